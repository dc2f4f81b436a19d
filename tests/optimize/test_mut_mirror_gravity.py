"""The mirror test compares gravity to its own tolerance, which is tighter on the bodies'
masses than the mass matrix's when rotary inertias dominate that matrix
(``optimize/symmetry._invariant``; issue 19).

Survivor ``_invariant`` mutmut_39 returned True (mirror kept, the remaining checks skipped)
when gravity was not invariant. With gravity along the vertical and a vertical mirror plane,
T g = g says that mirrored bodies weigh the same. T M Tᵀ = M says so too, but only to 1e-9 of
M's largest entry (with inertias of 1e5 kg m², 1e-4 kg), and the plane through the centre
of gravity moves with the masses, but only by δm·x/M. The gravity check holds the weights to
1e-9 of the largest (600 kg · g_n: 5.9e-6 N).

Reference: two 200 kg side bodies on the symmetric base at x = ±0.5, one of them 4.25e-9
heavier (8.5e-7 kg). Its weight differs by 8.3e-6 N, 1.4 times the gravity check's
tolerance; the plane moves by δm·x/M = 4.25e-10 m, so a side body's image misses the other by
8.5e-10 m, 1.4 times inside the position match's 1.2e-9 m (1e-9 × the 1.2 m extent); the mass
matrix differs by 1e-11 of its largest entry. The x mirror (and the half turn) must go and
the z mirror stay, from the data checks alone (``samples=0``); equal masses keep all three.
"""

from __future__ import annotations

import pytest

from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import group_symmetries

from .small_problems import load, symmetric_data

INERTIA = [[1.0e5, 0.0, 0.0], [0.0, 1.0e5, 0.0], [0.0, 0.0, 1.0e5]]  # kg m²: dominates M


def _two_sides(relative: float) -> dict:
    data = symmetric_data()
    for name, x, mass in (("left", -0.5, 200.0), ("right", 0.5, 200.0 * (1 + relative))):
        data["bodies"].append(
            {"name": name, "mass": mass, "cog": [x, 1.0, 0.0], "inertia": INERTIA}
        )
        data["joints"].append(
            {
                "name": f"J-{name}",
                "bodies": ["base", name],
                "at": [x, 0.8, 0.0],
                "stiffness": [5.0e7, 1.0e8, 5.0e7],
                "rotational_stiffness": [2.0e4, 2.0e4, 2.0e4],
            }
        )
    return data


@pytest.mark.parametrize(("relative", "kept"), [(0.0, 3), (4.25e-9, 1)])
def test_mirrored_bodies_must_weigh_the_same_to_the_gravity_tolerance(relative, kept):
    space = design_space(load(_two_sides(relative)))
    assert len(group_symmetries(space, LayoutEvaluator(space), samples=0)) == kept
