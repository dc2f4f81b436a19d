"""The stiffness range of a curve type is a bound, found in closed form (issue 13).

``tangent_range`` claims the smallest and largest tangent dF/dd of a PCHIP force–deflection
curve over a compression interval from the interval ends, the points and each piece's vertex.
Checked against an independent search: on every piece between consecutive points the tangent
is a quadratic, so a bounded Brent search (``scipy.optimize.minimize_scalar``) finds its
extremes to ~1e-12; the claim must contain them (soundness) and be attained (tightness, which
a 2001-point sample misses by ~1e-7 relative near an interior extreme).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.optimize

from mountopt.batch.candidates import TANGENT_MARGIN, tangent_range
from mountopt.dynamics.nonlinear import ForceDeflectionCurve

INSTANCES = 2000


def _random_curve(rng: np.random.Generator) -> ForceDeflectionCurve:
    """2–7 points, steps of very different lengths, progressive, regressive or S-shaped."""
    n = int(rng.integers(2, 8))
    d = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 5.0, n - 1) * 1e-3)])
    slope = rng.uniform(0.1, 10.0, n - 1) * 1e5  # secant stiffness of each step [N/m]
    f = np.concatenate([[0.0], np.cumsum(slope * np.diff(d))])
    return ForceDeflectionCurve(d, f)


def _reference_range(curve: ForceDeflectionCurve, d_lo: float, d_hi: float) -> tuple[float, float]:
    """Extremes of the tangent by bounded Brent searches on each piece (unimodal quadratic)."""
    cuts = np.unique(np.clip(np.concatenate([[d_lo, d_hi], curve.deflection]), d_lo, d_hi))
    values = list(curve.tangent(cuts))
    for left, right in itertools.pairwise(cuts):
        for sign in (1.0, -1.0):
            best = scipy.optimize.minimize_scalar(
                lambda x, s=sign: s * float(curve.tangent(x)),
                bounds=(left, right),
                method="bounded",
                options={"xatol": 1e-14 * max(right, 1e-3)},
            )
            values.append(float(curve.tangent(best.x)))
    return min(values), max(values)


@pytest.mark.parametrize("seed", range(4))
def test_tangent_range_contains_and_attains_the_extremes(seed):
    rng = np.random.default_rng(seed)
    interior = 0
    for _ in range(INSTANCES // 4):
        curve = _random_curve(rng)
        end = curve.deflection[-1]
        # Intervals inside, across and beyond the points (the linear continuation).
        d_lo, d_hi = np.sort(rng.uniform(-0.2 * end, 1.3 * end, 2))
        least, most = tangent_range(curve, d_lo, d_hi)
        ref_lo, ref_hi = _reference_range(curve, d_lo, d_hi)
        scale = max(abs(ref_lo), abs(ref_hi))
        # Sound: the claimed range contains every tangent (Brent's extremes to ~1e-12).
        assert least <= ref_lo + 1e-11 * scale and most >= ref_hi - 1e-11 * scale
        # Tight: it exceeds the true extremes by no more than the stated rounding margin.
        assert least >= ref_lo - 2 * TANGENT_MARGIN * scale
        assert most <= ref_hi + 2 * TANGENT_MARGIN * scale
        ends = curve.tangent(np.array([d_lo, d_hi]))
        interior += bool(ref_hi > ends.max() * (1 + 1e-6) or ref_lo < ends.min() * (1 - 1e-6))
    # The instances exercise interior extremes (points and vertices), not only the ends.
    assert interior > INSTANCES // 40


def test_an_interior_vertex_is_found_where_a_sample_would_miss_it():
    # A progressive then regressive curve: the tangent peaks inside the middle piece, at the
    # vertex of its quadratic, between any two of 2001 equally spaced samples.
    d = np.array([0.0, 1e-3, 2e-3, 3e-3])
    curve = ForceDeflectionCurve(d, np.array([0.0, 500.0, 1000.0, 1100.0]))
    least, most = tangent_range(curve, 0.0, 3e-3)
    ref_lo, ref_hi = _reference_range(curve, 0.0, 3e-3)
    assert most == pytest.approx(ref_hi, rel=2 * TANGENT_MARGIN) and most >= ref_hi
    assert least == pytest.approx(ref_lo, abs=1e-6) and least <= ref_lo
    assert ref_hi > curve.tangent(d).max() * 1.1  # the peak is not at a point
    sample = curve.tangent(np.linspace(0.0, 3e-3, 2001))
    assert sample.max() < ref_hi * (1 - 1e-8)  # the old sampled range fell short of it
