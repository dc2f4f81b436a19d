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
from ..random_boxes import box_evaluator, random_box

KEEP = 7


def _plain_ranked(case: BoxCase, candidates, objective: str) -> list[tuple[float, tuple]]:
    """The keep best feasible designs by (objective, choice), choices as candidate indices."""
    rows = [
        (getattr(d, objective), tuple(candidates.index(t) for t in d.types))
        for d in every_design(case, candidates)
        if d.feasible
    ]
    return sorted(rows)[:KEEP]


def _searched(case: BoxCase, candidates, objective: str, **options):
    evaluator = box_evaluator(case, candidates, objective)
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
        case, candidates = random_box(seed)
        expected = _plain_ranked(case, candidates, objective)
        result, ranked = _searched(case, candidates, objective)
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
        case, candidates = random_box(1000 + seed)
        feasible = [d for d in every_design(case, candidates) if d.feasible]
        if not 0 < len(feasible) < KEEP:
            continue
        _, ranked = _searched(case, candidates, "transmissibility")
        assert len(ranked) == len(feasible), seed
        checked += 1
    assert checked >= 3


def test_the_leaf_bound_never_cuts_a_design_tying_the_threshold():
    # The leaf bound (the objective over a subset of the speeds) cuts a design only when it
    # is strictly above the keep-th best by more than the tie band (2·TIE relative): a
    # design whose own objective equals the threshold, or lies within the band below it,
    # must stay, or which of two tied designs is ranked depends on the search order. The
    # subset holds both ends of the speed range, where the floor force of most of these
    # designs peaks, so for them the bound equals the objective (checked below).
    from mountopt.optimize.leafbound import TIE, LeafBound, speed_subset_bound

    def _speed_subset_cut(evaluator, leaves, objective, threshold):
        # the search's own leaf cut, before any incumbent has taught it a worst speed
        return LeafBound(evaluator, objective).cut(
            leaves, evaluator.screen(leaves), threshold, ranked=[]
        )

    for seed in range(6):
        case, candidates = random_box(seed)
        evaluator = box_evaluator(case, candidates)
        choices = np.array(np.meshgrid(*[range(3)] * 4, indexing="ij")).reshape(4, -1).T
        full = evaluator.transmissibility(choices)
        bound, _ = speed_subset_bound(evaluator, choices)
        assert np.all(bound <= full * (1 + 1e-12))  # a lower bound (max over a subset)
        tight = np.abs(bound - full) <= 1e-12 * full
        assert tight.sum() >= 10, seed  # the tie case is exercised on many designs
        for threshold in (full, full * (1 - 0.5 * TIE)):
            for i in np.flatnonzero(tight):
                cut = _speed_subset_cut(
                    evaluator, choices[i : i + 1], "transmissibility", float(threshold[i])
                )
                assert not cut[0], (seed, i)
        # and it does cut a design clearly above the threshold
        cut = _speed_subset_cut(evaluator, choices, "transmissibility", float(full.min()))
        assert cut[full > full.min() * 1.01].all()


@pytest.mark.parametrize("speed", [(12.0, 30.0), (10.0, 40.0)])
def test_the_closest_rated_design_is_the_one_least_deep_in_the_window(speed):
    # The infeasibility report names, among the designs within their load ratings, the one
    # whose modes sit least deep inside the forbidden window [lo, hi] = [f1/r, f2·r]:
    # depth = Σ over modes inside of min(f/lo − 1, 1 − f/hi), written out here from the plain
    # reference's frequencies. Depth to 1e-9 relative (the frequencies agree to 1e-9).
    case = BoxCase(speed=speed)
    candidates = ("hard", "medium", "soft")  # the softest design, least deep, is screened last
    lo, hi = speed[0] / case.ratio, speed[1] * case.ratio
    depths, plain = {}, {}
    for d in every_design(case, candidates):
        plain[tuple(candidates.index(t) for t in d.types)] = d
        if d.load_ok:
            f = d.frequency_hz
            inside = (f >= lo) & (f <= hi)
            depths[tuple(candidates.index(t) for t in d.types)] = float(
                np.where(inside, np.minimum(f / lo - 1, 1 - f / hi), 0.0).sum()
            )
    # without bounds every design is screened (the frequency cut skips designs in the window)
    result, _ = _searched(case, candidates, "transmissibility", use_bounds=False)
    choice, row, depth = result.closest_rated
    best = min(depths.values())
    assert depth == pytest.approx(best, rel=1e-9, abs=1e-12)
    key = tuple(int(x) for x in choice)
    assert depths[key] == pytest.approx(best, rel=1e-9, abs=1e-12)
    # the reported row is that design's: its frequencies and loads
    np.testing.assert_allclose(row["frequency_hz"], plain[key].frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(row["load"], plain[key].load_n, rtol=1e-9)
    # the choice matters: the least deep design is not the first rated one screened
    assert min(depths, key=depths.get) != min(depths)


@pytest.mark.parametrize(
    ("objective", "needs"),
    [
        ("floor_motion", "floor_excitations and point"),
        ("floor_transmissibility", "floor_excitations and point"),
        ("displacement", "[operation] speed_range, excitations and point"),
    ],
)
def test_an_undefined_objective_names_what_it_needs(objective, needs):
    # The box has no design point and no floor excitation: asked for directly (the loader
    # refuses such a problem file), the search refuses the objective by name, saying what
    # the problem lacks, instead of ranking designs by nan.
    problem = box_problem()
    evaluator = LayoutEvaluator(design_space(problem))
    message = f"objective {objective!r} is undefined for this problem (it needs {needs})"
    with pytest.raises(ValueError) as caught:
        search_types(evaluator, objective=objective)
    assert str(caught.value) == message


def test_the_diagnosis_is_recorded_only_when_asked_for():
    # Without diagnose the search leaves `blocking` empty (and keeps its leaf bound); with it,
    # every constraint of the box gets its best value among the designs meeting the others.
    case, candidates = random_box(0)
    plain, _ = _searched(case, candidates, "transmissibility")
    asked, _ = _searched(case, candidates, "transmissibility", diagnose=True)
    assert plain.blocking == {}
    assert set(asked.blocking) == {"isolation", "load range"}
    assert plain.objective == pytest.approx(asked.objective, rel=1e-12)
