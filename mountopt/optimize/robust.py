"""Designs that hold for every mount stiffness within a tolerance (rubber of ±5 Shore A).

The tolerance box logic — every vertex, the rank-one (Sherman–Morrison) proof of the static
limits, the Loewner-order proof of isolation, the sampled fallback above
:data:`MAX_EXHAUSTIVE_MOUNTS` mounts — lives in the engine (:mod:`mountopt.batch.tolerance`);
the search calls it through the names below. This module adds the guaranteed frequency margin
that ``solve`` reports for its design.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..batch.tolerance import (
    MAX_EXHAUSTIVE_MOUNTS,
    RobustCheck,
    feasible_share,
    robust_screen,
    tolerance_vertices,
)
from .evaluate import LayoutEvaluator

__all__ = [
    "MAX_EXHAUSTIVE_MOUNTS",
    "RobustCheck",
    "feasible_share",
    "robust_assumptions",
    "robust_margins",
    "robust_screen",
    "static_over_box",
    "tolerance_vertices",
]


def robust_margins(
    evaluator: LayoutEvaluator, choice: np.ndarray, tolerance: float, check: RobustCheck
) -> dict[str, Any]:
    """Guaranteed frequency margin of a design over its tolerance box, and what is proven."""
    m = len(evaluator.space.mounts)
    soft = evaluator.screen(choice[None], np.full((1, m), 1.0 - tolerance))
    stiff = evaluator.screen(choice[None], np.full((1, m), 1.0 + tolerance))
    out: dict[str, Any] = {"tolerance": tolerance, "static_scenarios": check.vertices}
    out.update(check.describe())
    speed = evaluator.study.speed_range_hz
    windows = evaluator.isolation_windows
    if speed is None and windows:  # several forcing ranges: one window each
        f_soft, f_stiff = soft.frequency_hz[0], stiff.frequency_hz[0]
        # a mode's frequency lies in [f_soft, f_stiff] over the box (Loewner order); its gap
        # to a window is how far that interval stays below or above it
        gaps = [np.maximum(lo - f_stiff, f_soft - hi) for lo, hi in windows]
        out["windows_hz"] = [[float(lo), float(hi)] for lo, hi in windows]
        out["guaranteed_margin_hz"] = float(np.min(gaps)) if len(f_soft) else None
    if speed is not None:
        lo = speed[0] / evaluator.study.isolation_ratio
        hi = speed[1] * evaluator.study.isolation_ratio
        f_soft, f_stiff = soft.frequency_hz[0], stiff.frequency_hz[0]
        below = f_stiff[f_stiff < lo]
        above = f_soft[f_soft > hi]
        out["highest_mode_below_window_hz"] = float(below.max()) if below.size else None
        out["window_hz"] = [lo, hi]
        margin = min(
            lo - below.max() if below.size else np.inf,
            above.min() - hi if above.size else np.inf,
        )
        out["guaranteed_margin_hz"] = float(margin) if np.isfinite(margin) else None
    return out


def static_over_box(evaluator, choice, tolerance, check, robust: dict[str, Any]):
    """Where the vertex check is not a proof for the loads (mounts stiff on several axes),
    try to prove the chosen design's load ratings and static deflection over the whole box
    by enclosures on sub-boxes (:mod:`mountopt.batch.enclosure`; linear mounts, no tilt or
    decoupling limit). On success ``robust`` (``margins.robust``) says so and the check
    returned counts the static limits as proven; else the check is returned unchanged."""
    from dataclasses import replace

    from ..batch.enclosure import static_box_proof

    design = evaluator.space.problem.design
    if check.static_exact or not check.exhaustive:
        return check
    if design.max_tilt is not None or design.min_decoupling is not None:
        return check
    broken: list = []
    boxes = static_box_proof(evaluator, choice, tolerance, broken)
    if broken:  # a counterexample inside the box although every vertex holds
        factors = ", ".join(f"{a:.4f}" for a in broken[0])
        robust["static"] += (
            f"; NOT robust inside the box: a load rating or the static deflection is broken "
            f"at stiffness factors ({factors})"
        )
        robust["broken_at"] = [float(a) for a in broken[0]]
    if boxes is None:
        return check
    robust["static"] = (
        f"every vertex of the tolerance box ({check.vertices}), and proven over the whole box: "
        f"each load and compression enclosed on {boxes} sub-boxes (Neumann-series bound, "
        "mountopt.batch.enclosure)"
    )
    proven = replace(check, static_exact=True)
    robust["proven"] = proven.proven
    return proven


def robust_assumptions(check: RobustCheck, mounts: int) -> list[str]:
    """What a robust verdict rests on where the vertex check is not a proof over the whole
    tolerance box (:meth:`mountopt.batch.tolerance.RobustCheck.describe`), for
    ``search.assumed`` and the message of ``solve`` (empty when it is a proof)."""
    out: list[str] = []
    if not check.exhaustive:
        return [f"robust: sampled at {check.vertices} vertices of the tolerance box"]
    if not check.static_exact:
        out.append(
            f"robust: loads and compressions checked at the 2^{mounts} = {check.vertices} "
            "vertices of the tolerance box only (with stiffness on several axes per mount, "
            "or curves, they need not peak at a vertex)"
        )
    if not check.isolation_exact:
        out.append(
            f"robust: isolation checked at the {check.vertices} vertices of the tolerance box "
            "only (nonlinear mounts: no Loewner-order proof)"
        )
    return out
