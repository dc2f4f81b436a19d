"""Static operating point of rubber mounts with a force–deflection curve on the load axis.

A catalogue gives the load-axis force F(d) against compression d. The static state under
gravity is solved with that curve (Newton on the body coordinates); the other local axes keep
their ratio to the load-axis stiffness (DESIGN §5, "Nonlinear mounts"), so at compression d
every axis has stiffness k_a(d) = k_a · F'(d) / k_y. The dynamic stiffness at the operating
point is then F'(d_st) · dynamic_ratio along y, scaled likewise on the other axes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
import scipy.optimize
from scipy.interpolate import PchipInterpolator

from .assembly import Model, SystemMatrices, assemble
from .static import StaticState, UnderSupportedError, require_carried
from .support import free_motions_of

__all__ = [
    "ForceDeflectionCurve",
    "OperatingPoint",
    "StaticNotConvergedError",
    "operating_point",
]


class StaticNotConvergedError(UnderSupportedError):
    """Newton on the force–deflection curves did not reach equilibrium."""


class ForceDeflectionCurve:
    """A monotone, C¹ force–deflection curve on a mount's load axis.

    The measured points are joined by a shape-preserving cubic (PCHIP, Fritsch–Carlson), so a
    progressive curve stays progressive and the slope is continuous. Outside the points the
    curve continues linearly with the end slope; ``in_range`` tells whether d is covered.

    Parameters
    ----------
    deflection : numpy.ndarray
        Compressions, strictly increasing, starting at 0 [m].
    force : numpy.ndarray
        Forces at those compressions, strictly increasing, starting at 0 [N].
    """

    def __init__(self, deflection: np.ndarray, force: np.ndarray) -> None:
        d = np.asarray(deflection, dtype=float)
        f = np.asarray(force, dtype=float)
        if d.ndim != 1 or d.shape != f.shape or len(d) < 2:
            raise ValueError("a force–deflection curve needs at least two (d, F) points")
        if np.any(np.diff(d) <= 0) or np.any(np.diff(f) <= 0):
            raise ValueError("a force–deflection curve must increase in deflection and force")
        self.deflection, self.force_points = d, f
        self._spline = PchipInterpolator(d, f)
        self._derivative = self._spline.derivative()
        self._end_slopes = (float(self._derivative(d[0])), float(self._derivative(d[-1])))

    def in_range(self, d: float) -> bool:
        """True when the compression d [m] lies within the given points."""
        return bool(self.deflection[0] <= d <= self.deflection[-1])

    def force(self, d: np.ndarray | float) -> np.ndarray:
        """Load-axis force at compression d [N]."""
        d = np.asarray(d, dtype=float)
        lo, hi = self.deflection[0], self.deflection[-1]
        inside = self._spline(np.clip(d, lo, hi))
        below = self.force_points[0] + self._end_slopes[0] * (d - lo)
        above = self.force_points[-1] + self._end_slopes[1] * (d - hi)
        return np.where(d < lo, below, np.where(d > hi, above, inside))

    def tangent(self, d: np.ndarray | float) -> np.ndarray:
        """Tangent stiffness dF/dd at compression d [N/m]."""
        d = np.asarray(d, dtype=float)
        lo, hi = self.deflection[0], self.deflection[-1]
        inside = self._derivative(np.clip(d, lo, hi))
        return np.where(d < lo, self._end_slopes[0], np.where(d > hi, self._end_slopes[1], inside))

    def compression_at(self, load: float) -> float:
        """Compression under a load-axis force [m] (inverse of :meth:`force`)."""
        lo_f, hi_f = self.force_points[0], self.force_points[-1]
        if load <= lo_f:
            return float(self.deflection[0] + (load - lo_f) / self._end_slopes[0])
        if load >= hi_f:
            return float(self.deflection[-1] + (load - hi_f) / self._end_slopes[1])
        return float(
            scipy.optimize.brentq(
                lambda d: self.force(d) - load,
                self.deflection[0],
                self.deflection[-1],
                xtol=1e-15,
                rtol=1e-14,
            )
        )


@dataclass(frozen=True)
class OperatingPoint:
    """The consistent static operating point of a model with nonlinear mounts.

    Attributes
    ----------
    static : StaticState
        Static state under gravity, computed with the curves.
    dynamic_model : Model
        The model with each curved mount's stiffness replaced by its operating stiffness
        F'(d_st) · dynamic_ratio (scaled on the other local axes).
    tangent_stiffness : numpy.ndarray
        F'(d_st) on the load axis of every element (nan for elements without a curve) [N/m].
    in_curve_range : numpy.ndarray
        Per element, whether its static compression lies within its curve's points.
    iterations : int
        Newton iterations used.
    """

    static: StaticState
    dynamic_model: Model
    tangent_stiffness: np.ndarray
    in_curve_range: np.ndarray
    iterations: int


def operating_point(
    model: Model,
    curves: dict[int, ForceDeflectionCurve],
    dynamic_ratio: dict[int, float] | None = None,
    tol: float = 1e-12,
    max_iterations: int = 100,
) -> OperatingPoint:
    """Solve the nonlinear static equilibrium Σ G_sᵀ f_s(G_s δ) = F_g by damped Newton.

    Parameters
    ----------
    model : Model
        The model; each element's ``stiffness`` gives the ratios between its local axes.
    curves : dict
        Element index → force–deflection curve on that element's local y axis.
    dynamic_ratio : dict, optional
        Element index → dynamic-to-static stiffness ratio (default 1).
    tol : float
        Convergence: ‖residual‖ ≤ tol · ‖F_g‖ + the round-off floor of the residual itself,
        64 n ε (‖K_t‖ ‖δ‖ + Σ_s ‖G_sᵀ f_s‖ + ‖F_g‖) [-]. A backward-stable solve leaves a
        residual of order ε ‖K_t‖ ‖δ‖ however well it converges, so with joints of 10¹⁰ N/m
        a test relative to the weight alone can never be met (see :func:`_residual_floor`).
    max_iterations : int
        Newton iteration limit.

    Returns
    -------
    OperatingPoint
        The operating point and the model linearised about it.

    Raises
    ------
    UnderSupportedError
        When the tangent stiffness is singular or Newton does not converge.
    """
    dynamic_ratio = dynamic_ratio or {}
    elements = model.elements
    jacobians = [model.element_jacobian(e)[:3] for e in elements]
    load = model.gravity_load()
    scale = max(np.linalg.norm(load), 1.0)

    def internal(delta):
        """Σ G_sᵀ f_s, the tangent Σ G_sᵀ (∂f_s/∂e_s) G_s, forces, and Σ ‖G_sᵀ f_s‖."""
        residual = np.zeros_like(delta)
        magnitude = 0.0
        tangent = np.zeros((len(delta), len(delta)))
        forces = np.empty((len(elements), 3))
        for s, (e, g) in enumerate(zip(elements, jacobians, strict=True)):
            strain = g @ delta
            if s in curves:
                d = -strain[1]
                kt = float(curves[s].tangent(d))
                local_k = e.stiffness * kt / e.stiffness[1]
                f = local_k * strain
                f[1] = -float(curves[s].force(d))
            else:
                local_k = e.stiffness
                f = local_k * strain
            forces[s] = f
            contribution = g.T @ f
            magnitude += float(np.linalg.norm(contribution))
            residual += contribution
            tangent += g.T @ (local_k[:, None] * g)
        return residual, tangent, forces, magnitude

    # Rotational stiffness of elements (joints) is linear; it enters through assemble().
    rotational = assemble(
        replace(
            model,
            elements=tuple(
                replace(e, stiffness=np.zeros(3), damping=np.zeros(3)) for e in elements
            ),
        )
    ).stiffness

    free = free_motions_of(model)
    require_carried(free, load)
    complement = scipy.linalg.null_space(free.vectors.T) if free.count else np.eye(model.n_dofs)
    delta = np.zeros(model.n_dofs)
    residual, tangent, forces, magnitude = internal(delta)
    residual = residual + rotational @ delta - load

    def converged() -> bool:
        floor = _residual_floor(tangent + rotational, delta, magnitude, load)
        return bool(np.linalg.norm(residual) <= tol * scale + floor)

    iterations = 0
    while iterations < max_iterations and not converged():
        iterations += 1
        # On the complement of the free motions (the residual has no part along them).
        reduced = complement.T @ (tangent + rotational) @ complement
        try:
            factor = scipy.linalg.cho_factor(reduced, lower=True)
        except np.linalg.LinAlgError:
            raise UnderSupportedError(
                "the mounts cannot carry the weight: the tangent stiffness is singular "
                "(a curve's slope vanishes at the static load)"
            ) from None
        step = complement @ scipy.linalg.cho_solve(factor, -(complement.T @ residual))
        norm0 = np.linalg.norm(residual)
        t = 1.0
        while True:  # backtracking keeps Newton safe on strongly progressive curves
            trial = delta + t * step
            r_trial, k_trial, f_trial, m_trial = internal(trial)
            r_trial = r_trial + rotational @ trial - load
            if np.linalg.norm(r_trial) < (1 - 1e-4 * t) * norm0 or t < 1e-6:
                break
            t *= 0.5
        delta, residual, tangent, forces = trial, r_trial, k_trial, f_trial
        magnitude = m_trial
    if not converged():
        raise StaticNotConvergedError(
            f"static equilibrium with the force–deflection curves did not converge in "
            f"{max_iterations} iterations (residual {np.linalg.norm(residual):.3g} N against "
            f"a weight of {np.linalg.norm(load):.3g} N); check that each curve covers the "
            "static load and that the mounts carry the machine"
        )

    deformation = np.array([g @ delta for g in jacobians])
    global_force = np.array([f @ e.axes for f, e in zip(forces, elements, strict=True)])
    static = StaticState(delta, deformation, global_force)
    tangent_y = np.full(len(elements), np.nan)
    in_range = np.ones(len(elements), dtype=bool)
    new_elements = list(elements)
    for s, curve in curves.items():
        d = -deformation[s, 1]
        kt = float(curve.tangent(d))
        tangent_y[s] = kt
        in_range[s] = curve.in_range(d)
        factor = kt * dynamic_ratio.get(s, 1.0) / elements[s].stiffness[1]
        new_elements[s] = replace(elements[s], stiffness=elements[s].stiffness * factor)
    return OperatingPoint(
        static,
        replace(model, elements=tuple(new_elements)),
        tangent_y,
        in_range,
        iterations,
    )


def _residual_floor(
    tangent: np.ndarray, delta: np.ndarray, magnitude: float, load: np.ndarray
) -> float:
    """What double precision can reach for ‖Σ G_sᵀ f_s + C_rot δ − F_g‖ [N].

    The residual is a sum of element forces (Σ ‖G_sᵀ f_s‖ of them) and the Newton step comes
    from a backward-stable solve, whose residual is of order ε ‖K_t‖ ‖δ‖: with stiff joints
    both exceed any fixed fraction of the weight. 64 n ε leaves room for the n-term sums.
    """
    n = max(len(delta), 1)
    eps = np.finfo(float).eps
    return float(
        64
        * n
        * eps
        * (np.linalg.norm(tangent, 2) * np.linalg.norm(delta) + magnitude + np.linalg.norm(load))
    )


def linear_matrices(point: OperatingPoint) -> SystemMatrices:
    """Matrices of the model linearised about its operating point."""
    return assemble(point.dynamic_model)
