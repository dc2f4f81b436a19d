"""Results as small HTML tables, for notebooks (``_repr_html_`` of the result objects).

Rendering only: every number shown is a field of the result, converted for reading (kN, mm,
%). Text from the problem (names, messages) is escaped.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from html import escape
from typing import TYPE_CHECKING, Any

from .modes import MODE_COLUMNS, mode_notes, mode_rows

if TYPE_CHECKING:
    from mountopt.analysis.results import AnalysisResult
    from mountopt.optimize.solve import SolveResult

__all__ = ["analysis_html", "solve_html"]

_STYLE = "border-collapse:collapse;font-size:90%"
_CELL = "padding:2px 8px;border-bottom:1px solid #ddd;text-align:right"


def _fmt(value: Any, digits: int = 4) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return escape(str(value))


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    head = "".join(f'<th style="{_CELL}">{escape(h)}</th>' for h in header)
    body = "".join(
        "<tr>" + "".join(f'<td style="{_CELL}">{_fmt(v)}</td>' for v in row) + "</tr>"
        for row in rows
    )
    return f'<table style="{_STYLE}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _scaled(value: float | None, factor: float) -> float | None:
    return None if value is None else value * factor


def analysis_html(result: AnalysisResult) -> str:
    """An analysis as HTML: verdict, modes, mounts, broken design checks, warnings.

    Parameters
    ----------
    result : AnalysisResult
        From :func:`mountopt.analyze`.

    Returns
    -------
    str
        An HTML fragment.
    """
    iso = result.isolation
    if iso.ok is None:
        verdict = "no running speed given: isolation not judged"
    else:
        state = "isolated" if iso.ok else "NOT isolated"
        ratio = "–" if iso.ratio is None else f"{iso.ratio:.3g}"
        verdict = f"{state}: ratio {ratio} (required {iso.required:.3g})"
        if iso.offending_hz:
            verdict += "; modes in the window: " + ", ".join(
                f"{f:.3g} Hz" for f in iso.offending_hz
            )
    cog = ", ".join(f"{c:.3g}" for c in result.cog_m)
    cells = mode_rows(result)
    parts = [
        f"<h4>{escape(result.name)}</h4>",
        f"<p>mass {result.mass_kg:.6g} kg, centre of gravity ({cog}) m; "
        f"<b>{escape(verdict)}</b></p>",
        _table(MODE_COLUMNS, cells.rows),
        *(f"<p>{escape(note)}</p>" for note in mode_notes(cells)),
        _table(
            ["mount", "type", "static load [kN]", "deflection [mm]", "load / rating"],
            (
                (
                    m.name,
                    m.type,
                    m.static_load_n / 1e3,
                    m.static_deflection_m * 1e3,
                    m.load_utilisation,
                )
                for m in result.mounts
            ),
        ),
    ]
    broken = [c for c in result.design_checks if c.ok is False]
    if broken:
        items = "".join(
            f"<li>{escape(c.constraint)}: {_fmt(c.value)} (limit {_fmt(c.limit)})</li>"
            for c in broken
        )
        parts.append(f"<p>broken design checks:</p><ul>{items}</ul>")
    if result.warnings:
        items = "".join(f"<li>{escape(w)}</li>" for w in result.warnings)
        parts.append(f"<p>warnings:</p><ul>{items}</ul>")
    return "<div>" + "".join(parts) + "</div>"


def solve_html(result: SolveResult) -> str:
    """A solve result as HTML: status, objective, the chosen mounts, or why none.

    Parameters
    ----------
    result : SolveResult
        From :func:`mountopt.solve`.

    Returns
    -------
    str
        An HTML fragment.
    """
    parts = [
        f"<p><b>{escape(result.status)}</b>: {escape(result.objective_name)} = "
        f"{_fmt(result.objective)}</p>",
        f"<p>{escape(result.message)}</p>",
    ]
    assumed = result.search.get("assumed") or []
    if assumed:  # next to the status: what it rests on beyond proof
        items = "".join(f"<li>{escape(a)}</li>" for a in assumed)
        parts.append(f"<p>assumed:</p><ul>{items}</ul>")
    if result.mounts:
        parts.append(
            _table(
                ["mount", "type", "x [m]", "y [m]", "z [m]", "static load [kN]"],
                ((m.name, m.type, *m.at, _scaled(m.static_load_n, 1e-3)) for m in result.mounts),
            )
        )
    if result.infeasibility is not None:
        inf = result.infeasibility
        relax = "".join(f"<li>{escape(r)}</li>" for r in inf.relax)
        parts.append(
            f"<p>cannot meet <b>{escape(inf.constraint)}</b>: {escape(inf.message)}</p>"
            f"<ul>{relax}</ul>"
        )
    return "<div>" + "".join(parts) + "</div>"
