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


def test_the_evaluators_yield_is_the_tolerance_modules():
    evaluator = BatchEvaluator(design_space(box_problem()))
    choice = np.array([0, 2, 0, 1])
    direct = tolerance.feasible_share(evaluator, choice, 0.25, samples=30, seed=9)
    assert evaluator.feasible_share(choice, 0.25, 30, 9) == direct
    assert evaluator.feasible_share(choice, 0.25, 30, 10) != direct  # the seed is passed on
    # the same defaults (1000 draws, seed 0) on both
    defaults = tolerance.feasible_share(evaluator, choice, 0.25)
    assert evaluator.feasible_share(choice, 0.25) == defaults


def test_operating_point_and_floor_force_are_the_screens_and_the_running_responses():
    # The static state of operating_point against the screen's (both from batch/statics:
    # exactly the same floats), and floor_force against running_responses
    # with and without a chunk and a given screen (the kernel check of running_responses is
    # batch/test_ranges_mutants.py).
    evaluator = BatchEvaluator(design_space(box_problem()))
    choices = np.array(list(itertools.product(range(3), repeat=4)))[::4]
    screen = evaluator.screen(choices)
    scale = np.linspace(0.8, 1.2, 4)
    state = evaluator.operating_point(choices)
    np.testing.assert_array_equal(state.load, screen.load)
    np.testing.assert_array_equal(state.compression, screen.compression)
    assert state.stiffness.shape == (len(choices), 4, 6)
    scaled = evaluator.screen(choices, scale)
    load_s = evaluator.operating_point(choices, np.tile(scale, (len(choices), 1))).load
    np.testing.assert_array_equal(load_s, scaled.load)
    assert not np.array_equal(load_s, state.load)
    reference = evaluator.running_responses(choices).floor_force
    assert np.all(np.isfinite(reference))
    np.testing.assert_array_equal(evaluator.floor_force(choices), reference)
    # in chunks of 3 the batched products that build the operators round 1–2 ulp
    # differently (batch/test_running_vectors.py, the step test): equal to 1e-14, not bitwise
    np.testing.assert_allclose(evaluator.floor_force(choices, 3), reference, rtol=1e-14, atol=0)
    np.testing.assert_array_equal(evaluator.floor_force(choices, screen=screen), reference)
