"""`TypeSearch.copy`: a fresh search with the parent's bound data (issue 19, mutation testing).

The parallel search (`optimize/parallel.run_subtree`) hands each subtree to ``top.copy(shared)``
in a forked worker, where mutmut's stats pass cannot see it, so no selected test called it.
Here the copies run in this process, one per subtree, and are checked against the plain
per-design brute force of `optimize/plain_reference.py` (numpy/scipy, no mountopt code).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch
from mountopt.optimize.evaluate import LayoutEvaluator

from .plain_reference import BoxCase, every_design
from .small_problems import box_problem

KEEP = 4
CASE = BoxCase(x0=0.21, z0=-0.08, speed=(18.0, 40.0), ratio=1.3)
CANDIDATES = ("soft", "medium", "hard")


def _top() -> TypeSearch:
    problem = box_problem(
        x0=CASE.x0, z0=CASE.z0, speed=CASE.speed, ratio=CASE.ratio, candidates=CANDIDATES
    )
    evaluator = LayoutEvaluator(design_space(problem))
    return TypeSearch(evaluator, SearchOptions("transmissibility", batch=5, keep=KEEP))


def _plain(first: int | None = None) -> list[tuple[float, tuple[int, ...]]]:
    """The KEEP best feasible (T, choice) of the brute force, within the subtree whose first
    mount takes candidate ``first`` (all designs when None)."""
    rows = [
        (d.transmissibility, tuple(CANDIDATES.index(t) for t in d.types))
        for d in every_design(CASE, CANDIDATES)
        if d.feasible
    ]
    return sorted(r for r in rows if first is None or r[1][0] == first)[:KEEP]


def _ranked(search: TypeSearch) -> list[tuple[float, tuple[int, ...]]]:
    return [(v, tuple(int(x) for x in c)) for v, c in search.ranked[:KEEP]]


def _same(got, want) -> None:
    # T to 1e-9 relative (the reference solves each design alone, the search in batches);
    # the designs exactly (no near-ties: checked in `edges/test_search_ranked.py`'s boxes)
    assert [c for _, c in got] == [c for _, c in want]
    assert [v for v, _ in got] == pytest.approx([v for v, _ in want], rel=1e-9)


def test_a_copy_made_after_a_full_search_starts_fresh_and_finds_its_subtrees_best():
    top = _top()
    assert top.perms == []  # no mirror: every subtree holds its own designs, none skipped
    top.run(top.roots(), time.perf_counter())
    _same(_ranked(top), _plain())  # the parent's own search, for the record
    assert top.done > 0
    leaf_cuts = 0
    for first in range(len(CANDIDATES)):
        published: list[list[float]] = []

        def shared(mine: list[float], published=published) -> float:
            published.append(list(mine))
            return np.inf  # nothing known elsewhere: the copy cuts on its own incumbent

        search = top.copy(shared)
        # fresh: nothing of the parent's search carried over (its incumbent would cut the
        # subtree's designs worse than the parent's keep best)
        assert search.ranked == [] and search.done == 0 and search.result.best is None
        assert search.leaf is not top.leaf  # the leaf bound learns per search
        roots = np.array([[first]], dtype=np.int64)
        search.run(roots, time.perf_counter())
        want = _plain(first)
        _same(_ranked(search), want)
        # and it cuts exactly as a search built afresh for the subtree: the same bound data
        # (symmetries, stiffness ranges, prices, and a leaf bound on the same objective: the
        # leaf cut, `response_cut`, happens in subtree 0, checked below)
        fresh = _top()
        fresh.run(roots, time.perf_counter())
        for count in ("evaluated", "pruned", "response_cut", "feasible"):
            assert getattr(search.result, count) == getattr(fresh.result, count), (first, count)
        leaf_cuts += search.result.response_cut
        # the copy publishes its incumbent through the callable it was given
        assert published, first
        assert published[-1][: len(want)] == pytest.approx([v for v, _ in want], rel=1e-9)
    assert leaf_cuts > 0
    # the parent is untouched by its copies
    _same(_ranked(top), _plain())
