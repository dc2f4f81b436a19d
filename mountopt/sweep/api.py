"""``mountopt.sweep``: every catalogue combination of a problem, one row per design.

:func:`run_sweep` does the work and returns a :class:`SweepRun` (rows, summary, timing);
:func:`sweep` is the library entry point returning a pandas DataFrame.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import InputError, load_problem
from ..model.edit import label_of
from .store import PartStore, iter_file_batches, output_format
from .table import SweepPlan, file_digests, make_plan, plan_columns

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

    from ..model import Problem

__all__ = [
    "MAX_ROWS",
    "Summary",
    "SweepInterrupted",
    "SweepRun",
    "estimate_bytes",
    "run_sweep",
    "sidecar_path",
    "sweep",
]

MAX_ROWS = 10**8  # larger sweeps need an explicit --limit or --yes
_VIOLATIONS = {
    "isolation": "isolation_ok",
    "load range": "load_ok",
    "static deflection": "deflection_ok",
    "tilt": "tilt_ok",
    "response bound": "response_ok",
    "decoupling": "decoupling_ok",
}


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C (or SIGTERM); its finished chunks are kept.

    Attributes
    ----------
    done : int
        Designs whose chunks are on disk.
    total : int
        Designs in the sweep.
    parts : pathlib.Path or None
        The folder holding the finished chunks (None for a sweep without ``out``).
    """

    def __init__(self, done: int, total: int, parts: Path | None) -> None:
        super().__init__(f"sweep interrupted after {done} of {total} designs")
        self.done, self.total, self.parts = done, total, parts


_STORAGE_FULL = {errno.ENOSPC, errno.EDQUOT}


class SweepStorageFullError(OSError):
    """The disk filled up during a sweep; the chunks finished before are kept.

    Attributes
    ----------
    done, total : int
        Designs whose chunks are on disk, and in the sweep.
    parts : pathlib.Path
        The folder holding the finished chunks.
    """

    def __init__(self, done: int, total: int, parts: Path, cause: OSError) -> None:
        super().__init__(
            cause.errno,
            f"the disk is full ({cause.strerror}); the {done:,} of {total:,} designs finished "
            f"are kept in {parts}: free some space and continue with --resume",
        )
        self.done, self.total, self.parts = done, total, parts


@dataclass
class Summary:
    """What a sweep found, accumulated over the rows piece by piece.

    Attributes
    ----------
    designs : int
        Rows seen.
    feasible : int
        Feasible rows.
    violations : dict
        Constraint → rows violating it.
    best : pandas.DataFrame or None
        The ``keep`` best feasible rows by objective (lowest first, highest first for a
        maximised objective; ties: lower design id).
    pareto : pandas.DataFrame or None
        The Pareto front, when objectives were given.
    """

    keep: int = 10
    pareto_objectives: list[str] | None = None
    descending: bool = False
    designs: int = 0
    feasible: int = 0
    violations: dict[str, int] = field(default_factory=lambda: dict.fromkeys(_VIOLATIONS, 0))
    best: Any = None
    pareto: Any = None
    _front: Any = None

    def add(self, table: pa.Table) -> None:
        """Account for more rows."""
        import pandas as pd

        frame = table.to_pandas()
        self.designs += len(frame)
        feasible = frame["feasible"].astype(bool)
        self.feasible += int(feasible.sum())
        for name, column in _VIOLATIONS.items():
            if column in frame:
                self.violations[name] += int((~frame[column].astype(bool)).sum())
        good = frame[feasible & np.isfinite(frame["objective"].to_numpy(dtype=float))]
        if len(good):
            order = {"by": ["objective", "design"], "ascending": [not self.descending, True]}
            top = good.sort_values(**order).head(self.keep)
            merged = top if self.best is None else pd.concat([self.best, top])
            self.best = merged.sort_values(**order).head(self.keep)
        if self.pareto_objectives:
            from .pareto import ParetoFront

            if self._front is None:
                self._front = ParetoFront(self.pareto_objectives)
            self._front.add(frame)
            self.pareto = self._front.front

    def finish(self) -> Summary:
        """Reset indices of the result tables."""
        if self.best is not None:
            self.best = self.best.reset_index(drop=True)
        if self.pareto_objectives and self.pareto is None:
            import pandas as pd

            self.pareto = pd.DataFrame(columns=self.best.columns if self.best is not None else [])
        return self


@dataclass
class SweepRun:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    plan : SweepPlan
        The sweep.
    columns : list of str
        Column names.
    table : pyarrow.Table or None
        All rows (None when not loaded).
    summary : Summary
        Counts, best rows, Pareto front.
    seconds : float
        Wall time of this run [s].
    evaluated : int
        Designs evaluated by this run (less than ``plan.designs`` after a resume).
    resumed : int
        Designs found finished on disk at the start.
    executor : str
        ``in-process``, ``processes`` or ``dask``: what evaluated the chunks (``in-process``
        for ``workers > 1`` when no helper did, on a sweep too short for one).
    workers : int
        Processes that evaluated chunks (or Dask workers).
    out : pathlib.Path or None
        The output file.
    already_complete : bool
        ``resume`` found the output file finished and did nothing.
    """

    plan: SweepPlan
    columns: list[str]
    table: Any
    summary: Summary
    seconds: float
    evaluated: int
    resumed: int
    executor: str
    workers: int
    out: Path | None
    already_complete: bool = False

    @property
    def rate(self) -> float:
        """Designs evaluated per second by this run [1/s]."""
        return self.evaluated / self.seconds if self.seconds > 0 else float("nan")


def sidecar_path(out: Path, kind: str) -> Path:
    """``results.csv`` → ``results.<kind>.csv`` (the Pareto front, the robustness table)."""
    return out.with_name(f"{out.stem}.{kind}{out.suffix}")


def estimate_bytes(plan: SweepPlan, fmt: str) -> int:
    """Rough size of the output file [bytes] (CSV ≈ 19 characters per number)."""
    columns = plan_columns(plan)
    numbers = len(columns)
    per_row = 19 * numbers if fmt == "csv" else 6 * numbers
    return int(per_row * plan.designs)


def _human(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} TB"  # pragma: no cover


def _manifest(plan: SweepPlan, out: Path, columns: list[str]) -> dict[str, Any]:
    problem = plan.problem
    files = file_digests(problem)
    from .. import __version__

    return {
        "format": 1,
        "mountopt": __version__,
        "token": plan.token,
        "problem": str(problem.path) if problem.path is not None else None,
        "problem_file_sha256": files.get("problem"),
        "files_sha256": files,
        "designs": plan.designs,
        "space_size": plan.space_size,
        "chunk": plan.chunk,
        "chunks": plan.chunks,
        "responses": plan.responses,
        "method": plan.method,
        "modes": plan.modes,
        "columns": columns,
        "out": out.name,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def _repair_damaged(store, plan, pending, workers, scheduler, on_result) -> bool:
    """Recompute the chunks damaged since they were written (checksum); True if any were.

    Checked once more before the final file is assembled (which verifies every chunk again).
    """
    from .executors import make_executor

    bad = store.damaged(range(plan.chunks))
    if not bad:
        return False
    for index in bad:
        store.chunk_path(index).unlink(missing_ok=True)
    executor = make_executor(workers, scheduler)
    with executor:
        executor.run(plan, bad, on_result)
    return True


def _summary_of(store, plan, keep, pareto_columns) -> Summary:
    """The summary rebuilt from every chunk (after a repair added chunks a second time)."""
    summary = Summary(keep=max(1, keep), pareto_objectives=pareto_columns, descending=plan.maximise)
    for index in range(plan.chunks):
        summary.add(store.read_chunk(index))
    return summary


def run_sweep(
    problem: Problem | str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    workers: int = 1,
    scheduler: Any = None,
    chunk: int | None = None,
    resume: bool = False,
    progress: bool | Callable[[int, int], None] | None = None,
    limit: int | None = None,
    yes: bool = False,
    responses: str | None = None,
    method: str | None = None,
    modes: int | None = None,
    pareto: str | list[str] | None = None,
    keep: int = 10,
    load: bool = True,
    on_start: Callable[[SweepPlan, int], None] | None = None,
) -> SweepRun:
    """Evaluate every design of a problem's design space (see :func:`sweep`).

    Returns
    -------
    SweepRun
        Rows (if ``load``), summary, timing.
    """
    problem = _problem_of(problem)
    label = label_of(problem)
    if workers < 1:
        raise InputError(label, "--workers", f"must be at least 1 (got {workers})")
    out_path = None if out is None else Path(out)
    store, manifest = _open_store(out_path, resume, label)
    if manifest is not None:
        # Options not given again are the interrupted sweep's.
        chunk = manifest["chunk"] if chunk is None else chunk
        responses = manifest["responses"] if responses is None else responses
        method = manifest["method"] if method is None else method
        modes = manifest["modes"] if modes is None else modes
        if limit is None and manifest["designs"] < manifest["space_size"]:
            limit = manifest["designs"]
    plan = make_plan(
        problem,
        chunk=chunk,
        limit=limit,
        responses=responses or "all",
        method=method or "auto",
        modes=modes,
    )
    columns = plan_columns(plan)
    pareto_columns = _pareto_columns(pareto, columns, label)
    summary = Summary(keep=max(1, keep), pareto_objectives=pareto_columns, descending=plan.maximise)
    _check_resumable(manifest, plan, problem, store, out_path)
    _check_size(plan, limit, yes, out_path, label)
    started = time.perf_counter()
    if out_path is not None and manifest is None and resume and out_path.exists():
        return _finished_file(plan, columns, summary, out_path, load, started)
    if out_path is not None and manifest is None:
        _check_disk(plan, out_path)
    done = _start_store(store, manifest, plan, out_path, columns)
    resumed = sum(plan.bounds(i)[1] - plan.bounds(i)[0] for i in done)
    for i in sorted(done):
        summary.add(store.read_chunk(i))
    pending = [i for i in range(plan.chunks) if i not in done]
    if on_start is not None:
        on_start(plan, resumed)
    memory: dict[int, pa.Table] = {}
    from .executors import make_executor

    executor = make_executor(workers, scheduler)
    finished = _execute(
        executor, plan, pending, store, manifest, summary, memory, progress, resumed
    )
    if store is not None and _repair_damaged(store, plan, pending, workers, scheduler, finished):
        summary = _summary_of(store, plan, keep, pareto_columns)
    table = _collect(store, plan, memory, load)
    seconds = time.perf_counter() - started
    evaluated = finished.done - resumed
    return SweepRun(
        plan,
        columns,
        table,
        summary.finish(),
        seconds,
        evaluated,
        resumed,
        executor.name,
        executor.workers,
        out_path,
    )


def _problem_of(problem) -> Problem:
    """A Problem, loading it when given a path."""
    if not isinstance(problem, str | os.PathLike) and not hasattr(problem, "mounts"):
        raise TypeError("problem must be a Problem or the path of a problem file")
    return load_problem(problem) if isinstance(problem, str | os.PathLike) else problem


def _open_store(out_path: Path | None, resume: bool, label: str):
    """The chunk store of ``out_path`` (None without one) and the manifest of an interrupted
    sweep there (None unless resuming one); every refusal names ``--out`` or ``--resume``."""
    if out_path is None:
        if resume:
            raise InputError(label, "--resume", "needs an output file (--out) to resume")
        return None, None
    output_format(out_path)
    if not out_path.parent.is_dir():
        raise InputError(str(out_path), "--out", f"folder {str(out_path.parent)!r} does not exist")
    if out_path.is_dir():
        raise InputError(str(out_path), "--out", "is a directory, not a file")
    store = PartStore(out_path)
    if not store.exists():
        return store, None
    if store.in_use():
        raise InputError(
            str(out_path),
            "--out",
            f"{store.dir} is in use by a sweep running now: wait for it to finish, or "
            "write this one to another --out",
        )
    if not resume:
        raise InputError(
            str(out_path),
            "--out",
            f"{store.dir} holds an interrupted sweep: continue it with --resume, or "
            "delete that folder to start again",
        )
    return store, store.read_manifest()


def _pareto_columns(pareto, columns: list[str], label: str) -> list[str] | None:
    """The Pareto front's objective columns (None without ``--pareto``)."""
    if pareto is None:
        return None
    from .pareto import resolve_objectives

    try:
        return resolve_objectives(pareto, columns)
    except ValueError as err:
        raise InputError(label, "--pareto", str(err)) from None


def _check_resumable(manifest, plan: SweepPlan, problem, store, out_path) -> None:
    """An interrupted sweep is resumed only with the same problem and options."""
    if manifest is None or manifest.get("token") == plan.token:
        return
    differ = [
        k
        for k in ("designs", "chunk", "responses", "method", "modes")
        if manifest.get(k) != getattr(plan, k)
    ]
    recorded = manifest.get("files_sha256", {})
    changed = [k for k, v in file_digests(problem).items() if recorded.get(k) != v]
    what = (
        "options " + ", ".join(differ)
        if differ
        else "problem (content changed: " + ", ".join(changed) + ")"
        if changed
        else "problem (file or catalogue content)"
    )
    raise InputError(
        str(out_path),
        "--resume",
        f"{store.dir} was started for a different {what}; rerun with the same problem "
        "and options, or delete that folder to start again",
    )


def _check_size(plan: SweepPlan, limit, yes: bool, out_path, label: str) -> None:
    """More than :data:`MAX_ROWS` designs need ``--limit`` or ``--yes``."""
    if plan.designs > MAX_ROWS and limit is None and not yes:
        fmt = output_format(out_path) if out_path is not None else "parquet"
        raise InputError(
            label,
            "--limit",
            f"the sweep has {plan.designs:,} designs (about "
            f"{_human(estimate_bytes(plan, fmt))} of {fmt.upper()}); sweep a part with "
            "--limit N or confirm with --yes",
        )


def _check_disk(plan: SweepPlan, out_path: Path) -> None:
    """Refuse to start a sweep whose chunks and final file would not fit on the disk."""
    fmt = output_format(out_path)
    need = estimate_bytes(plan, "parquet") + estimate_bytes(plan, fmt)
    free = shutil.disk_usage(out_path.parent).free
    if need > free:
        raise OSError(
            f"{out_path}: the sweep needs about {_human(need)} (chunks and final file), "
            f"but only {_human(free)} are free there; use --limit or another folder"
        )


def _finished_file(plan, columns, summary, out_path: Path, load: bool, started: float):
    """``--resume`` with nothing interrupted: the finished file is the result."""
    table = None
    for piece in iter_file_batches(out_path):
        summary.add(piece)
        if load:
            import pyarrow as pa

            table = piece if table is None else pa.concat_tables([table, piece])
    return SweepRun(
        plan,
        columns,
        table,
        summary.finish(),
        time.perf_counter() - started,
        0,
        summary.designs,
        "none",
        0,
        out_path,
        already_complete=True,
    )


def _start_store(store, manifest, plan: SweepPlan, out_path, columns) -> set[int]:
    """Create the chunk store (new sweep) or lock it and list its finished chunks (resume)."""
    if store is None:
        return set()
    if manifest is None:
        store.create(_manifest(plan, out_path, columns))
        return set()
    store.lock()
    store.clean_temporaries()
    return store.finished(
        lambda i: (lambda b: b[1] - b[0])(plan.bounds(i)) if i < plan.chunks else None
    )


class _ChunkSink:
    """Where each finished chunk goes: the store (or memory), the summary, the progress."""

    def __init__(self, store, summary, memory, callback, total: int, done: int) -> None:
        self.store, self.summary, self.memory = store, summary, memory
        self.callback, self.total, self.done = callback, total, done

    def __call__(self, index: int, table: pa.Table) -> None:
        if self.store is not None:
            self.store.write_chunk(index, table)
        else:
            self.memory[index] = table
        self.summary.add(table)
        self.done += table.num_rows
        if self.callback is not None:
            self.callback(self.done, self.total)


def _execute(executor, plan, pending, store, manifest, summary, memory, progress, resumed):
    """Run the pending chunks; an interrupt keeps the finished chunks, any other failure of
    a sweep started here with nothing finished leaves nothing behind."""
    bar = None
    callback = progress if callable(progress) else None
    if progress is True:
        from .progress import SweepProgress

        bar = callback = SweepProgress(plan.designs, resumed)
    sink = _ChunkSink(store, summary, memory, callback, plan.designs, resumed)
    try:
        with contextlib.ExitStack() as stack:
            stack.enter_context(executor)
            if bar is not None:
                stack.enter_context(bar)
            executor.run(plan, pending, sink)
    except KeyboardInterrupt:
        if store is not None:
            store.unlock()
        raise SweepInterrupted(
            sink.done, plan.designs, None if store is None else store.dir
        ) from None
    except BaseException as err:
        if store is not None:
            if manifest is None and sink.done == 0:
                store.remove()  # started here and nothing finished: leave nothing behind
            else:
                store.unlock()
                if isinstance(err, OSError) and err.errno in _STORAGE_FULL:
                    raise SweepStorageFullError(sink.done, plan.designs, store.dir, err) from None
        raise
    return sink


def _collect(store, plan: SweepPlan, memory: dict, load: bool):
    """Assemble the output file from the chunks and remove them; the rows if ``load``."""
    import pyarrow as pa

    if store is not None:
        try:
            if load:
                memory = {i: store.read_chunk(i) for i in range(plan.chunks)}
            store.assemble(plan.chunks, plan.bounds)
        except KeyboardInterrupt:
            store.unlock()
            raise SweepInterrupted(plan.designs, plan.designs, store.dir) from None
        except BaseException:
            store.unlock()
            raise
        store.remove()
    return pa.concat_tables([memory[i] for i in range(plan.chunks)]) if load else None


def write_table(frame: pd.DataFrame, path: Path) -> None:
    """Write a small table (front, robustness) to CSV or Parquet atomically."""
    fmt = output_format(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        if fmt == "csv":
            frame.to_csv(tmp, index=False)
        else:
            frame.to_parquet(tmp, index=False)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def sweep(
    problem: Problem | str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    workers: int = 1,
    scheduler: Any = None,
    chunk: int | None = None,
    resume: bool = False,
    progress: bool | Callable[[int, int], None] | None = None,
    *,
    limit: int | None = None,
    yes: bool = False,
    responses: str | None = None,
    method: str | None = None,
    modes: int | None = None,
    pareto: str | list[str] | None = None,
    load: bool = True,
) -> pd.DataFrame | None:
    """Evaluate every combination of the mounts' candidate types (DESIGN §5, ``sweep``).

    Mounts stay at ``at``. Designs are enumerated by flat index over the mount groups (mirror
    pairs take one type), a chunk at a time, vectorised; see :mod:`mountopt.sweep.table`
    for the columns.

    Parameters
    ----------
    problem : Problem or path
        The problem, or its TOML file.
    out : path, optional
        Output file, ``.csv`` or ``.parquet``; written atomically at the end, with finished
        chunks kept in ``<out>.parts/`` meanwhile.
    workers : int
        1: in-process; N > 1: this process and N − 1 helper processes, started only when
        the sweep is long enough to pay for their start-up
        (:class:`mountopt.sweep.executors.ProcessExecutor`); or the size of a
        ``scheduler="local"`` cluster.
    scheduler : str or distributed.Client, optional
        ``tcp://host:port`` of a Dask scheduler, ``"local"`` (start a LocalCluster) or a
        client.
    chunk : int, optional
        Designs per chunk (default: about 10 000 for a 6-coordinate model, fewer for larger
        ones). Memory is bounded by the chunk, not by the sweep.
    resume : bool
        Continue the interrupted sweep of ``out`` (start one if there is none).
    progress : bool or callable, optional
        True: a progress bar on stderr; a callable receives (designs done, designs in all).
    limit : int, optional
        Sweep only the first ``limit`` designs (ids 0 … limit−1).
    yes : bool
        Go ahead with more than 10⁸ designs.
    responses : {"all", "feasible", "none"}, optional
        Which designs get transmissibility and displacement (default all; ``feasible``: only
        designs passing the static and frequency screen; ``none``: screen only, for a
        ``cost`` objective).
    method : {"auto", "modal", "direct"}, optional
        Response computation (default auto: the modal sum of the damped modes).
    modes : int, optional
        Natural frequencies per row (default: all of the model).
    pareto : str or list of str, optional
        Objectives (e.g. ``"transmissibility,cost"``): the design ids of the Pareto front
        are in the returned table's ``attrs["pareto"]``; with ``out``, the front's rows are
        also written to ``<stem>.pareto<suffix>``. :func:`mountopt.pareto_front` gives the
        front's rows of any table.
    load : bool
        Return the table (False: return None, keeping memory bounded for huge sweeps).

    Returns
    -------
    pandas.DataFrame or None
        One row per design, ordered by ``design`` (columns: :mod:`mountopt.sweep.table`).

    Raises
    ------
    InputError
        For a bad problem or option (the field names the option, e.g. ``--out``).
    SweepInterrupted
        On Ctrl-C; finished chunks stay in ``<out>.parts/`` for ``resume=True``.
    """
    run = run_sweep(
        problem,
        out,
        workers=workers,
        scheduler=scheduler,
        chunk=chunk,
        resume=resume,
        progress=progress,
        limit=limit,
        yes=yes,
        responses=responses,
        method=method,
        modes=modes,
        pareto=pareto,
        load=load,
    )
    if pareto is not None and run.out is not None and run.summary.pareto is not None:
        write_table(run.summary.pareto, sidecar_path(run.out, "pareto"))
    if run.table is None:
        return None
    frame = run.table.to_pandas()
    if run.summary.pareto is not None:
        frame.attrs["pareto"] = [int(d) for d in run.summary.pareto["design"]]
    return frame
