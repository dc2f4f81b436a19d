"""The verdict that opens a report: isolated or not, why, and what to change (DESIGN §8).

Built from :func:`mountopt.analysis.advice.advise` (offending modes, broken design checks,
stiffness changes verified by re-analysis) and, with ``report --solve``, the optimiser's
recommendation or its diagnosis and relaxations. Rendered as an HTML ``<section
id="verdict">`` placed before any figure, and as Markdown.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from .units import DisplayUnits

if TYPE_CHECKING:
    from ..analysis.advice import Advice, PositionRemedy, Remedy, StiffnessChange
    from ..analysis.results import AnalysisResult

__all__ = ["Verdict", "build_verdict", "verdict_html", "verdict_markdown", "what_to_change"]


@dataclass(frozen=True)
class Verdict:
    """The opening statement of a report.

    Attributes
    ----------
    status : str
        ``isolated``, ``not isolated`` or ``no verdict``.
    headline : str
        One sentence: the verdict and its reason.
    blocks : list of (str, list of str)
        (heading, items): offending modes, broken checks, what to change, optimisation.
    sensitivity : tuple or None
        (mount names, rows of (mode label, Δf per mount for 10 % softer [Hz])) or None.
    """

    status: str
    headline: str
    blocks: list[tuple[str, list[str]]] = field(default_factory=list)
    sensitivity: tuple[list[str], list[tuple[str, list[float]]]] | None = None


def _length(units: DisplayUnits, metres: float) -> str:
    return f"{units.length_value(metres):.3g} {units.length_label}"


def _headline(result: AnalysisResult) -> tuple[str, str]:
    iso = result.isolation
    if iso.ok is None:
        return "no verdict", (
            "No isolation verdict: the problem gives no [operation] speed_range, so there is "
            "no forbidden window to check."
        )
    n = len(iso.offending_hz)
    state = "isolated" if iso.ok else "not isolated"
    if iso.ok:
        opening = "Isolated: no natural frequency lies"
    else:
        what = "natural frequency lies" if n == 1 else "natural frequencies lie"
        opening = f"NOT isolated: {n} {what}"
    return state, f"{opening} in {_windows(result)}."


def _windows(result: AnalysisResult) -> str:
    """The forbidden window(s) and what they come from."""
    iso = result.isolation
    if len(iso.ranges) > 1:  # one window per operation and order
        listed = "; ".join(
            f"{r.operation} × {r.order:g}: {r.window_hz[0]:.2f}–{r.window_hz[1]:.2f} Hz"
            + ("" if r.ok else " (broken)")
            for r in iso.ranges
        )
        return (
            f"the {len(iso.ranges)} forbidden windows ({listed}; required ratio {iso.required:.4g})"
        )
    lo, hi = iso.window_hz
    study = result.study
    speeds = (
        ""
        if study is None or study.speed_range_hz is None
        else (
            f" (running speeds {study.speed_range_hz[0]:g}–{study.speed_range_hz[1]:g} Hz, "
            f"required ratio {iso.required:.4g})"
        )
    )
    return f"the forbidden window {lo:.2f}–{hi:.2f} Hz{speeds}"


def _offending_items(advice: Advice) -> list[str]:
    items = []
    for m in advice.offending:
        held = ", ".join(f"{name} ({100 * share:.0f} %)" for name, share in m.mounts)
        items.append(
            f"mode {m.number} at {m.frequency_hz:.2f} Hz: dominant {m.dominant} "
            f"({100 * m.dominant_share:.0f} % of its kinetic energy); strain energy mostly in "
            f"{held}"
        )
    return items


def _change_item(change: StiffnessChange, result: AnalysisResult, units: DisplayUnits) -> str:
    percent = 100 * abs(change.factor - 1)
    kind = "softer" if change.action == "soften" else "stiffer"
    n = len(result.study.model.dofs) * len({e.first_body for e in result.study.model.mounts})
    suspension = change.frequencies_hz[: max(n, 1)]
    outcome = "isolated" if change.isolated else "still NOT isolated"
    text = (
        f"{change.action.capitalize()} every mount to {change.factor:.3g} × its stiffness "
        f"(a type about {percent:.0f} % {kind}): re-analysed, the suspension modes are then "
        f"{min(suspension):.2f}–{max(suspension):.2f} Hz, {outcome}"
    )
    if change.max_deflection_m is not None:
        text += f"; largest static compression {_length(units, change.max_deflection_m)}"
        design = result.study.design
        limit = None if design is None else design.max_static_deflection
        if limit is not None and change.max_deflection_m > limit:
            text += f", which breaks max_static_deflection = {_length(units, limit)}"
    others = [c for c in change.newly_broken if c.constraint != "max_static_deflection"]
    if others:
        text += "; it breaks " + "; ".join(
            c.text(units.length_label, units.length_factor) for c in others
        )
    return text + "."


def _check_items(advice: Advice, units: DisplayUnits) -> list[str]:
    return [c.text(units.length_label, units.length_factor) for c in advice.broken]


def _rating_advice(advice: Advice, result: AnalysisResult) -> list[str]:
    """A mount loaded outside its rating: the load a replacement type must be rated for; and
    when the weight exceeds the sum of the upper ratings, that no load split can help."""
    items = []
    rated = [m.load_range_n for m in result.mounts]
    overloaded = any(
        c.constraint.startswith("load_range:") and c.value is not None and c.value > c.limit[1]
        for c in advice.broken
    )
    model = None if result.study is None else result.study.model
    upright = model is not None and all(
        abs(e.axes[1][model.vertical]) > 1 - 1e-9 for e in model.mounts
    )  # vertical load axes: together they carry the weight, however it splits
    if overloaded and upright and all(r is not None for r in rated):
        weight = sum(m.static_load_n for m in result.mounts)
        capacity = sum(r[1] for r in rated)
        if weight > capacity:
            items.append(
                f"The mounts carry {weight:.0f} N along their load axes in all, more than the "
                f"{capacity:.0f} N their ratings allow together: no change of stiffness or "
                f"load split fixes that; choose types rated for {weight - capacity:.0f} N more "
                f"in all, or add mounts."
            )
    for c in advice.broken:
        if c.constraint.startswith("load_range:") and c.value is not None:
            name = c.constraint.split(":", 1)[1]
            items.append(
                f"Mount {name} carries {c.value:.0f} N, outside its type's rating "
                f"{c.limit[0]:.0f}–{c.limit[1]:.0f} N: choose a type rated for {c.value:.0f} N "
                f"(its load range must include it)."
            )
    return items


def _consequences(change: Remedy | PositionRemedy, units: DisplayUnits) -> str:
    """What a verified change breaks and worsens (re-analysed), ending the sentence."""
    text = ""
    if change.newly_broken:
        text += "; but it breaks " + "; ".join(
            c.text(units.length_label, units.length_factor) for c in change.newly_broken
        )
    if change.worsened:
        text += "; and it worsens " + "; ".join(
            c.text(units.length_label, units.length_factor) for c in change.worsened
        )
    return text + "."


def _remedy_item(remedy: Remedy, result: AnalysisResult, units: DisplayUnits) -> str:
    """One verified remedy: which mounts, which way, by how much, and what re-analysis found."""
    every = len(remedy.mounts) == len(result.mounts) and len(result.mounts) > 1
    if every:
        who = "every mount"
    else:
        who = ("mount " if len(remedy.mounts) == 1 else "mounts ") + ", ".join(remedy.mounts)
    raise_ = remedy.factor > 1
    percent = 100 * abs(remedy.factor - 1)
    after = remedy.after.text(units.length_label, units.length_factor).split(": ", 1)[1]
    text = (
        f"{remedy.constraint}: {'raise' if raise_ else 'lower'} the stiffness of {who} by "
        f"{percent:.3g} % (× {remedy.factor:.4g}, translational and rotational: a "
        f"{'stiffer' if raise_ else 'softer'} type): re-analysed, {remedy.constraint} is "
        f"then {after}"
    )
    return text + _consequences(remedy, units)


def _move_item(moves: list[PositionRemedy], units: DisplayUnits) -> str:
    """One verified move of the mounts (the checks it meets, when one move meets several):
    how, to which points, and what re-analysis found."""
    move = moves[0]
    points = ", ".join(
        f"{name} ({', '.join(f'{v:.4f}' for v in at)})" for name, at in move.positions
    )
    if move.action == "centre":
        shift = ", ".join(f"{v:+.4f}" for v in move.shift_m)
        how = (
            f"move every mount by ({shift}) m so that their elastic centre stands under the "
            "centre of gravity"
        )
    else:
        how = (
            f"{move.action} the mounts: their horizontal distances from the centre of gravity "
            f"× {move.spread:.4g}"
        )
    if move.held:
        whose = "its" if len(move.held) == 1 else "their"
        how += f" ({', '.join(move.held)} held at the edge of {whose} region)"
    met = {m.constraint for m in moves}
    after = "; ".join(
        f"{m.constraint} is then "
        + m.after.text(units.length_label, units.length_factor).split(": ", 1)[1]
        for m in moves
    )
    worsened = {c.constraint: c for m in moves for c in m.worsened if c.constraint not in met}
    joint = replace(move, worsened=tuple(worsened.values()))
    text = f"{', '.join(m.constraint for m in moves)}: {how}, to {points} m: re-analysed, {after}"
    return text + _consequences(joint, units)


def _moves_items(moves: tuple[PositionRemedy, ...], units: DisplayUnits) -> list[str]:
    """The moves as sentences, one per distinct move (several checks a move meets together)."""
    groups: dict[tuple, list[PositionRemedy]] = {}
    for move in moves:
        groups.setdefault((move.action, move.positions), []).append(move)
    return [_move_item(group, units) for group in groups.values()]


def what_to_change(result: AnalysisResult, advice: Advice, units: DisplayUnits) -> list[str]:
    """The advice as sentences: verified uniform changes for isolation, the rating a mount
    needs, the verified remedy of every other broken check, the verified moves of the mounts,
    and what was assumed."""
    change = [_change_item(c, result, units) for c in advice.changes]
    change += _rating_advice(advice, result)
    change += [_remedy_item(r, result, units) for r in advice.remedies]
    change += _moves_items(advice.moves, units)
    return change + list(advice.notes)


def _solve_items(
    solution: Any, written: AnalysisResult, optimised: AnalysisResult | None, units
) -> list[str]:
    items = [f"mountopt solve: {solution.status}: {solution.message}"]
    if solution.infeasibility is not None:
        inf = solution.infeasibility
        if inf.message != solution.message:
            items.append(inf.message)
        items.extend(f"relax: {hint}" for hint in inf.relax)
        return items
    before = {m.name: m.type or "explicit" for m in written.mounts}
    changed = [
        f"{m.name}: {before.get(m.name, '–')} → {m.type}"
        for m in solution.mounts
        if before.get(m.name) != m.type
    ]
    if changed:
        items.append("recommended change: " + ", ".join(changed))
    else:
        items.append("recommended design: the types as written")
    if optimised is not None:
        _, headline = _headline(optimised)
        broken = [c for c in optimised.design_checks if c.ok is False]
        items.append(f"the recommended design, re-analysed: {headline}")
        if broken:
            items.extend(
                "it breaks " + c.text(units.length_label, units.length_factor) for c in broken
            )
        elif optimised.design_checks:
            items.append(f"it meets all {len(optimised.design_checks)} design checks")
    return items


def build_verdict(
    result: AnalysisResult,
    units: DisplayUnits | None = None,
    solution: Any = None,
    optimised: AnalysisResult | None = None,
) -> Verdict:
    """The verdict on the design as written (and the optimiser's answer, if given).

    Parameters
    ----------
    result : AnalysisResult
        The analysis of the design as written.
    units : DisplayUnits, optional
        Display units.
    solution : SolveResult, optional
        The result of ``solve`` (``report --solve``).
    optimised : AnalysisResult, optional
        The analysis of the recommended design.
    """
    from ..analysis.advice import advise

    units = units or DisplayUnits()
    advice = advise(result)
    status, headline = _headline(result)
    blocks: list[tuple[str, list[str]]] = []
    if advice.offending:
        blocks.append(("Offending modes", _offending_items(advice)))
    broken = _check_items(advice, units)
    if broken:
        blocks.append(("Broken design checks", broken))
    elif result.design_checks:
        blocks.append(("Design checks", [f"all {len(result.design_checks)} met"]))
    change = what_to_change(result, advice, units)
    if change or (solution is None and status == "not isolated"):
        if solution is None and (advice.offending or advice.broken):
            change.append(
                "To choose catalogue types under every constraint, run "
                "`mountopt report --solve` (or `mountopt solve`)."
            )
        blocks.append(("What to change", change))
    if solution is not None:
        blocks.append(("Optimisation", _solve_items(solution, result, optimised, units)))
    sensitivity = None
    if advice.offending:
        names = [n for n, _ in advice.offending[0].sensitivity_hz]
        rows = [
            (f"mode {m.number}, {m.frequency_hz:.2f} Hz", [-0.1 * v for _, v in m.sensitivity_hz])
            for m in advice.offending
        ]
        sensitivity = (names, rows)
    return Verdict(status, headline, blocks, sensitivity)


def verdict_html(verdict: Verdict) -> str:
    """The verdict as ``<section id="verdict">`` (coloured by status)."""
    esc = html.escape
    tone = {"isolated": "ok", "not isolated": "bad"}.get(verdict.status, "none")
    parts = [
        f'<section id="verdict" class="verdict {tone}">',
        f'<p class="headline">{esc(verdict.headline)}</p>',
    ]
    for heading, items in verdict.blocks:
        parts.append(f"<h3>{esc(heading)}</h3><ul>")
        parts.extend(f"<li>{esc(item)}</li>" for item in items)
        parts.append("</ul>")
    if verdict.sensitivity is not None:
        names, rows = verdict.sensitivity
        head = "".join(f"<th>{esc(n)}</th>" for n in names)
        body = "".join(
            f"<tr><td>{esc(label)}</td>"
            + "".join(f'<td class="num">{v:+.3f}</td>' for v in values)
            + "</tr>"
            for label, values in rows
        )
        parts.append(
            "<table><caption>Change of each offending frequency [Hz] if one mount is made "
            "10 % softer (first order, from the exact sensitivities ∂f/∂k)</caption>"
            f"<thead><tr><th>mode</th>{head}</tr></thead><tbody>{body}</tbody></table>"
        )
    parts.append("</section>")
    return "\n".join(parts)


def verdict_markdown(verdict: Verdict) -> str:
    """The verdict as Markdown (a ``## Verdict`` section)."""
    lines = ["## Verdict", "", f"**{verdict.headline}**", ""]
    for heading, items in verdict.blocks:
        lines += [f"### {heading}", ""] + [f"- {item}" for item in items] + [""]
    if verdict.sensitivity is not None:
        names, rows = verdict.sensitivity
        lines.append("Change of each offending frequency [Hz] if one mount is 10 % softer:")
        lines.append("")
        lines.append("| mode | " + " | ".join(names) + " |")
        lines.append("|---|" + "---:|" * len(names))
        for label, values in rows:
            lines.append(f"| {label} | " + " | ".join(f"{v:+.3f}" for v in values) + " |")
        lines.append("")
    return "\n".join(lines)
