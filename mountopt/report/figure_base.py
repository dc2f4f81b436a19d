"""What every report figure shares: the look, the cases drawn, rendering, the frequency marks.

Every figure is a ``matplotlib.figure.Figure`` built without pyplot (no display, no global
figure state: headless, Agg rendering for PNG). matplotlib is imported inside the functions,
so importing mountopt stays light.
"""

from __future__ import annotations

import io
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .units import DisplayUnits

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..analysis import Study
    from ..analysis.results import AnalysisResult

__all__ = [
    "RenderedFigure",
    "ReportCase",
    "as_cases",
    "mark_frequencies",
    "render",
]

LINESTYLES = ("-", "--")
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "*")
STYLE = {
    "font.size": 8.5,
    "axes.titlesize": 9.5,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.3,
    "legend.fontsize": 7.5,
    "legend.framealpha": 0.85,
    "svg.fonttype": "none",
    "svg.hashsalt": "mountopt",
    "figure.dpi": 100,
    "savefig.dpi": 110,
}
#: gid of the shaded running speeds and of the forbidden window's edges (tests find them).
RUNNING_GID = "running-speeds"
WINDOW_GID = "forbidden-window"


@dataclass(frozen=True)
class ReportCase:
    """One design to draw.

    Attributes
    ----------
    label : str
        Legend label (``as written``, ``optimised``).
    result : AnalysisResult
        Its analysis (made by :func:`mountopt.analyze`, so it holds its kernel model).
    """

    label: str
    result: AnalysisResult

    @property
    def study(self) -> Study:
        """The kernel model analysed (geometry, running speeds)."""
        if self.result.study is None:
            raise ValueError("this analysis result holds no model to draw (made by hand?)")
        return self.result.study


def as_cases(what: Any, label: str = "as written") -> list[ReportCase]:
    """Normalise an analysis result, a case or a sequence of them to a list of cases."""
    items = list(what) if isinstance(what, list | tuple) else [what]
    if not items:
        raise ValueError("nothing to draw: no analysis result given")
    cases = []
    for i, item in enumerate(items):
        if isinstance(item, ReportCase):
            cases.append(item)
        else:
            cases.append(ReportCase(label if i == 0 else f"design {i + 1}", item))
    return cases


@dataclass(frozen=True)
class RenderedFigure:
    """A figure rendered in both formats.

    Attributes
    ----------
    name : str
        File stem (``bode``, ``mode-1``, ...).
    title : str
        Caption.
    svg : str
        SVG document text.
    png : bytes
        PNG image.
    """

    name: str
    title: str
    svg: str
    png: bytes


@contextmanager
def style() -> Iterator[None]:
    """The shared look of every figure (rcParams in a context, nothing global changed)."""
    import matplotlib

    with matplotlib.rc_context(STYLE):
        yield


def new_figure(rows: int, cols: int, width: float, height: float, **kwargs: Any):
    """A pyplot-free figure with a grid of axes (always a 2-D array)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kwargs)
    return fig, axes


def render(
    fig: Figure, name: str, title: str, svg: bool = True, png: bool = True
) -> RenderedFigure:
    """Render a figure to SVG text and PNG bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    name : str
        File stem.
    title : str
        Caption.
    svg, png : bool
        Which formats to render (one not rendered is left empty).
    """
    svg_text, png_bytes = "", b""
    with style():
        if svg:
            buffer = io.BytesIO()
            fig.savefig(buffer, format="svg", metadata={"Date": None})
            svg_text = buffer.getvalue().decode("utf-8")
        if png:
            buffer = io.BytesIO()
            fig.savefig(buffer, format="png", metadata={"Software": None})
            png_bytes = buffer.getvalue()
    return RenderedFigure(name, title, svg_text, png_bytes)


def colours(n: int) -> list[Any]:
    """``n`` distinguishable colours (tab10, repeated)."""
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return [cmap(i % 10) for i in range(n)]


def in_units(units: DisplayUnits, metres: Any) -> np.ndarray:
    """Lengths [m] (scalar or array) in the display unit."""
    return np.asarray(metres, dtype=float) / units.length_factor


def mark_frequencies(ax: Axes, case: ReportCase, label: bool = True) -> None:
    """Shade the running speeds and draw the forbidden window's edges on a frequency axis.

    The forbidden window is where no natural frequency may lie (DESIGN §5): running speeds
    ÷ / × the required isolation ratio. Nothing is drawn without a speed range.
    """
    speed = case.study.speed_range_hz
    window = case.result.isolation.window_hz
    if speed is not None:
        ax.axvspan(
            *speed,
            color="tab:green",
            alpha=0.14,
            lw=0,
            label="running speeds" if label else None,
            gid=RUNNING_GID,
        )
    if window is not None:
        for k, edge in enumerate(window):
            ax.axvline(
                edge,
                color="tab:red",
                lw=0.9,
                ls="-.",
                label="forbidden window" if label and k == 0 else None,
                gid=WINDOW_GID,
            )


def coinciding(curves: Sequence[np.ndarray], rtol: float = 1e-6) -> list[int | None]:
    """For each curve the index of an earlier curve it coincides with (None if none).

    Two curves coincide when they agree to ``rtol`` of the larger one's largest value (mirror
    images of a symmetric machine): drawn on top of each other, one would be invisible.
    """
    out: list[int | None] = []
    for k, curve in enumerate(curves):
        match = None
        for j in range(k):
            if out[j] is None and curves[j].shape == curve.shape:
                scale = max(float(np.nanmax(np.abs(curves[j]), initial=0.0)), 1e-300)
                if np.allclose(curve, curves[j], rtol=0.0, atol=rtol * scale, equal_nan=True):
                    match = j
                    break
        out.append(match)
    return out


def mount_styles(n: int, points: int) -> list[dict[str, Any]]:
    """Colour, marker and staggered marker positions per mount (coinciding curves stay visible)."""
    step = max(points // 8, 1)
    return [
        {
            "color": c,
            "marker": MARKERS[k % len(MARKERS)],
            "markevery": (int(k * step / max(n, 1)), step),
            "ms": 4,
            "mfc": "none",
        }
        for k, c in enumerate(colours(n))
    ]


def outside_legend(ax: Axes, **kwargs: Any) -> None:
    """A legend to the right of the axes (it never covers a curve); none without labels."""
    if not ax.get_legend_handles_labels()[0]:
        return
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)
