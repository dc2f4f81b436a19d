"""Terminal tables of an analysis (rich)."""

from __future__ import annotations

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..analysis.results import AnalysisResult
from .modes import MODE_COLUMNS, mode_notes, mode_rows

__all__ = ["render_analysis"]


def _fmt(value: float | None, spec: str) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "–"
    return format(value, spec)


def _rich_table(title: str, columns, left: set[str]) -> Table:
    """An empty rich table; columns named in ``left`` are left-aligned, the rest right."""
    table = Table(title=title, title_justify="left")
    for column in columns:
        table.add_column(escape(column), justify="left" if column in left else "right")
    return table


def render_analysis(result: AnalysisResult, console: Console) -> None:
    """Print the human view of ``mountopt analyze``.

    Parameters
    ----------
    result : AnalysisResult
        The analysis.
    console : rich.console.Console
        Where to print.
    """
    _render_summary(result, console)
    _render_modes(result, console)
    _render_mounts(result, console)
    _render_peaks(result, console)
    for floor in result.floor_responses:
        _render_floor(floor, console)
    _render_levelling(result, console)
    _render_isolation(result, console)
    _render_operations(result, console)
    _render_checks(result, console)
    for warning in result.warnings:
        console.print(f"[yellow]warning:[/yellow] {warning}")


def _render_summary(result: AnalysisResult, console: Console) -> None:
    console.print(f"[bold]{result.name}[/bold]")
    cog = ", ".join(f"{v:.3f}" for v in result.cog_m)
    console.print(
        f"mass {result.mass_kg:.1f} kg, centre of gravity ({cog}) m, "
        f"coordinates {' '.join(result.dofs)} per body ({len(result.coordinates)} in all), "
        f"vertical {result.vertical}"
    )


def _render_modes(result: AnalysisResult, console: Console) -> None:
    """The mode table (internal modes marked, :mod:`.modes`) and its notes."""
    cells = mode_rows(result)
    table = _rich_table("Undamped modes", MODE_COLUMNS, {"dominant"})
    for row in cells.rows:
        table.add_row(*row)
    console.print(table)
    for note in mode_notes(cells):
        console.print(escape(note))


def _render_mounts(result: AnalysisResult, console: Console) -> None:
    columns = (
        "mount",
        "type",
        "load [N]",
        "compr. [mm]",
        "k_y [kN/mm]",
        "rating use",
        "raise [mm]",
        "ζ eq.34",
        "peak K_py, running",
    )
    mounts = _rich_table("Mounts under gravity", columns, {"mount", "type"})
    for m in result.mounts:
        use = None if m.load_utilisation is None else 100 * m.load_utilisation
        mounts.add_row(
            m.name,
            m.type or "explicit",
            _fmt(m.static_load_n, ".0f"),
            _fmt(1e3 * m.static_deflection_m, ".3f"),
            _fmt(1e-6 * m.operating_stiffness_n_per_m[1], ".3f"),
            "–" if use is None else f"{use:.0f} %",
            _fmt(1e3 * m.height_adjustment_m, ".3f"),
            _fmt(m.damping_ratio, ".4f"),
            _fmt(m.peak_force_ratio, ".3f"),
        )
    console.print(mounts)


def _render_peaks(result: AnalysisResult, console: Console) -> None:
    """Peak vertical displacement and K_py at each mount, per excitation."""
    if not result.responses:
        return
    band = result.responses[0].frequency_hz
    peaks = _rich_table(
        f"Peak {result.vertical} displacement at the mounts ({band[0]:g}–{band[-1]:g} Hz)",
        ("excitation", "mount", "peak [mm]", "at [Hz]", "peak K_py", "at [Hz]"),
        {"excitation", "mount"},
    )
    for response in result.responses:
        freq = np.asarray(response.frequency_hz)
        for m in response.mounts:
            disp = np.asarray(m.displacement_m[result.vertical])
            kpy = np.asarray(m.force_ratio[result.vertical])
            peaks.add_row(
                response.excitation,
                m.name,
                f"{1e3 * disp.max():.4f}",
                f"{freq[disp.argmax()]:.2f}",
                f"{kpy.max():.3f}",
                f"{freq[kpy.argmax()]:.2f}",
            )
    console.print(peaks)


def _render_levelling(result: AnalysisResult, console: Console) -> None:
    lev = result.levelling
    if lev.tilt_rad is None:
        return
    footprint = {True: "inside", False: "OUTSIDE", None: "–"}[lev.cog_inside_footprint]
    console.print(
        f"levelling: tilt under gravity {1e3 * lev.tilt_rad:.3f} mm/m; raise each mount by "
        f"the amount shown to level it; centre of gravity {footprint} the mounts' footprint"
    )


def _render_isolation(result: AnalysisResult, console: Console) -> None:
    """The isolation verdict: one line, or one per operating range and order."""
    iso = result.isolation
    if iso.ok is None:
        console.print("isolation: no [operation] speed_range given, no verdict")
        return
    ratio = "none below the running speeds" if iso.ratio is None else f"{iso.ratio:.3f}"
    verdict = "[green]isolated[/green]" if iso.ok else "[red]NOT isolated[/red]"
    lo, hi = iso.window_hz
    if len(iso.ranges) <= 1:
        console.print(
            f"isolation: {verdict}; Ω_min/ω = {ratio} (required ≥ {iso.required:.4g}); "
            f"no natural frequency may lie in [{lo:.2f}, {hi:.2f}] Hz"
        )
        return
    console.print(f"isolation: {verdict}; required ratio {iso.required:.4g}, per range:")
    for r in iso.ranges:
        state = (
            "ok"
            if r.ok
            else "[red]BROKEN[/red] by " + ", ".join(f"{f:.2f} Hz" for f in r.offending_hz)
        )
        console.print(
            f"  {escape(r.operation)} × {r.order:g}: forcing {r.forcing_hz[0]:.2f}–"
            f"{r.forcing_hz[1]:.2f} Hz, window [{r.window_hz[0]:.2f}, "
            f"{r.window_hz[1]:.2f}] Hz: {state}"
        )


def _render_operations(result: AnalysisResult, console: Console) -> None:
    """Largest floor force per operation, order and excitation, and the overall ratio."""
    for figures in result.operations:
        ratio_text = (
            ""
            if figures.transmissibility is None
            else f", floor-force ratio {figures.transmissibility:.4f}"
        )
        console.print(
            f"{escape(figures.operation)} × {figures.order:g}, {escape(figures.excitation)}: "
            f"largest floor force {figures.floor_force_n:.1f} N at "
            f"{figures.at_speed_hz * 60:.0f} rpm{ratio_text}"
        )
    if result.transmissibility is not None:
        console.print(
            f"largest total floor-force ratio over the running speeds: "
            f"{result.transmissibility:.4f}"
        )


def _render_checks(result: AnalysisResult, console: Console) -> None:
    """Every broken design check, one line each with the amount; or that all are met."""
    checks = result.design_checks
    broken = [c for c in checks if c.ok is False]
    unknown = [c for c in checks if c.ok is None]
    if not checks:
        return
    if not broken:
        console.print(f"design checks: all {len(checks) - len(unknown)} met", markup=False)
    for check in broken:
        console.print(f"[red]design check BROKEN:[/red] {escape(check.text())}")
    for check in unknown:
        console.print(escape(f"design check {check.text()}"))
    if broken and result.study is not None:
        _render_advice(result, console)


def _render_advice(result: AnalysisResult, console: Console) -> None:
    """What to change for the broken checks (:mod:`mountopt.analysis.advice`, re-analysed)."""
    from ..analysis.advice import advise
    from .units import DisplayUnits
    from .verdict import what_to_change

    for item in what_to_change(result, advise(result), DisplayUnits()):
        console.print(f"  what to change: {escape(item)}")


def _peak(values, freq) -> tuple[float, float]:
    arr = np.array([np.nan if v is None else v for v in values], dtype=float)
    if not np.isfinite(arr).any():
        return float("nan"), float("nan")
    i = int(np.nanargmax(arr))
    return float(arr[i]), float(freq[i])


def _render_floor(floor, console: Console) -> None:
    """Passive isolation: peak transmissibility and motion per location and relative pair."""
    freq = np.asarray(floor.frequency_hz)
    table = Table(
        title=f"Floor excitation {escape(floor.excitation)}: motion of the locations",
        title_justify="left",
    )
    for column in (
        "location",
        "peak T [-]",
        "at [Hz]",
        "T at band end [-]",
        "peak motion [µm]",
        "at [Hz]",
    ):
        table.add_column(escape(column), justify="left" if column == "location" else "right")
    for motion in (*floor.locations, *floor.relative_motions):
        t_peak, t_at = _peak(motion.transmissibility["total"], freq)
        d_peak, d_at = _peak(motion.displacement_m["total"], freq)
        table.add_row(
            escape(motion.name),
            _fmt(t_peak, ".3f"),
            _fmt(t_at, ".2f"),
            _fmt(motion.transmissibility["total"][-1], ".4f"),
            _fmt(1e6 * d_peak, ".3f"),
            _fmt(d_at, ".2f"),
        )
    console.print(table)


def render_solve(result, console: Console) -> None:
    """Print the human view of ``mountopt solve``.

    Parameters
    ----------
    result : mountopt.optimize.SolveResult
        The solve result.
    console : rich.console.Console
        Where to print.
    """
    colour = {"optimal": "green", "feasible": "yellow", "infeasible": "red"}.get(
        result.status, "yellow"
    )  # time_limit: nothing proven
    label = result.status
    assumed = result.search.get("assumed") or []
    if result.status == "infeasible" and result.search.get("proven") is False:
        label += " (not proven)"  # e.g. designs left unjudged, positions not searched
    elif assumed and result.status in ("optimal", "feasible"):
        label += " (assuming what is listed below)"
    message = result.message
    if assumed:  # said once, in the list under the status, not also in the message
        message = message.replace("; not proven, assumed: " + "; ".join(assumed), "")
        for text in assumed:
            message = message.replace(f"; assumed {text}", "")
    console.print(f"[bold {colour}]{label}[/bold {colour}]: {escape(message)}")
    for text in assumed:  # next to the status: what it rests on beyond proof
        console.print(f"  assumed: {escape(text)}")
    if result.infeasibility is not None:
        inf = result.infeasibility
        console.print(f"constraint that cannot be met: {inf.constraint}")
        if inf.message.strip() not in result.message:  # said once, not twice
            console.print(escape(inf.message))
        for hint in inf.relax:
            console.print(f"  relax: {escape(hint)}")
        return
    if not result.mounts:  # time_limit: no design was found, nothing to show
        return
    table = Table(title="Chosen design", title_justify="left")
    for column in ("mount", "type", "x [m]", "y [m]", "z [m]", "load [N]", "rating [N]"):
        table.add_column(escape(column), justify="left" if column in ("mount", "type") else "right")
    for m in result.mounts:
        rating = (
            "–" if m.load_range_n is None else f"{m.load_range_n[0]:.0f}–{m.load_range_n[1]:.0f}"
        )
        table.add_row(m.name, m.type, *(f"{v:.3f}" for v in m.at), f"{m.static_load_n:.0f}", rating)
    console.print(table)
    freqs = ", ".join(f"{m.frequency_hz:.2f}" for m in result.modes[:8])
    console.print(f"natural frequencies [Hz]: {freqs}{' …' if len(result.modes) > 8 else ''}")
    iso = result.isolation
    if iso.window_hz is not None:
        ratio = "–" if iso.ratio is None else f"{iso.ratio:.3f}"
        console.print(
            f"isolation: Ω_min/ω = {ratio} (required ≥ {iso.required:.4g}); window "
            f"[{iso.window_hz[0]:.2f}, {iso.window_hz[1]:.2f}] Hz kept free"
        )
    s = result.search
    console.print(
        f"search: {_count(s['designs'], 'design')}, {s['evaluated']} evaluated, {s['pruned']} "
        f"cut by frequency bounds, {_count(s['mirror_images_skipped'], 'mirror image')} "
        f"skipped, {s['feasible']} feasible (a design and its mirror image counted once; "
        f"sweep lists both); positions {s['positions']}; {s['seconds']:.2f} s"
    )


def _count(n: int, noun: str) -> str:
    """``1 design``, ``2 designs``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"
