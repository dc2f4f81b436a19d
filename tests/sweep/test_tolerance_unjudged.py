"""``tolerance_study`` counts the draws it could not judge (``unjudged``), never hides them.

A draw whose static point with the force–deflection curves is not verified is counted as not
feasible in ``feasible_share``; the ``unjudged`` column says how many there were, so a share
with any is read as a lower bound. With the kernel fallback made to fail, every draw of a
curve design is unjudged and none of a linear design; judged honestly, none is.
"""

from __future__ import annotations

import numpy as np

import mountopt
from mountopt.batch import BatchEvaluator, statics
from mountopt.optimize import design_space
from tests.batch.test_statics_verified import _failing_kernel, _flat_problem

SAMPLES = 6


def _designs(problem):
    space = design_space(problem)
    ids = np.arange(space.size)
    groups = np.stack(np.unravel_index(ids, space.group_sizes), axis=1)
    curved = BatchEvaluator(space).candidates.has_curve(space.mount_indices(groups)).any(axis=1)
    return ids.tolist(), curved


def test_tolerance_study_counts_unjudged_draws_in_their_own_column(monkeypatch):
    problem = _flat_problem()
    ids, curved = _designs(problem)
    honest = mountopt.tolerance_study(problem, ids, 0.05, SAMPLES, seed=2)
    assert (honest["unjudged"] == 0).all()
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)  # every curve point to the kernel
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    study = mountopt.tolerance_study(problem, ids, 0.05, SAMPLES, seed=2)
    np.testing.assert_array_equal(study["unjudged"].to_numpy(), np.where(curved, SAMPLES, 0))
    # an unjudged draw is never counted feasible; the linear designs keep their share
    assert (study.loc[curved, "feasible_share"] == 0.0).all()
    np.testing.assert_array_equal(
        study.loc[~curved, "feasible_share"], honest.loc[~curved, "feasible_share"]
    )
