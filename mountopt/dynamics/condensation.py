"""Undamped modes of models whose joints are far stiffer than the mounts, without the floor.

An eigen-solver returns ω² with an absolute error of about ε ω²_max: a 10 g sensor on
10¹² N/m joints puts ω_max near 10⁸ rad/s, and the machine's 3.7 Hz modes then carry an
error of 0.3 % (ε ω²_max / ω² ≈ 10⁻²). The joints are condensed here instead.

Coordinates. T (n × m, orthonormal) spans the motions that leave every joint undeformed
(C_J T = 0, :func:`mountopt.dynamics.support.joint_motions`: the rigid motions of each group
of joined bodies and any mechanism of its joints); S (n × (n − m)) spans its M-orthogonal
complement (Tᵀ M S = 0), so that with q = 0 the motions left are the joints' own modes: a
Euclidean complement would mix the heavy bodies into a 10 g sensor's joint modes and make
them look 10⁸ times softer. The stiffness C = C_M + C_J (mounts, joints) is then, with no
rounding of the large joint terms into the small ones,

    K_tt = Tᵀ C_M T,  K_ts = Tᵀ C_M S,  K_ss = Sᵀ (C_M + C_J) S,

because C_J T = 0 exactly (it is dropped, not computed: computing Tᵀ C_J T would reintroduce
ε ‖C_J‖). Static (Guyan) condensation moves to δ = Ψ q + S p with Ψ = T − S K_ss⁻¹ K_st, in
which the stiffness is block diagonal, diag(K_r, K_ss), K_r = K_tt − K_ts K_ss⁻¹ K_st. This
is an invertible change of coordinates, not an approximation. The mass becomes
[[M_r, M_rs], [M_sr, M_ss]] (M_r = ΨᵀMΨ, M_rs = ΨᵀMS, M_ss = SᵀMS) and the eigenproblem
C φ = λ M φ reads, eliminating p = λ (K_ss − λ M_ss)⁻¹ M_sr q exactly,

    K_r q = λ [M_r + λ M_rs (K_ss − λ M_ss)⁻¹ M_sr] q.

What is exact and what is not:

- **Guyan alone** (drop the bracket's second term) is the classical static condensation: exact
  for statics, an *approximation* for the modes (a Rayleigh–Ritz bound from above). With S
  M-orthogonal to T, M_rs = −(K_ss⁻¹ K_st)ᵀ M_ss is of order k_M / k_J and the error is of
  order λ / μ_min · (k_M / k_J) (μ_min the lowest eigenvalue of (K_ss, M_ss), the joints' own
  modes): 6e-11 on a skid with 10⁹ N/m joints. It is only the start here.
- **The iteration** λ_{k+1} = r-th eigenvalue of (K_r, M(λ_k)) solves the equation above,
  which is the full eigenproblem rewritten: its fixed point is an exact eigenpair of the
  written model (not of a rigid-joint one), to the round-off of matrices of mount size. It
  contracts by about λ / μ_min per step; it is used for mode r only when
  λ_r ≤ :data:`CONTRACTION` · μ_min, and iterated until the change is below 1e-14
  (relative). Modes that fail that test (joints not stiff relative to the mounts, or the
  joints' own modes) keep the full solver's values, which are accurate then.
- Merging the jointed bodies into one rigid body is the limit k_J → ∞: a different model,
  which the condensed modes approach as k_M / k_J (the tests compare with it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from .assembly import Model, SystemMatrices, assemble
from .modes import UndampedModes, _normalise_sign
from .support import joint_motions, undamped_modes_with_free

__all__ = [
    "CONTRACTION",
    "CondensedJoints",
    "condense_joints",
    "refine_low_modes",
    "undamped_modes_condensed",
]

#: Largest λ_r / μ_min for which mode r is refined: the fixed point contracts by about this
#: ratio per step, so 1e-3 reaches 1e-14 in five steps [-].
CONTRACTION = 1e-3
#: Relative change of λ at which the iteration stops [-].
TOLERANCE = 1e-14
MAX_ITERATIONS = 30
#: The condensation is skipped when the full solver's floor ε ω²_max on the lowest non-zero
#: ω² is below this fraction of it (relative error of ω below half of that) [-].
FLOOR_SKIP = 1e-12


@dataclass(frozen=True)
class CondensedJoints:
    """The model in the coordinates δ = Ψ q + S p of the module notes.

    Attributes
    ----------
    psi, complement : numpy.ndarray
        Ψ (n, m) and S (n, n − m).
    k_r, k_ss : numpy.ndarray
        Condensed stiffness (m, m) and the joints' stiffness on S (n − m, n − m) [N/m].
    m_r, m_rs, m_ss : numpy.ndarray
        Mass blocks (m, m), (m, n − m), (n − m, n − m) [kg].
    joint_lambda : float
        μ_min, the lowest eigenvalue of (K_ss, M_ss) [rad²/s²]; inf without joints.
    """

    psi: np.ndarray
    complement: np.ndarray
    k_r: np.ndarray
    k_ss: np.ndarray
    m_r: np.ndarray
    m_rs: np.ndarray
    m_ss: np.ndarray
    joint_lambda: float

    def mass_at(self, lam: float) -> np.ndarray:
        """M(λ) = M_r + λ M_rs (K_ss − λ M_ss)⁻¹ M_sr, shape (m, m) [kg]."""
        if self.k_ss.shape[0] == 0:
            return self.m_r
        solved = np.linalg.solve(self.k_ss - lam * self.m_ss, self.m_rs.T)
        extra = lam * self.m_rs @ solved
        return self.m_r + 0.5 * (extra + extra.T)

    def shape(self, lam: float, q: np.ndarray) -> np.ndarray:
        """The full-coordinate shape δ = Ψ q + S p of an eigenpair (λ, q), unscaled."""
        if self.k_ss.shape[0] == 0:
            return self.psi @ q
        p = lam * np.linalg.solve(self.k_ss - lam * self.m_ss, self.m_rs.T @ q)
        return self.psi @ q + self.complement @ p


def condense_joints(
    mass: np.ndarray, mount_stiffness: np.ndarray, joint_stiffness: np.ndarray, motions: np.ndarray
) -> CondensedJoints:
    """Build the condensed blocks of the module notes.

    Parameters
    ----------
    mass : numpy.ndarray
        M, shape (n, n) [kg, kg m²].
    mount_stiffness, joint_stiffness : numpy.ndarray
        C_M and C_J, the mounts' and the joints' parts of C, each (n, n) [N/m].
    motions : numpy.ndarray
        T, orthonormal columns with C_J T = 0, shape (n, m)
        (:func:`mountopt.dynamics.support.joint_motions`).
    """
    t = motions
    # S: the M-orthogonal complement of T, so that (K_ss, M_ss) are the joints' own modes
    s = scipy.linalg.null_space(t.T @ mass) if t.shape[1] < t.shape[0] else np.zeros((len(t), 0))
    k_tt = t.T @ mount_stiffness @ t  # Tᵀ C_J T = 0 exactly: not computed
    k_ts = t.T @ mount_stiffness @ s
    k_ss = s.T @ (mount_stiffness + joint_stiffness) @ s
    k_ss = 0.5 * (k_ss + k_ss.T)
    if s.shape[1]:
        coupling = np.linalg.solve(k_ss, k_ts.T)  # K_ss⁻¹ K_st
        psi = t - s @ coupling
        k_r = k_tt - k_ts @ coupling
        m_ss = s.T @ mass @ s
        joint_lambda = float(scipy.linalg.eigh(k_ss, m_ss, eigvals_only=True)[0])
    else:
        psi, k_r, m_ss, joint_lambda = t, k_tt, np.zeros((0, 0)), float("inf")
    m_r = psi.T @ mass @ psi
    return CondensedJoints(
        psi,
        s,
        0.5 * (k_r + k_r.T),
        k_ss,
        0.5 * (m_r + m_r.T),
        psi.T @ mass @ s,
        m_ss,
        joint_lambda,
    )


def refine_low_modes(
    modes: UndampedModes, mass: np.ndarray, condensed: CondensedJoints, first: int = 0
) -> tuple[UndampedModes, int]:
    """The low modes of ``modes`` recomputed by the exact condensed iteration.

    Parameters
    ----------
    modes : UndampedModes
        The full solver's modes (ascending); its high (joint) modes are kept.
    mass : numpy.ndarray
        M, shape (n, n), to mass-normalise the refined shapes.
    condensed : CondensedJoints
        From :func:`condense_joints`.
    first : int
        Modes below this index (the free motions, exactly 0) are kept as they are.

    Returns
    -------
    tuple
        The modes with every mode r < m that passes λ_r ≤ CONTRACTION · μ_min replaced, and the
        number of modes replaced.
    """
    m = condensed.k_r.shape[0]
    guyan = scipy.linalg.eigh(condensed.k_r, condensed.m_r, eigvals_only=True)
    omega = modes.omega.copy()
    shapes = modes.shapes.copy()
    replaced = 0
    for r in range(first, m):
        lam = max(float(guyan[r]), 0.0)
        if not lam <= CONTRACTION * condensed.joint_lambda:
            break  # the rest are closer to the joints' modes: the full solver's values stand
        for _ in range(MAX_ITERATIONS):
            values, vectors = scipy.linalg.eigh(condensed.k_r, condensed.mass_at(lam))
            new = max(float(values[r]), 0.0)
            done = abs(new - lam) <= TOLERANCE * max(new, 1e-300)
            lam = new
            if done:
                break
        else:
            continue  # not converged: keep the full solver's mode
        shape = condensed.shape(lam, vectors[:, r])
        shapes[:, r] = shape / np.sqrt(shape @ mass @ shape)
        omega[r] = np.sqrt(lam)
        replaced += 1
    return UndampedModes(omega=omega, shapes=_normalise_sign(shapes)), replaced


def undamped_modes_condensed(
    model: Model, matrices: SystemMatrices, free: np.ndarray
) -> tuple[UndampedModes, int]:
    """Undamped modes, the low ones by the exact condensed iteration when joints are stiff.

    The full solver (:func:`~mountopt.dynamics.support.undamped_modes_with_free`) gives every
    mode, with the free motions at exactly 0; where the model has joints, the modes below
    CONTRACTION · μ_min are then recomputed by :func:`refine_low_modes`, which removes the
    ε ω²_max floor of the full solver from them. Skipped when that floor is already below
    :data:`FLOOR_SKIP` of the lowest non-zero ω² (joints not much stiffer than the mounts).

    Parameters
    ----------
    model : Model
        The model.
    matrices : SystemMatrices
        Its assembled matrices.
    free : numpy.ndarray
        Its free motions as columns, (n, k).

    Returns
    -------
    tuple
        The modes and how many were recomputed.
    """
    modes = undamped_modes_with_free(matrices.mass, matrices.stiffness, free)
    k = free.shape[1]
    if all(e.is_mount for e in model.elements) or k == len(modes.omega):
        return modes, 0
    if FLOOR_SKIP * modes.omega[k] ** 2 >= np.finfo(float).eps * modes.omega[-1] ** 2:
        return modes, 0  # the full solver's floor is already negligible on every mode
    mounts = tuple(e for e in model.elements if e.is_mount)
    c_m = assemble(replace(model, elements=mounts)).stiffness
    c_j = matrices.stiffness - c_m  # large entries: their round-off is ε ‖C_J‖, harmless
    condensed = condense_joints(matrices.mass, c_m, c_j, joint_motions(model))
    return refine_low_modes(modes, matrices.mass, condensed, first=free.shape[1])
