"""The ``mountopt`` command line: parses arguments, calls the library, renders. No physics."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from ..report.terminal import SafeConsole
from .catalog import catalog_app
from .faults import EXIT_BAD_INPUT, EXIT_FAILURE, failure
from .report import calibrate as _calibrate_command
from .report import compare as _compare_command
from .report import report as _report_command
from .sweep import sweep as _sweep_command

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Choose elastic machine mounts by rigid-body dynamics and optimisation.",
)

app.add_typer(catalog_app, name="catalog")


def _fail(message: str, code: int) -> None:
    SafeConsole(stderr=True, highlight=False, soft_wrap=True).print(
        f"error: {_one_line(message)}", markup=False
    )
    raise typer.Exit(code)


def layout_warnings(problem, file: object, action: str) -> list[str]:
    """Check the layout before any solve: a model fault exits 2 (as in ``analyze``); the
    warnings naming each free motion as ``analyze`` names it, to print after the result
    (warnings come after an error line or not at all)."""
    from ..analysis.support import free_motion_warnings, layout_free_motions

    try:
        free = layout_free_motions(problem)
    except Exception as err:  # reported without a traceback, one exit code per fault
        _fail(*failure(err, file, action))
    return [f"warning: {line}" for line in free_motion_warnings(free)]


def print_warnings(lines: list[str], console: Console) -> None:
    """The warnings, each one printable line, on the given (stderr) console."""
    for line in lines:
        console.print(line, markup=False)


def _one_line(message: object) -> str:
    """A message as one printable line (an exception's text may hold newlines)."""
    from ..model.errors import printable

    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    return printable(" ".join(lines)) or type(message).__name__


@app.command()
def analyze(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML).")],
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
) -> None:
    """Modes, static state, responses and isolation verdict of the design as written."""
    from ..analysis import analyze as run_analysis
    from ..model import InputError, load_problem

    try:
        problem = load_problem(file)
    except InputError as err:
        _fail(str(err), EXIT_BAD_INPUT)
    try:
        result = run_analysis(problem)
    except Exception as err:
        _fail(*failure(err, file, "analysis"))
    try:
        if json_output:
            document = result.to_json()
        else:
            from ..report.tables import render_analysis

            render_analysis(
                result, SafeConsole(highlight=False, width=max(130, SafeConsole().width))
            )
            return
    except Exception as err:  # reported without a traceback
        _fail(f"{file}: cannot write the result: {_one_line(err)}", EXIT_FAILURE)
    sys.stdout.write(document + "\n")


@app.command()
def solve(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML) with design freedom.")],
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
    robust: Annotated[
        float | None,
        typer.Option(
            "--robust",
            min=0.0,
            max=0.9,
            help="Hold every constraint for each mount stiffness within ±this "
            "fraction (e.g. 0.15 for rubber of ±5 Shore A).",
        ),
    ] = None,
    yield_samples: Annotated[
        int,
        typer.Option(
            "--yield-samples",
            min=0,
            help="Estimate the share of mount sets within the tolerance that "
            "keep the design feasible (default 1000 with --robust).",
        ),
    ] = 0,
    time_limit: Annotated[
        float | None,
        typer.Option(
            "--time-limit",
            min=0.0,
            help="Stop the search after this many seconds and report the best "
            "design found so far (status feasible).",
        ),
    ] = None,
) -> None:
    """Choose each mount's catalogue type (and position in its region) by optimisation."""
    from ..model import InputError, load_problem
    from ..optimize import solve as run_solve

    err_console = SafeConsole(stderr=True, highlight=False, soft_wrap=True)
    try:
        problem = load_problem(file)
    except InputError as err:
        _fail(str(err), EXIT_BAD_INPUT)
    warnings = layout_warnings(problem, file, "solve")
    try:
        result = run_solve(
            problem,
            progress=lambda m: err_console.print(m, markup=False),
            robust=robust,
            yield_samples=yield_samples,
            time_limit=time_limit,
        )
    except Exception as err:  # reported without a traceback, one exit code per fault
        _fail(*failure(err, file, "solve"))
    if json_output:
        sys.stdout.write(result.to_json() + "\n")
    else:
        from ..report.tables import render_solve

        render_solve(result, SafeConsole(highlight=False, width=max(130, SafeConsole().width)))
    print_warnings(warnings, err_console)


app.command(name="sweep")(_sweep_command)
app.command(name="report")(_report_command)
app.command(name="compare")(_compare_command)
app.command(name="calibrate")(_calibrate_command)


@app.callback()
def main() -> None:
    """mountopt: elastic machine mounts chosen by optimisation."""
    import warnings

    # numpy's and scipy's numerical warnings are not messages for the user: the library names
    # the model's fault itself (issue 15, item 16); tests still turn every warning into an error.
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    warnings.filterwarnings("ignore", module="scipy")
