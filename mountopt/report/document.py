"""``mountopt report``: analyse a design (and optionally its optimum), draw it, write the files."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .atomic import write_bytes_atomic, write_text_atomic
from .html import Section, Table, analysis_tables, render_html, render_markdown
from .units import DisplayUnits
from .verdict import build_verdict, verdict_html, verdict_markdown

if TYPE_CHECKING:
    from ..model import Problem
    from .plots import RenderedFigure, ReportCase

__all__ = ["FORMATS", "ReportOutput", "build_report", "parse_formats", "report_cases"]

#: Output formats of ``mountopt report``: figure files and the two pages.
FORMATS = ("svg", "png", "html", "md")


@dataclass(frozen=True)
class ReportOutput:
    """What a report wrote.

    Attributes
    ----------
    paths : tuple of Path
        Every file written, pages first.
    figures : tuple of str
        Figure names (file stems).
    solve_status : str or None
        Status of the optimisation with ``solve``; None without.
    """

    paths: tuple[Path, ...]
    figures: tuple[str, ...]
    solve_status: str | None


def parse_formats(text: str | Iterable[str] | None) -> tuple[str, ...]:
    """Parse ``--formats`` (comma-separated, from :data:`FORMATS`; None: all).

    Raises
    ------
    ValueError
        For an unknown or empty list.
    """
    if text is None:
        return FORMATS
    items = text.split(",") if isinstance(text, str) else list(text)
    chosen = [i.strip().lower() for i in items if i.strip()]
    unknown = [i for i in chosen if i not in FORMATS]
    if unknown or not chosen:
        raise ValueError(
            f"unknown format {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(FORMATS)}"
        )
    return tuple(f for f in FORMATS if f in chosen)


def report_cases(
    problem: Problem, solve: bool = False, units: DisplayUnits | None = None
) -> tuple[list[ReportCase], Table | None, Any]:
    """The design as written and, with ``solve``, the optimised design, analysed.

    Returns
    -------
    tuple
        (cases, solve summary table or None, SolveResult or None). An infeasible
        optimisation gives one case and a table saying why.
    """
    from ..analysis import analyze_study, build_study
    from .plots import ReportCase

    study = build_study(problem)
    cases = [ReportCase("as written", analyze_study(study))]
    if not solve:
        return cases, None, None
    from ..optimize import solve as run_solve

    solution = run_solve(problem)
    rows = [["status", solution.status], ["message", solution.message]]
    rows.append(
        [
            f"objective ({solution.objective_name}), as written",
            "–"
            if solution.objective_as_written is None
            else f"{solution.objective_as_written:.4g}",
        ]
    )
    rows.append(
        [
            f"objective ({solution.objective_name}), optimised",
            "–" if solution.objective is None else f"{solution.objective:.4g}",
        ]
    )
    if solution.status != "infeasible":
        types = {m.name: problem.catalog.lookup(m.type) for m in solution.mounts}
        positions = {m.name: np.asarray(m.at, dtype=float) for m in solution.mounts}
        best = build_study(problem, types=types, positions=positions)
        cases.append(ReportCase("optimised", analyze_study(best)))
        written = {m.name: m.type or "explicit" for m in cases[0].result.mounts}
        units = units or DisplayUnits()
        for m in solution.mounts:
            at = ", ".join(f"{units.length_value(v):.4g}" for v in m.at)
            rows.append(
                [
                    f"mount {m.name}",
                    f"{written.get(m.name, '–')} → {m.type} at ({at}) {units.length_label}",
                ]
            )
    return cases, Table("Optimisation (mountopt solve)", ["item", "value"], rows), solution


def _figures(
    cases: list[ReportCase], units: DisplayUnits, formats: tuple[str, ...]
) -> list[RenderedFigure]:
    from . import plots

    def render(fig, name: str, title: str) -> RenderedFigure:
        svg = "svg" in formats or "html" in formats  # the page embeds the SVG
        return plots.render(fig, name, title, svg=svg, png="png" in formats)

    first = cases[0].result
    out = []
    many = len(first.responses) > 1
    for e, response in enumerate(first.responses):
        tag = f"-{e + 1}" if many else ""
        what = f" ({response.excitation})"
        out.append(
            render(
                plots.bode_figure(cases, units, e),
                f"bode{tag}",
                f"Bode plot of the vertical displacement at the mounts{what}",
            )
        )
        out.append(
            render(
                plots.spectra_figure(cases, units, e),
                f"spectra{tag}",
                f"Displacement spectra at the mounts{what}",
            )
        )
        out.append(
            render(
                plots.force_ratio_figure(cases, e),
                f"force-ratio{tag}",
                f"Floor-force ratio per mount and total{what}",
            )
        )
    for f, floor in enumerate(first.floor_responses):
        tag = f"-{f + 1}" if len(first.floor_responses) > 1 else ""
        out.append(
            render(
                plots.floor_response_figure(cases, units, f),
                f"floor-response{tag}",
                f"Passive isolation: transmissibility and motion of every location "
                f"({floor.excitation})",
            )
        )
    for c, case in enumerate(cases):
        prefix = "" if c == 0 else "optimised-"
        out.append(
            render(
                plots.ked_figure(case),
                f"{prefix}ked",
                f"Kinetic-energy distribution of the suspension modes ({case.label})",
            )
        )
        for r in plots.suspension_modes(case.result):
            mode = case.result.modes[r]
            out.append(
                render(
                    plots.mode_shape_figure(case, r, units),
                    f"{prefix}mode-{r + 1}",
                    f"Mode {r + 1} ({case.label}), {mode.frequency_hz:.2f} Hz",
                )
            )
    out.append(
        render(
            plots.frequency_chart_figure(cases),
            "frequencies",
            "Natural frequencies against the running speeds and the isolation window",
        )
    )
    return out


def build_report(
    problem: Problem,
    out: str | Path,
    solve: bool = False,
    units: DisplayUnits | None = None,
    formats: Iterable[str] = FORMATS,
    progress: Callable[[str], None] | None = None,
) -> ReportOutput:
    """Analyse, draw and write a report into a directory.

    Everything is computed and rendered before the first file is written; each file is
    written atomically. Files: ``report.html`` (self-contained: tables and inline SVG
    figures), ``report.md`` (tables, figures linked), and per figure ``NAME.svg`` and
    ``NAME.png``, as chosen by ``formats``.

    Parameters
    ----------
    problem : Problem
        The problem (:func:`mountopt.load_problem`).
    out : path-like
        Output directory (created if missing).
    solve : bool
        Also optimise the design (``mountopt solve``) and show it beside the original.
    units : DisplayUnits, optional
        Display units (mm by default).
    formats : iterable of str
        Subset of :data:`FORMATS`.
    progress : callable, optional
        Receives one-line progress messages.

    Returns
    -------
    ReportOutput
        The files written.
    """
    units = units or DisplayUnits()
    formats = tuple(formats)
    say = progress or (lambda message: None)
    say("analysing" + (" and optimising" if solve else ""))
    cases, solve_table, solution = report_cases(problem, solve, units)
    verdict = build_verdict(
        cases[0].result,
        units,
        solution,
        cases[1].result if len(cases) > 1 else None,
    )
    say("drawing")
    figures = _figures(cases, units, formats)
    columns = [(case.label, analysis_tables(case.result, units)) for case in cases]
    notes = [f"warning ({case.label}): {w}" for case in cases for w in case.result.warnings]
    sections = [Section("Design" if len(cases) == 1 else "Designs side by side", columns, notes)]
    if solve_table is not None:
        sections.insert(0, Section("Optimisation", [("", [solve_table])]))
    title = f"mountopt report: {problem.name}"
    images = [f for f in ("svg", "png") if f in formats]
    directory = Path(out)
    written: list[Path] = []
    if "html" in formats:
        page = render_html(title, sections, figures, images, verdict_html(verdict))
        written.append(write_text_atomic(directory / "report.html", page))
    if "md" in formats:
        page = render_markdown(
            title, sections, figures, images[0] if images else None, verdict_markdown(verdict)
        )
        written.append(write_text_atomic(directory / "report.md", page))
    for fig in figures:
        if "svg" in formats:
            written.append(write_text_atomic(directory / f"{fig.name}.svg", fig.svg))
        if "png" in formats:
            written.append(write_bytes_atomic(directory / f"{fig.name}.png", fig.png))
    status = None
    if solve_table is not None:
        status = solve_table.rows[0][1]
    return ReportOutput(tuple(written), tuple(f.name for f in figures), status)
