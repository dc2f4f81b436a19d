"""The ``mountopt`` command line: parses arguments, calls the library, renders. No physics."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperGroup

try:  # typer ≥ 0.20 carries its own copy of click
    from typer._click import exceptions as _click_errors
except ImportError:  # pragma: no cover - older typer on click
    from click import exceptions as _click_errors

from .catalog import catalog_app
from .command import (
    error_console,
    fail,
    layout_warnings,
    load_problem_or_exit,
    one_line,
    output_console,
    print_warnings,
    run_or_exit,
)
from .faults import EXIT_BAD_INPUT, EXIT_FAILURE, failure
from .report import calibrate as _calibrate_command
from .report import compare as _compare_command
from .report import report as _report_command
from .sweep import sweep as _sweep_command
from .threads import pin_blas_threads


class _OneLineUsageErrors(TyperGroup):
    """The top-level command group: a usage error is one line on stderr, exit code 2.

    click and typer print a usage error as a framed block (usage line, hint, boxed message);
    scripts and people read one line: ``error: mountopt analyze: No such option: --bogus
    (see 'mountopt analyze --help')``.
    """

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        prog_name = "mountopt"  # also under python -m mountopt.cli and in tests
        pin_blas_threads()  # before any command imports numpy (mountopt.cli.threads)
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except _click_errors.NoArgsIsHelpError as err:
            typer.echo(err.ctx.get_help())
            sys.exit(err.exit_code)
        except _click_errors.UsageError as err:
            where = err.ctx.command_path if err.ctx is not None else "mountopt"
            message = one_line(err.format_message())
            typer.echo(f"error: {where}: {message} (see '{where} --help')", err=True)
            sys.exit(EXIT_BAD_INPUT)
        except _click_errors.ClickException as err:
            typer.echo(f"error: {one_line(err.format_message())}", err=True)
            sys.exit(err.exit_code)
        except typer.Abort:
            typer.echo("error: aborted", err=True)
            sys.exit(EXIT_FAILURE)
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    cls=_OneLineUsageErrors,
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,  # plain help: flags shown as flags (typer's panels print <bool>)
    help="Choose elastic machine mounts by rigid-body dynamics and optimisation.",
)

app.add_typer(catalog_app, name="catalog")


@app.command()
def analyze(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML).")],
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
) -> None:
    """Modes, static state, responses and isolation verdict of the design as written."""
    from ..analysis import analyze as run_analysis

    problem = load_problem_or_exit(file)
    result = run_or_exit(lambda: run_analysis(problem), file, "analysis")
    try:
        if json_output:
            document = result.to_json()
        else:
            from ..report.tables import render_analysis

            render_analysis(result, output_console())
            return
    except Exception as err:  # reported without a traceback
        fail(f"{file}: cannot write the result: {one_line(err)}", EXIT_FAILURE)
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
            "verified design found so far (status feasible; time_limit when none).",
        ),
    ] = None,
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            "-w",
            min=1,
            help="Processes of the type search (subtrees sharing the incumbent; the "
            "optimum equals that of 1).",
        ),
    ] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Run the type search on a Dask cluster: tcp://host:port, or 'local' to "
            "start a LocalCluster of --workers processes (the optimum equals that of 1).",
        ),
    ] = None,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress display or messages on stderr.")
    ] = False,
) -> None:
    """Choose each mount's catalogue type (and position in its region) by optimisation."""
    from ..optimize import solve as run_solve

    err_console = error_console()
    problem = load_problem_or_exit(file)
    if scheduler is not None and not (scheduler == "local" or "://" in scheduler):
        fail(
            f"{file}: --scheduler: expected tcp://host:port or 'local' (got {scheduler!r})",
            EXIT_BAD_INPUT,
        )
    warnings = layout_warnings(problem, file, "solve")
    from contextlib import nullcontext

    from ..optimize.progress import SolveProgress

    bar = SolveProgress(err_console) if not quiet and sys.stderr.isatty() else None
    try:
        with bar or nullcontext():
            result = run_solve(
                problem,
                progress=None if quiet else (lambda m: err_console.print(m, markup=False)),
                robust=robust,
                yield_samples=yield_samples,
                time_limit=time_limit,
                report=bar,
                workers=workers,
                scheduler=scheduler,
            )
    except Exception as err:  # reported without a traceback, one exit code per fault
        fail(*failure(err, file, "solve"))
    if json_output:
        sys.stdout.write(result.to_json() + "\n")
    else:
        from ..report.tables import render_solve

        render_solve(result, output_console())
    print_warnings(warnings, err_console)


app.command(name="sweep")(_sweep_command)
app.command(name="report")(_report_command)
app.command(name="compare")(_compare_command)
app.command(name="calibrate")(_calibrate_command)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            number = version("mountopt")
        except PackageNotFoundError:  # run from a source tree
            from .. import __version__ as number
        typer.echo(f"mountopt {number}")
        raise typer.Exit(0)


@app.callback()
def main(
    show_version: Annotated[
        bool,
        typer.Option(
            "--version", help="Print the version and exit.", is_eager=True, callback=_version
        ),
    ] = False,
) -> None:
    """mountopt: elastic machine mounts chosen by optimisation."""
    import warnings

    # numpy's and scipy's numerical warnings are not messages for the user: the library names
    # the model's fault itself (issue 15, item 16); tests still turn every warning into an error.
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    warnings.filterwarnings("ignore", module="scipy")
