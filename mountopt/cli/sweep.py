"""``mountopt sweep``: the command (registered on the app in :mod:`mountopt.cli`). No physics.

Exit codes: 0 done; 2 bad problem file or option (one message naming the file and the field or
option); 1 any other failure; 130 interrupted by Ctrl-C or SIGTERM (finished chunks are kept,
and the message says how to resume).
"""

from __future__ import annotations

import json
import math
import signal
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer

from .command import error_console, fail, output_console
from .faults import EXIT_BAD_INPUT, EXIT_FAILURE, failure

EXIT_INTERRUPTED = 130
_PRINT_ROWS = 25


def _plain(value: Any) -> Any:
    """A JSON-able scalar: numpy types to Python, nan to None."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _records(frame) -> list[dict[str, Any]]:
    if frame is None:
        return []
    return [{str(k): _plain(v) for k, v in row.items()} for row in frame.to_dict(orient="records")]


def _raise_interrupt(signum, frame) -> None:  # SIGTERM → the same clean stop as Ctrl-C
    raise KeyboardInterrupt


def sweep(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML) with `types` lists.")],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output table: PATH.csv or PATH.parquet.")
    ],
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue the interrupted sweep of --out.")
    ] = False,
    workers: Annotated[int, typer.Option("--workers", "-w", help="Processes (1: in-process).")] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Dask scheduler tcp://host:port, or 'local' to start a LocalCluster.",
        ),
    ] = None,
    chunk: Annotated[
        int | None, typer.Option("--chunk", help="Designs per chunk (the unit of resume).")
    ] = None,
    limit: Annotated[
        int | None, typer.Option("--limit", help="Sweep only designs 0 … N−1.")
    ] = None,
    yes: Annotated[bool, typer.Option("--yes", help="Allow more than 10⁸ designs.")] = False,
    responses: Annotated[
        str | None,
        typer.Option(
            "--responses",
            help="Designs that get responses: all (default), feasible, none (screen only).",
        ),
    ] = None,
    method: Annotated[
        str | None,
        typer.Option("--method", help="Responses by auto (default), modal or direct."),
    ] = None,
    modes: Annotated[
        int | None, typer.Option("--modes", help="Natural frequencies per row (default all).")
    ] = None,
    pareto: Annotated[
        str | None,
        typer.Option(
            "--pareto",
            help="Objectives of a Pareto front, e.g. transmissibility,displacement,cost.",
        ),
    ] = None,
    tolerance: Annotated[
        float | None,
        typer.Option("--tolerance", help="Stiffness tolerance of the best designs, e.g. 0.15."),
    ] = None,
    robust_top: Annotated[
        int, typer.Option("--robust-top", help="Best designs in the tolerance study.")
    ] = 10,
    samples: Annotated[int, typer.Option("--samples", help="Stiffness samples per design.")] = 200,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the stiffness samples.")] = 0,
    top: Annotated[int, typer.Option("--top", help="Best feasible designs printed.")] = 5,
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar or messages on stderr.")
    ] = False,
) -> None:
    """Evaluate every combination of the mounts' candidate types; one row per design."""
    problem = _checked_inputs(file, out, tolerance, samples, robust_top, top, scheduler)
    from .app import layout_warnings, print_warnings

    talk = not quiet and not json_output
    warnings = [] if quiet else layout_warnings(problem, file, "sweep")
    try:
        keep = max(top, robust_top if tolerance is not None else 0, 1)
        options = {
            **dict(workers=workers, scheduler=scheduler, chunk=chunk, resume=resume),
            **dict(limit=limit, yes=yes, responses=responses, method=method, modes=modes),
            **dict(pareto=pareto, keep=keep),
        }
        run = _run(problem, file, out, options, talk, show_bar=talk and sys.stderr.isatty())
        extra = _follow_ups(problem, file, out, run, pareto, tolerance, robust_top, samples, seed)
        summary = run.summary
        best = summary.best.head(top) if summary.best is not None else None
        if json_output:
            doc = _document(problem, out, run, best, pareto, tolerance, samples, seed, extra)
            sys.stdout.write(json.dumps(doc, allow_nan=False) + "\n")
            return
        _render(run, best, extra.robust, extra.pareto_path, extra.robust_path, tolerance, samples)
    finally:  # the warnings after the result, or after the error line
        print_warnings(warnings, error_console())


def _checked_inputs(file, out, tolerance, samples, robust_top, top, scheduler):
    """The problem, after every option is checked (exit 2 naming the file or the option)."""
    from ..model import InputError, load_problem
    from ..sweep.store import output_format

    label = str(file)
    try:
        problem = load_problem(file)
        output_format(out)
        if tolerance is not None and not 0 < tolerance < 1:
            raise InputError(label, "--tolerance", f"must lie between 0 and 1 (got {tolerance})")
        if samples < 1:
            raise InputError(label, "--samples", f"must be at least 1 (got {samples})")
        if robust_top < 1:
            raise InputError(label, "--robust-top", f"must be at least 1 (got {robust_top})")
        if top < 0:
            raise InputError(label, "--top", f"must be at least 0 (got {top})")
        if scheduler is not None and not (scheduler == "local" or "://" in scheduler):
            raise InputError(
                label, "--scheduler", f"expected tcp://host:port or 'local' (got {scheduler!r})"
            )
    except InputError as error:
        fail(str(error), EXIT_BAD_INPUT)
    return problem


def _run(problem, file, out, options: dict, talk: bool, show_bar: bool):
    """The sweep itself, SIGTERM stopping it like Ctrl-C (finished chunks kept, exit 130)."""
    from ..sweep.api import SweepInterrupted, run_sweep

    err = error_console()

    def on_start(plan, resumed: int) -> None:
        if talk:
            again = f", {resumed:,} already done" if resumed else ""
            err.print(
                f"sweep: {plan.designs:,} designs in {plan.chunks:,} chunks of {plan.chunk:,}"
                f"{again} → {out}",
                markup=False,
            )

    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        progress = True if show_bar else None
        return run_sweep(problem, out, progress=progress, load=False, on_start=on_start, **options)
    except SweepInterrupted as stop:
        where = f" are kept in {stop.parts}" if stop.parts is not None else " are lost"
        fail(
            f"interrupted: {stop.done:,} of {stop.total:,} designs{where}; continue with: "
            f"mountopt sweep {file} --out {out} --resume",
            EXIT_INTERRUPTED,
        )
    except KeyboardInterrupt:
        fail("interrupted before the sweep started", EXIT_INTERRUPTED)
    except Exception as error:  # reported without a traceback, one exit code per fault
        fail(*failure(error, file, "sweep"))
    finally:
        signal.signal(signal.SIGTERM, previous)


@dataclass(frozen=True)
class _FollowUps:
    """The Pareto front's and the tolerance study's files, and the study's rows."""

    robust: Any = None
    pareto_path: Path | None = None
    robust_path: Path | None = None


def _follow_ups(problem, file, out, run, pareto, tolerance, robust_top, samples, seed):
    """Write the Pareto front and the tolerance study of the best designs beside ``out``."""
    from ..sweep.api import sidecar_path, write_table

    summary = run.summary
    pareto_path = robust_path = robust = None
    try:
        if pareto is not None and summary.pareto is not None:
            pareto_path = sidecar_path(out, "pareto")
            write_table(summary.pareto, pareto_path)
        if tolerance is not None and summary.best is not None and len(summary.best):
            from ..sweep.robust import robustness

            ids = summary.best["design"].to_numpy()[:robust_top]
            robust = robustness(problem, ids, tolerance, samples, seed, run.plan.method)
            robust_path = sidecar_path(out, "robust")
            write_table(robust, robust_path)
    except Exception as error:
        fail(f"{file}: sweep finished ({out}), but the follow-up failed: {error}", EXIT_FAILURE)
    return _FollowUps(robust, pareto_path, robust_path)


def _document(problem, out, run, best, pareto, tolerance, samples, seed, extra) -> dict:
    """The ``--json`` document (DESIGN §8)."""
    summary = run.summary
    doc = {
        "out": str(out),
        "designs": run.plan.designs,
        "space_size": run.plan.space_size,
        "feasible": summary.feasible,
        "objective": problem.design.objective,
        "violations": summary.violations,
        "seconds": run.seconds,
        "designs_per_second": _plain(run.rate),
        "evaluated": run.evaluated,
        "resumed_designs": run.resumed,
        "already_complete": run.already_complete,
        "executor": run.executor,
        "workers": run.workers,
        "chunk": run.plan.chunk,
        "columns": run.columns,
        "best": _records(best),
    }
    if pareto is not None:
        doc["pareto"] = {
            "objectives": summary.pareto_objectives,
            "out": None if extra.pareto_path is None else str(extra.pareto_path),
            "rows": _records(summary.pareto),
        }
    if tolerance is not None:
        doc["robustness"] = {
            "tolerance": tolerance,
            "samples": samples,
            "seed": seed,
            "out": None if extra.robust_path is None else str(extra.robust_path),
            "rows": _records(extra.robust),
        }
    return doc


def _render(run, best, robust, pareto_path, robust_path, tolerance, samples) -> None:
    from rich.table import Table

    console = output_console()
    plan, summary = run.plan, run.summary
    objective = plan.problem.design.objective
    share = summary.feasible / summary.designs if summary.designs else 0.0
    if run.already_complete:
        console.print(f"{run.out} is already complete (nothing to resume).", markup=False)
    else:
        again = f"; {run.resumed:,} were done before" if run.resumed else ""
        console.print(
            f"{run.evaluated:,} designs evaluated in {run.seconds:.2f} s "
            f"({run.rate:,.0f} designs/s, {run.executor}, {run.workers} worker"
            f"{'s' if run.workers != 1 else ''}){again} → {run.out}",
            markup=False,
        )
    console.print(
        f"{summary.designs:,} designs, {summary.feasible:,} feasible ({100 * share:.1f} %); "
        "violations: " + ", ".join(f"{k} {v:,}" for k, v in summary.violations.items() if v),
        markup=False,
    )
    from ..optimize.space import design_space
    from ..sweep.table import free_mounts

    space = design_space(plan.problem)
    free = [space.mounts[i].name for i in free_mounts(space)]
    extra = [c for c in ("transmissibility", "displacement_m", "cost") if c in run.columns]

    def table_of(title: str, frame, more: list[str]) -> Table:
        table = Table(title=title, title_justify="left")
        for c in ["design", *free, *more]:
            table.add_column(c, justify="left" if c in free else "right")
        for _, row in frame.head(_PRINT_ROWS).iterrows():
            table.add_row(*[_cell(row[c]) for c in ["design", *free, *more]])
        return table

    if best is not None and len(best):
        cols = ["objective", *[c for c in extra if c != _OBJECTIVE_COLUMN.get(objective)]]
        console.print(
            table_of(f"best feasible designs ({objective})", best, [*cols, "isolation_ratio"])
        )
    elif summary.feasible == 0:
        console.print("no feasible design", markup=False)
    if summary.pareto_objectives:
        front = summary.pareto
        title = f"Pareto front of {', '.join(summary.pareto_objectives)}: {len(front)} designs" + (
            f" → {pareto_path}" if pareto_path else ""
        )
        if len(front):
            others = [c for c in extra if c not in summary.pareto_objectives]
            console.print(table_of(title, front, [*summary.pareto_objectives, *others]))
        else:
            console.print(title, markup=False)
        if len(front) > _PRINT_ROWS:
            console.print(f"… {len(front) - _PRINT_ROWS} more in {pareto_path}", markup=False)
    if robust is not None:
        title = f"stiffness ±{100 * tolerance:g} %, {samples} samples per design" + (
            f" → {robust_path}" if robust_path else ""
        )
        console.print(
            table_of(
                title,
                robust,
                ["objective", "worst_objective", "feasible_share", "worst_isolation_ratio"],
            )
        )


_OBJECTIVE_COLUMN = {
    "transmissibility": "transmissibility",
    "floor_force": "floor_force_n",
    "displacement": "displacement_m",
}


def _cell(value: Any) -> str:
    value = _plain(value)
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
