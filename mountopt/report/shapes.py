"""Figures of the suspension modes: mode shapes (with the torque-roll axis) and the KED map."""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from .figure_base import as_cases, in_units, new_figure, style
from .units import DisplayUnits

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..analysis.results import AnalysisResult

__all__ = ["ked_figure", "mode_shape_figure", "suspension_modes"]

_AXES = ("x", "y", "z")


def suspension_modes(result: AnalysisResult, limit: int = 12, share: float = 0.5) -> list[int]:
    """Indices of the suspension modes: those whose strain energy is mostly in the mounts.

    For each undamped mode φ the strain energy of element s is ½ (G_s φ)ᵀ k_s (G_s φ); a
    mode is a suspension mode when the mounts hold at least ``share`` of the total (a stiff
    internal mode strains the joints instead). At most ``limit``, ascending.
    """
    model = as_cases(result)[0].study.model
    jac = model.element_jacobians  # (n_elements, 6, n)
    stiffness = np.array([e.stiffness6 for e in model.elements])  # (n_elements, 6)
    is_mount = np.array([e.is_mount for e in model.elements])
    chosen = []
    for r, mode in enumerate(result.modes):
        strain = jac @ np.asarray(mode.shape)  # (n_elements, 6)
        energy = (stiffness * strain**2).sum(axis=1)
        total = energy.sum()
        if total > 0 and energy[is_mount].sum() >= share * total:
            chosen.append(r)
    return chosen[:limit]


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


def mode_shape_figure(what: Any, mode: int, units: DisplayUnits | None = None) -> Figure:
    """One mode shape: bodies (as boxes) and mounts, undeformed and deformed, two views.

    Views: the front (first horizontal axis against the vertical) and the side (second
    horizontal axis against the vertical), drawn to true proportions (equal axes, limits
    fitted to the machine). Bodies given by mass and inertia are drawn as the uniform box of
    the same mass and inertia. Each mount is drawn along its own load axis (inclined mounts
    inclined). The deformation is scaled so that the largest displacement of a drawn point
    is 12 % of the machine's size. The torque-roll axis, when the problem sets a torque
    axis, is drawn through the centre of gravity.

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
    model = case.study.model
    result = case.result
    shape = np.zeros(6 * len(model.bodies))
    shape[model.kept] = np.asarray(result.modes[mode].shape)
    vertical = model.vertical
    horizontal = [a for a in range(3) if a != vertical]

    def moved(points: np.ndarray, body: int) -> np.ndarray:
        u = shape[6 * body : 6 * body + 3]
        phi = shape[6 * body + 3 : 6 * body + 6]
        return np.cross(phi, points - model.bodies[body].cog) + u

    boxes = [_corners(b.cog, _equivalent_box(b)) for b in model.bodies]
    mounts = [(e.position, e.first_body, e.axes[1]) for e in model.mounts]
    every = np.vstack(boxes + [p[None] for p, _, _ in mounts])
    size = float(np.ptp(every, axis=0).max()) or 1.0
    motion = np.vstack(
        [moved(c, i) for i, c in enumerate(boxes)] + [moved(p[None], b) for p, b, _ in mounts]
    )
    largest = float(np.abs(motion).max())
    scale = 0.12 * size / largest if largest > 0 else 0.0
    lowest = min(p[vertical] for p, _, _ in mounts) if mounts else every[:, vertical].min()
    floor = lowest - 0.08 * size
    roll = None if result.decoupling is None else result.decoupling.torque_roll_axis
    cog = np.asarray(result.cog_m)
    f = partial(in_units, units)
    m = result.modes[mode]
    with style():
        fig, axes = new_figure(1, 2, 8.5, 3.9)
        for ax, h in zip(axes[0], horizontal, strict=True):
            view = [h, vertical]
            for i, corners in enumerate(boxes):
                still = _outline(corners[:, view])
                ax.plot(f(still[:, 0]), f(still[:, 1]), color="0.6", ls="--", lw=0.9)
                bent = _outline((corners + scale * moved(corners, i))[:, view])
                ax.fill(f(bent[:, 0]), f(bent[:, 1]), color="tab:blue", alpha=0.18)
                ax.plot(f(bent[:, 0]), f(bent[:, 1]), color="tab:blue", lw=1.2)
            for k, (position, body, load_axis) in enumerate(mounts):
                # the floor end lies along the load axis, down to the floor line
                drop = position[vertical] - floor
                length = drop / load_axis[vertical] if load_axis[vertical] > 0.25 else drop
                base = position - length * load_axis
                tip = position + scale * moved(position[None], body)[0]
                ax.plot(f(base[h]), f(base[vertical]), "^", color="0.3", ms=7)
                ax.plot(
                    f([base[h], tip[h]]),
                    f([base[vertical], tip[vertical]]),
                    color="tab:orange",
                    lw=1.6,
                    label="mount (along its load axis)" if k == 0 else None,
                )
                ax.plot(f(tip[h]), f(tip[vertical]), "o", color="tab:orange", ms=4)
            if roll is not None:
                d = np.asarray(roll)[view]
                if np.linalg.norm(d) > 0.05:
                    ends = cog[view] + np.outer([-0.6, 0.6], d / np.linalg.norm(d)) * size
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
                        f(cog[h]),
                        f(cog[vertical]),
                        marker="o",
                        mfc="none",
                        ms=9,
                        color="tab:purple",
                        ls="none",
                        label="torque-roll axis (end-on)",
                    )
            ax.plot(
                f(cog[h]), f(cog[vertical]), "+", color="black", ms=8, label="centre of gravity"
            )
            ax.axhline(f(floor), color="0.3", lw=1.5)
            ax.set_aspect("equal", adjustable="box")
            pad = 0.12 * size
            ax.set_xlim(f(every[:, h].min() - pad), f(every[:, h].max() + pad))
            ax.set_ylim(f(floor - 0.04 * size), f(every[:, vertical].max() + pad))
            ax.set_xlabel(f"{_AXES[h]} [{units.length_label}]")
            ax.set_ylabel(f"{_AXES[vertical]} [{units.length_label}]")
            ax.set_title(f"view along {_AXES[3 - h - vertical]}")
        axes[0, 1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        fig.suptitle(
            f"{case.label}: mode {mode + 1}, {m.frequency_hz:.3f} Hz, dominant {m.dominant} "
            f"({100 * m.dominant_share:.0f} %); grey dashed: at rest, blue: deformed",
            fontsize=9,
        )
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
