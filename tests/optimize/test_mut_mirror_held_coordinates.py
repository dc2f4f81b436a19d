"""Mirror symmetry with held coordinates: the reflection maps every kept coordinate onto a
kept one, whatever ``analysis.dofs`` keeps (``optimize/symmetry._coordinate_map``; issue 19).

``_coordinate_map`` returned None (no mirror) when a kept coordinate's image was not kept,
a branch no model can reach: every body keeps the same coordinates (``Model.kept``) and the
reflection maps coordinate c of a body onto coordinate c of its image. Its mutant
(``_invariant`` mutmut_10) survived for that reason, and the branch was removed. These tests
pin what the removal rests on, for the two-body symmetric machine (the head maps onto
itself, the four mounts in pairs) under the planar motion in x–y (which the x mirror maps
onto itself with rz reversed), the translations only, one coordinate, and the paper's three
coordinates: the mirrors are found, and the answer under them (the optimum, or
infeasible) equals the enumeration of all 81 designs by the kernel (``reference.py``).
"""

from __future__ import annotations

import pytest

from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import group_symmetries

from .reference import optimal_designs
from .small_problems import load, symmetric_data


@pytest.mark.parametrize("dofs", [["x", "y", "rz"], ["x", "y", "z"], ["y"], ["y", "rx", "rz"]])
def test_mirrors_are_found_under_held_coordinates_and_keep_the_optimum(dofs):
    data = symmetric_data(two_bodies=True)
    data.setdefault("analysis", {})["dofs"] = dofs
    problem = load(data)
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    assert evaluator.model.n_dofs == 2 * len(dofs)
    assert len(group_symmetries(space, evaluator)) == 3  # two mirrors and the half turn
    value, designs = optimal_designs(problem)
    result = solve(problem)
    if not designs:  # no design is feasible by enumeration (so with y, rx, rz here)
        assert result.status == "infeasible"
        return
    assert result.status == "optimal" and result.search["mirror_images_skipped"] > 0
    # 1e-9: the evaluator and the kernel solve the same systems by different factorisations
    assert result.objective == pytest.approx(value, rel=1e-9)
    assert {m.name: m.type for m in result.mounts} in designs
