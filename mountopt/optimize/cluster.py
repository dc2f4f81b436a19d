"""The type search on a Dask cluster (``solve --scheduler``): subtrees sharing the incumbent.

The same split as ``--workers`` (:mod:`mountopt.optimize.parallel`): the parent expands the top
of the tree with every bound until there are ``TASKS_PER_WORKER`` prefixes per Dask worker,
deals them out round-robin, and each task searches every completion of its prefixes. The
connection (a running scheduler, or ``local`` for a ``distributed.LocalCluster``) is the
sweep's :class:`mountopt.sweep.executors.DaskExecutor`.

The incumbent is shared through one ``distributed.Variable`` per task holding that task's best
``keep`` objective values; each task publishes its own row when it changes and reads the
others' at most every :data:`SHARE_SECONDS`, and cuts against the ``keep``-th smallest value of
the table it knows. Every value in it is the objective of a distinct feasible design (the
subtrees are disjoint), so that threshold is at least the final ``keep``-th best and the cut is
as sound as in one process; a stale table only holds larger values and cuts less. Hence, as for
``--workers``, ``ranked`` equals one process's: every design whose objective is at most the
final ``keep``-th best is evaluated in every run (module docstring of
:mod:`~mountopt.optimize.parallel`). The time limit is a deadline on the wall clock
(``time.time``), so a cluster whose clocks agree keeps it.
"""

from __future__ import annotations

import time
import uuid
from typing import Any

import numpy as np

from .discrete import DiscreteResult, SearchOptions, TypeSearch
from .evaluate import LayoutEvaluator
from .parallel import POLL, TASKS_PER_WORKER, merge, run_subtree, split

__all__ = ["SHARE_SECONDS", "search_on_dask"]

#: Seconds between a task's reads of the other tasks' best values (one scheduler call each).
SHARE_SECONDS = 0.5


def search_on_dask(
    evaluator: LayoutEvaluator,
    options: SearchOptions,
    scheduler: Any,
    workers: int = 1,
    time_limit: float | None = None,
    progress=None,
    report=None,
) -> DiscreteResult:
    """:func:`mountopt.optimize.discrete.search_types` as tasks of a Dask cluster.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        Positions and design space (sent to the workers once).
    options : SearchOptions
        What to minimise and which bounds to use.
    scheduler : str or distributed.Client
        ``tcp://host:port``, ``local`` (a LocalCluster of ``workers`` processes) or a client.
    workers : int
        Processes of a ``local`` cluster (1: one per core).
    time_limit, progress, report
        As for :func:`~mountopt.optimize.discrete.search_types`.
    """
    import os

    from ..sweep.executors import DaskExecutor

    start = time.perf_counter()
    deadline = None if time_limit is None else time.time() + time_limit
    with DaskExecutor(scheduler, workers if workers > 1 else (os.cpu_count() or 1)) as dask:
        top = TypeSearch(evaluator, options)
        roots = split(top, dask.workers * TASKS_PER_WORKER)
        if roots.shape[1] == top.n_groups or len(roots) < 2:
            return top.run(roots, start, time_limit, progress, report)  # too small to share
        n_tasks = min(len(roots), dask.workers * TASKS_PER_WORKER)
        names = _variables(dask.client, n_tasks, options.keep)
        try:
            shared_top = dask.client.scatter(top, broadcast=True, hash=False)
            futures = [
                dask.client.submit(
                    _dask_task,
                    shared_top,
                    i,
                    roots[i::n_tasks],
                    names,
                    deadline,
                    key=f"mountopt-solve-{names[0][-12:]}-{i}",
                )
                for i in range(n_tasks)
            ]
            parts = _collect(top, futures, start, progress, report)
        finally:
            _delete(dask.client, names)
    return merge(top, parts, start)


def _variables(client, n_tasks: int, keep: int) -> list[str]:
    """One Variable per task, every row at inf (nothing known yet)."""
    from distributed import Variable

    tag = uuid.uuid4().hex[:12]
    names = [f"mountopt-incumbent-{tag}-{i}" for i in range(n_tasks)]
    for name in names:
        Variable(name, client=client).set([float("inf")] * keep)
    return names


def _delete(client, names: list[str]) -> None:
    from distributed import Variable

    for name in names:
        try:
            Variable(name, client=client).delete()
        except Exception:  # the cluster may be gone: nothing to release then
            pass


def _collect(top: TypeSearch, futures: list, start: float, progress, report) -> list:
    """The tasks' results in task order, reporting progress while they run."""
    from distributed import wait

    total = int(np.prod(top.sizes))
    pending = list(futures)
    finished: dict[int, tuple] = {}
    while pending:
        try:
            wait(pending, timeout=POLL, return_when="FIRST_COMPLETED")
        except TimeoutError:
            pass
        still = []
        for future in pending:
            if future.done():
                finished[futures.index(future)] = future.result()
            else:
                still.append(future)
        pending = still
        state = _state(top, finished, total, start)
        if progress is not None:
            progress(state["done"], total)
        if report is not None:
            report(state)
    return [finished[i] for i in range(len(futures))]


def _state(top: TypeSearch, finished: dict, total: int, start: float) -> dict:
    """Progress of the finished tasks and the parent's cuts (keys of search_types' report)."""
    parts = [part for part, _ in finished.values()]
    done = top.done + sum(part.evaluated + part.pruned + part.orbits_skipped for part in parts)
    best = min((part.ranked[0][0] for part in parts if part.ranked), default=None)
    return {
        "done": done,
        "total": total,
        "evaluated": sum(part.evaluated for part in parts),
        "cut": top.result.pruned + sum(part.pruned + part.response_cut for part in parts),
        "incumbent": best,
        "seconds": time.perf_counter() - start,
    }


def _dask_task(top: TypeSearch, index: int, roots: np.ndarray, names: list[str], deadline):
    """One subtree search on a worker, sharing its best values through the Variables."""
    from distributed import Variable

    keep = top.options.keep
    rows = [Variable(name) for name in names]
    table = np.full((len(names), keep), np.inf)
    clock = {"read": -np.inf, "published": None}

    def shared(mine: list[float]) -> float:
        row = [float(v) for v in mine[:keep]] + [np.inf] * (keep - min(len(mine), keep))
        if row != clock["published"]:
            rows[index].set(row)
            clock["published"] = row
        now = time.monotonic()
        if now - clock["read"] >= SHARE_SECONDS:
            for i, variable in enumerate(rows):
                if i != index:
                    table[i] = variable.get()
            clock["read"] = now
        table[index] = row
        return float(np.partition(table.ravel(), keep - 1)[keep - 1])

    start = time.perf_counter()
    time_limit = None if deadline is None else max(0.0, deadline - time.time())
    return run_subtree(top, roots, start, time_limit, shared)
