"""`robust.robust_margins`: the guaranteed frequency margin `solve --robust` reports (issue 19).

Five of ten sampled mutants of it survived (the softest corner screened stiffer, `<` for `<=`
below the window, the highest mode below the window dropped, the margin above the window
added instead of subtracted, a non-finite margin reported): `optimize/test_robust.py` checks
only that the margin is positive. Reference: the plain per-design frequencies of
`optimize/plain_reference.py` (numpy/scipy, no mountopt code). Every mount stiffness scaled
by s scales K, so the frequencies by √s: over the box ±t the modes lie in
[f √(1 − t), f √(1 + t)] (Loewner order); the margin is how far those intervals stay below
and above the window [speed₀ / ratio, speed₁ · ratio].
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import solve

from .plain_reference import BoxCase, evaluate
from .small_problems import box_problem

TOL = 0.1
# Windows in the gap between the 4th and 5th modes of some designs: in the first the gap
# below the window is the smaller (all medium: 0.21 vs 0.36 Hz), in the second the gap above
# (soft, soft, medium, medium: 1.62 vs 0.19 Hz), so each term decides once.
CASES = [((10.5, 11.4), 1.05, "below"), ((10.2, 11.0), 1.03, "above")]


@pytest.mark.parametrize(("SPEED", "RATIO", "binding"), CASES)
def test_the_robust_margin_is_the_gap_of_the_tolerance_intervals_to_the_window(
    SPEED, RATIO, binding
):
    result = solve(box_problem(speed=SPEED, ratio=RATIO), robust=TOL)
    assert result.status == "optimal", result.message
    margins = result.margins["robust"]
    types = tuple(m.type for m in result.mounts)
    f = evaluate(BoxCase(speed=SPEED, ratio=RATIO), types).frequency_hz
    lo, hi = SPEED[0] / RATIO, SPEED[1] * RATIO
    f_soft, f_stiff = f * np.sqrt(1 - TOL), f * np.sqrt(1 + TOL)
    below, above = f_stiff[f_stiff < lo], f_soft[f_soft > hi]
    assert below.size and above.size  # modes on both sides: both terms of the margin count
    # frequencies by two eigen-solvers of the same 6×6 problems: 1e-9 relative
    assert margins["window_hz"] == pytest.approx([lo, hi], rel=1e-12)
    assert margins["highest_mode_below_window_hz"] == pytest.approx(below.max(), rel=1e-9)
    gaps = {"below": lo - below.max(), "above": above.min() - hi}
    assert min(gaps, key=gaps.get) == binding
    want = min(gaps.values())
    assert margins["guaranteed_margin_hz"] == pytest.approx(want, rel=1e-7)
    assert margins["tolerance"] == TOL
