"""The worst point learnt skips the speeds where the lead quantity is undefined.

The floor-force ratio T = |F_floor| / amplitude is undefined (nan) where the excitation's
amplitude is zero: a force whose amplitude table is 0 N up to 15 Hz, run over 8–30 Hz, has T
undefined at the lower speeds of the grid. ``LeafBound.learn`` must record the speed where T
is largest among the defined ones (numpy's ``nanargmax``), not an undefined one.

Reference: T at each grid point alone, by the engine's running responses with a one-point
subset; ``numpy.nanargmax`` of that row.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.leafbound import GRID_POINTS, LeafBound

from .small_problems import box_problem, catalog

RTOL = 1e-12  # the same solves in other batch shapes: a few ulp apart
FORCE = {
    "name": "force",
    "kind": "force",
    "body": "box",
    "at": [0.3, 0.7, 0.1],
    "direction": [0.2, 1.0, 0.1],
    # 0 N up to 15 Hz (PCHIP keeps a flat segment flat), then rising to 150 N
    "amplitude_table": {"speed_hz": [0.0, 15.0, 20.0, 45.0], "amplitude": [0, 0, 100, 150]},
}


def _evaluator() -> LayoutEvaluator:
    data = box_problem().model_dump()
    data["excitations"] = [FORCE]
    data.pop("operation", None)
    data["operation"] = [{"name": "run", "speed_range": [8.0, 30.0], "orders": [1]}]
    return LayoutEvaluator(design_space(load_problem_dict(data, catalog=catalog())))


def test_the_learnt_worst_point_is_the_largest_defined_value_not_an_undefined_one():
    evaluator = _evaluator()
    assert not evaluator.constant_forces  # the point-by-point path of the bound
    choices = np.array(list(np.ndindex(*evaluator.space.group_sizes)))
    values = np.stack(
        [
            evaluator.running_responses(choices, speeds=np.array([p])).transmissibility
            for p in range(GRID_POINTS)
        ],
        axis=1,
    )
    undefined = ~np.isfinite(values)
    assert undefined[:, 0].all() and not undefined.all(axis=1).any()  # premise: some of each
    bound = LeafBound(evaluator, "transmissibility")
    bound.learn(choices)
    for c, row in zip(choices, values, strict=True):
        point = bound.worst[tuple(int(x) for x in c)]
        assert np.isfinite(row[point]), (c, point)
        assert row[point] == pytest.approx(np.nanmax(row), rel=RTOL), (c, point)
