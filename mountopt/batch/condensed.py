"""Suspension frequencies of stiff-joint machines without the eigen-solver's floor, batched.

The batched ``eigvalsh`` of the whitened stiffness returns ω² with an absolute error of about
ε ω²_max; with 10⁹ N/m joints that is 1e-9 of the lathe's f₁. ``analyze`` removes it with the
exact condensed iteration of :mod:`mountopt.dynamics.condensation`; this module is the same
computation for a batch of designs, so that ``solve`` and ``sweep`` give ``analyze``'s
frequencies. See that module for the derivation; in short, with T the joint-rigid motions
(C_J T = 0, the same for every design: only the mounts change), S its M-orthogonal complement
and C_M(k) = Σ_sa k_sa G_saᵀ G_sa the mounts,

    K_tt = Tᵀ C_M T,  K_ts = Tᵀ C_M S,  K_ss = Sᵀ C_M S + Sᵀ C_J S,

each a contraction of the per-mount values with constant projected bases (Tᵀ C_J T is never
formed), Ψ = T − S K_ss⁻¹ K_st, K_r = K_tt − K_ts K_ss⁻¹ K_st, and mode r is the fixed point of
λ ← r-th eigenvalue of (K_r, M_r + λ M_rs (K_ss − λ M_ss)⁻¹ M_sr), an exact eigenpair of the
written model. As in ``analyze``: a design is refined only when the floor ε ω²_max is at least
:data:`~mountopt.dynamics.condensation.FLOOR_SKIP` of its lowest non-zero ω²; mode r only
while its Guyan value is at most CONTRACTION · μ_min (μ_min the joints' lowest mode), from the
first non-free mode up, stopping at the first that is not; each iterated to a relative change
of TOLERANCE in at most MAX_ITERATIONS steps, and a mode that does not converge keeps the
full solver's value. All active (design, mode) pairs step together.

Only the frequencies are refined; the whitened mode shapes (used for the decoupling measure)
keep the full solver's, as do designs with frequency-dependent mounts (their own-frequency
iteration runs on the full model).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..dynamics.condensation import CONTRACTION, FLOOR_SKIP, MAX_ITERATIONS, TOLERANCE
from ..dynamics.support import joint_motions
from .layout import WhitenedLayout

__all__ = ["CondensedLayout", "condensed_layout"]

_EPS = np.finfo(float).eps


def _project(values: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Σ_sa values[d, s, a] basis[s, a] for (D, m, 6) values and (m, 6, p, q) bases."""
    m, axes, p, q = basis.shape
    flat = values.reshape(len(values), m * axes) @ basis.reshape(m * axes, p * q)
    return flat.reshape(len(values), p, q)


def _symmetric(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + np.swapaxes(a, -1, -2))


def _generalised_eigvalsh(k: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Eigenvalues of the pencils (K, M), M positive definite, batched, ascending."""
    inverse = np.linalg.inv(np.linalg.cholesky(m))
    return np.linalg.eigvalsh(_symmetric(inverse @ k @ np.swapaxes(inverse, -1, -2)))


class CondensedLayout:
    """The constant parts of the condensed coordinates of one layout.

    Parameters
    ----------
    layout : WhitenedLayout
        The layout; its model must have joints (non-mount elements with stiffness).
    """

    def __init__(self, layout: WhitenedLayout) -> None:
        mass = layout.mass
        t = joint_motions(layout.model)
        s = scipy.linalg.null_space(t.T @ mass)
        self.t, self.s, self.mass = t, s, mass
        basis = layout.basis  # (m, 6, n, n), unwhitened G_saᵀ G_sa
        self.basis_tt = np.einsum("ip,saij,jq->sapq", t, basis, t)
        self.basis_ts = np.einsum("ip,saij,jq->sapq", t, basis, s)
        self.basis_ss = np.einsum("ip,saij,jq->sapq", s, basis, s)
        self.joint_ss = s.T @ layout.c0 @ s  # Sᵀ C_J S; Tᵀ C_J T = 0 is never formed
        self.m_ss = s.T @ mass @ s
        self.m_ts = t.T @ mass @ s
        self.m_tt = t.T @ mass @ t
        self.whiten_ss = np.linalg.inv(np.linalg.cholesky(self.m_ss))

    @property
    def rigid(self) -> int:
        """Number of joint-rigid motions m (columns of T)."""
        return self.t.shape[1]

    def refine(self, k: np.ndarray, omega2: np.ndarray, first: np.ndarray) -> np.ndarray:
        """The full solver's ω² with the low modes replaced by the condensed iteration.

        Parameters
        ----------
        k : numpy.ndarray
            Per-mount local stiffness values, (D, m, 6) [N/m, N m/rad].
        omega2 : numpy.ndarray
            The full solver's ω², ascending, (D, n) [rad²/s²].
        first : numpy.ndarray
            Number of free motions of each design (its lowest modes, kept), (D,).

        Returns
        -------
        numpy.ndarray
            ω², (D, n) [rad²/s²].
        """
        out = omega2.copy()
        n = omega2.shape[1]
        low = np.take_along_axis(omega2, np.minimum(first, n - 1)[:, None], axis=1)[:, 0]
        floor = _EPS * omega2[:, -1]
        finite = np.isfinite(k).all(axis=(1, 2))
        rows = np.flatnonzero((first < self.rigid) & (FLOOR_SKIP * low < floor) & finite)
        if rows.size == 0:
            return out
        blocks = self._blocks(k[rows])
        lam, active = self._start(blocks, first[rows])
        for _ in range(MAX_ITERATIONS):
            which, modes = np.nonzero(active)
            if which.size == 0:
                break
            mass = self._mass_at(blocks, which, lam[which, modes])
            values = _generalised_eigvalsh(blocks["k_r"][which], mass)
            new = np.maximum(values[np.arange(len(which)), modes], 0.0)
            done = np.abs(new - lam[which, modes]) <= TOLERANCE * np.maximum(new, 1e-300)
            lam[which, modes] = new
            active[which[done], modes[done]] = False
            blocks["converged"][which[done], modes[done]] = True
        which, modes = np.nonzero(blocks["converged"])
        out[rows[which], modes] = lam[which, modes]
        return out

    def _blocks(self, k: np.ndarray) -> dict:
        """K_r, M_r, M_rs, K_ss and μ_min of each design (the module's formulas)."""
        k_tt = _symmetric(_project(k, self.basis_tt))
        k_ts = _project(k, self.basis_ts)
        k_ss = _symmetric(_project(k, self.basis_ss) + self.joint_ss)
        coupling = np.linalg.solve(k_ss, np.swapaxes(k_ts, 1, 2))  # K_ss⁻¹ K_st, (D, ns, m)
        k_r = _symmetric(k_tt - k_ts @ coupling)
        # Ψ = T − S K_ss⁻¹ K_st: M_r = ΨᵀMΨ and M_rs = ΨᵀMS from the constant blocks
        m_rs = self.m_ts - np.swapaxes(coupling, 1, 2) @ self.m_ss
        m_r = _symmetric(
            self.m_tt
            - self.m_ts @ coupling
            - np.swapaxes(coupling, 1, 2) @ self.m_ts.T
            + np.swapaxes(coupling, 1, 2) @ self.m_ss @ coupling
        )
        joint = np.linalg.eigvalsh(_symmetric(self.whiten_ss @ k_ss @ self.whiten_ss.T))[:, 0]
        count = len(k)
        return {
            "k_r": k_r,
            "m_r": m_r,
            "m_rs": m_rs,
            "k_ss": k_ss,
            "joint": joint,
            "converged": np.zeros((count, self.rigid), dtype=bool),
        }

    def _start(self, blocks: dict, first: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Guyan values and which (design, mode) pairs are refined (as ``analyze`` picks)."""
        lam = np.maximum(_generalised_eigvalsh(blocks["k_r"], blocks["m_r"]), 0.0)
        index = np.arange(self.rigid)[None, :]
        eligible = lam <= CONTRACTION * blocks["joint"][:, None]
        # from the first non-free mode up, stopping at the first mode that is not eligible
        eligible |= index < first[:, None]
        run = np.cumprod(eligible, axis=1).astype(bool)
        return lam, run & (index >= first[:, None])

    def _mass_at(self, blocks: dict, which: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """M(λ) = M_r + λ M_rs (K_ss − λ M_ss)⁻¹ M_sr for each (design, λ) pair."""
        m_rs = blocks["m_rs"][which]
        shifted = blocks["k_ss"][which] - lam[:, None, None] * self.m_ss
        extra = lam[:, None, None] * m_rs @ np.linalg.solve(shifted, np.swapaxes(m_rs, 1, 2))
        return blocks["m_r"][which] + _symmetric(extra)


def condensed_layout(layout: WhitenedLayout) -> CondensedLayout | None:
    """The layout's condensed coordinates, built once and cached; None without joints or
    when every body is joint-free (nothing to condense)."""
    cache = layout.__dict__
    if "_condensed" not in cache:
        model = layout.model
        has_joints = any(
            not e.is_mount and np.any(np.asarray(e.stiffness6) != 0.0) for e in model.elements
        )
        built = CondensedLayout(layout) if has_joints else None
        if built is not None and built.s.shape[1] == 0:
            built = None
        cache["_condensed"] = built
    return cache["_condensed"]
