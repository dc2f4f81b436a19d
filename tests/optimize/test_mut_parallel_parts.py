"""The parts of the parallel search run in this process (issue 19, mutation testing).

`optimize/test_parallel.py` compares the ranked designs of ``--workers 2`` with one process;
the task body runs in forked workers, where mutmut's stats pass cannot trace it, and nothing
checked the merged counters or the progress reports. Here a task runs in this process on
the shared tables (`_init_worker` then `_task`, as a forked worker does), the merge is
checked against the parts' counters summed by hand, and the reports of a real parallel run
against the design count; the ranked designs against the plain per-design brute force of
`optimize/plain_reference.py` (numpy/scipy, no mountopt code).
"""

from __future__ import annotations

import multiprocessing
import time

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize import parallel as par
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .plain_reference import BoxCase, every_design
from .small_problems import box_problem

KEEP = 4
CASE = BoxCase(x0=0.21, z0=-0.08, speed=(18.0, 40.0), ratio=1.3)
CANDIDATES = ("soft", "medium", "hard")
STATE_KEYS = {"done", "total", "evaluated", "cut", "incumbent", "seconds"}


def _evaluator(**extra) -> LayoutEvaluator:
    problem = box_problem(
        x0=CASE.x0, z0=CASE.z0, speed=CASE.speed, ratio=CASE.ratio, candidates=CANDIDATES, **extra
    )
    return LayoutEvaluator(design_space(problem))


def _plain() -> list[tuple[float, tuple[int, ...]]]:
    rows = [
        (d.transmissibility, tuple(CANDIDATES.index(t) for t in d.types))
        for d in every_design(CASE, CANDIDATES)
        if d.feasible
    ]
    return sorted(rows)[:KEEP]


def _ranked(result) -> list[tuple[float, tuple[int, ...]]]:
    return [(v, tuple(int(x) for x in c)) for v, c in result.ranked]


def _same(got, want) -> None:
    # T to 1e-9 relative (the reference solves each design alone), the designs exactly
    assert [c for _, c in got] == [c for _, c in want]
    assert [v for v, _ in got] == pytest.approx([v for v, _ in want], rel=1e-9)


def test_a_task_on_the_shared_tables_publishes_its_best_and_its_counts():
    top = TypeSearch(_evaluator(), SearchOptions("transmissibility", batch=5, keep=KEEP))
    roots = par.split(top, 3)
    fork = multiprocessing.get_context("fork")
    values = fork.Array("d", [np.inf] * (len(roots) * KEEP))
    counts = fork.Array("d", [0.0] * (len(roots) * 3))
    par._init_worker(top, values, counts)
    start = time.perf_counter()
    parts = [par._task(i, roots[i : i + 1], start, None) for i in range(len(roots))]
    table = np.frombuffer(values.get_obj()).reshape(len(roots), KEEP)
    tally = np.frombuffer(counts.get_obj()).reshape(len(roots), 3)
    for i, (part, _) in enumerate(parts):
        mine = sorted(v for v, _ in part.candidates)[:KEEP]
        # row i holds task i's best values (inf where it has fewer), its final counts
        assert list(table[i, : len(mine)]) == mine
        assert np.all(np.isinf(table[i, len(mine) :]))
        assert tally[i, 1] == part.evaluated
        assert tally[i, 2] == part.pruned + part.response_cut
    # the parent's view of the tables: the keys of the one-process report, the sums
    state = par._state(top, values, counts, 81, start)
    assert set(state) == STATE_KEYS == set(top._state(81, start))
    assert state["done"] == int(tally[:, 0].sum()) + top.done
    assert state["evaluated"] == sum(p.evaluated for p, _ in parts)
    assert state["incumbent"] == pytest.approx(_plain()[0][0], rel=1e-9)
    assert state["total"] == 81

    # the merge: every counter is the parent's plus the parts' (summed here by hand)
    before = {
        "evaluated": top.result.evaluated,
        "pruned": top.result.pruned,
        "violations": dict(top.result.violations),
        "counts": dict(top.result.counts),
    }
    merged = par.merge(top, parts, start)
    for name in ("evaluated", "pruned"):
        assert getattr(merged, name) == before[name] + sum(getattr(p, name) for p, _ in parts)
    for key, value in before["violations"].items():
        assert merged.violations[key] == value + sum(p.violations.get(key, 0) for p, _ in parts)
    for key, value in before["counts"].items():
        assert merged.counts[key] == value + sum(p.counts[key] for p, _ in parts)
    assert sum(merged.violations.values()) > 0  # some designs fail: the sums are not all 0
    _same(_ranked(merged), _plain())


def test_the_reports_of_a_parallel_search_count_the_designs_of_the_whole_space():
    evaluator = _evaluator()
    reports: list[dict] = []
    progress: list[tuple[int, int]] = []
    result = search_types(
        evaluator,
        "transmissibility",
        keep=KEEP,
        batch=2,
        workers=2,
        report=reports.append,
        progress=lambda done, total: progress.append((done, total)),
    )
    _same(_ranked(result), _plain())
    assert reports and progress
    assert all(set(r) == STATE_KEYS for r in reports)
    assert {r["total"] for r in reports} == {81} == {t for _, t in progress}
    assert all(0 <= r["done"] <= 81 for r in reports)


def test_a_space_too_small_to_share_out_is_searched_in_this_process_with_its_reports():
    # the four mounts tied into one group (pairs chain): three designs, one root, so
    # search_in_parallel searches in this process, and must still report
    evaluator = _evaluator(pairs=(("M1", "M2"), ("M2", "M3"), ("M3", "M4")))
    assert evaluator.space.group_sizes == (3,)
    reports: list[dict] = []
    result = search_types(
        evaluator, "transmissibility", keep=KEEP, workers=2, report=reports.append
    )
    assert reports and all(r["total"] == 3 for r in reports)
    assert set(reports[-1]) == STATE_KEYS
    # against the brute force: the three designs with one type on every mount
    want = sorted(
        (d.transmissibility, (CANDIDATES.index(d.types[0]),))
        for d in every_design(CASE, CANDIDATES)
        if d.feasible and len(set(d.types)) == 1
    )[:KEEP]
    _same(_ranked(result), want)
