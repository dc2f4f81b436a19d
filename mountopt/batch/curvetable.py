"""Every force–deflection curve of a design space evaluated in one vectorised pass.

:class:`mountopt.dynamics.nonlinear.ForceDeflectionCurve` joins its points by PCHIP
(scipy ``PchipInterpolator``, a piecewise cubic) and continues linearly with its end slopes.
Called once per (mount, type) for a batch, its per-call overhead dominated the curve-type
static solve. :class:`CurveTable` holds the same pieces (breakpoints, cubic coefficients and
those of the derivative) of every curve in padded arrays and evaluates F(d) and F'(d) of a
whole batch at once, with the floating-point operations of scipy's evaluation in the same
order (the interval x_i ≤ d < x_{i+1}, the last one at the end point; then
c₃ + c₂ s + c₁ s² + c₀ s³ with s = d − x_i and s², s³ built by repeated products), so the
values are the curve's own to the last bit (tested in ``tests/batch/test_curvetable.py``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["CurveTable"]


class CurveTable:
    """The curves of every (mount, candidate) pair, padded into arrays.

    Parameters
    ----------
    curves : dict
        (mount, candidate) → ForceDeflectionCurve.
    shape : tuple of int
        (mounts, candidates) of the design space.
    """

    def __init__(self, curves: dict, shape: tuple[int, int]) -> None:
        keys = list(curves)
        self.index = np.full(shape, -1, dtype=np.int64)
        width = max((len(curves[k].deflection) for k in keys), default=2)
        count = len(keys)
        self.x = np.full((count, width), np.inf)
        self.last = np.zeros(count, dtype=np.int64)  # index of the last interval
        self.c = np.zeros((count, width - 1, 4))
        self.cd = np.zeros((count, width - 1, 3))
        self.lo, self.hi = np.zeros(count), np.zeros(count)
        self.f_lo, self.f_hi = np.zeros(count), np.zeros(count)
        self.s_lo, self.s_hi = np.zeros(count), np.zeros(count)
        for i, key in enumerate(keys):
            curve = curves[key]
            self.index[key] = i
            x, c, cd, (s_lo, s_hi) = curve.pieces
            self.x[i, : len(x)] = x
            self.last[i] = len(x) - 2
            self.c[i, : len(x) - 1] = c.T
            self.cd[i, : len(x) - 1] = cd.T
            self.lo[i], self.hi[i] = x[0], x[-1]
            self.f_lo[i], self.f_hi[i] = curve.force_points[0], curve.force_points[-1]
            self.s_lo[i], self.s_hi[i] = s_lo, s_hi

    def evaluate(
        self, choice: np.ndarray, compression: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F'(d) [N/m] and F(d) [N] of each curve mount at its compression, (D, m), and which
        mounts carry a curve type (D, m); 0 at the other mounts (unscaled values)."""
        slope = np.zeros(compression.shape)
        force = np.zeros(compression.shape)
        which = self.index[np.arange(choice.shape[1]), choice]
        curved = which >= 0
        if not curved.any():
            return slope, force, curved
        c = which[curved]
        d = compression[curved]
        lo, hi = self.lo[c], self.hi[c]
        inside = np.clip(d, lo, hi)
        interval = np.minimum((self.x[c] <= inside[:, None]).sum(axis=1) - 1, self.last[c])
        interval = np.maximum(interval, 0)
        s = inside - self.x[c, interval]
        s2 = s * s
        s3 = s2 * s
        k = self.c[c, interval]
        value = k[:, 3] + k[:, 2] * s
        value = value + k[:, 1] * s2
        value = value + k[:, 0] * s3
        kd = self.cd[c, interval]
        rate = kd[:, 2] + kd[:, 1] * s
        rate = rate + kd[:, 0] * s2
        below = self.f_lo[c] + self.s_lo[c] * (d - lo)
        above = self.f_hi[c] + self.s_hi[c] * (d - hi)
        force[curved] = np.where(d < lo, below, np.where(d > hi, above, value))
        slope[curved] = np.where(d < lo, self.s_lo[c], np.where(d > hi, self.s_hi[c], rate))
        return slope, force, curved
