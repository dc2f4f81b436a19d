"""The type search on several processes: subtrees sharing the incumbent (``solve --workers``).

The parent expands the top of the tree itself (with every bound of :class:`TypeSearch`) until
there are enough prefixes for the workers, then deals them out round-robin (the most promising
first in every task) to forked worker processes. Each task searches every completion of its
prefixes. The tasks share one table of objective values: each writes its own best ``keep``
values into its row, and every task cuts against the ``keep``-th smallest value of the whole
table — the values of ``keep`` distinct feasible designs (the tasks' subtrees are disjoint), so
the cut is as sound as in one process.

Why the result equals ``--workers 1``: every design whose objective is at most the final
``keep``-th best has a bound at most that value, never above any threshold a search uses
(thresholds only fall, and cuts are strict with a margin), so it is evaluated in every
run; ``ranked`` is then the ``keep`` smallest (objective, choice) pairs of the feasible
designs, whatever the order of evaluation. The statistics (designs evaluated, cut) depend on
when each incumbent was found and can differ between runs; the optimum and the status do not.
"""

from __future__ import annotations

import multiprocessing
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np

from .discrete import DiscreteResult, SearchOptions, TypeSearch, settle
from .evaluate import LayoutEvaluator

__all__ = ["TASKS_PER_WORKER", "merge", "run_subtree", "search_in_parallel", "split"]

#: Tasks per worker: several subtrees each, so one slow subtree does not idle the others.
TASKS_PER_WORKER = 8
#: Seconds between progress updates of the parent.
POLL = 0.5

_WORKER: dict = {}  # the forked worker's evaluator, options and shared tables


def search_in_parallel(
    evaluator: LayoutEvaluator,
    options: SearchOptions,
    workers: int,
    time_limit: float | None = None,
    progress=None,
    report=None,
) -> DiscreteResult:
    """:func:`mountopt.optimize.discrete.search_types` on ``workers`` processes.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        Positions and design space (inherited by the forked workers).
    options : SearchOptions
        What to minimise and which bounds to use.
    workers : int
        Worker processes (≥ 2).
    time_limit, progress, report
        As for :func:`~mountopt.optimize.discrete.search_types`.
    """
    start = time.perf_counter()
    top = TypeSearch(evaluator, options)
    roots = split(top, workers * TASKS_PER_WORKER)
    if roots.shape[1] == top.n_groups or len(roots) < 2:
        return top.run(roots, start, time_limit, progress, report)  # too small to share out
    n_tasks = min(len(roots), workers * TASKS_PER_WORKER)
    keep = options.keep
    values = multiprocessing.get_context("fork").Array("d", [np.inf] * (n_tasks * keep))
    counts = multiprocessing.get_context("fork").Array("d", [0.0] * (n_tasks * 3))
    total = int(np.prod(top.sizes))
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("fork"),
        initializer=_init_worker,
        initargs=(top, values, counts),
    )
    with pool:
        futures = [
            pool.submit(_task, i, roots[i::n_tasks], start, time_limit) for i in range(n_tasks)
        ]
        pending = set(futures)
        while pending:
            _, pending = wait(pending, timeout=POLL, return_when=FIRST_COMPLETED)
            state = _state(top, values, counts, total, start)
            if progress is not None:
                progress(state["done"], total)
            if report is not None:
                report(state)
        parts = [f.result() for f in futures]
    return merge(top, parts, start)


def split(top: TypeSearch, wanted: int) -> np.ndarray:
    """Prefixes left by the bounds at the first depth with at least ``wanted`` of them."""
    nodes = top.roots()
    while len(nodes) < wanted and nodes.shape[1] < top.n_groups - 1:
        nodes = top._expand(nodes)
        if not len(nodes):
            break
    return nodes


def _init_worker(top: TypeSearch, values, counts) -> None:
    _WORKER.update(top=top, values=values, counts=counts)


def _task(index: int, roots: np.ndarray, start: float, time_limit: float | None):
    """Search the completions of ``roots``; (result, distance of its closest design)."""
    top: TypeSearch = _WORKER["top"]
    values, counts = _WORKER["values"], _WORKER["counts"]
    keep = top.options.keep

    def shared(mine: list[float]) -> float:
        with values.get_lock():
            for i in range(keep):
                values[index * keep + i] = mine[i] if i < len(mine) else np.inf
            table = np.frombuffer(values.get_obj())
            return float(np.partition(table, keep - 1)[keep - 1])

    def report(state: dict) -> None:
        with counts.get_lock():
            counts[3 * index : 3 * index + 3] = [state["done"], state["evaluated"], state["cut"]]

    return run_subtree(top, roots, start, time_limit, shared, report)


def run_subtree(top: TypeSearch, roots, start, time_limit, shared, report=None):
    """One task: search every completion of ``roots`` with ``top``'s bound data, cutting
    against ``shared`` (see :class:`TypeSearch`); (result, distance of its closest design).
    ``report`` receives the task's final state too."""
    search = top.copy(shared)
    result = search.run(roots, start, time_limit, None, report)
    if report is not None:
        report(search._state(0, start))
    result.candidates = search.ranked  # with the designs tying the keep-th (settled by the parent)
    return result, search.best_score


def _state(top: TypeSearch, values, counts, total: int, start: float) -> dict:
    """The search's progress summed over the tasks (keys of ``search_types``' report)."""
    with counts.get_lock():
        done, evaluated, cut = np.frombuffer(counts.get_obj()).reshape(-1, 3).sum(axis=0)
    with values.get_lock():
        best = float(np.frombuffer(values.get_obj()).min())
    return {
        "done": int(done) + top.done,
        "total": total,
        "evaluated": int(evaluated),
        "cut": int(cut) + top.result.pruned,
        "incumbent": best if np.isfinite(best) else None,
        "seconds": time.perf_counter() - start,
    }


def merge(top: TypeSearch, parts: list, start: float) -> DiscreteResult:
    """One result from the tasks' results and the parent's cuts at the top of the tree."""
    out = top.result
    best_score = np.inf
    for part, score in parts:
        for name in (
            "evaluated",
            "feasible",
            "pruned",
            "orbits_skipped",
            "response_cut",
            "unjudged",
        ):
            setattr(out, name, getattr(out, name) + getattr(part, name))
        for key, value in part.violations.items():
            out.violations[key] = out.violations.get(key, 0) + value
        for key, value in part.counts.items():
            out.counts[key] += value
        if score < best_score:
            best_score, out.closest = score, part.closest
        for name in ("closest_isolated", "closest_rated"):
            mine, theirs = getattr(out, name), getattr(part, name)
            if theirs is not None and (mine is None or theirs[2] < mine[2]):
                setattr(out, name, theirs)
        out.robust_check = out.robust_check or part.robust_check
        out.timed_out = out.timed_out or part.timed_out
    ranked = [item for part, _ in parts for item in part.candidates]
    return settle(top.evaluator, top.options, out, ranked, start)
