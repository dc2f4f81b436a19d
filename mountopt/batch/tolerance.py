"""Screens under stiffness tolerance: every mount's stiffness anywhere within ±tol.

A factor a_s ∈ [1 − tol, 1 + tol] scales all of mount s's stiffness values (and a curve's
forces, a table's stiffness); damping is left as catalogued.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .engine import Evaluation

if TYPE_CHECKING:
    from .engine import BatchEvaluator

__all__ = ["feasible_share", "robust_screen"]


def _corners(m: int, max_vertices: int, seed: int) -> np.ndarray:
    """Factor scenarios: every vertex of the box (or seeded random ones) and the two uniform
    corners, as 0/1 per mount, (S, m)."""
    if 2**m <= max_vertices:
        vertices = np.array(list(np.ndindex(*(2,) * m)), dtype=float)
    else:
        rng = np.random.default_rng(seed)
        vertices = rng.integers(0, 2, size=(max_vertices, m)).astype(float)
    return np.vstack([vertices, np.zeros(m), np.ones(m)])


def robust_screen(
    evaluator: BatchEvaluator,
    group_choice: np.ndarray,
    tolerance: float,
    max_vertices: int = 64,
    seed: int = 0,
) -> tuple[Evaluation, int]:
    """Screen requiring the constraints for every stiffness within ±tolerance per mount.

    Isolation is checked exactly where :attr:`BatchEvaluator.exact_corners` holds (linear
    mounts, frequency tables non-decreasing in frequency): each natural frequency is then
    monotone in every mount's factor, so over the box it sweeps exactly the interval between
    its values at all-(1 − tol) and all-(1 + tol), and the window must miss every such
    interval. The static constraints (the load split depends on stiffness ratios) are checked
    on a scenario set: every vertex of the box when there are at most ``max_vertices`` (else
    that many seeded random vertices) plus the two uniform corners; without exact corners
    isolation uses the same scenarios.

    Returns
    -------
    tuple
        The evaluation (nominal values, robust flags) and the number of scenarios.
    """
    nominal = evaluator.screen(group_choice)
    gc = np.atleast_2d(group_choice)
    m = len(evaluator.space.mounts)
    factors = 1.0 - tolerance + 2.0 * tolerance * _corners(m, max_vertices, seed)
    exact = evaluator.exact_corners
    # Only designs feasible at nominal stiffness can be robustly feasible.
    alive = nominal.feasible.copy()
    rows = np.flatnonzero(alive)
    keys = ("iso", "load", "defl", "tilt", "dec")
    ok = {key: np.zeros(len(gc), dtype=bool) for key in keys}
    if rows.size:
        sub = gc[rows]
        part = {key: np.ones(len(rows), dtype=bool) for key in keys}
        for factor in factors:
            e = evaluator.screen(sub, np.broadcast_to(factor, (len(sub), m)))
            part["load"] &= e.load_ok
            part["defl"] &= e.deflection_ok
            part["tilt"] &= e.tilt_ok
            if e.decoupling_ok is not None:
                part["dec"] &= e.decoupling_ok
            if not exact:
                part["iso"] &= e.isolation_ok
        windows = evaluator.isolation_windows
        if exact and windows:
            soft = evaluator.screen(sub, np.full((len(sub), m), 1.0 - tolerance)).frequency_hz
            stiff = evaluator.screen(sub, np.full((len(sub), m), 1.0 + tolerance)).frequency_hz
            part["iso"] = np.ones(len(sub), dtype=bool)
            for lo, hi in windows:  # every forcing range's window
                part["iso"] &= ~np.any((stiff >= lo) & (soft <= hi), axis=1)
        for key in keys:
            ok[key][rows] = part[key]
    # Designs infeasible at nominal keep their nominal flags (they fail anyway).
    nominal_flags = {
        "iso": nominal.isolation_ok,
        "load": nominal.load_ok,
        "defl": nominal.deflection_ok,
        "tilt": nominal.tilt_ok,
        "dec": nominal.decoupling_ok,
    }
    for key, flag in nominal_flags.items():
        if flag is not None:
            ok[key][~alive] = flag[~alive]
    evaluation = Evaluation(
        nominal.frequency_hz,
        nominal.load,
        nominal.compression,
        nominal.tilt_rad,
        ok["iso"] & nominal.isolation_ok,
        ok["load"] & nominal.load_ok,
        ok["defl"] & nominal.deflection_ok,
        ok["tilt"] & nominal.tilt_ok,
        nominal.isolation_ratio,
        nominal.decoupling,
        None if nominal.decoupling_ok is None else ok["dec"] & nominal.decoupling_ok,
        nominal.choice,
        nominal.stiffness,
        nominal.scale,
    )
    return evaluation, len(factors)


def feasible_share(
    evaluator: BatchEvaluator,
    group_choice: np.ndarray,
    tolerance: float,
    samples: int = 1000,
    seed: int = 0,
) -> float:
    """Yield: the share of sampled mount sets (each stiffness uniform within ±tolerance,
    independently) for which one design stays feasible [-]."""
    rng = np.random.default_rng(seed)
    m = len(evaluator.space.mounts)
    factors = rng.uniform(1.0 - tolerance, 1.0 + tolerance, size=(samples, m))
    choice = np.repeat(np.atleast_2d(group_choice), samples, axis=0)
    return float(evaluator.screen(choice, factors).feasible.mean())
