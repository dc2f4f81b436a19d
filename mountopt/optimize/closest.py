"""What the type search records of the designs that fail: counts, the closest, the blockers.

While :class:`~mountopt.optimize.discrete.TypeSearch` screens leaves it keeps, for an
``infeasible`` answer, how many designs broke each constraint, the design closest to meeting
isolation and the one closest to meeting the load ratings, and (in diagnose mode,
:mod:`mountopt.optimize.diagnose`) for each constraint the best value reachable while every
other constraint holds. None of this affects which designs are cut or ranked.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .evaluate import Evaluation, LayoutEvaluator

if TYPE_CHECKING:
    from .discrete import DiscreteResult

__all__ = [
    "BLOCKING",
    "diagnose_leaves",
    "forcing_bands",
    "infeasibility",
    "isolation_reach",
    "record_violations",
    "screen_row",
    "track_closest",
    "window_depth",
]


def record_violations(result: DiscreteResult, screen: Evaluation, leaves: np.ndarray) -> None:
    result.violations["isolation"] += int((~screen.isolation_ok).sum())
    result.violations["load range"] += int((~screen.load_ok).sum())
    result.violations["static deflection"] += int((~screen.deflection_ok).sum())
    result.violations["tilt"] += int((~screen.tilt_ok).sum())
    if screen.decoupling_ok is not None:
        result.violations["decoupling"] = result.violations.get("decoupling", 0) + int(
            (~screen.decoupling_ok).sum()
        )


def _load_shortfall(screen: Evaluation, leaves: np.ndarray, evaluator) -> np.ndarray:
    """Largest amount by which a mount's load leaves its rating, per design [N]."""
    per_mount = evaluator.space.mount_indices(leaves)
    limits = evaluator._range[np.arange(per_mount.shape[1]), per_mount]
    short = np.maximum(limits[..., 0] - screen.load, screen.load - limits[..., 1])
    return np.maximum(short, 0.0).max(axis=1)


def forcing_bands(evaluator: LayoutEvaluator) -> np.ndarray:
    """The forcing frequencies (lowest, highest) of every operating range and order, (R, 2) [Hz].

    The isolation window of row i is [lo_i/r, hi_i·r] (r the ``isolation_ratio``): the windows
    of :attr:`~mountopt.batch.BatchEvaluator.isolation_windows`, which the screen's isolation
    flag reads. One row with a single speed range and constant forces; none without forcing.
    """
    bands = [f.frequency_range_hz for f in evaluator.forcing_ranges]
    return np.asarray(bands, dtype=float).reshape(-1, 2)


def window_depth(frequency_hz: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """How deep the natural frequencies sit inside the forbidden windows, per design [-].

    Summed over the modes and over the windows (a mode inside two overlapping windows counts
    in each): a mode at f inside [lo, hi] adds min(f/lo − 1, 1 − f/hi), a mode outside adds
    nothing, so the depth is 0 for every design that meets isolation and positive for every
    design with a mode strictly inside a window (a mode exactly on an edge adds 0).

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Natural frequencies, (N, n) [Hz].
    windows : numpy.ndarray
        The windows [lo, hi], (W, 2) [Hz], e.g. ``evaluator.isolation_windows``.
    """
    f = np.asarray(frequency_hz, dtype=float)
    depth = np.zeros(f.shape[0])
    for lo, hi in np.asarray(windows, dtype=float).reshape(-1, 2):
        inside = (f >= lo) & (f <= hi)
        depth += np.where(inside, np.minimum(f / lo - 1, 1 - f / hi), 0.0).sum(axis=1)
    return depth


def _window_depth(screen: Evaluation, evaluator) -> np.ndarray:
    """:func:`window_depth` of a screen over every isolation window of the evaluator [-]."""
    return window_depth(screen.frequency_hz, np.asarray(evaluator.isolation_windows, float))


def track_closest(result: DiscreteResult, screen: Evaluation, leaves, evaluator) -> None:
    iso, rated = screen.isolation_ok, screen.load_ok
    result.counts["isolation"] += int(iso.sum())
    result.counts["load range"] += int(rated.sum())
    result.counts["both"] += int((iso & rated).sum())
    if iso.any():
        short = np.where(iso, _load_shortfall(screen, leaves, evaluator), np.inf)
        i = int(np.argmin(short))
        if result.closest_isolated is None or short[i] < result.closest_isolated[2]:
            result.closest_isolated = (leaves[i].copy(), screen_row(screen, i), float(short[i]))
    if rated.any():
        depth = np.where(rated, _window_depth(screen, evaluator), np.inf)
        i = int(np.argmin(depth))
        if result.closest_rated is None or depth[i] < result.closest_rated[2]:
            result.closest_rated = (leaves[i].copy(), screen_row(screen, i), float(depth[i]))


def screen_row(screen: Evaluation, i: int) -> dict:
    """Every screened quantity of design ``i``, by field name."""
    return {name: getattr(screen, name)[i] for name in screen.__dataclass_fields__}


def infeasibility(screen: Evaluation, evaluator: LayoutEvaluator) -> np.ndarray:
    """A scalar distance to feasibility per design, for choosing the closest infeasible one:
    the depth in every isolation window (:func:`window_depth`) plus one per other failed flag."""
    score = _window_depth(screen, evaluator)
    return score + (~screen.load_ok) + (~screen.deflection_ok) + (~screen.tilt_ok)


def isolation_reach(frequency_hz: np.ndarray, bands) -> np.ndarray:
    """The largest isolation ratio each design meets, per design [-].

    min over the forcing bands [lo_i, hi_i] and the modes f of max(lo_i/f, f/hi_i). A design
    meets ``isolation_ratio = r`` exactly when no mode lies in any window [lo_i/r, hi_i·r],
    i.e. when for every band every mode has lo_i/f > r or f/hi_i > r: exactly when r is below
    this value (at r equal to it, a mode sits on a window's edge, which the rule counts as
    inside).

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Natural frequencies, (N, n) [Hz].
    bands : array_like
        Forcing frequencies (lowest, highest) of one band, (2,), or of several, (R, 2) [Hz]
        (:func:`forcing_bands`). Without bands (0 rows) every ratio is met: inf.
    """
    f = np.maximum(np.asarray(frequency_hz, dtype=float), 1e-300)
    reach = np.full(f.shape[0], np.inf)
    for lo, hi in np.asarray(bands, dtype=float).reshape(-1, 2):
        reach = np.minimum(reach, np.maximum(lo / f, f / hi).min(axis=1))
    return reach


#: Per constraint of the diagnosis: how its value is read and whether larger is better.
BLOCKING = {
    "isolation": True,  # isolation ratio reached
    "load range": False,  # worst distance outside a rating [N]
    "static deflection": False,  # largest compression [m]
    "tilt": False,  # static tilt [rad]
    "decoupling": True,  # worst kinetic-energy share [-]
    "max_transmissibility": False,
    "max_displacement": False,
    "max_floor_motion": False,
}


def diagnose_leaves(result: DiscreteResult, screen: Evaluation, leaves, evaluator) -> None:
    """Per constraint, the best value among designs meeting every other constraint."""
    design = evaluator.space.problem.design
    bands = forcing_bands(evaluator)
    values: dict[str, np.ndarray] = {}
    flags: dict[str, np.ndarray] = {}
    if len(bands):  # every operating range and order (several ranges included)
        values["isolation"] = isolation_reach(screen.frequency_hz, bands)
        flags["isolation"] = screen.isolation_ok
    values["load range"] = _load_shortfall(screen, leaves, evaluator)
    flags["load range"] = screen.load_ok
    if design.max_static_deflection is not None:
        values["static deflection"] = screen.compression.max(axis=1)
        flags["static deflection"] = screen.deflection_ok
    if design.max_tilt is not None:
        values["tilt"] = screen.tilt_rad
        flags["tilt"] = screen.tilt_ok
    if design.min_decoupling is not None and screen.decoupling_ok is not None:
        values["decoupling"] = screen.decoupling
        flags["decoupling"] = screen.decoupling_ok
    failed = sum((~f).astype(int) for f in flags.values())
    bounds = {
        "max_transmissibility": design.max_transmissibility,
        "max_displacement": design.max_displacement,
        "max_floor_motion": design.max_floor_motion,
    }
    if any(v is not None for v in bounds.values()):
        # Responses of the designs that fail at most one screened constraint (the others
        # cannot meet "every constraint but one").
        near = np.flatnonzero(failed <= 1)
        response = {key: np.full(len(leaves), np.nan) for key in bounds}
        if near.size:
            force, disp = evaluator.responses(leaves[near])
            _, motion = evaluator.floor_responses(leaves[near])
            response["max_transmissibility"][near] = force
            response["max_displacement"][near] = disp
            response["max_floor_motion"][near] = motion
        for key, limit in bounds.items():
            if limit is not None:
                values[key] = response[key]
                flags[key] = np.where(np.isnan(response[key]), False, response[key] <= limit)
        failed = sum((~f).astype(int) for f in flags.values())
    for key, value in values.items():
        others_ok = failed - (~flags[key]).astype(int) == 0
        if not others_ok.any():
            continue
        larger = BLOCKING[key]
        score = np.where(others_ok, -value if larger else value, np.inf)
        i = int(np.argmin(score))
        best = result.blocking.get(key)
        if best is None or score[i] < (-best[0] if larger else best[0]):
            result.blocking[key] = (float(value[i]), leaves[i].copy())
