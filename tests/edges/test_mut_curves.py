"""A force–deflection curve beyond its last point continues with the end slope of its PCHIP
interpolant (``dynamics/nonlinear.ForceDeflectionCurve``), from scipy's own interpolant.
Written for issue 19 (a mutant taking the upper slope at the last point but one survived).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from mountopt.dynamics.nonlinear import ForceDeflectionCurve

# A progressive curve: the slope at the last point (PCHIP) differs from the slope at the
# last point but one by a factor of 2.7 (3.0e6 against 1.1e6 N/m): a wrong end point shows.
D = np.array([0.0, 0.002, 0.004, 0.006, 0.008])
F = np.array([0.0, 1000.0, 2000.0, 3500.0, 8000.0])


def test_beyond_the_points_the_force_and_tangent_continue_with_the_end_slopes():
    curve = ForceDeflectionCurve(D, F)
    slope = PchipInterpolator(D, F).derivative()
    lo, hi = float(slope(D[0])), float(slope(D[-1]))
    assert hi > 2.0 * float(slope(D[-2]))
    # linear continuation: one product and a sum, 1e-12 relative
    assert float(curve.force(0.010)) == pytest.approx(F[-1] + hi * 0.002, rel=1e-12)
    assert float(curve.force(-0.001)) == pytest.approx(F[0] - lo * 0.001, rel=1e-12)
    assert float(curve.tangent(0.010)) == pytest.approx(hi, rel=1e-12)
    assert float(curve.tangent(-0.001)) == pytest.approx(lo, rel=1e-12)
    assert curve.compression_at(9000.0) == pytest.approx(D[-1] + 1000.0 / hi, rel=1e-12)
