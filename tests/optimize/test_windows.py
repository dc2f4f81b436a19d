"""The frequency node bound with several isolation windows (several operating ranges).

What is proven, on random boxes with two or three operating ranges (so the evaluator has no
single speed range) and random orders:

- a node cut by :meth:`TypeSearch._frequency_cut` has no completion that meets isolation
  (every completion enumerated and screened), on thousands of random partial assignments;
- the region bound (:func:`mountopt.optimize.regions._excluded`) with slack 0 excludes only
  assignments that fail isolation;
- the search's optimum equals plain enumeration, and the bound does cut (the windows are
  used: before, several ranges switched the bound off).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.regions import _excluded

from .small_problems import box_problem, catalog, random_ranges
from .test_parallel import _random_types


def _machine(seed: int):
    """A random 4-mount box with 5–7 types and 2–3 operating ranges at random orders."""
    rng = np.random.default_rng(seed)
    types = _random_types(rng, int(rng.integers(5, 8)))
    data = box_problem(candidates=tuple(types), types=types, ratio=1.15).model_dump()
    ranges = random_ranges(rng)
    data["operation"] = ranges
    data["design"]["objective"] = "transmissibility" if seed % 2 else "cost"
    problem = load_problem_dict(data, catalog=catalog(types))
    return problem, rng


def _completions(prefix: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    rest = [range(int(n)) for n in sizes[len(prefix) :]]
    return np.array([tuple(prefix) + c for c in itertools.product(*rest)], dtype=np.int64)


@pytest.mark.parametrize("seed", range(8))
def test_no_window_cut_removes_a_design_that_meets_isolation(seed):
    problem, rng = _machine(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    assert evaluator.study.speed_range_hz is None  # several ranges: no single window
    search = TypeSearch(evaluator, SearchOptions(problem.design.objective))
    assert len(search.windows) == len(evaluator.isolation_windows) >= len(problem.operation)
    sizes = search.sizes
    iso = evaluator.screen(_completions(np.zeros(0, dtype=np.int64), sizes)).isolation_ok
    all_designs = _completions(np.zeros(0, dtype=np.int64), sizes)
    index = {tuple(c): i for i, c in enumerate(all_designs)}
    cut_count = 0
    for depth in (1, 2, 3):
        prefixes = np.stack([rng.integers(0, sizes[g], 200) for g in range(depth)], axis=1)
        cut = search._frequency_cut(prefixes)
        cut_count += int(cut.sum())
        for prefix in prefixes[cut]:
            rows = [index[tuple(c)] for c in _completions(prefix, sizes)]
            assert not iso[rows].any(), (seed, prefix)
    # the region bound, with no slack, is the same test on complete assignments
    excluded = _excluded(evaluator, all_designs, 0.0)
    assert not np.any(excluded & iso)
    assert cut_count > 0 or excluded.sum() == 0


@pytest.mark.parametrize("seed", [1, 3, 6, 8, 11, 13])  # seeds with feasible designs
def test_search_with_several_windows_equals_enumeration(seed):
    problem, _ = _machine(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    objective = problem.design.objective
    found = search_types(evaluator, objective)
    plain = search_types(evaluator, objective, keep=10**6, use_bounds=False, use_symmetry=False)
    assert plain.best is not None and found.best is not None
    # same solves in other batch shapes: 1e-12 relative
    assert found.objective == pytest.approx(plain.objective, rel=1e-12, abs=0.0)
    best = [tuple(c) for v, c in plain.ranked if v <= plain.objective * (1 + 1e-12)]
    assert tuple(found.best) in best
    assert found.evaluated + found.pruned + found.orbits_skipped == evaluator.space.size


def test_several_windows_prune_some_random_machine():
    # Across the seeds the frequency bound does cut nodes (it was off with several ranges).
    pruned = 0
    for seed in range(20, 30):
        problem, _ = _machine(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        pruned += search_types(evaluator, problem.design.objective).pruned
    assert pruned > 0
