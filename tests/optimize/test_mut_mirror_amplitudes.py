"""Force excitations pair across a mirror only when their amplitudes agree to
``MIRROR_TOLERANCE`` (1e-9 relative), not to numpy's default 1e-5
(``optimize/symmetry._same_amplitude``; issue 19).

Survivor ``_same_amplitude`` mutmut_10 dropped ``rtol=MIRROR_TOLERANCE``: two forces at mirror
points whose amplitudes differ by 1e-7 then passed the data checks, and only the sampled guard
(which compares evaluated designs, a backstop) refused the mirror. The data checks must refuse
it on their own: ``samples=0`` switches the guard off. The forces carry amplitude tables over
speed: their unit loads then map exactly and the amplitude curves alone differ (a constant
amplitude is part of the load vector, compared to the same tolerance by ``_loads_map``).

Reference: the symmetric box (``small_problems.symmetric_data``) keeps its two mirrors and
their half turn (3 permutations) with equal forces at x = ±0.3 on z = 0. An amplitude 1e-7
larger on one side breaks the x mirror (and so the half turn); the z mirror maps each force
onto itself and stays (1 permutation). 1e-11 is round-off, below the tolerance: all 3 stay.
"""

from __future__ import annotations

import copy

import pytest

from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import group_symmetries

from .small_problems import load, symmetric_data


def _two_forces(relative: float) -> dict:
    data = symmetric_data()
    left = data["excitations"][0]
    right = copy.deepcopy(left)
    left["at"], right["at"] = [0.3, 1.2, 0.0], [-0.3, 1.2, 0.0]
    right["name"] = "f-mirrored"
    del left["amplitude"], right["amplitude"]
    left["amplitude_table"] = {"speed_hz": [20.0, 70.0], "amplitude": [100.0, 150.0]}
    right["amplitude_table"] = {
        "speed_hz": [20.0, 70.0],
        "amplitude": [100.0, 150.0 * (1 + relative)],
    }
    data["excitations"].append(right)
    return data


@pytest.mark.parametrize(("relative", "kept"), [(0.0, 3), (1e-11, 3), (1e-7, 1), (1e-3, 1)])
@pytest.mark.parametrize("samples", [0, 8], ids=["data checks alone", "with the guard"])
def test_mirrored_forces_pair_only_with_amplitudes_equal_to_the_tolerance(relative, kept, samples):
    space = design_space(load(_two_forces(relative)))
    assert len(group_symmetries(space, LayoutEvaluator(space), samples=samples)) == kept
