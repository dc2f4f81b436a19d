"""Random boxes of the search tests: the 600 kg box of ``optimize/small_problems.py`` with a
random off-centre centre of gravity, running speeds, isolation ratio and candidate order.

``edges/test_search_ranked.py`` (the bounded search against a plain brute force) and
``edges/test_mut_robust_search.py`` (the robust search) draw their instances here, so that
seed s is the same box in both.
"""

from __future__ import annotations

import numpy as np

from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator

from .optimize.plain_reference import BoxCase
from .optimize.small_problems import box_problem


def random_box(seed: int) -> tuple[BoxCase, tuple[str, ...]]:
    """A random box and its candidate list in a random order: the search visits the cheapest
    child first, so with the types not listed by price its visiting order is not the
    lexicographic order of the choices that breaks ties."""
    rng = np.random.default_rng(seed)
    low = float(rng.uniform(8.0, 40.0))
    case = BoxCase(
        x0=float(rng.uniform(-0.3, 0.3)),
        z0=float(rng.uniform(-0.2, 0.2)),
        speed=(low, float(low * rng.uniform(1.3, 3.0))),
        ratio=float(rng.uniform(1.1, 1.8)),
    )
    return case, tuple(str(t) for t in rng.permutation(["soft", "medium", "hard"]))


def box_evaluator(
    case: BoxCase, candidates, objective: str = "transmissibility"
) -> LayoutEvaluator:
    """The evaluator of the box problem of ``case`` with ``candidates`` and ``objective``."""
    problem = box_problem(
        x0=case.x0,
        z0=case.z0,
        speed=case.speed,
        ratio=case.ratio,
        objective=objective,
        candidates=candidates,
    )
    return LayoutEvaluator(design_space(problem))
