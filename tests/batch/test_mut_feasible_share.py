"""``batch/tolerance.feasible_share`` (the yield of one design) against a per-draw reference.

The reference follows the documented contract: ``samples`` uniform draws of each stiffness in
[1 − tol, 1 + tol] from ``numpy.random.default_rng(seed)``, then every vertex of the box
(4 mounts: 16), each judged on its own by the eigenvalue screen (``frequencies=True``, one
design per call), not by the batched inertia verdict. Written for issue 19: no test of the
mutation selection called this function, so its mutants survived.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator, tolerance
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem


@pytest.mark.parametrize("batch", [7, tolerance.BATCH])
@pytest.mark.parametrize(("choice", "tol"), [((0, 2, 0, 1), 0.3), ((1, 0, 1, 2), 0.2)])
def test_the_yield_counts_the_draws_and_vertices_that_stay_feasible(
    monkeypatch, batch, choice, tol
):
    # Both designs are feasible at nominal stiffness and partly infeasible within the box
    # (found by a scan of the 81 box designs), so a share of 0 or 1 fails. batch=7 splits
    # the 56 mount sets over 8 batches of the loop.
    monkeypatch.setattr(tolerance, "BATCH", batch)
    evaluator = BatchEvaluator(design_space(box_problem()))
    samples, seed = 40, 5
    draws = np.random.default_rng(seed).uniform(1 - tol, 1 + tol, size=(samples, 4))
    corners = np.array(list(itertools.product([1 - tol, 1 + tol], repeat=4)))
    ok = [
        bool(evaluator.screen(np.array([choice]), row[None], frequencies=True).feasible[0])
        for row in np.vstack([draws, corners])
    ]
    got = tolerance.feasible_share(evaluator, np.array(choice), tol, samples=samples, seed=seed)
    assert got["tolerance"] == tol
    assert (got["samples"], got["corners"]) == (samples, 16)
    assert got["corners_feasible"] == sum(ok[samples:])
    assert 0 < got["corners_feasible"] < 16
    # shares of counts: exact fractions
    assert got["uniform_share"] == sum(ok[:samples]) / samples
    assert got["feasible_share"] == sum(ok) / (samples + 16)


def test_the_yield_of_vertices_alone_has_no_uniform_share():
    evaluator = BatchEvaluator(design_space(box_problem()))
    got = tolerance.feasible_share(evaluator, np.array([1, 0, 1, 2]), 0.2, samples=0)
    assert got["uniform_share"] is None
    assert got["feasible_share"] == got["corners_feasible"] / 16
