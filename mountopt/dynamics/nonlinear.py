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
        from scipy.interpolate import PchipInterpolator  # on first use: a costly import

        self._spline = PchipInterpolator(d, f)
        self._derivative = self._spline.derivative()
        self._end_slopes = (float(self._derivative(d[0])), float(self._derivative(d[-1])))

    @property
    def pieces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float]]:
        """Breakpoints (P,) [m], cubic coefficients (4, P − 1) and those of the derivative
        (3, P − 1) in scipy's PPoly layout (highest power first, in d − x_i), and the end
        slopes [N/m]; for a batched evaluation (:mod:`mountopt.batch.curvetable`)."""
        return self._spline.x, self._spline.c, self._derivative.c, self._end_slopes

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
        import scipy.optimize  # on first use: a costly import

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
    load = model.gravity_load()
    free = free_motions_of(model)
    require_carried(free, load)
    complement = scipy.linalg.null_space(free.vectors.T) if free.count else np.eye(model.n_dofs)
    balance = _Balance(model, curves, load)
    state, iterations = _newton(balance, complement, tol, max_iterations)
    if not balance.converged(state, tol):
        raise StaticNotConvergedError(
            f"static equilibrium with the force–deflection curves did not converge in "
            f"{max_iterations} iterations (residual {np.linalg.norm(state.residual):.3g} N "
            f"against a weight of {np.linalg.norm(load):.3g} N); check that each curve covers "
            "the static load and that the mounts carry the machine"
        )
    deformation = np.array([g @ state.delta for g in balance.jacobians])
    global_force = np.array([f @ e.axes for f, e in zip(state.forces, model.elements, strict=True)])
    static = StaticState(state.delta, deformation, global_force)
    dynamic_model, tangent_y, in_range = _linearised(model, curves, dynamic_ratio, deformation)
    return OperatingPoint(static, dynamic_model, tangent_y, in_range, iterations)


@dataclass(frozen=True)
class _State:
    """A Newton iterate: δ, residual Σ G_sᵀ f_s + C_rot δ − F_g, tangent, forces, Σ ‖G_sᵀ f_s‖."""

    delta: np.ndarray
    residual: np.ndarray
    tangent: np.ndarray
    forces: np.ndarray
    magnitude: float


class _Balance:
    """The equilibrium Σ G_sᵀ f_s(G_s δ) + C_rot δ = F_g of a model with curved mounts."""

    def __init__(self, model: Model, curves: dict[int, ForceDeflectionCurve], load: np.ndarray):
        self.elements = model.elements
        self.jacobians = [model.element_jacobian(e)[:3] for e in self.elements]
        self.curves = curves
        self.load = load
        self.scale = max(np.linalg.norm(load), 1.0)
        # Rotational stiffness of elements (joints) is linear; it enters through assemble().
        self.rotational = assemble(
            replace(
                model,
                elements=tuple(
                    replace(e, stiffness=np.zeros(3), damping=np.zeros(3)) for e in self.elements
                ),
            )
        ).stiffness

    def at(self, delta: np.ndarray) -> _State:
        """The residual, tangent (with C_rot) and element forces at δ."""
        residual = np.zeros_like(delta)
        magnitude = 0.0
        tangent = np.zeros((len(delta), len(delta)))
        forces = np.empty((len(self.elements), 3))
        for s, (e, g) in enumerate(zip(self.elements, self.jacobians, strict=True)):
            strain = g @ delta
            if s in self.curves:
                d = -strain[1]
                kt = float(self.curves[s].tangent(d))
                local_k = e.stiffness * kt / e.stiffness[1]
                f = local_k * strain
                f[1] = -float(self.curves[s].force(d))
            else:
                local_k = e.stiffness
                f = local_k * strain
            forces[s] = f
            contribution = g.T @ f
            magnitude += float(np.linalg.norm(contribution))
            residual += contribution
            tangent += g.T @ (local_k[:, None] * g)
        residual = residual + self.rotational @ delta - self.load
        return _State(delta, residual, tangent + self.rotational, forces, magnitude)

    def converged(self, state: _State, tol: float) -> bool:
        """‖residual‖ ≤ tol ‖F_g‖ + what double precision can reach (:func:`_residual_floor`)."""
        floor = _residual_floor(state.tangent, state.delta, state.magnitude, self.load)
        return bool(np.linalg.norm(state.residual) <= tol * self.scale + floor)


def _newton(
    balance: _Balance, complement: np.ndarray, tol: float, max_iterations: int
) -> tuple[_State, int]:
    """Damped Newton on the complement of the free motions (the residual has no part along
    them); backtracking keeps it safe on strongly progressive curves."""
    state = balance.at(np.zeros(complement.shape[0]))
    iterations = 0
    while iterations < max_iterations and not balance.converged(state, tol):
        iterations += 1
        reduced = complement.T @ state.tangent @ complement
        try:
            factor = scipy.linalg.cho_factor(reduced, lower=True)
        except np.linalg.LinAlgError:
            raise UnderSupportedError(
                "the mounts cannot carry the weight: the tangent stiffness is singular "
                "(a curve's slope vanishes at the static load)"
            ) from None
        step = complement @ scipy.linalg.cho_solve(factor, -(complement.T @ state.residual))
        norm0 = np.linalg.norm(state.residual)
        t = 1.0
        while True:
            trial = balance.at(state.delta + t * step)
            if np.linalg.norm(trial.residual) < (1 - 1e-4 * t) * norm0 or t < 1e-6:
                break
            t *= 0.5
        state = trial
    return state, iterations


def _linearised(
    model: Model,
    curves: dict[int, ForceDeflectionCurve],
    dynamic_ratio: dict[int, float],
    deformation: np.ndarray,
) -> tuple[Model, np.ndarray, np.ndarray]:
    """The model with each curved mount at F'(d_st) · dynamic_ratio, the tangents and whether
    each compression lies within its curve's points."""
    elements = model.elements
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
    return replace(model, elements=tuple(new_elements)), tangent_y, in_range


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
