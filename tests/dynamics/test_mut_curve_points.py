"""What a force–deflection curve accepts as points (``dynamics/nonlinear.ForceDeflectionCurve``):
one (d, F) pair per point, at least two, in one dimension; anything else is refused with the
curve's own message (too few points, or arrays that do not pair up), not with an error from
inside scipy's interpolant.

Written for issue 19: joining the shape and count checks with ``and`` instead of ``or``
survived (a single point, or d and F of different lengths, then reached PCHIP, which failed
with its own message).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.nonlinear import ForceDeflectionCurve

COUNT = r"a force–deflection curve needs at least two \(d, F\) points"
SHAPES = r"two 1-D arrays of equal length \(got shapes \({}\) and \({}\)\)"


@pytest.mark.parametrize(
    ("deflection", "force", "message"),
    [
        ([0.0], [0.0], COUNT),  # one point: no slope
        ([], [], COUNT),  # no point
        ([0.0, 0.01, 0.02], [0.0, 100.0], SHAPES.format("3,", "2,")),  # 3 deflections, 2 forces
        ([0.0, 0.01], [0.0, 100.0, 300.0], SHAPES.format("2,", "3,")),  # 2 deflections, 3 forces
        (  # a table, not a curve
            [[0.0, 0.01], [0.02, 0.03]],
            [[0.0, 1.0], [2.0, 3.0]],
            SHAPES.format("2, 2", "2, 2"),
        ),
    ],
    ids=["one point", "no point", "more deflections", "more forces", "two-dimensional"],
)
def test_a_curve_refuses_points_that_are_not_two_or_more_pairs(deflection, force, message):
    # The message says what is wrong: too few points, or arrays that do not pair up (with
    # their shapes, as numpy prints them).
    with pytest.raises(ValueError, match=message):
        ForceDeflectionCurve(deflection, force)


def test_two_points_make_the_linear_spring():
    # The fewest points accepted: PCHIP through two points is their chord, and beyond them the
    # end slopes are the chord's: F = k d everywhere, to round-off (1e-12 relative).
    k = 4.0e5
    curve = ForceDeflectionCurve([0.0, 0.01], [0.0, 0.01 * k])
    d = np.array([-0.002, 0.0, 0.003, 0.01, 0.025])
    np.testing.assert_allclose(curve.force(d), k * d, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(curve.tangent(d), k, rtol=1e-12)
    assert curve.compression_at(1000.0) == pytest.approx(1000.0 / k, rel=1e-12)
