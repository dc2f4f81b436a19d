"""The batched responses of a machine with two operating ranges against the kernel.

`batch/test_engine.py` covers problems with one operating range; here the box of the optimiser
tests runs in two (1–2 Hz, below its suspension modes, and 5–15 Hz, through them), whose
running cases the engine groups by range, each on its own speed grid. The second range's
resonances decide T, so evaluating its case on the first range's grid would show.
"""

from __future__ import annotations

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem, catalog
from .cases import random_designs, reference


def test_two_operating_ranges_give_the_kernel_transmissibility_of_each_design():
    # T of each design: the max over both ranges, their orders and their speeds, from
    # analyze of the design's own study (per-design kernel solves). 1e-8 relative as in
    # batch/test_engine.py (both sides exact; measured agreement ~1e-12).
    data = box_problem().model_dump()
    data["operation"] = [
        {"name": "slow", "speed_range": [1.0, 2.0]},
        {"name": "fast", "speed_range": [5.0, 15.0]},
    ]
    problem = load_problem_dict(data, catalog=catalog())
    groups = random_designs(problem, 4, seed=7)
    evaluator = BatchEvaluator(design_space(problem))
    force, _ = evaluator.responses(groups)
    expected = [reference(problem, g).transmissibility for g in groups]
    np.testing.assert_allclose(force, expected, rtol=1e-8)
    assert min(expected) > 1.5  # resonant: the fast range's, not the quasi-static T ≈ 1
