"""Figures of the suspension modes: mode shapes (with the torque-roll axis) and the KED map."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.advice import INTERNAL_BELOW, mount_energy_shares
from .figure_base import as_cases, in_units, new_figure, style
from .units import DisplayUnits

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..analysis.results import AnalysisResult

__all__ = ["ked_figure", "mode_shape_figure", "suspension_modes"]

_AXES = ("x", "y", "z")


def suspension_modes(result: AnalysisResult, limit: int = 12) -> list[int]:
    """Indices of the suspension modes: those whose strain energy is mostly in the mounts.

    A mode is a suspension mode when the mounts hold at least
    :data:`~mountopt.analysis.advice.INTERNAL_BELOW` of its strain energy
    (:func:`~mountopt.analysis.advice.mount_energy_shares`; an internal mode strains the
    joints instead), the rule the mode table marks ``internal`` by. At most ``limit``,
    ascending.
    """
    held = mount_energy_shares(result)
    return [r for r, h in enumerate(held) if h is not None and h >= INTERNAL_BELOW][:limit]


def _equivalent_box(body) -> np.ndarray:
    """Edge lengths of the uniform box with the body's mass and diagonal inertia [m].

    For a body given as a box this is the box itself (a_x² = 6 (I_yy + I_zz − I_xx) / m).
    """
    i = np.diag(body.inertia)
    squares = 6.0 / body.mass * (i.sum() - 2.0 * i)
    return np.sqrt(np.clip(squares, 1e-4, None))


def _corners(centre: np.ndarray, size: np.ndarray) -> np.ndarray:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return centre + 0.5 * signs * size


def _outline(points: np.ndarray) -> np.ndarray:
    """Convex outline of projected points (closed polygon)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return points
    ring = points[hull.vertices]
    return np.vstack([ring, ring[:1]])


@dataclass(frozen=True)
class _Scene:
    """What a mode-shape figure draws, in metres: the machine at rest and its motion."""

    boxes: list[np.ndarray]  # corners of each body's (equivalent) box, (8, 3)
    mounts: list[tuple[np.ndarray, int, np.ndarray]]  # (position, body, load axis)
    shape: np.ndarray  # the mode on all 6 coordinates of every body
    cogs: list[np.ndarray]  # each body's centre of mass
    every: np.ndarray  # every drawn point at rest
    size: float  # the machine's largest extent
    scale: float  # deformation scale: the largest motion drawn is 12 % of size
    floor: float  # height of the floor line
    vertical: int
    cog: np.ndarray  # the machine's centre of gravity
    roll: np.ndarray | None  # direction of the torque-roll axis

    def moved(self, points: np.ndarray, body: int) -> np.ndarray:
        """Displacement of points of a body in the mode, u + φ × (p − C_i)."""
        u = self.shape[6 * body : 6 * body + 3]
        phi = self.shape[6 * body + 3 : 6 * body + 6]
        return np.cross(phi, points - self.cogs[body]) + u


def _scene(case, mode: int) -> _Scene:
    """The machine's boxes and mounts, and the scale and floor the figure draws them with."""
    model, result = case.study.model, case.result
    shape = np.zeros(6 * len(model.bodies))
    shape[model.kept] = np.asarray(result.modes[mode].shape)
    vertical = model.vertical
    boxes = [_corners(b.cog, _equivalent_box(b)) for b in model.bodies]
    mounts = [(e.position, e.first_body, e.axes[1]) for e in model.mounts]
    every = np.vstack(boxes + [p[None] for p, _, _ in mounts])
    size = float(np.ptp(every, axis=0).max()) or 1.0
    lowest = min(p[vertical] for p, _, _ in mounts) if mounts else every[:, vertical].min()
    roll = None if result.decoupling is None else result.decoupling.torque_roll_axis
    scene = _Scene(
        boxes,
        mounts,
        shape,
        [b.cog for b in model.bodies],
        every,
        size,
        0.0,
        lowest - 0.08 * size,
        vertical,
        np.asarray(result.cog_m),
        None if roll is None else np.asarray(roll),
    )
    motion = np.vstack(
        [scene.moved(c, i) for i, c in enumerate(boxes)]
        + [scene.moved(p[None], b) for p, b, _ in mounts]
    )
    largest = float(np.abs(motion).max())
    return replace(scene, scale=0.12 * size / largest if largest > 0 else 0.0)


def _draw_bodies(ax, scene: _Scene, view: list[int], f) -> None:
    """Each box at rest (grey dashed) and deformed (blue)."""
    for i, corners in enumerate(scene.boxes):
        still = _outline(corners[:, view])
        ax.plot(f(still[:, 0]), f(still[:, 1]), color="0.6", ls="--", lw=0.9)
        bent = _outline((corners + scene.scale * scene.moved(corners, i))[:, view])
        ax.fill(f(bent[:, 0]), f(bent[:, 1]), color="tab:blue", alpha=0.18)
        ax.plot(f(bent[:, 0]), f(bent[:, 1]), color="tab:blue", lw=1.2)


def _draw_mounts(ax, scene: _Scene, h: int, f) -> None:
    """Each mount from its floor end, along its load axis, to its deformed top."""
    v = scene.vertical
    for k, (position, body, load_axis) in enumerate(scene.mounts):
        # the floor end lies along the load axis, down to the floor line
        drop = position[v] - scene.floor
        length = drop / load_axis[v] if load_axis[v] > 0.25 else drop
        base = position - length * load_axis
        tip = position + scene.scale * scene.moved(position[None], body)[0]
        ax.plot(f(base[h]), f(base[v]), "^", color="0.3", ms=7)
        ax.plot(
            f([base[h], tip[h]]),
            f([base[v], tip[v]]),
            color="tab:orange",
            lw=1.6,
            label="mount (along its load axis)" if k == 0 else None,
        )
        ax.plot(f(tip[h]), f(tip[v]), "o", color="tab:orange", ms=4)


def _draw_roll_axis(ax, scene: _Scene, view: list[int], f) -> None:
    """The torque-roll axis through the centre of gravity (a circle when seen end-on)."""
    if scene.roll is None:
        return
    d = scene.roll[view]
    cog = scene.cog[view]
    if np.linalg.norm(d) > 0.05:
        ends = cog + np.outer([-0.6, 0.6], d / np.linalg.norm(d)) * scene.size
        ax.plot(
            f(ends[:, 0]),
            f(ends[:, 1]),
            color="tab:purple",
            ls="-.",
            lw=1.2,
            label="torque-roll axis",
        )
    else:
        ax.plot(
            f(cog[0]),
            f(cog[1]),
            marker="o",
            mfc="none",
            ms=9,
            color="tab:purple",
            ls="none",
            label="torque-roll axis (end-on)",
        )


def _frame_view(ax, scene: _Scene, h: int, units: DisplayUnits, f) -> None:
    """Centre of gravity, floor line, true proportions, limits fitted, labels."""
    v, size = scene.vertical, scene.size
    ax.plot(f(scene.cog[h]), f(scene.cog[v]), "+", color="black", ms=8, label="centre of gravity")
    ax.axhline(f(scene.floor), color="0.3", lw=1.5)
    ax.set_aspect("equal", adjustable="box")
    pad = 0.12 * size
    ax.set_xlim(f(scene.every[:, h].min() - pad), f(scene.every[:, h].max() + pad))
    ax.set_ylim(f(scene.floor - 0.04 * size), f(scene.every[:, v].max() + pad))
    ax.set_xlabel(f"{_AXES[h]} [{units.length_label}]")
    ax.set_ylabel(f"{_AXES[v]} [{units.length_label}]")
    ax.set_title(f"view along {_AXES[3 - h - v]}")


def _mode_title(case, mode: int) -> str:
    """Label, number, frequency and what moves (or that the mode is internal)."""
    m = case.result.modes[mode]
    held = mount_energy_shares(case.result)[mode]
    if held is not None and held < INTERNAL_BELOW:
        what = f"internal (mounts hold {100 * held:.0f} % of its strain energy)"
    else:
        what = f"dominant {m.dominant} ({100 * m.dominant_share:.0f} %)"
    return (
        f"{case.label}: mode {mode + 1}, {m.frequency_hz:.3f} Hz, {what}; "
        "grey dashed: at rest, blue: deformed"
    )


def mode_shape_figure(what: Any, mode: int, units: DisplayUnits | None = None) -> Figure:
    """One mode shape: bodies (as boxes) and mounts, undeformed and deformed, two views.

    Views: the front (first horizontal axis against the vertical) and the side (second
    horizontal axis against the vertical), drawn to true proportions (equal axes, limits
    fitted to the machine). Bodies given by mass and inertia are drawn as the uniform box of
    the same mass and inertia. Each mount is drawn along its own load axis (inclined mounts
    inclined). The deformation is scaled so that the largest displacement of a drawn point
    is 12 % of the machine's size. The torque-roll axis, when the problem sets a torque
    axis, is drawn through the centre of gravity. An internal (joint) mode says so in the
    title.

    Parameters
    ----------
    what : AnalysisResult or ReportCase
        The design.
    mode : int
        Index of the mode (0-based).
    units : DisplayUnits, optional
        Display length unit of the coordinates (mm by default).
    """
    case = as_cases(what)[0]
    units = units or DisplayUnits()
    scene = _scene(case, mode)
    f = partial(in_units, units)
    with style():
        fig, axes = new_figure(1, 2, 8.5, 3.9)
        horizontal = [a for a in range(3) if a != scene.vertical]
        for ax, h in zip(axes[0], horizontal, strict=True):
            view = [h, scene.vertical]
            _draw_bodies(ax, scene, view, f)
            _draw_mounts(ax, scene, h, f)
            _draw_roll_axis(ax, scene, view, f)
            _frame_view(ax, scene, h, units, f)
        axes[0, 1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        fig.suptitle(_mode_title(case, mode), fontsize=9)
    return fig


def ked_figure(what: Any) -> Figure:
    """Kinetic-energy distribution of the suspension modes: a heat map, modes × coordinates.

    Each cell is the share of the mode's kinetic energy in one coordinate (x … rz, summed
    over bodies) in percent; a perfectly decoupled mode has one cell at 100 %.

    Parameters
    ----------
    what : AnalysisResult or ReportCase
        The design.
    """
    case = as_cases(what)[0]
    result = case.result
    rows = suspension_modes(result) or list(range(min(len(result.modes), 6)))
    coords = list(result.dofs)
    table = np.array(
        [[(result.modes[r].kinetic_energy or {}).get(c, 0.0) for c in coords] for r in rows]
    )
    with style():
        fig, axes = new_figure(
            1, 1, max(5.0, 1.8 + 0.75 * len(coords)), max(2.4, 1.3 + 0.42 * len(rows))
        )
        ax = axes[0, 0]
        image = ax.imshow(100 * table, cmap="Blues", vmin=0.0, vmax=100.0, aspect="auto")
        for i in range(len(rows)):
            for j in range(len(coords)):
                v = 100 * table[i, j]
                ax.text(
                    j,
                    i,
                    f"{v:.0f}",
                    ha="center",
                    va="center",
                    fontsize=7.5,
                    color="white" if v > 60 else "black",
                )
        ax.set_xticks(range(len(coords)), coords)
        ax.set_yticks(
            range(len(rows)),
            [f"mode {r + 1}, {result.modes[r].frequency_hz:.2f} Hz" for r in rows],
        )
        ax.grid(False)
        fig.colorbar(image, ax=ax, label="share of kinetic energy [%]")
        ax.set_title(f"{case.label}: kinetic-energy distribution of the suspension modes")
    return fig
