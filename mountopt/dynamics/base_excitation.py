"""Passive isolation: the floor moves and the mounts pass its motion to the machine.

With floor displacement u_f,s at mount s (the same vector at every mount for a rigid floor,
delayed per mount for a travelling wave), each mount's deformation is
e_s = R_s (u_i(P_s) − u_f,s), so the equation of motion (eq. 1) gains the load
F(Ω) = Σ_s G_sᵀ Z_s(Ω) R_s u_f,s with Z_s = diag(k_s (1 + iη_s) + iΩ b_s), G_s the mount's
translational Jacobian. The machine's response is δ(Ω) = H(Ω) F(Ω) with the same receptance as
for active isolation, so the two are reciprocal: the motion at P along d per unit floor motion
along e equals the force passed to a rigid floor along e per unit force at P along d.
"""

from __future__ import annotations

import numpy as np

from .assembly import Model, SystemMatrices
from .response import solve_verified

__all__ = ["floor_load", "floor_response", "mount_phase_lags"]


def mount_phase_lags(
    model: Model, wave_direction: np.ndarray | None, wave_speed: float | None
) -> np.ndarray:
    """Travel time of a floor wave to each mount, τ_s = (P_s · n) / c [s] (0 without a wave).

    n is the wave's horizontal direction of travel (the problem loader refuses a direction
    with a vertical component); it is normalised here.
    """
    positions = np.array([e.position for e in model.mounts]).reshape(-1, 3)
    if wave_direction is None or wave_speed is None:
        return np.zeros(len(positions))
    n = np.asarray(wave_direction, dtype=float)
    return positions @ (n / np.linalg.norm(n)) / wave_speed


def floor_load(
    model: Model,
    direction: np.ndarray,
    omega: np.ndarray,
    delays: np.ndarray | None = None,
    mount_stiffness: np.ndarray | None = None,
    mount_damping: np.ndarray | None = None,
) -> np.ndarray:
    """Generalised load of a unit floor displacement along ``direction``.

    Parameters
    ----------
    model : Model
        The model.
    direction : numpy.ndarray
        Unit direction of the floor motion [-].
    omega : numpy.ndarray
        Angular frequencies, (nf,) [rad/s].
    delays : numpy.ndarray, optional
        Per mount, the travel time τ_s of the floor motion [s]: u_f,s = d · exp(−iΩτ_s).
    mount_stiffness, mount_damping : numpy.ndarray, optional
        Per mount and frequency, local complex stiffness k(1 + iη) [N/m] and damping [N s/m],
        (nf, n_mounts, 3), for frequency-dependent mounts; default: the elements' values.

    Returns
    -------
    numpy.ndarray
        F(Ω) per unit floor displacement, (nf, n) [N/m, N m/m], complex.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    mount_index = [s for s, e in enumerate(model.elements) if e.is_mount]
    mounts = [model.elements[s] for s in mount_index]
    jac = model.element_jacobians[mount_index, :3]  # (m, 3, n)
    axes = np.array([e.axes for e in mounts]).reshape(-1, 3, 3)
    if mount_stiffness is None:
        k = np.array([e.stiffness * (1 + 1j * e.loss_factor) for e in mounts])[None]
    else:
        k = mount_stiffness
    b = np.array([e.damping for e in mounts])[None] if mount_damping is None else mount_damping
    z = k + 1j * omega[:, None, None] * b  # (nf, m, 3)
    delays = np.zeros(len(mounts)) if delays is None else np.asarray(delays, dtype=float)
    phase = np.exp(-1j * omega[:, None] * delays[None, :])  # (nf, m)
    local = np.einsum("sab,b->sa", axes, np.asarray(direction, dtype=float))  # R_s d
    return np.einsum("sai,fsa,sa,fs->fi", jac, z, local, phase)


def floor_response(
    model: Model,
    matrices: SystemMatrices,
    direction: np.ndarray,
    omega: np.ndarray,
    delays: np.ndarray | None = None,
) -> np.ndarray:
    """Machine coordinates δ(Ω) per unit floor displacement (direct solve per frequency).

    Returns
    -------
    numpy.ndarray
        (nf, n) [m/m, rad/m], complex.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    load = floor_load(model, direction, omega, delays)
    z = (
        (matrices.stiffness + 1j * matrices.hysteretic)[None]
        - omega[:, None, None] ** 2 * (matrices.mass[None])
        + 1j * omega[:, None, None] * matrices.damping[None]
    )
    return solve_verified(z, load)
