"""Mount inclination: the rotation of a mount's local axes about an axis, and its inverse use.

A mount tilted by θ about a unit axis a has local axes R(θ) = R₀ Rot(a, θ)ᵀ: each local axis
(a row of R₀, in global coordinates) is turned by Rodrigues' rotation
Rot(a, θ) = cos θ E + sin θ [a]× + (1 − cos θ) a aᵀ.
"""

from __future__ import annotations

import numpy as np

from .elements import skew

__all__ = [
    "roll_coupling",
    "roll_motion",
    "rotation_about",
    "tilted_axes",
    "translational_rows",
]


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix Rot(a, θ) turning vectors by `angle` about `axis` (right-hand rule).

    Parameters
    ----------
    axis : numpy.ndarray
        Axis of rotation, shape (3,), non-zero [-].
    angle : float
        θ [rad].

    Returns
    -------
    numpy.ndarray
        Shape (3, 3), orthonormal, determinant 1.
    """
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    c, s = np.cos(angle), np.sin(angle)
    return c * np.eye(3) + s * skew(a) + (1.0 - c) * np.outer(a, a)


def tilted_axes(axes: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Local axes of a mount tilted by `angle` about `axis`: R₀ Rot(a, θ)ᵀ.

    Parameters
    ----------
    axes : numpy.ndarray
        R₀, rows = local x, y, z in global coordinates, shape (3, 3) [-].
    axis : numpy.ndarray
        Tilt axis in global coordinates [-].
    angle : float
        Tilt angle [rad].

    Returns
    -------
    numpy.ndarray
        Shape (3, 3), rows the turned local axes.
    """
    return np.asarray(axes, dtype=float) @ rotation_about(axis, angle).T


def roll_motion(model, torque_axis: np.ndarray) -> np.ndarray:
    """Rigid rotation of the whole machine about its torque-roll axis, on the kept coordinates.

    The TRA has direction t = I⁻¹a / |I⁻¹a| through the centre of gravity G (about G, the
    inertia of all bodies; :func:`mountopt.dynamics.decoupling.torque_roll_axis`); body i then
    moves by u_i = t × (C_i − G) and turns by t.

    Parameters
    ----------
    model : Model
        The model.
    torque_axis : numpy.ndarray
        Axis a of the driving torque [-].

    Returns
    -------
    numpy.ndarray
        ψ, shape (n,) [m/rad, -].
    """
    from .decoupling import torque_roll_axis

    direction, centre = torque_roll_axis(model, torque_axis)
    full = np.zeros(6 * len(model.bodies))
    for i, body in enumerate(model.bodies):
        full[6 * i : 6 * i + 3] = np.cross(direction, body.cog - centre)
        full[6 * i + 3 : 6 * i + 6] = direction
    return full[model.kept]


def translational_rows(model) -> np.ndarray:
    """Indices of the kept translational coordinates (x, y, z of every body)."""
    return np.flatnonzero(model.kept % 6 < 3)


def roll_coupling(
    stiffness: np.ndarray, mass: np.ndarray, psi: np.ndarray, rows: np.ndarray, kind: str
) -> float:
    """How far the suspension is from decoupling roll about the TRA (0 when decoupled).

    - ``"focal"`` (focalisation: the elastic centre on the TRA): turning about the TRA
      produces no net force, (Cψ)_T = 0 on the translational coordinates T;
      value ‖(Cψ)_T‖² / (ψᵀCψ · tr C_TT).
    - ``"roll"`` (the TRA roll is a mode): Cψ = λMψ with λ = ψᵀCψ / ψᵀMψ; value
      rᵀM⁻¹r / (λ² ψᵀMψ), r = Cψ − λMψ, the squared relative residual of the eigen-equation.

    Parameters
    ----------
    stiffness, mass : numpy.ndarray
        C and M on the kept coordinates, (n, n).
    psi : numpy.ndarray
        TRA roll motion (:func:`roll_motion`), (n,).
    rows : numpy.ndarray
        Translational coordinates (:func:`translational_rows`).
    kind : {"focal", "roll"}
        Which condition.

    Returns
    -------
    float
        Dimensionless, ≥ 0.
    """
    c_psi = stiffness @ psi
    energy = float(psi @ c_psi)
    if kind == "focal":
        force = c_psi[rows]
        return float(force @ force / (energy * np.trace(stiffness[np.ix_(rows, rows)])))
    if kind == "roll":
        m_psi = mass @ psi
        lam = energy / float(psi @ m_psi)
        r = c_psi - lam * m_psi
        return float(r @ np.linalg.solve(mass, r) / (lam**2 * float(psi @ m_psi)))
    raise ValueError(f"kind must be 'focal' or 'roll', got {kind!r}")
