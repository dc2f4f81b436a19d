"""Per mount and candidate type: the catalogue values a batch of designs looks up.

Every array is indexed (mount, candidate, ...); a design is one candidate index per mount, so
its values are ``table[arange(m), choice]``. Types with a force–deflection curve keep the
curve; types with a frequency table keep the table (the same :class:`PropertyTable` that
``analyze`` uses, built by :func:`~mountopt.analysis.build.property_table`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..analysis.build import force_curve, property_table
from ..dynamics.frequency_dependent import PropertyTable
from ..dynamics.nonlinear import ForceDeflectionCurve
from .curvetable import CurveTable

if TYPE_CHECKING:
    from ..optimize.space import DesignSpace

__all__ = ["CandidateTables", "per_mount", "tangent_range"]

#: Relative widening of a tangent range: covers the rounding of the quadratic's vertex and of
#: the compressions found by root finding (both ≲ 1e-14 relative), so the range stays a bound.
TANGENT_MARGIN = 1e-9


def tangent_range(curve: ForceDeflectionCurve, d_lo: float, d_hi: float) -> tuple[float, float]:
    """Smallest and largest tangent stiffness dF/dd of a curve over compressions [d_lo, d_hi].

    A proof, not a sample: the curve is PCHIP between its points, so on each interval
    [d_i, d_i+1] the tangent is the quadratic F'(d) = 3a (d − d_i)² + 2b (d − d_i) + c, and
    outside the points it is the constant end slope (the curve continues linearly). The
    tangent is continuous (C¹ curve), so its extremes over [d_lo, d_hi] are among its values
    at d_lo, d_hi, the points inside, and each interval's vertex d_i − b / (3a) where that
    lies inside both. The range is widened by :data:`TANGENT_MARGIN` (relative) for rounding.

    Parameters
    ----------
    curve : ForceDeflectionCurve
        The type's curve.
    d_lo, d_hi : float
        Compression interval, d_lo ≤ d_hi [m].

    Returns
    -------
    tuple of float
        (min, max) of F' over the interval [N/m].
    """
    knots = curve.deflection
    # The curve's own piecewise cubic (the same construction as ForceDeflectionCurve's).
    from scipy.interpolate import PchipInterpolator  # on first use: a costly import

    coefficients = PchipInterpolator(knots, curve.force_points).c  # (4, intervals)
    a, b = coefficients[0], coefficients[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = knots[:-1] - b / (3.0 * a)
    inside = (a != 0) & (vertex > knots[:-1]) & (vertex < knots[1:])
    points = np.concatenate([[d_lo, d_hi], knots, vertex[inside]])
    points = np.clip(points, d_lo, d_hi)  # points outside [d_lo, d_hi] fall on its ends
    tangent = curve.tangent(points)
    least, most = float(tangent.min()), float(tangent.max())
    return least - TANGENT_MARGIN * abs(least), most + TANGENT_MARGIN * abs(most)


def per_mount(table: np.ndarray, choice: np.ndarray) -> np.ndarray:
    """Look a (m, T, ...) table up for per-mount choices (D, m) → (D, m, ...)."""
    m, width = table.shape[:2]
    flat = choice + width * np.arange(m)  # row of (mount, candidate) in the flattened table
    return np.take(table.reshape(m * width, *table.shape[2:]), flat, axis=0)


class CandidateTables:
    """Catalogue values of every candidate of every mount of a design space.

    Parameters
    ----------
    space : DesignSpace
        The design space.
    positions : dict, optional
        Mount name → position [m] (only used to build the frequency tables' studies).
    mount_elements : list of int
        Element index of each mount in the layout's model.

    Attributes
    ----------
    k : numpy.ndarray
        Catalogue stiffness, translational then rotational, (m, T, 6) [N/m, N m/rad].
    b : numpy.ndarray
        Viscous damping, (m, T, 6) [N s/m, N m s/rad].
    eta : numpy.ndarray
        Loss factor of each axis, translational then rotational, (m, T, 6) [-].
    dynamic_ratio : numpy.ndarray
        Dynamic to static stiffness ratio of curve types (1 elsewhere), (m, T) [-].
    load_range : numpy.ndarray
        Allowed static load on the load axis, (m, T, 2) [N] (±inf without a rating).
    price : numpy.ndarray
        Price per mount (nan without one), (m, T).
    curves : dict
        (mount, candidate) → ForceDeflectionCurve.
    curve_table : CurveTable
        The same curves in arrays, evaluated for a whole batch at once.
    tables : dict
        (mount, candidate) → PropertyTable of a frequency-dependent type.
    """

    def __init__(self, space: DesignSpace) -> None:
        mounts = space.mounts
        m = len(mounts)
        width = max(len(c.candidates) for c in mounts)
        self.k = np.zeros((m, width, 6))
        self.b = np.zeros((m, width, 6))
        self.eta = np.zeros((m, width, 6))
        self.dynamic_ratio = np.ones((m, width))
        self.load_range = np.tile([-np.inf, np.inf], (m, width, 1))
        self.price = np.full((m, width), np.nan)
        self.curves: dict[tuple[int, int], ForceDeflectionCurve] = {}
        self.tables: dict[tuple[int, int], PropertyTable] = {}
        for s, choice in enumerate(mounts):
            for t, kind in enumerate(choice.candidates):
                self.k[s, t, :3] = kind.stiffness
                self.k[s, t, 3:] = kind.rotational_stiffness
                self.b[s, t, :3] = kind.damping
                self.b[s, t, 3:] = kind.rotational_damping
                self.eta[s, t] = kind.loss_factor6
                if kind.load_range is not None:
                    self.load_range[s, t] = kind.load_range
                if kind.price is not None:
                    self.price[s, t] = kind.price
                if kind.force_deflection is not None:
                    self.curves[(s, t)] = force_curve(kind)
                    self.dynamic_ratio[s, t] = float(kind.dynamic_ratio or 1.0)
                if kind.frequency_table is not None:
                    self.tables[(s, t)] = property_table(kind)
        self.hysteretic = bool(np.any(self.eta))
        self.curve_table = CurveTable(self.curves, self.k.shape[:2])

    def has_curve(self, choice: np.ndarray) -> np.ndarray:
        """Which mounts of each design carry a curve type, (D, m)."""
        out = np.zeros(choice.shape, dtype=bool)
        for s, t in self.curves:
            out[:, s] |= choice[:, s] == t
        return out

    def has_table(self, choice: np.ndarray) -> np.ndarray:
        """Which mounts of each design carry a frequency-dependent type, (D, m)."""
        out = np.zeros(choice.shape, dtype=bool)
        for s, t in self.tables:
            out[:, s] |= choice[:, s] == t
        return out

    def stiffness_bounds(self, total_weight: float) -> tuple[np.ndarray, np.ndarray]:
        """Per mount and candidate, bounds on the dynamic stiffness any design can give it.

        - linear type: the catalogue values (lower = upper);
        - curve type: the tangent times ``dynamic_ratio`` over every compression whose load
          lies in the type's rating (a design outside it is infeasible anyway), the other
          axes scaled with the load axis (DESIGN §5); the tangent's extremes are found in
          closed form (:func:`tangent_range`), not sampled;
        - frequency table: the smallest and largest translational stiffness of the table's
          rows. PCHIP is monotone between consecutive rows and the table is held at its end
          rows outside, so k(f) lies between these for every f ≥ 0: the bound holds for every
          table, monotone in frequency or not.

        Parameters
        ----------
        total_weight : float
            The machine's weight [N], bounding the load of a curve type without a rating.

        Returns
        -------
        tuple of numpy.ndarray
            lower, upper, each (m, T, 6) [N/m, N m/rad].
        """
        lo = self.k.copy()
        hi = self.k.copy()
        for (s, t), curve in self.curves.items():
            load_lo, load_hi = self.load_range[s, t]
            load_lo = max(load_lo, 0.0)
            load_hi = load_hi if np.isfinite(load_hi) else max(total_weight, curve.force_points[-1])
            span = (curve.compression_at(load_lo), curve.compression_at(load_hi))
            least, most = tangent_range(curve, *span)
            factor = self.dynamic_ratio[s, t] / self.k[s, t, 1]
            lo[s, t, :3] = self.k[s, t, :3] * least * factor
            hi[s, t, :3] = self.k[s, t, :3] * most * factor
        for (s, t), table in self.tables.items():
            lo[s, t, :3] = table.stiffness.min(axis=0)
            hi[s, t, :3] = table.stiffness.max(axis=0)
        return lo, hi
