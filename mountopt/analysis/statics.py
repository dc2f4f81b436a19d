"""The static operating point of the design as written, levelling and support checks.

With linear mounts the static state is C δ_st = F_g; where a mount type has a force–deflection
curve, the nonlinear equilibrium is solved and the model is linearised about it (DESIGN §5,
"Nonlinear mounts"). Levelling: the machine's rigid tilt under gravity and the height each
mount must be raised by so that all mount points sit at the same height again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import (
    Model,
    StaticState,
    UnderSupportedError,
    assemble,
    largest_tilt,
    static_state,
    tilt_rows,
)
from ..dynamics.nonlinear import operating_point
from .build import Study

__all__ = ["StaticSummary", "static_summary"]


@dataclass(frozen=True)
class StaticSummary:
    """Static state, operating stiffness and levelling of the mounts.

    Attributes
    ----------
    model : Model
        The model linearised about the operating point (the file's model if all linear).
    state : StaticState or None
        Static state; None when the mounts cannot carry the machine.
    load : numpy.ndarray
        Per mount, force along its load axis, positive in compression [N].
    compression : numpy.ndarray
        Per mount, compression along its load axis [m].
    operating_stiffness : numpy.ndarray
        Per mount, stiffness along its local axes at the operating point, shape (nm, 3) [N/m].
    in_curve_range : numpy.ndarray
        Per mount, False when its compression lies beyond its curve's points.
    tilt_rad : float or None
        Largest rotation about a horizontal axis of a body that stands on mounts [rad].
    height_adjustment : numpy.ndarray
        Per mount, how much to raise it to level the machine (≥ 0) [m].
    cog_inside_footprint : bool or None
        Whether the centre of gravity lies over the convex hull of the mount points.
    warnings : tuple of str
        Problems found.
    """

    model: Model
    state: StaticState | None
    load: np.ndarray
    compression: np.ndarray
    operating_stiffness: np.ndarray
    in_curve_range: np.ndarray
    tilt_rad: float | None
    height_adjustment: np.ndarray
    cog_inside_footprint: bool | None
    warnings: tuple[str, ...]


def _inside_footprint(points: np.ndarray, cog: np.ndarray, vertical: int) -> bool | None:
    from scipy.spatial import ConvexHull, QhullError  # on first use: a costly import

    horizontal = [a for a in range(3) if a != vertical]
    plane = points[:, horizontal]
    target = cog[horizontal]
    try:
        hull = ConvexHull(plane)
    except (QhullError, ValueError):
        return False  # mounts on a line or a point: no footprint to stand on
    # Facet equations: normal · x + offset ≤ 0 inside.
    return bool(np.all(hull.equations[:, :2] @ target + hull.equations[:, 2] <= 1e-12))


def static_summary(study: Study) -> StaticSummary:
    """Static operating point, levelling and support checks of a study."""
    model = study.model
    mount_index = np.array([s for s, e in enumerate(model.elements) if e.is_mount])
    mounts = [model.elements[s] for s in mount_index]
    n_mounts = len(mounts)
    warnings: list[str] = []
    in_range = np.ones(n_mounts, dtype=bool)
    state = None
    linear_model = model
    try:
        if study.curves:
            point = operating_point(model, study.curves, study.dynamic_ratios)
            state, linear_model = point.static, point.dynamic_model
            in_range = point.in_curve_range[mount_index]
        else:
            state = static_state(model, assemble(model))
    except UnderSupportedError as err:
        warnings.append(f"static state: {err}")

    names = [info.name for info in study.mounts]
    if state is None:
        nan = np.full(n_mounts, np.nan)
        load, compression, adjustment, tilt = nan, nan, nan, None
    else:
        axes = np.array([e.axes for e in mounts])
        local_force = np.einsum("sab,sb->sa", axes, state.force[mount_index])
        load = -local_force[:, 1]  # the floor pushes back along local y: compression > 0
        compression = state.compression[mount_index]
        vertical = model.vertical
        heights = np.array(
            [
                (model.point_jacobian(e.first_body, e.position) @ state.coordinates)[vertical]
                for e in mounts
            ]
        )
        adjustment = heights.max() - heights
        tilt = float(largest_tilt(state.coordinates, tilt_rows(model)))
        for name, value in zip(names, load, strict=True):
            if value < 0.0:
                warnings.append(f"mount {name} is in tension ({value:.0f} N): it lifts off")
        for name, ok, d in zip(names, in_range, compression, strict=True):
            if not ok:
                warnings.append(
                    f"mount {name}: compression {1e3 * d:.2f} mm lies beyond its "
                    "force–deflection curve (extrapolated linearly)"
                )
        for info, value in zip(study.mounts, load, strict=True):
            if (
                info.load_range is not None
                and not info.load_range[0] <= value <= info.load_range[1]
            ):
                lo, hi = info.load_range
                warnings.append(
                    f"mount {info.name}: static load {value:.0f} N outside the "
                    f"rating [{lo:.0f}, {hi:.0f}] N of {info.type}"
                )

    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    inside = _inside_footprint(np.array([e.position for e in mounts]), cog, model.vertical)
    if inside is False:
        warnings.append(
            "the centre of gravity lies outside the mounts' footprint: the machine would tip over"
        )
    stiffness = np.array([linear_model.elements[s].stiffness for s in mount_index])
    return StaticSummary(
        linear_model,
        state,
        np.asarray(load),
        np.asarray(compression),
        stiffness,
        in_range,
        tilt,
        np.asarray(adjustment),
        inside,
        tuple(warnings),
    )
