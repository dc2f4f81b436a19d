"""Undamped and exact damped (complex, state-space) modes.

Undamped: C φ = ω² M φ, mass-normalised, ascending (the paper's eigenvalue is λ = 1/ω², eq. 32).

Damped, exact for non-proportional damping (eq. 2–27): with ψ = (δ̇, δ),
A = [[0, M], [M, B]], D = [[−M, 0], [0, C]] and A ψ̇ + D ψ = (0, F) (eq. 3–5), the eigenpairs
(λ_r A + D) φ_r = 0 have modal constants a_r = φ_rᵀ A φ_r (plain transpose; the diagonal of
G in eq. 26) and λ_r = −H_rr / G_rr (eq. 27).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = [
    "DampedModes",
    "UndampedModes",
    "damped_modes",
    "kinetic_energy_shares",
    "match_to_damped",
    "modal_assurance",
    "overdamped_partners",
    "state_matrices",
    "undamped_modes",
]


@dataclass(frozen=True)
class UndampedModes:
    """Undamped natural frequencies and mass-normalised mode shapes.

    Attributes
    ----------
    omega : numpy.ndarray
        Natural angular frequencies, ascending, shape (n,) [rad/s].
    shapes : numpy.ndarray
        Mode shapes as columns, φᵀ M φ = E, shape (n, n); the largest entry of each is positive.
    """

    omega: np.ndarray
    shapes: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """Natural frequencies ω/2π [Hz]."""
        return self.omega / (2.0 * np.pi)

    @property
    def eigenvalue_paper(self) -> np.ndarray:
        """The paper's eigenvalue λ = 1/ω² [s²] (eq. 32–33); inf for a zero frequency."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.omega**2


def _normalise_sign(vectors: np.ndarray) -> np.ndarray:
    idx = np.argmax(np.abs(vectors), axis=0)
    signs = np.sign(vectors[idx, np.arange(vectors.shape[1])])
    signs[signs == 0] = 1.0
    return vectors * signs


def undamped_modes(mass: np.ndarray, stiffness: np.ndarray) -> UndampedModes:
    """Solve C φ = ω² M φ.

    Parameters
    ----------
    mass : numpy.ndarray
        Mass matrix M, symmetric positive definite, shape (n, n).
    stiffness : numpy.ndarray
        Stiffness matrix C, symmetric positive semi-definite, shape (n, n).

    Returns
    -------
    UndampedModes
        Ascending frequencies; eigenvalues below round-off are reported as 0 rad/s.
    """
    eigenvalues, shapes = scipy.linalg.eigh(stiffness, mass)
    eigenvalues = np.where(eigenvalues > 0.0, eigenvalues, 0.0)
    return UndampedModes(omega=np.sqrt(eigenvalues), shapes=_normalise_sign(shapes))


def state_matrices(
    mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The reduced mass and stiffness matrices A and D of eq. (4) and (5).

    Returns
    -------
    tuple of numpy.ndarray
        A = [[0, M], [M, B]] and D = [[−M, 0], [0, C]], each shape (2n, 2n).
    """
    n = mass.shape[0]
    zero = np.zeros((n, n))
    a = np.block([[zero, mass], [mass, damping]])
    d = np.block([[-mass, zero], [zero, stiffness]])
    return a, d


@dataclass(frozen=True)
class DampedModes:
    """Complex modes of the state-space form (eq. 2–27).

    Attributes
    ----------
    eigenvalues : numpy.ndarray
        λ_r, shape (2n,) [rad/s], complex.
    vectors : numpy.ndarray
        φ_r = (λ_r u_r, u_r) as columns, shape (2n, 2n), complex.
    modal_constants : numpy.ndarray
        a_r = φ_rᵀ A φ_r, shape (2n,), complex.
    """

    eigenvalues: np.ndarray
    vectors: np.ndarray
    modal_constants: np.ndarray

    @property
    def displacement_vectors(self) -> np.ndarray:
        """Displacement part u_r of each φ_r, shape (n, 2n)."""
        return self.vectors[self.vectors.shape[0] // 2 :]

    def orthogonality_defect(self, mass: np.ndarray, damping: np.ndarray) -> float:
        """Largest scaled off-diagonal entry of G = Φᵀ A Φ [-]; 0 for exact modes.

        The modal sum of eq. (28) is exact for any invertible Φ of eigenvectors only when G is
        diagonal: in general (iΩA + D)⁻¹ = Φ (iΩ − Λ)⁻¹ G⁻¹ Φᵀ, and eq. (28) replaces G⁻¹ by
        diag(G)⁻¹. Eigenvectors of distinct eigenvalues of the symmetric pencil are
        A-orthogonal (eq. 26), but within a repeated eigenvalue the solver returns any basis
        of the eigenspace, and near one it returns vectors accurate only to ε / gap: G is then
        not diagonal and the sum can be wrong by far more than round-off (80 % and more for a
        single element at the centre of gravity with C = κM and B = βM, whose six damped
        poles coincide). Returns max_{r≠s} |G_rs| / √(|G_rr| |G_ss|) (inf if a G_rr is 0).

        Parameters
        ----------
        mass, damping : numpy.ndarray
            M and B, shape (n, n).
        """
        n = mass.shape[0]
        lam, u = self.eigenvalues, self.displacement_vectors
        # Φᵀ A Φ, φ_r = (λ_r u_r, u_r), A = [[0, M], [M, B]]: (λ_r + λ_s) u_rᵀMu_s + u_rᵀBu_s
        gram = (lam[:, None] + lam[None, :]) * (u.T @ mass @ u) + u.T @ damping @ u
        diagonal = np.abs(np.diag(gram))
        if n == 0:
            return 0.0
        if np.any(diagonal == 0.0):
            return float("inf")
        scaled = np.abs(gram) / np.sqrt(np.outer(diagonal, diagonal))
        np.fill_diagonal(scaled, 0.0)
        return float(scaled.max())

    def is_defective(
        self, mass: np.ndarray, damping: np.ndarray, rtol: float = 1e-8, orthogonality: float = 1e-7
    ) -> bool:
        """True when the modal sum of eq. (28) cannot be trusted for these modes.

        Three tests. (1) Some modal constant a_r nearly vanishes: for a well-separated mode,
        |a_r| = |2λ_r u_rᵀMu_r + u_rᵀBu_r| is of the order of (|λ_r| ‖M‖ + ‖B‖) ‖u_r‖²; a
        (nearly) defective state matrix, e.g. a critically damped mode, drives it to zero.
        (2) Two close roots have (nearly) parallel eigenvectors (a split double root).
        (3) The eigenvectors are not A-orthogonal to ``orthogonality``
        (:meth:`orthogonality_defect`): repeated or nearly repeated poles, where the sum uses
        the wrong modal constants. Callers then solve directly.

        Parameters
        ----------
        mass, damping : numpy.ndarray
            M and B, shape (n, n).
        rtol : float
            Relative threshold of the modal constants [-].
        orthogonality : float
            Largest scaled off-diagonal of Φᵀ A Φ accepted [-]. Well-separated modes give
            1e-15–1e-12 (the tests' random models); the error of the modal sum is of the
            order of this defect times the ratio of neighbouring modal terms, so 1e-7 keeps
            it far below the tests' 1e-6 agreement while flagging every coincident pole.
        """
        u = self.displacement_vectors
        scale = np.abs(self.eigenvalues) * np.linalg.norm(mass, 2) + np.linalg.norm(damping, 2)
        reference = scale * np.sum(np.abs(u) ** 2, axis=0)
        if np.any(np.abs(self.modal_constants) < rtol * reference):
            return True
        if self._parallel_close_pair():
            return True
        return not self.orthogonality_defect(mass, damping) <= orthogonality

    def _parallel_close_pair(self) -> bool:
        """Near a double root with a single eigenvector, round-off splits the root into two
        close ones whose eigenvectors are (nearly) parallel: their G_rs and G_rr are then both
        of order √ε and the orthogonality test alone can miss it."""
        lam = self.eigenvalues
        vectors = self.vectors / np.linalg.norm(self.vectors, axis=0)
        close = np.abs(lam[:, None] - lam[None, :]) <= 1e-6 * np.maximum(np.abs(lam), 1e-300)
        np.fill_diagonal(close, False)
        if not close.any():
            return False
        i, j = np.nonzero(np.triu(close))
        cosine = np.abs(np.einsum("ki,ki->i", vectors[:, i].conj(), vectors[:, j]))
        return bool(np.any(cosine > 1 - 1e-6))

    @property
    def natural_omega(self) -> np.ndarray:
        """|λ_r| [rad/s]."""
        return np.abs(self.eigenvalues)

    @property
    def damping_ratio(self) -> np.ndarray:
        """ζ_r = −Re λ_r / |λ_r| [-]."""
        mag = np.abs(self.eigenvalues)
        return np.divide(-self.eigenvalues.real, mag, out=np.zeros_like(mag), where=mag > 0.0)

    def oscillating(self, rtol: float = 1e-9) -> np.ndarray:
        """Indices of one eigenvalue of each complex pair (Im λ > 0), ascending by |λ|."""
        lam = self.eigenvalues
        idx = np.flatnonzero(lam.imag > rtol * np.maximum(np.abs(lam), 1e-300))
        return idx[np.argsort(np.abs(lam[idx]), kind="stable")]

    def overdamped(self, rtol: float = 1e-9) -> np.ndarray:
        """Indices of real eigenvalues (overdamped or rigid-body motion), ascending by |λ|."""
        lam = self.eigenvalues
        idx = np.flatnonzero(np.abs(lam.imag) <= rtol * np.maximum(np.abs(lam), 1e-300))
        return idx[np.argsort(np.abs(lam[idx]), kind="stable")]


def damped_modes(
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    hysteretic: np.ndarray | None = None,
) -> DampedModes:
    """Exact complex modes for non-proportional viscous damping (eq. 18–27).

    The eigenproblem (λ A + D) φ = 0 is solved as the standard eigenproblem of the state
    matrix −A⁻¹D = [[−M⁻¹B, −M⁻¹C], [E, 0]] (eq. 18–19), then each φ_r is scaled by its modal
    constant a_r = φ_rᵀ A φ_r = 2λ_r u_rᵀ M u_r + u_rᵀ B u_r.

    Parameters
    ----------
    mass, damping, stiffness : numpy.ndarray
        M, B, C, each shape (n, n).
    hysteretic : numpy.ndarray, optional
        H, the imaginary part of a complex stiffness C + iH (loss factors). The eigenvalues are
        then those of the complex-stiffness system, and the modal sum (eq. 28) remains exact for
        frequency responses.

    Returns
    -------
    DampedModes
        2n eigenpairs, unsorted (as the solver returns them).
    """
    n = mass.shape[0]
    stiff = (
        stiffness if hysteretic is None or not np.any(hysteretic) else (stiffness + 1j * hysteretic)
    )
    factor = scipy.linalg.cho_factor(mass)
    state = np.zeros((2 * n, 2 * n), dtype=np.result_type(stiff, float))
    state[:n, :n] = -scipy.linalg.cho_solve(factor, damping)
    state[:n, n:] = -scipy.linalg.cho_solve(factor, stiff)
    state[n:, :n] = np.eye(n)
    eigenvalues, vectors = np.linalg.eig(state)
    u = vectors[n:]
    # a_r = φ_rᵀ A φ_r with φ_r = (λ_r u_r, u_r)  (eq. 26, G = μᵀ A μ)
    modal_constants = 2.0 * eigenvalues * np.einsum("ir,ij,jr->r", u, mass, u) + np.einsum(
        "ir,ij,jr->r", u, damping, u
    )
    return DampedModes(eigenvalues, vectors, modal_constants)


def kinetic_energy_shares(mass: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Share of each mode's kinetic energy in each coordinate.

    E_jr = φ_jr (M φ_r)_j / (φ_rᵀ M φ_r); each column sums to 1.

    Parameters
    ----------
    mass : numpy.ndarray
        M, shape (n, n).
    shapes : numpy.ndarray
        Real mode shapes as columns, shape (n, m).

    Returns
    -------
    numpy.ndarray
        Shape (n, m) [-].
    """
    weighted = shapes * (mass @ shapes)
    return weighted / weighted.sum(axis=0)


PARTNER_MAC = 0.99  # two real roots are one overdamped mode when their shapes agree this well


def modal_assurance(mass: np.ndarray, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Modal assurance criterion in the mass metric between two sets of (complex) shapes.

    MAC_ij = |a_iᴴ M b_j|² / ((a_iᴴ M a_i)(b_jᴴ M b_j)), 1 for parallel shapes, 0 for
    M-orthogonal ones; a complex scale of either shape does not change it.

    Parameters
    ----------
    mass : numpy.ndarray
        M, shape (n, n).
    first, second : numpy.ndarray
        Shapes as columns, (n, p) and (n, q), real or complex.

    Returns
    -------
    numpy.ndarray
        (p, q) [-], each in [0, 1].
    """
    a = np.asarray(first)
    b = np.asarray(second)
    cross = a.conj().T @ mass @ b
    norm_a = np.real(np.einsum("ip,ij,jp->p", a.conj(), mass, a))
    norm_b = np.real(np.einsum("iq,ij,jq->q", b.conj(), mass, b))
    scale = np.outer(norm_a, norm_b)
    return np.divide(np.abs(cross) ** 2, scale, out=np.zeros(scale.shape), where=scale > 0.0)


def overdamped_partners(
    modes: DampedModes, mass: np.ndarray, min_mac: float = PARTNER_MAC, rtol: float = 1e-9
) -> dict[int, int]:
    """Real roots proven to be the two roots of one overdamped mode.

    DESIGN §5 lists every real root on its own; an overdamped mode of a single coordinate (or
    of a proportionally damped system) has two real roots λ₁, λ₂ < 0 with one displacement
    shape, and as a pair √(λ₁λ₂) is its undamped natural frequency and −(λ₁ + λ₂)/(2√(λ₁λ₂))
    its damping ratio. Two roots are partners when their displacement shapes agree to
    MAC ≥ ``min_mac`` in the mass metric, each is the only such root for the other, and
    neither is a free motion (λ = 0). Roots of different shapes are never paired.

    Parameters
    ----------
    modes : DampedModes
        The complex modes.
    mass : numpy.ndarray
        M, shape (n, n).
    min_mac : float
        Shape agreement required [-].

    Returns
    -------
    dict
        Eigenvalue index → its partner's eigenvalue index (both directions).
    """
    idx = [int(i) for i in modes.overdamped(rtol) if modes.eigenvalues[i].real < 0.0]
    if len(idx) < 2:
        return {}
    mac = modal_assurance(mass, *(modes.displacement_vectors[:, idx],) * 2)
    np.fill_diagonal(mac, 0.0)
    close = mac >= min_mac
    partners: dict[int, int] = {}
    for a in range(len(idx)):
        (candidates,) = np.nonzero(close[a])
        if len(candidates) == 1 and np.count_nonzero(close[candidates[0]]) == 1:
            partners[idx[a]] = idx[int(candidates[0])]
    return partners


def match_to_damped(
    mass: np.ndarray, undamped_shapes: np.ndarray, damped_shapes: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Match each undamped mode to one damped mode by shape, one-to-one.

    The matching maximises the sum of the mass-metric MAC (:func:`modal_assurance`) over all
    matched pairs (a linear assignment problem, solved exactly by
    :func:`scipy.optimize.linear_sum_assignment`); no damped mode is used twice.

    Parameters
    ----------
    mass : numpy.ndarray
        M, shape (n, n).
    undamped_shapes : numpy.ndarray
        Real shapes as columns, (n, p).
    damped_shapes : numpy.ndarray
        Displacement parts of the damped modes as columns, (n, q), q ≥ p, complex.

    Returns
    -------
    tuple of numpy.ndarray
        Per undamped mode, the column of its damped mode (p,) and their MAC (p,) [-].
    """
    from scipy.optimize import linear_sum_assignment

    mac = modal_assurance(mass, undamped_shapes, damped_shapes)
    if mac.shape[1] < mac.shape[0]:
        raise ValueError("fewer damped modes than undamped modes to match")
    rows, cols = linear_sum_assignment(mac, maximize=True)
    match = np.empty(mac.shape[0], dtype=int)
    match[rows] = cols
    return match, mac[np.arange(mac.shape[0]), match]
