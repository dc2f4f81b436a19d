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
        if d.ndim != 1 or d.shape != f.shape:
            raise ValueError(
                "a force–deflection curve needs deflections and forces as two 1-D arrays of "
                f"equal length (got shapes {d.shape} and {f.shape})"
            )
        if len(d) < 2:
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

    def energy(self, d: np.ndarray | float) -> np.ndarray:
        """Strain energy Φ(d) = ∫ F from the first point to compression d [J], with the
        linear continuations outside the points (Φ' = :meth:`force`, Φ'' = :meth:`tangent`)."""
        d = np.asarray(d, dtype=float)
        if not hasattr(self, "_integral"):
            self._integral = self._spline.antiderivative()
        lo, hi = self.deflection[0], self.deflection[-1]
        inside = self._integral(np.clip(d, lo, hi))
        below, above = d - lo, d - hi
        f_lo, f_hi = self.force_points[0], self.force_points[-1]
        low = f_lo * below + 0.5 * self._end_slopes[0] * below**2
        high = float(self._integral(hi)) + f_hi * above + 0.5 * self._end_slopes[1] * above**2
        return np.where(d < lo, low, np.where(d > hi, high, inside))

    def compression_at(self, load: float) -> float:
        """Compression under a load-axis force [m] (inverse of :meth:`force`); inf for a load
        above a curve whose end slope is 0 (it goes flat below that load)."""
        lo_f, hi_f = self.force_points[0], self.force_points[-1]
        if load <= lo_f:
            if self._end_slopes[0] == 0.0:
                return float(self.deflection[0]) if load == lo_f else float("-inf")
            return float(self.deflection[0] + (load - lo_f) / self._end_slopes[0])
        if load >= hi_f:
            if self._end_slopes[1] == 0.0:  # flat beyond the points: no compression carries it
                return float(self.deflection[-1]) if load == hi_f else float("inf")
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
    try:
        state, iterations = _newton(balance, complement, tol, max_iterations)
    except UnderSupportedError:  # a singular tangent on the way: the energy fallback
        state, iterations = balance.at(np.zeros(model.n_dofs)), max_iterations
    if not balance.converged(state, tol):
        state, extra = energy_minimum(balance, complement, tol, max_iterations)
        iterations += extra
    if not balance.converged(state, tol):
        raise StaticNotConvergedError(_not_converged(balance, state, max_iterations))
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

    def ratios(self, delta: np.ndarray) -> dict[int, float]:
        """Per curve element the factor F'(d)/k_y of its local axes at δ [-]."""
        out = {}
        for s, curve in self.curves.items():
            d = -float(self.jacobians[s][1] @ delta)
            out[s] = float(curve.tangent(d)) / self.elements[s].stiffness[1]
        return out

    def energy(
        self, delta: np.ndarray, ratios: dict[int, float]
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """Potential energy E(δ) [J], its gradient [N, N m] and Hessian with every curve
        element's off-load axes frozen at ``ratios`` (:func:`energy_minimum`)."""
        value = 0.5 * delta @ self.rotational @ delta - self.load @ delta
        gradient = self.rotational @ delta - self.load
        hessian = self.rotational.copy()
        for s, (e, g) in enumerate(zip(self.elements, self.jacobians, strict=True)):
            strain = g @ delta
            local_k = e.stiffness * ratios.get(s, 1.0)
            f = local_k * strain
            if s in self.curves:
                d = -strain[1]
                local_k = local_k.copy()
                local_k[1] = float(self.curves[s].tangent(d))
                f[1] = -float(self.curves[s].force(d))
                value += float(self.curves[s].energy(d)) + 0.5 * (
                    f[0] * strain[0] + f[2] * strain[2]
                )
            else:
                value += 0.5 * float(f @ strain)
            gradient = gradient + g.T @ f
            hessian += g.T @ (local_k[:, None] * g)
        return float(value), gradient, hessian

    def converged(self, state: _State, tol: float) -> bool:
        """‖residual‖ ≤ tol ‖F_g‖ + what double precision can reach (:func:`_residual_floor`)."""
        floor = _residual_floor(state.tangent, state.delta, state.magnitude, self.load)
        return bool(np.linalg.norm(state.residual) <= tol * self.scale + floor)


def _newton(
    balance: _Balance,
    complement: np.ndarray,
    tol: float,
    max_iterations: int,
    start: np.ndarray | None = None,
) -> tuple[_State, int]:
    """Damped Newton on the complement of the free motions (the residual has no part along
    them) from ``start`` (default δ = 0); backtracking keeps it safe on strongly progressive
    curves."""
    state = balance.at(np.zeros(complement.shape[0]) if start is None else start)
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


#: Rounds of the energy fallback, each with the off-load axes frozen at the last point.
_FROZEN_ROUNDS = 30


def energy_minimum(
    balance: _Balance, complement: np.ndarray, tol: float, max_iterations: int
) -> tuple[_State, int]:
    """The static point as the minimum of the potential energy: the globally convergent
    fallback when damped Newton fails (a singular tangent, or no convergence).

    Claim. With every curve non-decreasing (F' ≥ 0) and each curve element's off-load axes
    frozen at a factor r_s ≥ 0 (local stiffness k_a r_s), the potential energy

        E(δ) = Σ_curves [Φ_s(d_s) + ½ r_s Σ_{a≠y} k_sa (g_sa δ)²] + ½ Σ_linear δᵀ G_sᵀ K_s G_s δ
               + ½ δᵀ C_rot δ − F_gᵀ δ,   d_s = −g_sy δ,   Φ_s(d) = ∫ F_s (:meth:`energy`),

    is convex and C² on the complement of the free motions, and its gradient is the
    equilibrium residual Σ G_sᵀ f_s + C_rot δ − F_g (:meth:`_Balance.at`) wherever r_s equals
    F_s'(d_s)/k_sy. Proof: Φ_s'' = F_s' ≥ 0, because a PCHIP of strictly increasing points is
    monotone (Fritsch–Carlson) and its continuations keep the end slopes ≥ 0, so Φ_s is
    convex and C² (F_s is C¹), and so is Φ_s(−g_sy δ), a convex function of a linear map;
    the quadratic terms have stiffness ≥ 0 (joints and rotational stiffness are linear and
    in C_rot, a sum of Gᵀ K G with K ≥ 0, hence positive semidefinite); −F_gᵀ δ is linear.
    The free motions are excluded (gravity does no work on them, ``require_carried``), so
    every stationary point of E on the complement is a global minimum, an equilibrium is a
    minimiser, and where the reduced Hessian is positive definite it is the only one. A
    trust-region Newton (scipy ``trust-exact``, globally convergent to a stationary point of
    a C² function with bounded level sets) therefore finds it from δ = 0; the kernel's
    Newton then polishes it to the residual test, which alone decides acceptance.

    Limits. (1) The law k_a F'(d)/k_y on the off-load axes is not conservative when a curve
    element has off-load strain (∂f_x/∂s_y = −k_x F''(d) s_x/k_y ≠ 0 = ∂f_y/∂s_x): the
    ratios are then frozen, E minimised, the ratios updated at the minimiser, for at most
    ``_FROZEN_ROUNDS`` rounds — a fixed point not proven to converge, so the answer is
    accepted only by its residual. Without off-load strain (a machine symmetric about its
    mounts' load axes) or off-load stiffness, one round is exact. (2) Non-monotone curves
    (snap-through, several equilibria) have no convex energy; the catalogue refuses them
    (``model.catalog``) and so does :class:`ForceDeflectionCurve`. (3) A curve whose end
    slope is 0 (PCHIP clips it when the last points flatten) is constant beyond its last
    point: E is then unbounded below when the load exceeds that force (no equilibrium) and
    flat at it (a continuum); :func:`_not_converged` names such a model degenerate.

    Returns
    -------
    tuple
        The last state (converged or not: the caller tests it) and the iterations used.
    """
    import scipy.optimize  # on first use: a costly import

    delta = np.zeros(complement.shape[0])
    state, used = balance.at(delta), 0
    gtol = 0.5 * tol * balance.scale
    for _ in range(_FROZEN_ROUNDS):
        ratios = balance.ratios(delta)

        def fun(q, ratios=ratios):
            value, gradient, _ = balance.energy(complement @ q, ratios)
            return value, complement.T @ gradient

        def hess(q, ratios=ratios):
            return complement.T @ balance.energy(complement @ q, ratios)[2] @ complement

        found = scipy.optimize.minimize(
            fun,
            complement.T @ delta,
            jac=True,
            hess=hess,
            method="trust-exact",
            options={"gtol": gtol, "maxiter": 2 * max_iterations},
        )
        used += int(found.nit)
        if found.status == 1:  # budget spent: E unbounded below (no equilibrium) or too slow
            return balance.at(complement @ found.x), used
        delta = complement @ found.x
        state = balance.at(delta)
        if not balance.converged(state, tol):
            try:
                polished, steps = _newton(balance, complement, tol, max_iterations, delta)
                used += steps
                state = polished if balance.converged(polished, tol) else state
            except UnderSupportedError:
                pass
        if balance.converged(state, tol) or not np.all(np.isfinite(state.delta)):
            return state, used
        change = [abs(r - ratios[s]) for s, r in balance.ratios(state.delta).items()]
        if max(change, default=0.0) <= 1e-12 * max(map(abs, ratios.values()), default=1.0):
            return state, used  # the frozen ratios are consistent: nothing more to gain
        delta = state.delta
    return state, used


def _not_converged(balance: _Balance, state: _State, max_iterations: int) -> str:
    """The message of a static point that neither Newton nor the energy fallback found;
    a curve with slope 0 where the search ended is named a degenerate model."""
    weight = np.linalg.norm(balance.load)
    message = (
        f"static equilibrium with the force–deflection curves did not converge in "
        f"{max_iterations} iterations nor by minimising the potential energy (residual "
        f"{np.linalg.norm(state.residual):.3g} N against a weight of {weight:.3g} N)"
    )
    flat = []
    for s, curve in balance.curves.items():
        d = (
            -float(balance.jacobians[s][1] @ state.delta)
            if np.all(np.isfinite(state.delta))
            else np.inf
        )
        if not np.isfinite(d) or float(curve.tangent(min(d, 1e300))) == 0.0:
            flat.append(
                f"{balance.elements[s].name} (slope 0 beyond {curve.deflection[-1]:g} m, "
                f"force {curve.force_points[-1]:g} N)"
            )
    if flat:
        return (
            message
            + "; degenerate model: the force–deflection curve of "
            + ", ".join(flat)
            + " is flat where the load puts it, so the equilibrium does not exist or is not "
            "unique; extend the curve beyond the static load"
        )
    return (
        message
        + "; check that each curve covers the static load and that the mounts carry the machine"
    )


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
