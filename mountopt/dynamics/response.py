"""Harmonic responses: receptance, point motion, forces through elements.

The receptance H(Ω) = (C + iH − Ω²M + iΩB)⁻¹ is computed either by a direct solve per
frequency or by the modal sum of eq. (28), the lower right block of
(iΩA + D)⁻¹ = Σ_r φ_r φ_rᵀ / (a_r (iΩ − λ_r)). Both must agree to round-off.
"""

from __future__ import annotations

import numpy as np

from .assembly import Model, SystemMatrices
from .elements import ElasticElement
from .modes import DampedModes

__all__ = [
    "BACKWARD_ERROR_LIMIT",
    "UnverifiedSolveError",
    "element_deformation",
    "element_force",
    "receptance_direct",
    "receptance_modal",
    "response_direct",
    "response_modal",
    "solve_verified",
]

BACKWARD_ERROR_LIMIT = 64.0
"""Backward error accepted of a direct solve, in units of n ε [-].

LU with partial pivoting gives ‖Z δ − F‖ ≤ c n ε (‖Z‖ ‖δ‖ + ‖F‖) with c of order 1 in practice
(growth factors of dense, diagonally dominant-ish dynamic stiffness matrices are small); 64
leaves room for the n-term sums of the residual itself."""


class UnverifiedSolveError(ValueError):
    """A direct solve whose residual fails its backward-error check (not returned)."""


def solve_verified(z: np.ndarray, load: np.ndarray) -> np.ndarray:
    """δ(Ω) = Z(Ω)⁻¹ F(Ω) for a stack of frequencies, with its backward error checked.

    The answer is verified, not assumed: the residual r = Z δ − F must satisfy
    ‖r‖ ≤ :data:`BACKWARD_ERROR_LIMIT` · n ε (‖Z‖ ‖δ‖ + ‖F‖) at every frequency (Frobenius
    norms), i.e. δ is the exact solution of a problem within round-off of the one posed. The
    forward error may still be κ(Z) times that near an undamped resonance; that is the
    conditioning of the physics, not of the method.

    Parameters
    ----------
    z : numpy.ndarray
        Dynamic stiffness per frequency, shape (nf, n, n), complex.
    load : numpy.ndarray
        F, shape (n,) or (nf, n).

    Returns
    -------
    numpy.ndarray
        δ, shape (nf, n), complex.

    Raises
    ------
    UnverifiedSolveError
        When the residual check fails at some frequency.
    """
    rhs = np.broadcast_to(np.asarray(load, dtype=complex), z.shape[:-1])
    delta = np.linalg.solve(z, rhs[..., None])[..., 0]
    residual = np.linalg.norm(np.einsum("fij,fj->fi", z, delta) - rhs, axis=-1)
    size = np.linalg.norm(z, axis=(-2, -1)) * np.linalg.norm(delta, axis=-1)
    size = size + np.linalg.norm(rhs, axis=-1)
    limit = BACKWARD_ERROR_LIMIT * z.shape[-1] * np.finfo(float).eps * size
    bad = ~(residual <= limit)
    if np.any(bad):
        worst = int(np.argmax(np.where(bad, residual / np.maximum(size, 1e-300), -1.0)))
        raise UnverifiedSolveError(
            f"the direct solve of the dynamic stiffness failed its residual check at "
            f"frequency {worst + 1} of {len(z)} (backward error "
            f"{residual[worst] / max(size[worst], 1e-300):.2g}): the matrices are singular to "
            "double precision there; check for stiffnesses or masses too far apart"
        )
    return delta


def receptance_direct(matrices: SystemMatrices, omega: np.ndarray) -> np.ndarray:
    """Receptance by a direct solve at each frequency.

    Parameters
    ----------
    matrices : SystemMatrices
        M, C, B, H.
    omega : numpy.ndarray
        Angular frequencies Ω, shape (nf,) [rad/s].

    Returns
    -------
    numpy.ndarray
        H(Ω), shape (nf, n, n) [m/N].
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    z = _dynamic_stiffness_stack(matrices, omega)
    eye = np.broadcast_to(np.eye(matrices.mass.shape[0], dtype=complex), z.shape)
    return np.linalg.solve(z, eye)


def _dynamic_stiffness_stack(matrices: SystemMatrices, omega: np.ndarray) -> np.ndarray:
    w = omega[:, None, None]
    return (
        (matrices.stiffness + 1j * matrices.hysteretic)[None]
        - w**2 * matrices.mass[None]
        + 1j * w * matrices.damping[None]
    )


def response_direct(matrices: SystemMatrices, load: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Complex coordinate amplitudes δ(Ω) = H(Ω) F by a direct solve per frequency, verified.

    The fallback of the modal sum when it cannot be trusted
    (:meth:`~mountopt.dynamics.modes.DampedModes.is_defective`); its residual is checked by
    :func:`solve_verified`.

    Parameters
    ----------
    matrices : SystemMatrices
        M, C, B, H.
    load : numpy.ndarray
        Generalised force amplitude F, shape (n,) [N, N m].
    omega : numpy.ndarray
        Angular frequencies, shape (nf,) [rad/s].

    Returns
    -------
    numpy.ndarray
        Shape (nf, n) [m, rad].

    Raises
    ------
    UnverifiedSolveError
        When the residual check fails.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    return solve_verified(_dynamic_stiffness_stack(matrices, omega), load)


def receptance_modal(modes: DampedModes, omega: np.ndarray) -> np.ndarray:
    """Receptance by the modal sum of eq. (28).

    H(Ω) = Σ_r u_r u_rᵀ / (a_r (iΩ − λ_r)), u_r the displacement part of φ_r.

    Parameters
    ----------
    modes : DampedModes
        All 2n complex modes.
    omega : numpy.ndarray
        Angular frequencies, shape (nf,) [rad/s].

    Returns
    -------
    numpy.ndarray
        Shape (nf, n, n) [m/N].
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    u = modes.displacement_vectors
    weights = 1.0 / (modes.modal_constants[None, :] * (1j * omega[:, None] - modes.eigenvalues))
    return np.einsum("ir,fr,jr->fij", u, weights, u)


def response_modal(
    modes: DampedModes,
    load: np.ndarray,
    omega: np.ndarray,
    output: np.ndarray | None = None,
) -> np.ndarray:
    """Complex amplitudes δ(Ω) = H(Ω) F by the modal sum of eq. (28).

    Parameters
    ----------
    modes : DampedModes
        All 2n complex modes.
    load : numpy.ndarray
        Generalised force amplitude F, shape (n,) [N, N m].
    omega : numpy.ndarray
        Angular frequencies, shape (nf,) [rad/s].
    output : numpy.ndarray, optional
        Linear map from the coordinates to the wanted outputs, shape (k, n), for example
        stacked point Jacobians (eq. 30). Projecting the modes first makes the sum cost
        O(nf · 2n · k) instead of O(nf · 2n · n).

    Returns
    -------
    numpy.ndarray
        Shape (nf, n), or (nf, k) with ``output`` [m, rad].
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    u = modes.displacement_vectors
    participation = (u.T @ np.asarray(load, dtype=complex)) / modes.modal_constants
    projected = u if output is None else output @ u
    residues = participation[:, None] * projected.T  # (2n, k): u_r u_rᵀF / a_r, projected
    # 1/(iΩ − λ_r) in real arithmetic: numpy's complex division is several times slower.
    real = -modes.eigenvalues.real
    imag = omega[:, None] - modes.eigenvalues.imag
    scale = 1.0 / (imag * imag + real * real)
    w_real = real * scale
    w_imag = -imag * scale
    r_real, r_imag = residues.real.copy(), residues.imag.copy()
    result = np.empty((len(omega), residues.shape[1]), dtype=complex)
    result.real = w_real @ r_real - w_imag @ r_imag
    result.imag = w_real @ r_imag + w_imag @ r_real
    return result


def element_deformation(
    model: Model, element: ElasticElement, coordinates: np.ndarray
) -> np.ndarray:
    """Translational deformation e_s = G_s δ along the element's local axes.

    Parameters
    ----------
    model : Model
        The model.
    element : ElasticElement
        The element.
    coordinates : numpy.ndarray
        δ, shape (..., n) [m, rad], real or complex.

    Returns
    -------
    numpy.ndarray
        Shape (..., 3) [m].
    """
    return coordinates @ model.element_jacobian(element)[:3].T


def element_force(
    model: Model, element: ElasticElement, coordinates: np.ndarray, omega: np.ndarray | float
) -> np.ndarray:
    """Force the element passes to its second end (the floor for a mount), global axes.

    f_s(Ω) = R_sᵀ (k_s (1 + iη_s) + iΩ b_s) e_s(Ω) (DESIGN §2); its vertical component is the
    numerator of the paper's transfer coefficient K_py (eq. 31).

    Parameters
    ----------
    model : Model
        The model.
    element : ElasticElement
        The element.
    coordinates : numpy.ndarray
        δ(Ω), shape (nf, n) [m, rad], complex.
    omega : numpy.ndarray or float
        Angular frequencies matching the rows of ``coordinates`` [rad/s]; 0 for a static state.

    Returns
    -------
    numpy.ndarray
        Shape (nf, 3) [N], complex.
    """
    deformation = element_deformation(model, element, coordinates)
    omega = np.asarray(omega, dtype=float)
    local_stiffness = element.stiffness * (1.0 + 1j * element.loss_factor)
    dynamic = local_stiffness + 1j * omega[..., None] * element.damping
    return (dynamic * deformation) @ element.axes
