"""Where the chunks of a sweep are evaluated: in-process, a local process pool, or Dask.

Every executor runs the same function, :func:`mountopt.sweep.table.evaluate_chunk`, on the
same chunk boundaries, and hands each finished chunk's rows back to the calling process, which
alone writes files. So the rows do not depend on the executor, and a Dask cluster needs no
shared file system (only mountopt installed on its workers).

At most a few chunks per worker are in flight at any time: memory stays bounded by the chunk
size, and an interrupt (Ctrl-C) loses at most the chunks being computed.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from .table import SweepPlan, evaluate_chunk

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["Executor", "make_executor"]

OnResult = Callable[[int, "pa.Table"], None]

_worker_plan: SweepPlan | None = None


#: How often a worker checks that the sweep that started it is still alive [s].
PARENT_CHECK_SECONDS = 0.5


#: Chunks in flight per ready helper: one computing and two queued behind it, so that a helper
#: up to twice as fast as this process (which also writes every chunk) does not run dry while
#: this process finishes a chunk of its own before handing out more (2 was not enough in the
#: simulation of ``tests/sweep/test_workers.py``: up to 8 chunks lost at a speed ratio of 2).
HELPER_WINDOW = 3

#: What starting the helpers costs before they compute [s]: from the start of the pool to a
#: helper's readiness probe, measured 1.6–2.6 s at load 2.5–6 on two cores
#: (``bench_sweep.py --workers``, benchmarks/README.md "sweep --workers 2").
HELPER_START_SECONDS = 2.0

#: Designs a helper evaluates (and discards) to warm up [-].
WARM_DESIGNS = 2


def _init_worker(plan: SweepPlan, parent: int) -> None:
    """Process-pool initializer: keep the plan; leave Ctrl-C to the parent; die with it; warm up.

    With ``forkserver`` a worker is the child of the fork server, not of the sweep, so
    neither a closed pipe nor ``PR_SET_PDEATHSIG`` tells it that the sweep was killed
    (``kill -9`` left the workers, the fork server and the resource tracker running, about
    400 MB). A daemon thread polls the sweep's process id and ends the worker when it is gone.
    Then :func:`_warm_up`.
    """
    global _worker_plan
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_plan = plan
    import threading

    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()
    _warm_up(plan)


def _warm_up(plan: SweepPlan) -> None:
    """Evaluate the plan's first :data:`WARM_DESIGNS` designs and discard them.

    That imports what a chunk needs, loads the compiled kernels from numba's cache and builds
    the evaluator (kept per plan token and reused by every chunk): about 2 s on the first
    chunk otherwise. Responses are computed for both designs (``all``) unless the plan has
    none, so the response kernels load even where the first designs fail the screen. A
    failure here is left to the real chunks, which report it.
    """
    count = min(plan.designs, WARM_DESIGNS)
    responses = "none" if plan.responses == "none" else "all"
    with contextlib.suppress(Exception):
        evaluate_chunk(replace(plan, designs=count, chunk=count, responses=responses), 0)


def worth_helpers(chunks_left: int, chunk_seconds: float) -> bool:
    """Whether starting the helpers can shorten the sweep.

    Parameters
    ----------
    chunks_left : int
        Chunks not yet started.
    chunk_seconds : float
        This process's fastest chunk so far [s] (its one-time warm-up done before); 0 before
        its first (then False: a first chunk is always done here, and timed).

    Returns
    -------
    bool
        True when at least two chunks are left and they would keep this process busy for
        longer than twice :data:`HELPER_START_SECONDS`. A helper joins after about S =
        HELPER_START_SECONDS, so on a rest R it saves about (R − S)/2 with one helper, while
        its start-up takes CPU from this process where no core is idle (measured on two
        shared cores: a helper started after the first chunk of a 78 125-design sweep,
        R ≈ 2 s, made it 0.82× one worker; the parent slowed by about 0.4 S while the helper
        started): worth it for R > S (1 + 2 · 0.4) ≈ 2 S.
    """
    return chunks_left >= 2 and chunks_left * chunk_seconds > 2 * HELPER_START_SECONDS


def handout(queued: int, running: int, ready: int) -> bool:
    """Whether to hand one more chunk to the helpers, or keep it for this process.

    Parameters
    ----------
    queued : int
        Chunks not yet handed out (this process takes the next one itself).
    running : int
        Chunks handed to the helpers and not yet collected.
    ready : int
        Helpers that have finished their warm-up.

    Returns
    -------
    bool
        True while the ready helpers hold fewer than :data:`HELPER_WINDOW` chunks each and,
        with one more, would hold at most their share ``ready / (ready + 1)`` of the chunks
        still to do (``queued + running``): near the end the last chunks stay with this
        process instead of queueing behind a helper's while this process waits. The share
        never reaches the last queued chunk (``queued = 1`` gives False), so this process
        always has one to do; no ready helper, nothing handed out.
    """
    share = (running + 1) * (ready + 1) <= ready * (queued + running)
    return running < HELPER_WINDOW * ready and share


def _ready() -> bool:
    """A helper's readiness probe: runs once its initializer (the warm-up) has finished."""
    return True


def _exit_with_parent(parent: int) -> None:
    import time

    while True:
        time.sleep(PARENT_CHECK_SECONDS)
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:  # the id now names another user's process: ours is gone
            os._exit(1)


def _pool_chunk(index: int) -> tuple[int, pa.Table, int]:
    assert _worker_plan is not None
    return index, evaluate_chunk(_worker_plan, index), os.getpid()


def _dask_chunk(plan: SweepPlan, index: int) -> tuple[int, pa.Table]:
    return index, evaluate_chunk(plan, index)


class Executor:
    """Evaluate chunks and pass each result to a callback in the calling thread.

    Subclasses implement :meth:`run`; :meth:`close` releases their resources.
    """

    name = "in-process"
    workers = 1

    def run(self, plan: SweepPlan, pending: Iterable[int], on_result: OnResult) -> None:
        """Evaluate the pending chunks (any order), calling ``on_result(index, table)``."""
        for index in pending:
            on_result(index, evaluate_chunk(plan, index))

    def close(self) -> None:
        """Release workers, clusters and connections."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ProcessExecutor(Executor):
    """This process and ``workers − 1`` helper processes (``forkserver``: no fork of a
    threaded parent), all evaluating chunks.

    This process warms up (:func:`_warm_up`), evaluates the first chunk itself and times it;
    the helpers are started only if the chunks left are worth it (:func:`worth_helpers`).
    They start in the background: each imports the package, loads the compiled kernels and
    builds the evaluator (:func:`_init_worker`, about 2 s) while this process goes on
    evaluating chunks; a helper gets chunks only once it is ready (:func:`handout`). A sweep
    finished before the helpers are ready does not wait for them. So the start-up of the pool
    runs beside useful work instead of before it (benchmarks/README.md, "sweep --workers 2").

    After :meth:`run`, :attr:`name` and :attr:`workers` say what was used: ``processes`` and
    1 + the helpers that evaluated a chunk, or ``in-process`` and 1 when none did.

    Parameters
    ----------
    workers : int
        Processes evaluating chunks, this one included.
    """

    name = "processes"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool = None
        self._probes: list = []

    def run(self, plan: SweepPlan, pending: Iterable[int], on_result: OnResult) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait

        queue, running, fastest, helped = deque(pending), set(), 0.0, set()
        if len(queue) >= 2:
            _warm_up(plan)  # the one-time cost, so that the first chunk is timed alone
        try:
            while queue or running:
                if self._pool is None and worth_helpers(len(queue), fastest):
                    self._start(plan)
                ready = sum(p.done() for p in self._probes)
                while handout(len(queue), len(running), ready):
                    running.add(self._pool.submit(_pool_chunk, queue.popleft()))
                if queue:
                    index, start = queue.popleft(), time.perf_counter()
                    on_result(index, evaluate_chunk(plan, index))
                    took = time.perf_counter() - start
                    fastest = took if fastest == 0.0 else min(fastest, took)
                    finished = {f for f in running if f.done()}
                else:
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                running -= finished
                for future in finished:
                    index, table, pid = future.result()
                    helped.add(pid)
                    on_result(index, table)
        except BaseException:
            for future in running:
                future.cancel()
            self._terminate()
            raise
        # what was used: the processes that evaluated chunks
        self.workers = 1 + len(helped)
        self.name = "processes" if helped else "in-process"

    def _start(self, plan: SweepPlan) -> None:
        """Start the helpers (one readiness probe each, which also spawns it)."""
        from concurrent.futures import ProcessPoolExecutor

        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else None
        context = multiprocessing.get_context(method)
        if method == "forkserver":
            # Nothing imported in the fork server: its imports would hold up this process
            # (the first start of a helper waits for them); the helpers warm up themselves.
            context.set_forkserver_preload([])
        helpers = self.workers - 1
        self._pool = ProcessPoolExecutor(
            max_workers=helpers,
            mp_context=context,
            initializer=_init_worker,
            initargs=(plan, os.getpid()),
        )
        self._probes = [self._pool.submit(_ready) for _ in range(helpers)]

    def _terminate(self) -> None:
        """End the helpers now, whatever they are doing (their chunks are lost)."""
        pool, self._pool, self._probes = self._pool, None, []
        if pool is None:
            return
        processes = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            with contextlib.suppress(Exception):
                p.terminate()
        for p in processes:
            with contextlib.suppress(Exception):
                p.join(timeout=5)

    def close(self) -> None:
        """Shut the helpers down; those still warming up (a short sweep) are terminated."""
        if not all(p.done() for p in self._probes):
            self._terminate()
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True)


class DaskExecutor(Executor):
    """Chunks as tasks of a Dask distributed cluster.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``tcp://host:port`` of a running scheduler, ``local`` to start a
        ``distributed.LocalCluster`` of ``workers`` single-threaded processes, or a client.
    workers : int
        Processes of the local cluster (``local`` only).
    """

    name = "dask"

    def __init__(self, scheduler: Any, workers: int = 1) -> None:
        try:
            import distributed
        except ImportError as err:  # pragma: no cover - a declared dependency
            raise RuntimeError(f"--scheduler needs dask.distributed ({err})") from None
        self._own_client = False
        self._cluster = None
        if isinstance(scheduler, distributed.Client):
            self.client = scheduler
        elif scheduler == "local":
            self._cluster = distributed.LocalCluster(
                n_workers=max(1, workers),
                threads_per_worker=1,
                processes=True,
                # the scheduler's HTTP server listens even without a dashboard, by default
                # on :8787: a free port instead, so that a second cluster does not clash
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
            self.client = distributed.Client(self._cluster)
            self._own_client = True
        else:
            try:
                self.client = distributed.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as err:
                raise RuntimeError(
                    f"cannot connect to the Dask scheduler {scheduler}: {err}"
                ) from None
            self._own_client = True
        info = self.client.scheduler_info()
        self.workers = max(1, len(info.get("workers", {})))
        self.address = getattr(self.client.scheduler, "address", str(scheduler))

    def run(self, plan: SweepPlan, pending: Iterable[int], on_result: OnResult) -> None:
        from distributed import as_completed

        plan_future = self.client.scatter(plan, broadcast=True, hash=False)
        queue = iter(pending)
        window = 2 * self.workers + 2
        futures = []
        for _ in range(window):
            index = next(queue, None)
            if index is None:
                break
            futures.append(self._submit(plan_future, plan, index))
        if not futures:
            return
        stream = as_completed(futures)
        try:
            for future in stream:
                on_result(*future.result())
                future.release()
                index = next(queue, None)
                if index is not None:
                    stream.add(self._submit(plan_future, plan, index))
        except BaseException:
            with contextlib.suppress(Exception):
                self.client.cancel(list(stream.futures))
            raise

    def _submit(self, plan_future, plan: SweepPlan, index: int):
        return self.client.submit(
            _dask_chunk, plan_future, index, key=f"mountopt-chunk-{plan.token[:16]}-{index}"
        )

    def close(self) -> None:
        if self._own_client:
            with contextlib.suppress(Exception):
                self.client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()


def make_executor(workers: int = 1, scheduler: Any = None) -> Executor:
    """The executor for ``--workers`` / ``--scheduler``.

    Parameters
    ----------
    workers : int
        1: in-process; more: a local process pool of that size (or the size of a
        ``scheduler="local"`` cluster).
    scheduler : str or distributed.Client, optional
        Use Dask distributed instead (see :class:`DaskExecutor`).
    """
    if scheduler is not None:
        return DaskExecutor(scheduler, workers if workers > 1 else (os.cpu_count() or 1))
    if workers > 1:
        return ProcessExecutor(workers)
    return Executor()
