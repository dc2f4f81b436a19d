"""The search's bounds and cuts against a plain brute force, over the whole ranked list.

`optimize/test_solve.py` compares the optimum of a few problems; a bound that cuts a design
of the best few (a threshold taken from the best instead of the keep-th best, a cut that also
removes ties, a window in the wrong units, children labelled in the wrong order) can leave
the optimum alone. Here random box problems (off-centre centre of gravity, random running
speeds and isolation ratios, so that the frequency cut bites at different depths) are
searched with every bound on and compared, design by design, with the ``keep`` best feasible
designs of `optimize/plain_reference.py` (numpy/scipy per design, no mountopt code).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from ..optimize.plain_reference import BoxCase, every_design
from ..optimize.small_problems import box_problem

KEEP = 7


def _case(seed: int) -> BoxCase:
    rng = np.random.default_rng(seed)
    low = float(rng.uniform(8.0, 40.0))
    return BoxCase(
        x0=float(rng.uniform(-0.3, 0.3)),
        z0=float(rng.uniform(-0.2, 0.2)),
        speed=(low, float(low * rng.uniform(1.3, 3.0))),
        ratio=float(rng.uniform(1.1, 1.8)),
    )


def _plain_ranked(case: BoxCase, objective: str) -> list[tuple[float, tuple[int, ...]]]:
    """The keep best feasible designs by (objective, choice), choices as indices 0..2."""
    index = {"soft": 0, "medium": 1, "hard": 2}
    rows = [
        (getattr(d, objective), tuple(index[t] for t in d.types))
        for d in every_design(case)
        if d.feasible
    ]
    return sorted(rows)[:KEEP]


def _searched(case: BoxCase, objective: str, **options):
    problem = box_problem(
        x0=case.x0, z0=case.z0, speed=case.speed, ratio=case.ratio, objective=objective
    )
    evaluator = LayoutEvaluator(design_space(problem))
    result = search_types(evaluator, objective=objective, keep=KEEP, batch=5, **options)
    return result, [(v, tuple(int(x) for x in c)) for v, c in result.ranked]


SEEDS = range(24)


@pytest.mark.parametrize("objective", ["transmissibility", "cost"])
def test_the_ranked_designs_of_the_bounded_search_are_the_brute_force_best(objective):
    # Each instance: the ranked list (values and designs) equals the plain reference's keep
    # best. Values to 1e-9 relative (the reference solves each design's 6×6 system on its
    # own; the search batches them), designs exactly: costs are sums of integer prices, so
    # their ties are exact and broken by the choice in both; the transmissibilities of
    # different designs of these asymmetric boxes are far apart (checked below).
    # batch=5 makes the search expand and cut level by level in many small batches.
    cut_some = 0
    for seed in SEEDS:
        case = _case(seed)
        expected = _plain_ranked(case, objective)
        result, ranked = _searched(case, objective)
        assert len(ranked) == len(expected), seed
        for (value, choice), (want, want_choice) in zip(ranked, expected, strict=True):
            assert value == pytest.approx(want, rel=1e-9), seed
            assert choice == want_choice, seed
        if objective == "transmissibility" and len(expected) > 1:
            values = np.array([v for v, _ in expected])
            assert np.all(np.diff(values) > 1e-7 * values[1:]), seed  # no near-ties
        cut_some += result.pruned + result.response_cut > 0
    # the bounds cut on most instances, so each cut is exercised against the reference
    assert cut_some >= len(SEEDS) // 2


def test_the_bounded_search_finds_every_feasible_design_when_few_are_feasible():
    # With keep above the number of feasible designs, ranked must hold all of them: no
    # bound may cut a feasible design (the frequency cut is the only cut then, as the
    # incumbent's threshold stays infinite).
    checked = 0
    for seed in range(60):
        case = _case(1000 + seed)
        feasible = [d for d in every_design(case) if d.feasible]
        if not 0 < len(feasible) < KEEP:
            continue
        _, ranked = _searched(case, "transmissibility")
        assert len(ranked) == len(feasible), seed
        checked += 1
    assert checked >= 3
