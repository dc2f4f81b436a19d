"""The search's speed-subset leaf bound (``optimize/leafbound.speed_subset_bound``) is the
maximum over the 16 speeds of :data:`BOUND_SPEEDS`, not merely some lower bound.

Soundness (the bound is at most the objective) is proven in ``test_solve.py`` and
``edges/test_search_ranked.py``; a bound equal to the full objective passes both, and only
costs the full 101-speed evaluation the bound is there to avoid. Here the bound's values are
compared with what the docstring says they are:

- T over BOUND_SPEEDS, from the plain reference of ``optimize/plain_reference.py`` (numpy and
  scipy per design, no mountopt code) at each of those speeds, on the designs whose peak the
  subset misses and on every 9th design (the reference is slow);
- the design-point displacement over BOUND_SPEEDS, on every design, from the engine's
  101-speed profile.

On every design of two random boxes (81 each; ``tests/random_boxes.py`` seeds with a
suspension mode inside the running range), designs whose peak lies between the subset's
speeds (a suspension mode inside the running range) have a bound strictly below their
objective: the test would see a bound taken over all speeds.

Written for issue 19: a mutant that dropped ``speeds=BOUND_SPEEDS`` survived.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.leafbound import BOUND_SPEEDS, speed_subset_bound

from ..random_boxes import random_box
from . import plain_reference
from .plain_reference import SPEEDS, BoxCase, evaluate
from .small_problems import box_problem, catalog

# The engine and the plain reference solve the same 6 × 6 systems in other orders; measured
# agreement ≤ 2e-15 relative on these designs (κ grows near resonance peaks): 1e-9 is far
# above that and far below the change between neighbouring speeds (≥ 1e-4 relative).
PLAIN_RTOL = 1e-9
# The subset and the profile are the same solves in other batch shapes: a few ulp.
SAME_RTOL = 1e-12


def _evaluator(case: BoxCase, candidates) -> LayoutEvaluator:
    data = box_problem(
        x0=case.x0, z0=case.z0, speed=case.speed, ratio=case.ratio, candidates=candidates
    ).model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    return LayoutEvaluator(design_space(load_problem_dict(data, catalog=catalog())))


@pytest.mark.parametrize("seed", [3, 12])  # boxes with suspension modes in the range
def test_the_speed_subset_bound_is_the_maximum_over_bound_speeds(seed, monkeypatch):
    case, candidates = random_box(seed)
    evaluator = _evaluator(case, candidates)
    choices = np.array(list(itertools.product(range(3), repeat=4)))  # every design
    bound_t, bound_u = speed_subset_bound(evaluator, choices)
    full_t, full_u = evaluator.responses(choices)
    speeds = np.linspace(*case.speed, SPEEDS)[BOUND_SPEEDS]
    monkeypatch.setattr(plain_reference, "SPEEDS", 1)  # one speed per plain evaluation
    # the plain reference (slow: its Jacobians per call) on the designs the subset misses the
    # peak of, and on every 9th design
    below = np.flatnonzero(bound_t < full_t * (1 - 1e-6))
    for d in np.union1d(below[:12], np.arange(0, len(choices), 9)):
        types = tuple(candidates[c] for c in choices[d])
        # the plain ratio at speed s: the reference's range reduced to the one speed s
        plain = max(evaluate(replace_speed(case, s), types).transmissibility for s in speeds)
        assert bound_t[d] == pytest.approx(plain, rel=PLAIN_RTOL), (seed, types)
    _, profile_u = evaluator.responses(choices, profile=True)
    np.testing.assert_allclose(bound_u, profile_u[:, BOUND_SPEEDS].max(axis=1), rtol=SAME_RTOL)
    # the subset misses the peak of some designs: their bound lies strictly below
    assert len(below) >= 3, seed
    assert np.sum(bound_u < full_u * (1 - 1e-6)) >= 3, seed


def replace_speed(case: BoxCase, speed: float) -> BoxCase:
    """``case`` with its running range reduced to the one speed ``speed`` [Hz]."""
    return BoxCase(case.x0, case.z0, (speed, speed), case.ratio)
