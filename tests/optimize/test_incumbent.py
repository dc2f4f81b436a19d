"""The seeds of the type search (:mod:`mountopt.optimize.incumbent`) against enumeration.

What is proven, on random boxes (:func:`.test_parallel.random_box`: duplicate types, so
objectives tie; cost or transmissibility) and random mirror-symmetric boxes (:func:`_mirrored`,
so one design per orbit is searched; the cost ones with a binding ``max_transmissibility``),
with seeding switched on for these small spaces and a
sample smaller than the space:

- the shortcut is sound: the seeded threshold (the ``keep``-th smallest seed value) is never
  below the ``keep``-th best objective of plain enumeration over one design per orbit, and every
  seed is a feasible canonical design whose value is enumeration's;
- the seeded search's ``ranked`` is the unseeded search's, with one worker and with two, and
  its optimum is enumeration's; every design is accounted for;
- a search stopped by its time limit still reports the seeds;
- the descent itself reaches a design no one-group change improves, valuing each design once.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize import design_space, incumbent
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import is_canonical

from .small_problems import catalog
from .test_parallel import _random_types, _ranked, random_box


def _mirrored(seed: int):
    """(problem, objective, rng): a random 4-mount box mirror-symmetric about z = 0 (centre
    of gravity and force in that plane), 3–5 random types, transmissibility, or cost with a
    ``max_transmissibility`` at the median T of every design (so that bound decides)."""
    rng = np.random.default_rng(5000 + seed)
    types = _random_types(rng, int(rng.integers(3, 6)))
    objective = ("transmissibility", "cost")[(seed // 2) % 2]
    data = box_machine(
        "mirrored",
        600.0,
        [float(rng.uniform(-0.2, 0.2)), 0.45, 0.0],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=tuple(types),
        force={"at": [float(rng.uniform(-0.3, 0.3)), 0.7, 0.0], "direction": [0.2, 1.0, 0.0]},
        speed_range=(float(rng.uniform(15, 35)), float(rng.uniform(40, 80))),
        design={"isolation_ratio": float(rng.uniform(1.2, 1.6)), "objective": objective},
    )
    problem = load_problem_dict(data, catalog=catalog(types))
    if objective == "cost":
        space = design_space(problem)
        every = np.stack(np.unravel_index(np.arange(space.size), space.group_sizes), axis=1)
        bound = float(np.median(LayoutEvaluator(space).transmissibility(every)))
        data["design"]["max_transmissibility"] = bound
        problem = load_problem_dict(data, catalog=catalog(types))
    return problem, objective, rng


def _box(seed: int):
    """Every other seed a mirrored box."""
    return _mirrored(seed) if seed % 2 else random_box(seed)


def _plain(evaluator, objective):
    """Every feasible design's objective by enumeration (no bounds, no symmetry): tuple → value."""
    plain = search_types(evaluator, objective, keep=10**6, use_bounds=False, use_symmetry=False)
    return {tuple(int(x) for x in c): v for v, c in plain.ranked}


@pytest.fixture
def seeding(monkeypatch):
    """Seeds on every space, however small, from a sample smaller than the space."""
    monkeypatch.setattr(incumbent, "SEED_ABOVE", 0)
    monkeypatch.setattr(incumbent, "SAMPLES", 48)
    monkeypatch.setattr(incumbent, "VALUED", 12)


def test_the_seeded_threshold_is_never_below_the_keep_th_best_of_enumeration(seeding):
    # 300 random boxes, keep 1–6. The soundness condition of seeding: the keep-th smallest
    # seed value is at least the keep-th best over the canonical feasible designs (what the
    # search ranks). Values to 1e-12 relative (the same solves in other batch shapes).
    # Counting a design and its mirror image as two seeds (no canonical filter) breaks it on
    # the symmetric boxes; an infeasible design, or one above max_transmissibility, among the
    # seeds breaks the membership check (each planted, each caught).
    seeded_some = symmetric_seeded = 0
    for seed in range(300):
        problem, objective, rng = _box(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        keep = int(rng.integers(1, 7))
        search = TypeSearch(evaluator, SearchOptions(objective, keep=keep))
        plain = _plain(evaluator, objective)
        designs = np.array(sorted(plain), dtype=np.int64).reshape(-1, search.n_groups)
        if search.perms and len(designs):
            designs = designs[is_canonical(designs, search.perms)]
        best = sorted(plain[tuple(int(x) for x in d)] for d in designs)
        for value, choice in search.seeds:
            key = tuple(int(x) for x in choice)
            assert key in plain, seed  # feasible, within every response bound
            assert value == pytest.approx(plain[key], rel=1e-12, abs=0.0), seed
        if search.perms and search.seeds:
            assert is_canonical(np.array([c for _, c in search.seeds]), search.perms).all()
        if len(best) >= keep:
            assert search.seeded >= best[keep - 1] * (1 - 1e-12), seed
        else:
            assert search.seeded == np.inf, seed
        seeded_some += bool(np.isfinite(search.seeded))
        symmetric_seeded += bool(search.perms) and bool(np.isfinite(search.seeded))
    # the threshold is finite on most boxes, symmetric ones included: the check bites
    assert seeded_some >= 150 and symmetric_seeded >= 60


@pytest.mark.parametrize("seed", range(24))
def test_the_seeded_search_ranks_the_designs_of_the_unseeded_one(seed, monkeypatch):
    # Exactly the same ranked list (values and choices: settle re-evaluates the final
    # candidates each alone), with one and with two workers; the optimum equals enumeration
    # to 1e-12 relative.
    problem, objective, rng = _box(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    keep = int(rng.integers(1, 6))
    batch = int(rng.integers(2, 9))
    unseeded = search_types(evaluator, objective, keep=keep, batch=batch)
    monkeypatch.setattr(incumbent, "SEED_ABOVE", 0)
    monkeypatch.setattr(incumbent, "SAMPLES", 48)
    seeded = search_types(evaluator, objective, keep=keep, batch=batch)
    two = search_types(evaluator, objective, keep=keep, batch=batch, workers=2)
    assert _ranked(seeded) == _ranked(unseeded)
    assert _ranked(two) == _ranked(unseeded)
    size = evaluator.space.size
    for result in (seeded, two):
        assert result.evaluated + result.pruned + result.orbits_skipped == size
        assert not result.timed_out
    plain = _plain(evaluator, objective)
    if plain:
        assert seeded.objective == pytest.approx(min(plain.values()), rel=1e-12, abs=0.0)
    else:
        assert seeded.best is None


def test_the_seeds_cut_more_than_the_search_alone(seeding, monkeypatch):
    # On most boxes a threshold known from the start lets the bounds cut designs the
    # unseeded search screens: summed over 24 boxes, fewer leaves are screened.
    screened = {True: 0, False: 0}
    for seed in range(24):
        problem, objective, _ = _box(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        for on in (True, False):
            monkeypatch.setattr(incumbent, "SEED_ABOVE", 0 if on else 10**9)
            screened[on] += search_types(evaluator, objective, keep=2).evaluated
    assert screened[True] < screened[False]


def test_a_timed_out_search_reports_the_seeds(seeding):
    # Stopped before its first leaf, the search still holds the seeds' best designs
    # (each a feasible design, settled like any candidate), and says it timed out.
    for seed in range(1, 30):
        problem, objective, _ = _box(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        search = TypeSearch(evaluator, SearchOptions(objective, keep=3))
        if not search.seeds:
            continue
        result = search.run(search.roots(), time.perf_counter() - 10.0, time_limit=1.0)
        assert result.timed_out and result.evaluated == 0
        assert _ranked(result)[0][1] == tuple(int(x) for x in search.seeds[0][1])
        assert result.objective == pytest.approx(search.seeds[0][0], rel=1e-12, abs=0.0)
        return
    pytest.fail("no box had seeds")


def test_the_descent_ends_where_no_one_group_change_improves():
    # Random tables on 4 groups of 2–6 choices (brute force over all designs): from every
    # start the descent ends at a design whose one-group neighbours are all no better; on
    # separable tables (a sum of per-group values) that is the global minimum. Each design is
    # valued once.
    rng = np.random.default_rng(7)
    for trial in range(200):
        sizes = rng.integers(2, 7, size=4)
        separable = trial % 2 == 0
        parts = [rng.normal(size=s) for s in sizes]
        table = (
            sum(np.meshgrid(*parts, indexing="ij")) if separable else rng.normal(size=tuple(sizes))
        )
        table = np.where(rng.random(table.shape) < 0.1, np.inf, table)  # some infeasible
        calls: list[int] = []

        def values(designs, table=table, calls=calls):
            calls.append(len(designs))
            return table[tuple(designs.T)]

        start = rng.integers(0, sizes)
        if not np.isfinite(table[tuple(start)]):
            continue
        memo = incumbent.descend(values, sizes, start[None], steps=100)
        assert sum(calls) == len(memo)  # each design valued once
        end = min(memo, key=memo.get)
        for g in range(4):
            for t in range(sizes[g]):
                other = list(end)
                other[g] = t
                assert table[tuple(other)] >= table[end]
        if separable and np.isfinite(table).all():
            assert table[end] == table.min()


@pytest.mark.parametrize("objective", ["transmissibility", "cost"])
def test_the_seeded_search_ranks_the_brute_force_best(objective, seeding):
    # edges/test_search_ranked.py's check with seeding on: on 24 random boxes the ranked list
    # equals, design by design, the keep best of the plain reference (numpy per design, no
    # mountopt code); values to 1e-9 relative as there (the reference solves each design
    # alone), designs exactly.
    from ..edges.test_search_ranked import SEEDS, _plain_ranked, _searched
    from ..random_boxes import random_box as ranked_box  # the boxes of that test

    for seed in SEEDS:
        case, candidates = ranked_box(seed)
        expected = _plain_ranked(case, candidates, objective)
        _, ranked = _searched(case, candidates, objective)
        assert [c for _, c in ranked] == [c for _, c in expected], seed
        for (value, _), (want, _) in zip(ranked, expected, strict=True):
            assert value == pytest.approx(want, rel=1e-9), seed


def test_the_descent_stops_stepping_at_its_budget():
    # 6 groups of 8 choices, a separable table whose minimum lies many steps away: with a
    # budget of 100 designs the descent stops after the step that reaches it (each step
    # values at most one neighbourhood, 1 + 6·7 designs), without the budget it goes on.
    sizes = np.full(6, 8)
    table = sum(np.meshgrid(*[np.arange(8.0)[::-1]] * 6, indexing="ij"))
    start = np.zeros((1, 6), dtype=np.int64)
    capped = incumbent.descend(lambda d: table[tuple(d.T)], sizes, start, steps=50, budget=100)
    assert 100 <= len(capped) < 100 + 43
    free = incumbent.descend(lambda d: table[tuple(d.T)], sizes, start, steps=50, budget=10**6)
    assert len(free) > len(capped) and min(free.values()) == table.min()
