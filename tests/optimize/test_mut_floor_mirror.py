"""A floor excitation that a mirror reverses keeps that mirror (``symmetry._floor_map``).

The machine of ``small_problems.symmetric_data`` is mirror-symmetric about x = 0 and z = 0.
A floor excitation along x with no travelling wave is mapped by the x mirror onto its
negative and by the z mirror onto itself. The response is linear in the excitation and every
quantity the search reads is an amplitude, so a sign-reversed excitation is as invariant as an
unchanged one (as `_loads_map` treats force excitations: "the same set up to the sign
of each"): all three permutations stay.
Along z the roles swap.
"""

from __future__ import annotations

import copy

import pytest

from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import group_symmetries

from .small_problems import load, symmetric_data


def _with_floor(direction: list[float]) -> dict:
    data = symmetric_data()
    data["floor_excitations"] = [{"name": "floor", "direction": direction, "displacement": 1e-5}]
    return data


@pytest.mark.parametrize("direction", [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
def test_a_floor_excitation_reversed_by_a_mirror_keeps_every_mirror(direction):
    problem = load(copy.deepcopy(_with_floor(direction)))
    space = design_space(problem)
    # samples=0: the checks on the data (the proof) alone decide
    found = group_symmetries(space, LayoutEvaluator(space), samples=0)
    # z mirror, x mirror, half turn (the four mounts M1 (+,+), M2 (+,−), M3 (−,+), M4 (−,−))
    assert sorted(p.tolist() for p in found) == [[1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]]


def test_an_oblique_floor_excitation_keeps_no_mirror():
    # Along x + z each mirror maps the direction onto neither itself nor its negative.
    problem = load(_with_floor([1.0, 0.0, 1.0]))
    space = design_space(problem)
    assert group_symmetries(space, LayoutEvaluator(space), samples=0) == []
