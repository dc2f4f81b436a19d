"""Command functions ``report``, ``compare`` and ``calibrate`` (registered in ``mountopt.cli``).

Arguments are parsed here, the work is done by :mod:`mountopt.report` and
:mod:`mountopt.measured`. Exit codes as for ``analyze``: 0 success, 2 bad input (problem,
catalogue or measured data file, or option value; one line ``error: FILE: FIELD: message`` on
stderr), 1 any other failure.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.table import Table as RichTable

from .command import error_console, fail, load_problem_or_exit, output_console, run_or_exit
from .faults import EXIT_BAD_INPUT, EXIT_FAILURE

if TYPE_CHECKING:
    from rich.console import Console

    from ..measured import ComparisonTable, MeasuredData
    from ..model import Problem
    from ..report.units import DisplayUnits

__all__ = ["calibrate", "compare", "report"]


def _units(text: str) -> DisplayUnits:
    from ..report.units import parse_units

    try:
        return parse_units(text)
    except ValueError as err:
        fail(f"--units: {err}", EXIT_BAD_INPUT)


def _measured(path: Path) -> MeasuredData:
    from ..measured import read_measured
    from ..model import InputError

    try:
        return read_measured(path)
    except InputError as err:
        fail(str(err), EXIT_BAD_INPUT)


def _study(file: Path, problem: Problem):
    from ..analysis import build_study

    try:
        return build_study(problem)
    except Exception as err:
        fail(f"{file}: cannot build the model: {err}", EXIT_FAILURE)


def _excitation(file: Path, study, name: str | None):
    from ..measured.model import select_excitation

    try:
        return select_excitation(study, name)
    except ValueError as err:
        where = "excitations" if not study.excitations else "--excitation"
        prefix = f"{file}: {where}" if where == "excitations" else where
        fail(f"{prefix}: {err}", EXIT_BAD_INPUT)


def _rich_table(title: str, columns: list[str], rows: list[list[str]], numeric) -> RichTable:
    table = RichTable(title=escape(title), title_justify="left")
    for j, column in enumerate(columns):
        table.add_column(escape(column), justify="right" if numeric(j) else "left")
    for row in rows:
        table.add_row(*(escape(c) for c in row))
    return table


def _print_comparison(console: Console, table: ComparisonTable, units: DisplayUnits, title: str):
    columns, rows = table.layout(units)
    console.print(_rich_table(title, columns, rows, lambda j: j >= 3))


def report(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory (created).")],
    solve: Annotated[
        bool, typer.Option("--solve", help="Also optimise, and show the optimum beside it.")
    ] = False,
    units: Annotated[
        str, typer.Option("--units", help="Length unit of tables and plots: m, cm, mm, um, in.")
    ] = "mm",
    formats: Annotated[
        str, typer.Option("--formats", help="Comma-separated subset of svg,png,html,md.")
    ] = "svg,png,html,md",
) -> None:
    """Figures (Bode, spectra, floor-force ratio, mode shapes, frequencies) and an HTML page."""
    from ..report.document import build_report, parse_formats

    display = _units(units)
    try:
        chosen = parse_formats(formats)
    except ValueError as err:
        fail(f"--formats: {err}", EXIT_BAD_INPUT)
    problem = load_problem_or_exit(file)
    err_console = error_console()
    output = run_or_exit(
        lambda: build_report(
            problem,
            out,
            solve=solve,
            units=display,
            formats=chosen,
            progress=lambda m: err_console.print(m, markup=False),
        ),
        file,
        "report",
        out,
    )
    console = output_console()
    if output.solve_status is not None:
        console.print(f"optimisation: {output.solve_status}")
    console.print(f"wrote {len(output.paths)} files to {out}:")
    for path in output.paths:
        console.print(f"  {path}", markup=False)


def compare(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML).")],
    measured: Annotated[
        Path, typer.Option("--measured", "-m", help="Measured data: .uff (dataset 58) or .csv.")
    ],
    units: Annotated[
        str, typer.Option("--units", help="Length unit of the table: m, cm, mm, um, in.")
    ] = "mm",
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
    excitation: Annotated[
        str | None, typer.Option("--excitation", help="Excitation measured (default: first).")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Also write comparison.svg/.png/.md into this directory."),
    ] = None,
) -> None:
    """Measured against computed peaks at the mounts, in the layout of the paper's Table 1."""
    from ..analysis import analyze_study
    from ..measured import compare as run_compare
    from ..model import InputError

    display = _units(units)
    problem = load_problem_or_exit(file)
    data = _measured(measured)
    study = _study(file, problem)
    exc = _excitation(file, study, excitation)
    try:
        result = analyze_study(study)
        table = run_compare(result, data, excitation=exc.name, force_n=exc.amplitude)
    except InputError as err:
        fail(str(err), EXIT_BAD_INPUT)
    except ValueError as err:
        fail(f"{measured}: {err}", EXIT_BAD_INPUT)
    except Exception as err:
        fail(f"{file}: compare failed: {err}", EXIT_FAILURE)
    if out is not None:
        run_or_exit(
            lambda: _write_comparison(out, problem, study, result, data, table, exc, display),
            file,
            "compare",
            out,
        )
    if json_output:
        sys.stdout.write(table.to_json() + "\n")
        return
    console = output_console()
    title = (
        f"Measured and computed peaks: {table.problem}; measured {table.measured_file}; "
        f"excitation '{table.excitation}' ({table.force_n:g} N)"
    )
    _print_comparison(console, table, display, title)
    worst = table.max_abs_deviation
    if worst is not None:
        console.print(
            f"relative deviation = (measured − computed) / computed; largest |deviation| "
            f"{100 * worst:.1f} %"
        )


def _write_comparison(out, problem, study, result, data, table, exc, display) -> None:
    from ..report.atomic import write_bytes_atomic, write_text_atomic
    from ..report.html import Table, table_markdown
    from ..report.plots import ChannelOverlay, ReportCase, comparison_figure, render

    overlays = []
    rows = {(r.quantity, r.mount, r.axis): r for r in table.rows}
    axes = [(r.mount, r.axis) for r in table.block("amplitude")]
    for k, (mount, axis) in enumerate(axes):
        amplitude = rows[("amplitude", mount, axis)].measured
        frequency = rows[("frequency", mount, axis)].measured
        if data.frfs:
            frf = data.frfs[k]
            freq, disp = frf.displacement(exc.amplitude)
            phase = frf.displacement_phase_deg(exc.amplitude)
            overlays.append(ChannelOverlay(mount, axis, freq, disp, phase, frequency, amplitude))
        else:
            overlays.append(ChannelOverlay(mount, axis, None, None, None, frequency, amplitude))
    index = [e.name for e in study.excitations].index(exc.name)
    case = ReportCase("model", result)
    figure = render(
        comparison_figure(case, overlays, display, index),
        "comparison",
        "Measured and computed displacement",
    )
    columns, cells = table.layout(display)
    markdown = table_markdown(Table("Measured and computed peaks", columns, cells))
    write_text_atomic(Path(out) / "comparison.svg", figure.svg)
    write_bytes_atomic(Path(out) / "comparison.png", figure.png)
    write_text_atomic(Path(out) / "comparison.md", markdown + "\n")


def calibrate(
    file: Annotated[Path, typer.Argument(help="Problem file (TOML).")],
    measured: Annotated[
        Path, typer.Option("--measured", "-m", help="Measured data: .uff (dataset 58) or .csv.")
    ],
    json_output: Annotated[
        bool, typer.Option("--json", help="Write one JSON document to stdout.")
    ] = False,
    excitation: Annotated[
        str | None, typer.Option("--excitation", help="Excitation measured (default: first).")
    ] = None,
    per: Annotated[
        str, typer.Option("--per", help="Factors per mount 'type' (default) or per 'mount'.")
    ] = "type",
    fit: Annotated[
        str, typer.Option("--fit", help="Fit 'peaks' (default) or whole FRF 'curves'.")
    ] = "peaks",
    units: Annotated[
        str, typer.Option("--units", help="Length unit of the tables: m, cm, mm, um, in.")
    ] = "mm",
) -> None:
    """Fit mount stiffness and damping scale factors to measured peaks (or FRFs)."""
    from ..measured import calibrate as run_calibrate
    from ..model import InputError

    display = _units(units)
    if per not in ("type", "mount"):
        fail(f"--per: must be 'type' or 'mount', not {per!r}", EXIT_BAD_INPUT)
    if fit not in ("peaks", "curves"):
        fail(f"--fit: must be 'peaks' or 'curves', not {fit!r}", EXIT_BAD_INPUT)
    problem = load_problem_or_exit(file)
    data = _measured(measured)
    study = _study(file, problem)
    exc = _excitation(file, study, excitation)
    try:
        result = run_calibrate(
            problem,
            data,
            excitation=exc.name,
            per=per,
            fit=fit,
            study=study,  # type: ignore[arg-type]
        )
    except InputError as err:
        fail(str(err), EXIT_BAD_INPUT)
    except ValueError as err:
        fail(f"{measured}: {err}", EXIT_BAD_INPUT)
    except Exception as err:
        fail(f"{file}: calibrate failed: {err}", EXIT_FAILURE)
    if json_output:
        sys.stdout.write(result.to_json() + "\n")
        return
    console = output_console()
    rows = []
    for p in result.parameters:
        if p.kind == "stiffness":
            nominal, fitted = (
                display.stiffness_value(p.nominal),
                display.stiffness_value(p.calibrated),
            )
            unit = display.stiffness_label
        else:
            nominal, fitted = display.damping_value(p.nominal), display.damping_value(p.calibrated)
            unit = display.damping_label
        rows.append(
            [
                p.kind,
                p.group,
                ", ".join(p.mounts),
                f"{p.value:.4f}",
                "–" if p.std_error is None else f"{p.std_error:.4f}",
                "–" if p.ci95 is None else f"{p.ci95[0]:.4f} – {p.ci95[1]:.4f}",
                f"{nominal:.4g} → {fitted:.4g} {unit}",
            ]
        )
    columns = ["factor", "group", "mounts", "value", "std. error", "95 % interval", "load axis"]
    console.print(
        _rich_table(
            f"Calibration of {result.problem} to {result.measured_file} ({result.fit}, per "
            f"{result.per}, excitation '{result.excitation}')",
            columns,
            rows,
            lambda j: 3 <= j <= 5,
        )
    )
    console.print(
        f"residual RMS {result.initial_rms:.4g} → {result.residual_rms:.4g} "
        f"({len(result.residuals)} residuals, {result.degrees_of_freedom} degrees of freedom; "
        f"{result.evaluations} evaluations; {result.message})"
    )
    _print_comparison(console, result.after, display, "After calibration")
    for warning in result.warnings:
        console.print(f"[yellow]warning:[/yellow] {escape(warning)}")
