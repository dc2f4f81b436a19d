"""A response bound is met by a design whose value equals it: ``max_transmissibility``,
``max_displacement`` and ``max_floor_motion`` are upper bounds (docs/problem-file.md), met with
equality as the kernel reference reads them (``reference.evaluate``: value ≤ bound), in the
ranking's mask too (``optimize/objective.objective_values``; issue 19).

Survivor ``objective_values`` mutmut_63 made the floor-motion bound strict (``<``): no test put
a design exactly on a bound. The bound here is set to one design's own value, as the same
evaluator computes it (the values do not depend on the bounds, and the same batch of the same
designs gives the same floats), so the design lies on the bound to the last bit; the mask must
be exactly the designs at or below it.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.objective import objective_values

from .small_problems import box_problem, catalog

#: Bound → (objective read with it, which output of the evaluator it bounds).
BOUNDS = {
    "max_transmissibility": ("transmissibility", "responses", 0),
    "max_displacement": ("displacement", "responses", 1),
    "max_floor_motion": ("floor_motion", "floor_responses", 1),
}


def _problem(**limits):
    data = box_problem().model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box", **limits)
    data["floor_excitations"] = [
        {
            "name": "tram",
            "direction": [0.0, 1.0, 0.0],
            "displacement": 1e-5,
            "wave_speed": 60.0,
            "wave_direction": [1.0, 0.0, 0.0],
        }
    ]
    return load_problem_dict(data, catalog=catalog())


@pytest.mark.parametrize("bound", list(BOUNDS))
def test_a_design_on_the_bound_meets_it(bound):
    kind, method, column = BOUNDS[bound]
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    free = LayoutEvaluator(design_space(_problem()))
    values = getattr(free, method)(choices)[column]
    on = int(np.argsort(values)[len(values) // 2])  # the median design: others lie above it
    limit = float(values[on])
    expected = values <= limit
    assert expected[on] and 0 < expected.sum() < len(values)  # a mixed mask, with `on` in it
    bounded = LayoutEvaluator(design_space(_problem(**{bound: limit})))
    within = objective_values(bounded, choices, kind)[1]
    np.testing.assert_array_equal(within, expected)
