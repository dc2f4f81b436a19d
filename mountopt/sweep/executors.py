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
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

from .table import SweepPlan, evaluate_chunk

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["Executor", "make_executor"]

OnResult = Callable[[int, "pa.Table"], None]

_worker_plan: SweepPlan | None = None


#: How often a worker checks that the sweep that started it is still alive [s].
PARENT_CHECK_SECONDS = 0.5


def _init_worker(plan: SweepPlan, parent: int) -> None:
    """Process-pool initializer: keep the plan; leave Ctrl-C to the parent; die with it.

    With ``forkserver`` a worker is the child of the fork server, not of the sweep, so
    neither a closed pipe nor ``PR_SET_PDEATHSIG`` tells it that the sweep was killed
    (``kill -9`` left the workers, the fork server and the resource tracker running, about
    400 MB). A daemon thread polls the sweep's process id and ends the worker when it is gone.
    """
    global _worker_plan
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_plan = plan
    import threading

    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()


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


def _pool_chunk(index: int) -> tuple[int, pa.Table]:
    assert _worker_plan is not None
    return index, evaluate_chunk(_worker_plan, index)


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
    """A local pool of worker processes (``forkserver``: no fork of a threaded parent).

    Parameters
    ----------
    workers : int
        Number of processes.
    """

    name = "processes"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool = None

    def run(self, plan: SweepPlan, pending: Iterable[int], on_result: OnResult) -> None:
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else None
        context = multiprocessing.get_context(method)
        if method == "forkserver":
            context.set_forkserver_preload(["mountopt.sweep.table"])
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_init_worker,
            initargs=(plan, os.getpid()),
        )
        queue = iter(pending)
        running: set = set()
        window = 2 * self.workers
        try:
            while True:
                while len(running) < window:
                    index = next(queue, None)
                    if index is None:
                        break
                    running.add(self._pool.submit(_pool_chunk, index))
                if not running:
                    break
                done, running = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    on_result(*future.result())
        except BaseException:
            for future in running:
                future.cancel()
            self._terminate()
            raise

    def _terminate(self) -> None:
        pool, self._pool = self._pool, None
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
