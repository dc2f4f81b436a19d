"""The residual test of batched curve-type static points, and the kernel fallback.

A static point of the batched iteration (:mod:`mountopt.batch.statics`) is accepted only when
its equilibrium residual meets the kernel's bound (:func:`equilibrium_met`): with the curves'
forces on the load axes, ‖Σ_s G_sᵀ f_s(G_s δ) + C₀ δ − F_g‖ ≤ tol ‖F_g‖ + the round-off floor
of that sum, the test of :func:`mountopt.dynamics.nonlinear.operating_point`. A design whose
point fails it, or that the iteration did not settle, is solved again alone by the kernel
(:func:`kernel_points`): its damped Newton, and where that fails the minimum of the convex
potential energy (:func:`mountopt.dynamics.nonlinear.energy_minimum`, globally convergent for
non-decreasing curves); its answer meets the same bound by construction.
A design the kernel cannot solve either is returned *unsettled*: the engine flags it, and the
search reports it as not judged rather than counting it infeasible.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics.nonlinear import ForceDeflectionCurve, operating_point
from ..dynamics.static import UnderSupportedError
from .candidates import CandidateTables, per_mount
from .layout import WhitenedLayout

__all__ = ["RESIDUAL_TOL", "equilibrium_met", "kernel_points", "residual_bound"]

#: Relative residual accepted, the kernel's default ``tol`` of ``operating_point`` [-].
RESIDUAL_TOL = 1e-12


def residual_bound(
    layout: WhitenedLayout,
    k_secant: np.ndarray,
    delta: np.ndarray,
    tol: float = RESIDUAL_TOL,
) -> tuple[np.ndarray, np.ndarray]:
    """Equilibrium residual norms (D,) [N] and their allowed bound (D,) [N].

    Parameters
    ----------
    layout : WhitenedLayout
        The layout.
    k_secant : numpy.ndarray
        Per-mount secant stiffness at the compressions of ``delta`` (curve mounts: F(d)/d on
        the load axis, so k_secant · strain is the curve's force), (D, m, 6).
    delta : numpy.ndarray
        Static coordinates, (D, n) [m, rad].
    tol : float
        Relative residual allowed [-].

    Notes
    -----
    The residual is Σ_sa f_sa g_sa + C₀ δ − F_g with f_sa = k_sa (g_sa · δ), g_sa row a of
    mount s's Jacobian, C₀ the joints. The bound is tol max(‖F_g‖, 1 N) (the kernel's
    ``_Balance.scale``) + 64 n ε (‖C‖ ‖δ‖ + Σ_s ‖G_sᵀ f_s‖ + ‖C₀ δ‖ + ‖F_g‖), the kernel's
    round-off floor
    (:func:`mountopt.dynamics.nonlinear._residual_floor`) with two norms replaced by their
    triangle-inequality upper bounds: ‖C‖ ≤ ‖C₀‖_F + Σ_sa |k_sa| ‖g_sa‖² and
    ‖G_sᵀ f_s‖ ≤ Σ_a |f_sa| ‖g_sa‖ (a floor at most a few times the kernel's, still of order
    ε ‖C‖ ‖δ‖, far below any unconverged residual).
    """
    rows = layout.jacobians.reshape(-1, layout.n)  # (m·6, n)
    norms = np.linalg.norm(rows, axis=1)
    k = k_secant.reshape(len(delta), rows.shape[0])
    force = k * (delta @ rows.T)  # f_sa, (D, m·6)
    joints = delta @ layout.c0.T
    residual = force @ rows + joints - layout.gravity
    load = np.linalg.norm(layout.gravity)
    stiffness = np.linalg.norm(layout.c0) + np.abs(k) @ norms**2
    magnitude = np.abs(force) @ norms + np.linalg.norm(joints, axis=1)
    size = np.linalg.norm(delta, axis=1)
    floor = 64 * max(layout.n, 1) * np.finfo(float).eps * (stiffness * size + magnitude + load)
    return np.linalg.norm(residual, axis=1), tol * max(load, 1.0) + floor


def equilibrium_met(layout: WhitenedLayout, k_secant: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Whether each design's static point meets the residual bound (:func:`residual_bound`),
    (D,); False where any value is not finite."""
    norm, bound = residual_bound(layout, k_secant, delta)
    return np.isfinite(norm) & (norm <= bound)


class _ScaledCurve:
    """A force–deflection curve with its forces times a factor (rubber tolerance)."""

    def __init__(self, curve: ForceDeflectionCurve, factor: float) -> None:
        self.curve, self.factor = curve, float(factor)

    def force(self, d):
        """Load-axis force at compression d [N]."""
        return self.factor * self.curve.force(d)

    def tangent(self, d):
        """Tangent stiffness at compression d [N/m]."""
        return self.factor * self.curve.tangent(d)

    def energy(self, d):
        """Strain energy at compression d [J]."""
        return self.factor * self.curve.energy(d)

    def in_range(self, d: float) -> bool:
        """True when d [m] lies within the curve's points."""
        return self.curve.in_range(d)

    @property
    def deflection(self) -> np.ndarray:
        """The curve's compressions [m]."""
        return self.curve.deflection

    @property
    def force_points(self) -> np.ndarray:
        """The curve's forces times the factor [N]."""
        return self.factor * self.curve.force_points


def kernel_points(
    layout: WhitenedLayout,
    tables: CandidateTables,
    choice: np.ndarray,
    factor: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Static coordinates of designs solved one by one by the kernel's damped Newton.

    Parameters
    ----------
    layout : WhitenedLayout
        The layout.
    tables : CandidateTables
        The candidates' catalogue values.
    choice, factor : numpy.ndarray
        Per-mount candidate indices and stiffness factors, (D, m).

    Returns
    -------
    tuple of numpy.ndarray
        δ (D, n) [m, rad] (nan where the kernel failed) and whether it succeeded (D,). A
        success meets the kernel's residual test (``operating_point`` raises otherwise).
    """
    model = layout.model
    delta = np.full((len(choice), layout.n), np.nan)
    solved = np.zeros(len(choice), dtype=bool)
    k = per_mount(tables.k, choice) * factor[..., None]
    for i in range(len(choice)):
        elements = list(model.elements)
        curves = {}
        for j, s in enumerate(layout.mount_elements):
            elements[s] = replace(
                elements[s], stiffness=k[i, j, :3], rotational_stiffness=k[i, j, 3:]
            )
            curve = tables.curves.get((j, int(choice[i, j])))
            if curve is not None:
                curves[s] = _ScaledCurve(curve, factor[i, j])
        try:
            point = operating_point(replace(model, elements=tuple(elements)), curves)
        except (UnderSupportedError, np.linalg.LinAlgError, FloatingPointError):
            continue
        delta[i], solved[i] = point.static.coordinates, True
    return delta, solved
