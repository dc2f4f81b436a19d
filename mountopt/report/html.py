"""Report tables and their HTML and Markdown rendering.

The tables of a report (summary, modes, mounts and static state, peak responses, isolation
verdict) are built once as :class:`Table` (text cells in display units) and rendered twice:
as one self-contained HTML page (figures inline as SVG, no external file needed) and as
Markdown (figures linked as files).
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .modes import MODE_COLUMNS, MODE_NUMERIC, mode_notes, mode_rows
from .units import DisplayUnits

if TYPE_CHECKING:
    from ..analysis.results import AnalysisResult
    from .plots import RenderedFigure

__all__ = [
    "Section",
    "Table",
    "analysis_tables",
    "render_html",
    "render_markdown",
    "table_html",
    "table_markdown",
]


@dataclass(frozen=True)
class Table:
    """A table of text cells.

    Attributes
    ----------
    title : str
        Caption.
    columns : list of str
        Column headers.
    rows : list of list of str
        Cells, one list per row.
    numeric : tuple of bool
        Per column: right-align (numbers).
    notes : tuple of str
        Lines printed under the table (how to read it, what is not listed).
    """

    title: str
    columns: list[str]
    rows: list[list[str]]
    numeric: tuple[bool, ...] = ()
    notes: tuple[str, ...] = ()

    def aligned(self, j: int) -> bool:
        """True when column j is right-aligned."""
        return self.numeric[j] if j < len(self.numeric) else False


@dataclass(frozen=True)
class Section:
    """A part of the report: tables in one or more columns (one per design), then notes.

    Attributes
    ----------
    title : str
        Heading.
    columns : list of (str, list of Table)
        (column heading, its tables); two columns put designs side by side.
    notes : list of str
        Paragraphs after the tables.
    """

    title: str
    columns: list[tuple[str, list[Table]]]
    notes: list[str] = field(default_factory=list)


def _range_rows(iso) -> list[list[str]]:
    """One summary row per operating range and order when there are several."""
    if len(iso.ranges) <= 1:
        return []
    rows = []
    for r in iso.ranges:
        state = "ok" if r.ok else "BROKEN by " + ", ".join(f"{f:.2f} Hz" for f in r.offending_hz)
        rows.append(
            [
                f"range {r.operation} × {r.order:g} [Hz]",
                f"forcing {r.forcing_hz[0]:.2f} – {r.forcing_hz[1]:.2f}, window "
                f"{r.window_hz[0]:.2f} – {r.window_hz[1]:.2f}: {state}",
            ]
        )
    return rows


def _fmt(value: float | None, spec: str) -> str:
    if value is None or not np.isfinite(value):
        return "–"
    return format(value, spec)


#: Lengths below this are round-off of a solve, not a displacement: shown as 0 [m].
ROUND_OFF_M = 1e-12


def _length(units: DisplayUnits, metres: float | None, spec: str) -> str:
    """A length in the display unit; round-off noise (3.47e-15 mm) shown as 0."""
    if metres is not None and np.isfinite(metres) and abs(metres) < ROUND_OFF_M:
        metres = 0.0
    return _fmt(None if metres is None else units.length_value(metres), spec)


def _num(n: int) -> tuple[bool, ...]:
    return (False,) + (True,) * (n - 1)


def analysis_tables(result: AnalysisResult, units: DisplayUnits) -> list[Table]:
    """The tables of one analysis: summary, modes, mounts (static state), checks, peaks.

    Parameters
    ----------
    result : AnalysisResult
        The analysis.
    units : DisplayUnits
        Display length unit (positions, compressions, displacements, stiffness per length).
    """
    tables = [
        _summary_table(result, units),
        _modes_table(result),
        _mounts_table(result, units),
        _checks_table(result, units),
        _peaks_table(result, units),
    ]
    return [t for t in tables if t is not None]


def _summary_table(result: AnalysisResult, u: DisplayUnits) -> Table:
    """Mass, centre of gravity, coordinates, isolation verdict and running figures."""
    lu = u.length_label
    iso = result.isolation
    verdict = {True: "isolated", False: "NOT isolated", None: "no speed range, no verdict"}
    window = "–" if iso.window_hz is None else f"{iso.window_hz[0]:.2f} – {iso.window_hz[1]:.2f}"
    return Table(
        "Summary",
        ["quantity", "value"],
        [
            ["problem", result.name],
            ["mass [kg]", f"{result.mass_kg:.1f}"],
            [
                "centre of gravity [" + lu + "]",
                ", ".join(_length(u, v, ".4g") for v in result.cog_m),
            ],
            ["coordinates per body", " ".join(result.dofs)],
            ["vertical axis", result.vertical],
            ["isolation", verdict[iso.ok]],
            ["Ω_min/ω (required)", f"{_fmt(iso.ratio, '.3f')} (≥ {iso.required:.4g})"],
            ["forbidden window [Hz]", window],
            ["largest floor-force ratio, running", _fmt(result.transmissibility, ".4f")],
            ["largest floor force, running [N]", _fmt(result.floor_force_n, ".1f")],
            *_range_rows(iso),
        ],
    )


def _modes_table(result: AnalysisResult) -> Table:
    """The undamped modes, internal ones marked (:mod:`.modes`)."""
    cells = mode_rows(result)
    return Table(
        f"Undamped modes (first {cells.shown} of {cells.total})",
        list(MODE_COLUMNS),
        cells.rows,
        MODE_NUMERIC,
        tuple(mode_notes(cells)),
    )


def _mounts_table(result: AnalysisResult, u: DisplayUnits) -> Table:
    """Each mount's type, static load, compression, stiffness, rating use and levelling."""
    lu = u.length_label
    return Table(
        "Mounts: static state under gravity",
        [
            "mount",
            "type",
            "load [N]",
            f"compression [{lu}]",
            f"k_y [{u.stiffness_label}]",
            "rating use",
            f"raise [{lu}]",
            "ζ eq. 34",
            "peak K_py, running",
        ],
        [
            [
                m.name,
                m.type or "explicit",
                _fmt(m.static_load_n, ".0f"),
                _length(u, m.static_deflection_m, ".4g"),
                _fmt(u.stiffness_value(m.operating_stiffness_n_per_m[1]), ".4g"),
                "–" if m.load_utilisation is None else f"{100 * m.load_utilisation:.0f} %",
                _length(u, m.height_adjustment_m, ".3g"),
                _fmt(m.damping_ratio, ".4f"),
                _fmt(m.peak_force_ratio, ".3f"),
            ]
            for m in result.mounts
        ],
        (False, False) + (True,) * 7,
    )


def _checks_table(result: AnalysisResult, u: DisplayUnits) -> Table | None:
    """Every design check: value against limit and verdict (None without checks)."""
    if not result.design_checks:
        return None
    verdicts = {True: "ok", False: "BROKEN", None: "not evaluated"}
    return Table(
        "Design checks (every limit of the problem)",
        ["constraint", "value against limit", "verdict"],
        [
            [
                c.constraint,
                c.text(u.length_label, u.length_factor).split(": ", 1)[1],
                verdicts[c.ok],
            ]
            for c in result.design_checks
        ],
    )


def _peaks_table(result: AnalysisResult, u: DisplayUnits) -> Table | None:
    """Peak vertical displacement and K_py at each mount, per excitation (None without)."""
    if not result.responses:
        return None
    rows = []
    v = result.vertical
    for response in result.responses:
        freq = np.asarray(response.frequency_hz)
        for m in response.mounts:
            disp = np.asarray(m.displacement_m[v])
            kpy = np.asarray(m.force_ratio[v])
            rows.append(
                [
                    response.excitation,
                    m.name,
                    f"{u.length_value(float(disp.max())):.4g}",
                    f"{freq[disp.argmax()]:.2f}",
                    f"{kpy.max():.3f}",
                    f"{freq[kpy.argmax()]:.2f}",
                ]
            )
    band = f"{result.responses[0].frequency_hz[0]:g}–{result.responses[0].frequency_hz[-1]:g}"
    return Table(
        f"Peak {v} displacement at the mounts ({band} Hz)",
        ["excitation", "mount", f"peak [{u.length_label}]", "at [Hz]", "peak K_py", "at [Hz]"],
        rows,
        (False, False, True, True, True, True),
    )


def markdown_text(text: object) -> str:
    """Text from the problem (names, titles) made inert in Markdown.

    HTML is escaped (``<script>`` stays text: Markdown renderers pass raw HTML through),
    control characters and newlines are written as escapes (a newline would break a table
    row or start a new block), ``|`` is escaped (a cell boundary) and ``](`` (a link target)
    is broken up. Units such as ``f [Hz]`` or ``k_y`` read as written.
    """
    from ..model.errors import printable

    out = html.escape(printable(str(text)), quote=False)
    return out.replace("|", "\\|").replace("](", "]\\(")


def table_markdown(table: Table) -> str:
    """A GitHub-flavoured Markdown table with a bold caption line."""
    cell = markdown_text
    lines = [f"**{cell(table.title)}**", ""]
    lines.append("| " + " | ".join(cell(c) for c in table.columns) + " |")
    lines.append(
        "|"
        + "|".join("---:" if table.aligned(j) else "---" for j in range(len(table.columns)))
        + "|"
    )
    for row in table.rows:
        lines.append("| " + " | ".join(cell(c) for c in row) + " |")
    if table.notes:
        lines.append("")
        lines.extend(f"*{cell(note)}*" for note in table.notes)
    return "\n".join(lines)


def table_html(table: Table) -> str:
    """An HTML ``<table>`` with caption."""
    esc = html.escape
    head = "".join(f"<th>{esc(c)}</th>" for c in table.columns)
    body = []
    for row in table.rows:
        cells = "".join(
            f'<td class="num">{esc(c)}</td>' if table.aligned(j) else f"<td>{esc(c)}</td>"
            for j, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    notes = "".join(f'<p class="note">{esc(note)}</p>' for note in table.notes)
    return (
        f"<table><caption>{esc(table.title)}</caption><thead><tr>{head}</tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table>{notes}"
    )


_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1150px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.9em; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.3em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.columns { display: flex; gap: 2em; overflow-x: auto; } .columns > div { flex: 1 0 0; }
body.wide { max-width: 2000px; }
.verdict { border: 2px solid #888; border-radius: 6px; padding: 0.4em 1.2em 0.8em; }
.verdict.ok { border-color: #2a8a2a; background: #f1faf1; }
.verdict.bad { border-color: #c0392b; background: #fdf2f1; }
.verdict .headline { font-size: 1.15em; font-weight: bold; }
.verdict h3 { font-size: 1em; margin: 0.8em 0 0.2em; } .verdict ul { margin: 0.2em 0; }
figure { margin: 1.2em 0; } figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #444; } .warn { color: #a60; }
p.note { font-size: 0.85em; color: #444; margin: -0.8em 0 1.2em; }
"""


def _inline_svg(svg: str) -> str:
    """The ``<svg>`` element of an SVG document (no XML declaration or doctype)."""
    start = svg.find("<svg")
    return re.sub(r"<!--.*?-->", "", svg[start:], flags=re.DOTALL).strip()


def render_html(
    title: str,
    sections: Sequence[Section],
    figures: Sequence[RenderedFigure],
    files: Sequence[str] = (),
    verdict: str = "",
) -> str:
    """One self-contained HTML page: the verdict, the sections' tables, every figure inline.

    Parameters
    ----------
    title : str
        Page title.
    sections : sequence of Section
        Tables and notes.
    figures : sequence of RenderedFigure
        Figures, embedded as inline SVG, each in ``<figure id="fig-NAME">``.
    files : sequence of str
        Formats written beside the page (``svg``, ``png``), linked under each figure.
    verdict : str
        HTML of the verdict (``<section id="verdict">``), placed first, before any figure.
    """
    esc = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{esc(title)}</title><style>{_CSS}</style></head>",
        '<body class="wide">' if any(len(s.columns) > 1 for s in sections) else "<body>",
        f"<h1>{esc(title)}</h1>",
    ]
    if verdict:
        parts.append(verdict)
    if figures:
        links = ", ".join(f'<a href="#fig-{esc(f.name)}">{esc(f.title)}</a>' for f in figures)
        parts.append(f"<p>Figures: {links}.</p>")
    for section in sections:
        parts.append(f"<h2>{esc(section.title)}</h2>")
        if len(section.columns) > 1:
            parts.append('<div class="columns">')
        for heading, tables in section.columns:
            if len(section.columns) > 1:
                parts.append(f"<div><h3>{esc(heading)}</h3>")
            parts.extend(table_html(t) for t in tables)
            if len(section.columns) > 1:
                parts.append("</div>")
        if len(section.columns) > 1:
            parts.append("</div>")
        parts.extend(f'<p class="warn">{esc(n)}</p>' for n in section.notes)
    if figures:
        parts.append("<h2>Figures</h2>")
    for fig in figures:
        links = " ".join(f'<a href="{esc(fig.name)}.{ext}">{ext.upper()}</a>' for ext in files)
        parts.append(
            f'<figure id="fig-{esc(fig.name)}">{_inline_svg(fig.svg)}'
            f"<figcaption>{esc(fig.title)} {links}</figcaption></figure>"
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def render_markdown(
    title: str,
    sections: Sequence[Section],
    figures: Sequence[RenderedFigure],
    image_format: str | None = "svg",
    verdict: str = "",
) -> str:
    """The same report as Markdown: tables, then figures linked as image files.

    Parameters
    ----------
    title : str
        Heading.
    sections : sequence of Section
        Tables and notes (side-by-side columns become consecutive sub-headings).
    figures : sequence of RenderedFigure
        Figures, linked as ``NAME.<image_format>``.
    image_format : str or None
        The image file format written beside the page; None lists the figures by title.
    verdict : str
        Markdown of the verdict, placed first.
    """
    md = markdown_text
    lines = [f"# {md(title)}", ""]
    if verdict:
        lines += [verdict, ""]
    for section in sections:
        lines += [f"## {md(section.title)}", ""]
        for heading, tables in section.columns:
            if len(section.columns) > 1:
                lines += [f"### {md(heading)}", ""]
            for table in tables:
                lines += [table_markdown(table), ""]
        lines += [f"> {md(n)}" for n in section.notes]
        if section.notes:
            lines.append("")
    if figures:
        lines += ["## Figures", ""]
    for fig in figures:
        if image_format is None:
            lines += [f"- {md(fig.title)}", ""]
        else:
            lines += [f"![{md(fig.title)}]({fig.name}.{image_format})", ""]
    return "\n".join(lines)
