"""Figures of a mount design: Bode plots, spectra, floor-force ratio, floor response, frequencies.

Each figure function takes an analysis result (:func:`mountopt.analyze`), a
:class:`ReportCase` or a sequence of them (overlaid: solid lines for the first, dashed for the
second) and returns a ``matplotlib.figure.Figure``; :func:`figure` picks one by name (what
``AnalysisResult.plot(kind)`` calls) and :func:`render` turns it into SVG text and PNG bytes.
The report and the library draw with the same code. Values are SI inside; axes show the
user's display units. Every frequency axis shows the running speeds and the forbidden window.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from .figure_base import (
    LINESTYLES,
    RenderedFigure,
    ReportCase,
    as_cases,
    coinciding,
    in_units,
    mark_frequencies,
    mount_styles,
    new_figure,
    outside_legend,
    render,
    style,
)
from .shapes import ked_figure, mode_shape_figure, suspension_modes
from .units import DisplayUnits, parse_units

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "KINDS",
    "ChannelOverlay",
    "RenderedFigure",
    "ReportCase",
    "bode_figure",
    "comparison_figure",
    "figure",
    "floor_response_figure",
    "force_ratio_figure",
    "frequency_chart_figure",
    "ked_figure",
    "mode_shape_figure",
    "render",
    "spectra_figure",
    "suspension_modes",
]


def _units(units: DisplayUnits | str | None) -> DisplayUnits:
    return units if isinstance(units, DisplayUnits) else parse_units(units)


def _labels(names: Sequence[str], curves: Sequence[np.ndarray]) -> list[str]:
    """Mount names, with ``(= M1)`` on a curve that coincides with an earlier one."""
    same = coinciding([np.asarray(c, dtype=float) for c in curves])
    return [n if j is None else f"{n} (= {names[j]})" for n, j in zip(names, same, strict=True)]


def _check_excitation(cases: Sequence[ReportCase], excitation: int) -> None:
    responses = cases[0].result.responses
    if not responses:
        raise ValueError("no excitation in this problem: there is no forced response to draw")
    if not 0 <= excitation < len(responses):
        raise ValueError(f"excitation index {excitation} out of range (0–{len(responses) - 1})")


def _suffix(cases: Sequence[ReportCase], case: ReportCase) -> str:
    return "" if len(cases) == 1 else f", {case.label}"


def bode_figure(what: Any, units: DisplayUnits | str | None = None, excitation: int = 0) -> Figure:
    """Bode plot of the vertical displacement at each mount (the paper's Fig. 6).

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        One or two designs (overlaid).
    units : DisplayUnits or str, optional
        Display length unit of the magnitude (mm by default).
    excitation : int
        Index of the excitation.
    """
    cases, units = as_cases(what), _units(units)
    _check_excitation(cases, excitation)
    with style():
        fig, axes = new_figure(2, 1, 8.5, 5.4, sharex=True)
        mag, phase = axes[0, 0], axes[1, 0]
        vertical = cases[0].result.vertical
        for c, case in enumerate(cases):
            response = case.result.responses[excitation]
            freq = np.asarray(response.frequency_hz)
            curves = [in_units(units, m.displacement_m[vertical]) for m in response.mounts]
            labels = _labels([m.name for m in response.mounts], curves)
            looks = mount_styles(len(curves), len(freq))
            for k, m in enumerate(response.mounts):
                look = {**looks[k], "ls": LINESTYLES[c % 2]}
                mag.semilogy(freq, curves[k], label=labels[k] + _suffix(cases, case), **look)
                phase.plot(freq, np.asarray(m.phase_deg[vertical], dtype=float), **look)
        mark_frequencies(mag, cases[0])
        mark_frequencies(phase, cases[0], label=False)
        mag.set_ylabel(f"|{vertical}| [{units.length_label}]")
        phase.set_ylabel("phase [deg]")
        phase.set_yticks(np.arange(-180, 181, 90))
        phase.set_xlabel("frequency [Hz]")
        outside_legend(mag)
        name = cases[0].result.responses[excitation].excitation
        mag.set_title(f"Vertical displacement at the mounts, excitation '{name}'")
    return fig


def spectra_figure(
    what: Any, units: DisplayUnits | str | None = None, excitation: int = 0
) -> Figure:
    """Displacement spectra, one panel per mount (the paper's Fig. 7), peak marked.

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        One or two designs (overlaid).
    units : DisplayUnits or str, optional
        Display length unit (mm by default).
    excitation : int
        Index of the excitation.
    """
    cases, units = as_cases(what), _units(units)
    names = [m.name for m in cases[0].result.mounts]
    cols = 2 if len(names) > 1 else 1
    rows = -(-len(names) // cols)
    _check_excitation(cases, excitation)
    with style():
        fig, axes = new_figure(rows, cols, 8.0, 1.4 + 2.0 * rows, sharex=True, sharey=True)
        vertical = cases[0].result.vertical
        for k, name in enumerate(names):
            ax = axes.flat[k]
            mark_frequencies(ax, cases[0], label=k == 0)
            for c, case in enumerate(cases):
                response = case.result.responses[excitation]
                freq = np.asarray(response.frequency_hz)
                disp = in_units(units, response.mounts[k].displacement_m[vertical])
                ax.plot(freq, disp, ls=LINESTYLES[c % 2], color=f"C{c}", label=case.label)
                i = int(np.nanargmax(disp))
                ax.plot(freq[i], disp[i], "o", ms=4, color=f"C{c}")
                right_half = freq[i] > 0.5 * (freq[0] + freq[-1])
                ax.annotate(
                    f"{disp[i]:.3g} {units.length_label} at {freq[i]:.2f} Hz",
                    (freq[i], disp[i]),
                    xytext=(-8 if right_half else 8, -10 - 11 * c),
                    textcoords="offset points",
                    ha="right" if right_half else "left",
                    fontsize=7.5,
                    color=f"C{c}",
                )
            ax.set_title(f"mount {name}")
        for ax in axes.flat[len(names) :]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("frequency [Hz]")
        for ax in axes[:, 0]:
            ax.set_ylabel(f"|{vertical}| [{units.length_label}]")
        handles, labels = axes.flat[0].get_legend_handles_labels()
        if handles:
            fig.legend(handles, labels, loc="outside lower center", ncols=len(labels))
        name = cases[0].result.responses[excitation].excitation
        fig.suptitle(f"Displacement spectra at the mounts, excitation '{name}'", fontsize=9.5)
    return fig


def force_ratio_figure(what: Any, excitation: int = 0) -> Figure:
    """Floor-force ratio per mount (vertical, K_py of eq. 31) and total, against frequency.

    The running band is shaded, the forbidden window's edges drawn and the ratio 1 marked:
    below it the mounts isolate.

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        One or two designs (overlaid).
    excitation : int
        Index of the excitation.
    """
    cases = as_cases(what)
    _check_excitation(cases, excitation)
    with style():
        fig, axes = new_figure(1, 1, 8.5, 3.9)
        ax = axes[0, 0]
        vertical = cases[0].result.vertical
        for c, case in enumerate(cases):
            response = case.result.responses[excitation]
            freq = np.asarray(response.frequency_hz)
            curves = [np.asarray(m.force_ratio[vertical], dtype=float) for m in response.mounts]
            labels = _labels([m.name for m in response.mounts], curves)
            looks = mount_styles(len(curves), len(freq))
            for k, curve in enumerate(curves):
                ax.semilogy(
                    freq,
                    curve,
                    ls=LINESTYLES[c % 2],
                    lw=1.0,
                    label=f"K_p{vertical} {labels[k]}{_suffix(cases, case)}",
                    **looks[k],
                )
            ax.semilogy(
                freq,
                np.asarray(response.total_force_ratio, dtype=float),
                color="black",
                ls=LINESTYLES[c % 2],
                lw=2.0,
                label=f"total |Σf|/F{_suffix(cases, case)}",
            )
        ax.axhline(1.0, color="tab:red", lw=1.0, ls=":", label="ratio 1")
        mark_frequencies(ax, cases[0])
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("force to the floor / exciting force [-]")
        outside_legend(ax)
        name = cases[0].result.responses[excitation].excitation
        ax.set_title(f"Floor-force ratio, excitation '{name}'")
    return fig


def floor_response_figure(
    what: Any, units: DisplayUnits | str | None = None, floor: int = 0
) -> Figure:
    """Passive isolation: the machine's motion under a floor excitation, at every location.

    Panels: the motion transmissibility of each location (|u| per unit floor displacement,
    total of the three axes), the absolute motion of each location with the floor's own
    displacement, and the relative motion of each named pair.

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        One or two designs (overlaid).
    units : DisplayUnits or str, optional
        Display length unit of the motion (mm by default).
    floor : int
        Index of the floor excitation.

    Raises
    ------
    ValueError
        When the problem has no floor excitation.
    """
    cases, units = as_cases(what), _units(units)
    first = cases[0].result
    if not first.floor_responses:
        raise ValueError("no floor excitation in this problem: there is no floor response")
    panels = ["transmissibility", "absolute"]
    if first.floor_responses[floor].relative_motions:
        panels.append("relative")
    f = partial(in_units, units)
    with style():
        fig, axes = new_figure(len(panels), 1, 8.5, 1.2 + 2.3 * len(panels), sharex=True)
        for c, case in enumerate(cases):
            fr = case.result.floor_responses[floor]
            freq = np.asarray(fr.frequency_hz)
            suffix = _suffix(cases, case)
            ls = LINESTYLES[c % 2]
            groups = {"transmissibility": fr.locations, "absolute": fr.locations}
            groups["relative"] = fr.relative_motions
            for row, panel in enumerate(panels):
                ax = axes[row, 0]
                items = groups[panel]
                if panel == "transmissibility":
                    curves = [np.asarray(i.transmissibility["total"], dtype=float) for i in items]
                else:
                    curves = [f(i.displacement_m["total"]) for i in items]
                labels = _labels([i.name for i in items], curves)
                looks = mount_styles(len(curves), len(freq))
                for k, curve in enumerate(curves):
                    ax.semilogy(freq, curve, ls=ls, label=labels[k] + suffix, **looks[k])
                if panel == "absolute" and c == 0:
                    ax.semilogy(
                        freq, f(fr.floor_displacement_m), color="black", lw=1.8, label="floor"
                    )
        titles = {
            "transmissibility": ("motion transmissibility |u|/|u_floor| [-]", "Transmissibility"),
            "absolute": (f"|u| [{units.length_label}]", "Absolute motion"),
            "relative": (f"|u₁ − u₂| [{units.length_label}]", "Relative motion"),
        }
        for row, panel in enumerate(panels):
            ax = axes[row, 0]
            if panel == "transmissibility":
                ax.axhline(1.0, color="tab:red", lw=1.0, ls=":", label="ratio 1")
            mark_frequencies(ax, cases[0])
            ax.set_ylabel(titles[panel][0])
            ax.set_title(titles[panel][1])
            outside_legend(ax)
        axes[-1, 0].set_xlabel("frequency [Hz]")
        name = first.floor_responses[floor].excitation
        fig.suptitle(f"Passive isolation: response to floor excitation '{name}'", fontsize=9.5)
    return fig


def frequency_chart_figure(what: Any) -> Figure:
    """Natural frequencies against the running band and the isolation window.

    One row per design; a mode inside the window (where it would not be isolated) is red.
    Stiff internal modes far above the window are counted in the title, not drawn.

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        One or two designs.
    """
    cases = as_cases(what)
    with style():
        fig, axes = new_figure(1, 1, 8.5, 1.9 + 0.9 * len(cases))
        ax = axes[0, 0]
        first = cases[0]
        window = first.result.isolation.window_hz
        freqs = [np.array([m.frequency_hz for m in c.result.modes]) for c in cases]
        n_rigid = len(first.study.model.dofs)
        top = window[1] if window is not None else max(f[:n_rigid].max() for f in freqs)
        upper = 3.0 * top
        lower = 0.5 * min(f[f > 0].min() for f in freqs if np.any(f > 0))
        hidden = sum(int(np.sum(f > upper)) for f in freqs)
        if window is not None:
            ax.axvspan(*window, color="tab:red", alpha=0.08, lw=0)
        mark_frequencies(ax, first)
        labelled = []
        for row, (case, f) in enumerate(zip(cases, freqs, strict=True)):
            shown = f[(f > 0) & (f <= upper)]
            bad = set(case.result.isolation.offending_hz)
            tints = ["tab:red" if v in bad else "tab:blue" for v in shown]
            ax.vlines(shown, row - 0.3, row + 0.3, colors=tints, lw=2.0)
            for k, v in enumerate(shown[: len(case.study.model.dofs) + 2]):
                above = k % 2 == 0  # alternate above and below: close modes stay legible
                labelled.append(v)
                ax.annotate(
                    f"{v:.2f}",
                    (v, row + (0.32 if above else -0.32)),
                    ha="center",
                    va="bottom" if above else "top",
                    fontsize=7,
                )
        ax.set_xscale("log")
        # room for the last label (centred on its line) inside the axes
        ax.set_xlim(lower, max([upper, *(1.25 * v for v in labelled)]))
        ax.set_ylim(-0.7, len(cases) - 0.1)
        ax.set_yticks(range(len(cases)), [c.label for c in cases])
        ax.set_xlabel("frequency [Hz]")
        ratio = first.result.isolation.required
        title = f"Natural frequencies; forbidden window = running speeds ÷ / × {ratio:.4g}"
        if hidden:
            title += f"\n({hidden} modes above {upper:.0f} Hz not drawn)"
        ax.set_title(title)
        outside_legend(ax)
    return fig


@dataclass(frozen=True)
class ChannelOverlay:
    """Measured data of one channel to draw over the model's response.

    Attributes
    ----------
    mount, axis : str
        Channel.
    frequency_hz : numpy.ndarray or None
        Measured frequencies [Hz] (None for a peaks-only channel).
    displacement_m : numpy.ndarray or None
        Measured displacement amplitude [m].
    phase_deg : numpy.ndarray or None
        Measured phase [deg].
    peak_hz, peak_m : float or None
        Measured peak frequency [Hz] and amplitude [m].
    """

    mount: str
    axis: str
    frequency_hz: np.ndarray | None
    displacement_m: np.ndarray | None
    phase_deg: np.ndarray | None
    peak_hz: float | None
    peak_m: float | None


def comparison_figure(
    case: Any,
    overlays: Sequence[ChannelOverlay],
    units: DisplayUnits | str | None = None,
    excitation: int = 0,
) -> Figure:
    """Measured over computed responses at the measured channels, peaks marked.

    One row per channel: magnitude (and phase, when the measurement has phase).

    Parameters
    ----------
    case : AnalysisResult or ReportCase
        The design compared.
    overlays : sequence of ChannelOverlay
        The measured channels.
    units : DisplayUnits or str, optional
        Display length unit.
    excitation : int
        Index of the excitation the measurement belongs to.
    """
    case, units = as_cases(case)[0], _units(units)
    with_phase = any(o.phase_deg is not None for o in overlays)
    cols = 2 if with_phase else 1
    response = case.result.responses[excitation]
    freq = np.asarray(response.frequency_hz)
    by_name = {m.name: m for m in response.mounts}
    f = partial(in_units, units)
    with style():
        fig, axes = new_figure(len(overlays), cols, 7.0, 0.6 + 2.0 * len(overlays), sharex=True)
        for row, o in enumerate(overlays):
            ax = axes[row, 0]
            model = by_name[o.mount]
            ax.plot(freq, f(model.displacement_m[o.axis]), color="C0", label="model")
            if o.frequency_hz is not None:
                ax.plot(o.frequency_hz, f(o.displacement_m), color="C3", lw=1.0, label="measured")
            if o.peak_hz is not None and o.peak_m is not None:
                ax.plot(o.peak_hz, f(o.peak_m), "*", color="C3", ms=10, label="measured peak")
            elif o.peak_hz is not None:
                ax.axvline(o.peak_hz, color="C3", ls=":", label="measured peak frequency")
            ax.set_ylabel(f"|{o.axis}| [{units.length_label}]")
            ax.set_title(f"mount {o.mount}, {o.axis}")
            ax.legend(loc="upper right")
            if with_phase:
                ph = axes[row, 1]
                ph.plot(freq, np.asarray(model.phase_deg[o.axis]), color="C0")
                if o.phase_deg is not None:
                    ph.plot(o.frequency_hz, o.phase_deg, color="C3", lw=1.0)
                ph.set_ylabel("phase [deg]")
                ph.set_yticks(np.arange(-180, 181, 90))
        for ax in axes[-1]:
            ax.set_xlabel("frequency [Hz]")
        fig.suptitle(
            f"Measured and computed displacement, excitation '{response.excitation}'",
            fontsize=9.5,
        )
    return fig


def _modes(what: Any, units: DisplayUnits | str | None = None, mode: int | None = None) -> Figure:
    case = as_cases(what)[0]
    if mode is None:
        chosen = suspension_modes(case.result)
        mode = chosen[0] if chosen else 0
    return mode_shape_figure(case, mode, _units(units))


#: Figure kinds of :func:`figure` (and ``AnalysisResult.plot``) and what draws each.
KINDS = {
    "bode": bode_figure,
    "spectra": spectra_figure,
    "force_ratio": force_ratio_figure,
    "modes": _modes,
    "frequencies": frequency_chart_figure,
    "floor_response": floor_response_figure,
    "ked": ked_figure,
}


def figure(what: Any, kind: str, **options: Any) -> Figure:
    """The figure of one kind for an analysis (or several overlaid).

    Parameters
    ----------
    what : AnalysisResult, ReportCase or sequence of them
        The design(s).
    kind : str
        One of :data:`KINDS`: ``bode``, ``spectra``, ``force_ratio``, ``modes`` (option
        ``mode``, 0-based; default the first suspension mode), ``frequencies``,
        ``floor_response`` (option ``floor``), ``ked``.
    **options
        Passed on: ``units`` (``"mm"``, ...), ``excitation`` (index), ``mode``, ``floor``.

    Raises
    ------
    ValueError
        For an unknown kind (the message lists the kinds).
    """
    if kind not in KINDS:
        raise ValueError(f"unknown figure kind {kind!r}; choose from {', '.join(KINDS)}")
    return KINDS[kind](what, **options)
