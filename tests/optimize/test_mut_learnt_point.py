"""The worst point learnt for each lead quantity is that quantity's own (leafbound.learn).

The cascade of speed-subset cuts starts at the grid points where the incumbents attain their
maxima of the lead quantity (:class:`mountopt.optimize.leafbound.LeafBound`). Over a speed
range that spans the suspension modes (3–30 Hz), the floor-force ratio T and the displacement
of a design point peak at different speeds for most designs (the premise is asserted), so a
bound that learnt the displacement's point while leading on T would still be sound, but would
start from the wrong speed: the learnt point must be the argmax of the lead quantity itself.

Reference: the quantity at each of the 101 grid points alone, by ``subset_values`` with a
one-point subset (the engine's per-speed path, not the profile the bound reads), over all 81
designs of the box.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.leafbound import GRID_POINTS, LeafBound, subset_values

from .small_problems import box_problem, catalog

RTOL = 1e-12  # the same solves in other batch shapes: a few ulp apart


def _evaluator() -> LayoutEvaluator:
    data = box_problem(speed=(3.0, 30.0)).model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    return LayoutEvaluator(design_space(load_problem_dict(data, catalog=catalog())))


def _per_point(evaluator, choices, quantity) -> np.ndarray:
    columns = [
        subset_values(evaluator, choices, {quantity}, np.array([p]))[quantity]
        for p in range(GRID_POINTS)
    ]
    return np.stack(columns, axis=1)  # (D, 101)


@pytest.mark.parametrize("lead", ["transmissibility", "displacement"])
def test_the_learnt_worst_point_is_the_argmax_of_the_lead_quantity(lead):
    evaluator = _evaluator()
    assert evaluator.constant_forces  # the profile path of LeafBound._profile
    choices = np.array(list(np.ndindex(*evaluator.space.group_sizes)))
    force = _per_point(evaluator, choices, "transmissibility")
    disp = _per_point(evaluator, choices, "displacement")
    assert np.sum(force.argmax(axis=1) != disp.argmax(axis=1)) > len(choices) // 2  # premise
    bound = LeafBound(evaluator, lead)
    assert bound.lead == lead
    bound.learn(choices)
    values = force if lead == "transmissibility" else disp
    for c, row in zip(choices, values, strict=True):
        point = bound.worst[tuple(int(x) for x in c)]
        assert row[point] == pytest.approx(row.max(), rel=RTOL), (c, point, int(row.argmax()))


def test_the_learnt_worst_floor_force_point_is_its_argmax_under_speed_dependent_forces():
    # Every excitation kind over two operating ranges (unbalances grow as Ω²): no constant
    # forces, so the bound takes the lead quantity point by point. The reference is the
    # engine's running responses at each grid point alone.
    from ..excitations.test_engine_running import running_box

    evaluator = LayoutEvaluator(design_space(running_box("loss")))
    assert not evaluator.constant_forces
    choices = np.array(list(np.ndindex(*evaluator.space.group_sizes)))[::3]
    values = np.stack(
        [
            evaluator.running_responses(choices, speeds=np.array([p])).floor_force
            for p in range(GRID_POINTS)
        ],
        axis=1,
    )
    assert np.sum(values.argmax(axis=1) != 0) > len(choices) // 2  # premise: not the first point
    bound = LeafBound(evaluator, "floor_force")
    assert bound.lead == "floor_force"
    bound.learn(choices)
    for c, row in zip(choices, values, strict=True):
        point = bound.worst[tuple(int(x) for x in c)]
        assert row[point] == pytest.approx(row.max(), rel=RTOL), (c, point, int(row.argmax()))
