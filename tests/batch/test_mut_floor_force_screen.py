"""The floor force of a screened batch is read from the screen alone, with the screen's own
stiffness (``batch/engine.BatchEvaluator.floor_force(screen=...)``; issue 19).

Survivor ``floor_force`` mutmut_6 dropped ``screen=screen``: every selected test also passed
the designs, so the state was recomputed from them and nothing changed. The sweep's table,
its robustness study and the mirror guard pass the screen only (no designs), and a screen
made under a stiffness factor (a rubber tolerance) carries stiffness the designs alone do not.

References: the same designs given explicitly (the nominal screen: exactly the same floats,
both from ``batch/statics``), and the problem with every mount's ``stiffness_scale`` at the
screen's factor, which scales the catalogue values before the engine sees them (another code
path: ``model.edit.scaled_type``); 1e-12 relative, the rounding of k·s taken in another order.
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem, catalog

FACTOR = 1.1  # 10 % stiffer mounts


def test_the_floor_force_of_a_screen_uses_the_screens_state():
    evaluator = BatchEvaluator(design_space(box_problem()))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    nominal = evaluator.floor_force(screen=evaluator.screen(choices))
    np.testing.assert_array_equal(nominal, evaluator.floor_force(choices))
    stiffer = evaluator.floor_force(screen=evaluator.screen(choices, np.full(4, FACTOR)))
    data = box_problem().model_dump()
    for mount in data["mounts"]:
        mount["stiffness_scale"] = FACTOR
    scaled = BatchEvaluator(design_space(load_problem_dict(data, catalog=catalog())))
    np.testing.assert_allclose(stiffer, scaled.floor_force(choices), rtol=1e-12, atol=0)
    assert np.all(np.abs(stiffer / nominal - 1) > 1e-4)  # the factor changes every design
