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
    "robust_margins",
    "robust_screen",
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
