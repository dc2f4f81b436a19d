"""The robust search (``search_types(robust=…)``) against a brute force over every design.

The reference screens all 81 designs of each random box at once with the robust screen
(``BatchEvaluator.robust_screen``: every vertex of the ±tol box) and ranks the robustly
feasible ones by the plain reference's objective (``optimize/plain_reference.py``). The
search instead checks robustness best-first in chunks, only for designs that could enter its
best ``keep`` (``discrete._robust_entrants``), and stops early: a wrong stop, chunk or order
changes the ranked list. Written for issue 19: no selected test ran the robust search.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize.discrete import search_types

from ..optimize.plain_reference import every_design
from ..random_boxes import box_evaluator, random_box
from .test_search_ranked import KEEP


@pytest.mark.parametrize("objective", ["cost", "transmissibility"])
def test_the_robust_search_ranks_the_brute_force_best_robust_designs(objective):
    # Values to 1e-9 relative (as in test_search_ranked: per-design solves against batched
    # ones), designs exactly (cost ties are exact sums of prices, broken by the choice).
    tol = 0.12
    fewer = 0
    for seed in range(10):
        case, candidates = random_box(seed)
        evaluator = box_evaluator(case, candidates, objective)
        designs = list(every_design(case, candidates))
        choices = np.array([[candidates.index(t) for t in d.types] for d in designs])
        robust, _ = evaluator.robust_screen(choices, tol)
        expected = sorted(
            (getattr(d, objective), tuple(int(x) for x in c))
            for d, c, ok in zip(designs, choices, robust.feasible, strict=True)
            if ok
        )[:KEEP]
        nominal = sum(d.feasible for d in designs)
        fewer += len(expected) < min(KEEP, nominal)  # robustness removed some of the best
        result = search_types(evaluator, objective=objective, keep=KEEP, batch=5, robust=tol)
        ranked = [(v, tuple(int(x) for x in c)) for v, c in result.ranked]
        assert len(ranked) == len(expected), seed
        for (value, choice), (want, want_choice) in zip(ranked, expected, strict=True):
            assert value == pytest.approx(want, rel=1e-9), seed
            assert choice == want_choice, seed
    assert fewer >= 1  # the tolerance bites on some instance
