"""``--workers N``: this process and N − 1 helpers share the chunks; the rows and the files do
not depend on who computed which chunk, and the hand-out rule keeps every process busy."""

from __future__ import annotations

import heapq
from concurrent.futures import wait

import numpy as np
import pandas as pd
import pytest

import mountopt
from mountopt.sweep import executors, run_sweep
from mountopt.sweep.executors import HELPER_WINDOW, ProcessExecutor, handout, worth_helpers
from mountopt.sweep.table import evaluate_chunk, make_plan

from ..optimize.small_problems import box_problem


@pytest.fixture(scope="module")
def reference():
    return mountopt.sweep(box_problem(), chunk=10)


@pytest.fixture
def counted(monkeypatch):
    """Chunks evaluated in this process (the helpers run their own, unpatched, module), and
    helpers started after the first chunk however short the sweep, and made ready before this
    process's second chunk, so that they get chunks at once."""
    seen: list[int] = []

    def parent_chunk(plan, index):
        if plan.designs > executors.WARM_DESIGNS:  # not the warm-up's two designs
            seen.append(index)
        return evaluate_chunk(plan, index)

    start = ProcessExecutor._start

    def start_and_wait(self, plan):
        start(self, plan)
        wait(self._probes)

    monkeypatch.setattr(executors, "HELPER_START_SECONDS", 0.0)
    monkeypatch.setattr(executors, "evaluate_chunk", parent_chunk)
    monkeypatch.setattr(ProcessExecutor, "_start", start_and_wait)
    return seen


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_chunks_split_between_processes_give_the_same_rows_and_bytes(
    reference, tmp_path, counted, suffix
):
    one, two = tmp_path / f"one{suffix}", tmp_path / f"two{suffix}"
    run_sweep(box_problem(), one, workers=1, chunk=10)
    counted.clear()  # the one-worker run above went through the same patched function
    run = run_sweep(box_problem(), two, workers=2, chunk=10)
    chunks = run.plan.chunks
    assert run.executor == "processes" and run.workers == 2
    # both kinds of process computed chunks: this one the first and at least one per round
    # (the rule never hands out the last queued chunk), the ready helper three at once
    assert counted[0] == 0 and 2 <= len(counted) <= chunks - 3
    assert len(set(counted)) == len(counted)
    pd.testing.assert_frame_equal(run.table.to_pandas(), reference, check_exact=True)
    assert one.read_bytes() == two.read_bytes()


def test_three_workers_give_the_same_rows(reference, counted):
    run = run_sweep(box_problem(), workers=3, chunk=10)  # the same chunks as the reference
    assert run.executor == "processes" and run.workers in (2, 3)  # those that computed
    assert 2 <= len(counted) <= run.plan.chunks - 3
    pd.testing.assert_frame_equal(run.table.to_pandas(), reference, check_exact=True)


def test_a_single_pending_chunk_starts_no_helper(monkeypatch):
    monkeypatch.setattr(executors, "HELPER_START_SECONDS", 0.0)
    plan = make_plan(box_problem(), chunk=100)
    assert plan.chunks == 1
    executor = ProcessExecutor(2)
    got = {}
    with executor:
        executor.run(plan, [0], got.__setitem__)
        assert executor._pool is None and executor._probes == []
    assert (executor.name, executor.workers) == ("in-process", 1)
    assert got[0].equals(evaluate_chunk(plan, 0))


def test_a_sweep_too_short_for_a_helper_runs_here_and_says_so(reference, tmp_path):
    # 9 chunks of about a millisecond: far below the helpers' start-up
    started = []
    executor = ProcessExecutor(2)
    executor._start = started.append
    plan = make_plan(box_problem(), chunk=10)
    got = {}
    with executor:
        executor.run(plan, range(plan.chunks), got.__setitem__)
    assert started == [] and (executor.name, executor.workers) == ("in-process", 1)
    run = run_sweep(box_problem(), tmp_path / "box.csv", workers=2, chunk=10)
    assert (run.executor, run.workers) == ("in-process", 1)
    pd.testing.assert_frame_equal(run.table.to_pandas(), reference, check_exact=True)


def test_helpers_start_only_when_the_chunks_left_outlast_twice_their_start_up(monkeypatch):
    monkeypatch.setattr(executors, "HELPER_START_SECONDS", 2.0)
    assert not worth_helpers(5, 0.0)  # before this process's first chunk is timed
    assert not worth_helpers(1, 10.0)  # one chunk left: this process takes it
    assert not worth_helpers(8, 0.5)  # 4 s exactly: the gain would not pay the start-up
    assert worth_helpers(8, 0.5001) and worth_helpers(2, 2.01) and worth_helpers(1000, 0.01)
    assert not worth_helpers(399, 0.01) and not worth_helpers(7, 0.28)  # a 78 125 sweep


def test_closing_ends_every_helper_ready_or_not():
    plan = make_plan(box_problem(), chunk=10)
    executor = ProcessExecutor(3)
    executor._start(plan)
    processes = list(executor._pool._processes.values())
    assert len(processes) == 2
    executor.close()  # at once: the helpers are (very likely) still warming up
    for p in processes:
        p.join(timeout=10)
    assert not [p for p in processes if p.is_alive()]


# -- the hand-out rule ------------------------------------------------------------------------
def test_handout_gives_nothing_without_a_ready_helper_or_a_queued_chunk():
    for q in range(30):
        for r in range(10):
            assert not handout(q, r, 0)
    for h in range(1, 6):
        for r in range(10):
            assert not handout(0, r, h)


def test_handout_never_gives_away_the_last_chunk_nor_beyond_the_window():
    for h in range(1, 8):
        for r in range(0, 3 * HELPER_WINDOW * h):
            assert not handout(1, r, h)  # this process always has a chunk to do
            for q in range(1, 200):
                if handout(q, r, h):
                    assert r < HELPER_WINDOW * h
                    # with it, the helpers hold at most their share of what is left
                    assert (r + 1) / (q + r) <= h / (h + 1) + 1e-12


def test_handout_fills_the_window_while_the_queue_is_long():
    for h in range(1, 8):
        q = (HELPER_WINDOW * h + 1) * (h + 1)
        r = 0
        while handout(q, r, h):
            q, r = q - 1, r + 1
        assert r == HELPER_WINDOW * h


def test_handout_stops_exactly_at_the_share():
    # h/(h+1) of the remaining: one helper and four chunks left, none running: it gets two
    assert handout(4, 0, 1) and handout(3, 1, 1) and not handout(2, 2, 1)
    assert handout(2, 0, 1) and not handout(1, 1, 1)  # two left: one each
    assert handout(3, 0, 2) and handout(2, 1, 2) and not handout(1, 2, 2)


def _simulate(n, helpers, ready_at, t_parent, t_helper):
    """The run loop of ProcessExecutor on a clock: which process computes which chunk, and
    when everything is done. Helpers run their handed-out chunks first come, first served."""
    queue, done, clock = list(range(n)), [], 0.0
    free_at = [max(0.0, r) for r in ready_at]  # helper k can start its next chunk then
    running: list[tuple[float, int]] = []  # (finish time, chunk)
    while queue or running:
        ready = sum(r <= clock for r in ready_at)
        while handout(len(queue), len(running), ready):
            k = min((k for k in range(helpers) if ready_at[k] <= clock), key=free_at.__getitem__)
            start = max(clock, free_at[k])
            free_at[k] = start + t_helper
            heapq.heappush(running, (free_at[k], queue.pop(0)))
        if queue:
            done.append(queue.pop(0))
            clock += t_parent
        else:
            clock = max(clock, running[0][0])
        while running and running[0][0] <= clock:
            done.append(heapq.heappop(running)[1])
    return sorted(done), clock


def test_simulated_sweeps_do_every_chunk_once_and_finish_near_the_ideal():
    rng = np.random.default_rng(20261223)
    for _ in range(3000):
        n = int(rng.integers(2, 120))
        helpers = int(rng.integers(1, 5))
        t_parent = float(rng.uniform(0.5, 1.5))
        t_helper = t_parent * float(rng.uniform(0.5, 2.0))  # a helper up to twice as fast/slow
        ready_at = list(rng.uniform(0.0, 5.0, helpers) * rng.integers(0, 2))
        done, end = _simulate(n, helpers, ready_at, t_parent, t_helper)
        assert done == list(range(n))
        # this process alone, and the ideal split with every helper busy from its ready time
        alone = n * t_parent
        ideal = min(alone, _ideal_end(n, ready_at, t_parent, t_helper))
        # never slower than this process alone, and at most 2.5 chunks off the ideal (the
        # tail: this process's last chunk and a helper's running one with the one queued
        # behind it; measured worst 2.03, and 7.9 with a window of 2: a window too small for
        # a fast helper fails here)
        assert end <= alone + 1e-9
        assert end <= ideal + 2.5 * max(t_parent, t_helper) + 1e-9


def _ideal_end(n, ready_at, t_parent, t_helper):
    """When n chunks are done if work divided like a fluid: every process busy from its ready
    time (this process from 0), by bisection of the chunks done by time t (increasing)."""
    lo, hi = 0.0, n * t_parent
    for _ in range(100):
        t = 0.5 * (lo + hi)
        done = t / t_parent + sum(max(0.0, t - r) / t_helper for r in ready_at)
        lo, hi = (t, hi) if done < n else (lo, t)
    return hi
