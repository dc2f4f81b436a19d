"""The isolation verdict of a batch by Sylvester's law of inertia, proven or left undecided.

A design is isolated from a forcing range when none of its natural frequencies lies in the
closed window [f_lo, f_hi] (``dynamics.isolation``), i.e. when no eigenvalue λ of its whitened
stiffness Ĉ lies in [σ_lo, σ_hi], σ = (2π f)². By Sylvester's law of inertia the number of
eigenvalues of Ĉ below σ is the number of negative pivots of Ĉ − σI = L D Lᵀ, so two
unpivoted L D Lᵀ factorisations, vectorised over the designs, decide the window without an
eigen-solve: isolated ⇔ ν(σ_hi) = ν(σ_lo).

**When the count is proven.** Rounding and the missing pivoting can make a computed count
wrong, and the engine's reference is not exact arithmetic but ``numpy.linalg.eigvalsh``
followed by f = √λ / 2π compared with the edges. So a design's verdict is returned only when
every eigenvalue is provably far enough from σ that all of these agree; otherwise it is
marked undecided and the caller computes its eigenvalues. The argument, per σ:

1. The computed factors are exact for a nearby matrix: L̂ D̂ L̂ᵀ = Ĉ − σI + E with
   |E| ≤ γ_n |L̂||Û| = γ_n |L̂||D̂||L̂ᵀ| (the right-looking elimination is Gaussian elimination
   with Û = D̂ L̂ᵀ; Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed.,
   Thm 9.3, with U = D Lᵀ) plus the rounding of the diagonal shift, ε |ĉ_ii − σ|; so
   ‖E‖₂ ≤ η_f = γ_{n+1} ‖ |L̂||D̂||L̂ᵀ| ‖_F + ε max_i |ĉ_ii − σ| (γ_k = kε/(1 − kε); one
   more than the theorem's n, for the division by the pivot).
2. The count of negative d̂_i is exactly the number of eigenvalues of Ĉ + E below σ
   (Sylvester: D̂ and L̂ D̂ L̂ᵀ are congruent).
3. Gap: the eigenvalue of Ĉ + E nearest σ is 1/‖(L̂ D̂ L̂ᵀ)⁻¹‖₂ from it, and
   (L̂ D̂ L̂ᵀ)⁻¹ = L̂⁻ᵀ D̂⁻¹ L̂⁻¹. For unit lower triangular L̂, |L̂⁻¹| ≤ Y = M(L̂)⁻¹ element by
   element, M the comparison matrix (unit diagonal, −|l̂_ij| below; Higham §8.2), and Y comes
   from forward substitution with sums of non-negative terms only, so its computed value is
   exact to a relative γ_{2n}. Hence ‖(L̂ D̂ L̂ᵀ)⁻¹‖₂ ≤ ‖Yᵀ |D̂|⁻¹ Y‖_F, inflated by
   1 + 8(n + 2)ε for its own rounding, and every eigenvalue of Ĉ + E is at least
   gap = 1 / that from σ.
4. Weyl: the eigenvalues of Ĉ are within η_f of those of Ĉ + E, and ``eigvalsh``'s within
   η_e = 64 n ε ‖Ĉ‖_F of Ĉ's (a backward-stable solver's error is a modest multiple of n ε ‖Ĉ‖₂;
   64 is a generous constant); the Hz conversion and the edge's own (2πf)² move the comparison
   by at most a relative 16 ε of σ.
5. If gap > η_f + η_e + 16 ε |σ|, every eigenvalue that ``eigvalsh`` returns lies on the same
   side of σ as the counted one, and at a distance that the conversion cannot cross: the
   count is the one the reference would find, and so is the closed-window verdict.

A design with a non-finite entry, a zero pivot, a window edge σ ≤ 0 (a free motion's 0 Hz
would then sit on the edge) or a failed gap test is undecided.
"""

from __future__ import annotations

import numpy as np

from .compiled import as_argument, jit, numba

__all__ = ["EIGEN_ERROR_FACTOR", "available", "isolation_by_inertia", "negative_pivots"]

available = numba is not None
_EPS = float(np.finfo(float).eps)
EIGEN_ERROR_FACTOR = 64.0  # η_e = EIGEN_ERROR_FACTOR · n · ε · ‖Ĉ‖_F (item 4 of the module)


def _kernel(c_hat, sigmas, eps, eigen_factor, count, proven):  # pragma: no cover
    """Per design i and shift σ_k: ν = negative pivots of Ĉ_i − σ_k I, and the gap test."""
    d_count, n = c_hat.shape[0], c_hat.shape[1]
    w = np.empty((n, n))
    piv = np.empty(n)
    col = np.empty(n)
    y = np.empty((n, n))
    gamma = (n + 1) * eps / (1 - (n + 1) * eps)
    for i in range(d_count):
        norm2 = 0.0
        for r in range(n):
            for c in range(n):
                norm2 += c_hat[i, r, c] * c_hat[i, r, c]
        eta_eigen = eigen_factor * n * eps * np.sqrt(norm2)
        for k in range(sigmas.shape[0]):
            sigma = sigmas[k]
            shifted = 0.0
            for r in range(n):  # lower triangle of Ĉ − σI
                for c in range(r + 1):
                    w[r, c] = c_hat[i, r, c]
                w[r, r] -= sigma
                shifted = max(shifted, abs(w[r, r]))
            for j in range(n):  # right-looking L D Lᵀ, L stored below the diagonal
                p = w[j, j]
                piv[j] = p
                for r in range(j + 1, n):  # u_jr = w_rj (U = D Lᵀ), then l_rj = u_jr / p
                    col[r] = w[r, j]
                    w[r, j] = col[r] / p
                for r in range(j + 1, n):
                    for c in range(j + 1, r + 1):
                        w[r, c] -= col[r] * w[c, j]
            negative = 0
            for r in range(n):
                negative += piv[r] < 0
            frob = 0.0  # ‖ |L||D||Lᵀ| ‖_F², unit diagonal of L
            for r in range(n):
                for c in range(n):
                    s = 0.0
                    for j in range(min(r, c) + 1):
                        lrj = 1.0 if j == r else abs(w[r, j])
                        lcj = 1.0 if j == c else abs(w[c, j])
                        s += lrj * abs(piv[j]) * lcj
                    frob += s * s
            # Y = M(L)⁻¹ ≥ |L⁻¹| by forward substitution on the comparison matrix (sums of
            # non-negative terms only), then ‖(L D Lᵀ)⁻¹‖₂ ≤ ‖Yᵀ |D|⁻¹ Y‖_F (item 3).
            for c in range(n):
                for r in range(n):
                    if r < c:
                        y[r, c] = 0.0
                    elif r == c:
                        y[r, c] = 1.0
                    else:
                        s = 0.0
                        for j in range(c, r):
                            s += abs(w[r, j]) * y[j, c]
                        y[r, c] = s
            inv2 = 0.0
            for r in range(n):
                for c in range(n):
                    s = 0.0
                    for j in range(max(r, c), n):
                        s += y[j, r] * y[j, c] / abs(piv[j])
                    inv2 += s * s
            margin = gamma * np.sqrt(frob) + eps * shifted + eta_eigen + 16 * eps * abs(sigma)
            gap = 1.0 / (np.sqrt(inv2) * (1.0 + 8 * (n + 2) * eps))
            count[i, k] = negative
            proven[i, k] = (sigma > 0) and (gap > margin) and np.isfinite(gap + margin)


_compiled = None


def negative_pivots(c_hat: np.ndarray, sigmas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of each Ĉ below each σ counted by L D Lᵀ, and whether each count is proven.

    Parameters
    ----------
    c_hat : numpy.ndarray
        Symmetric matrices, (D, n, n) (whitened stiffness [1/s²]); the lower triangle is read.
    sigmas : numpy.ndarray
        The shifts σ, (S,) [1/s²].

    Returns
    -------
    tuple of numpy.ndarray
        The count ν (D, S) (int) and ``proven`` (D, S) (bool): where True, ``eigvalsh`` of that
        matrix returns exactly ν values whose frequency √λ/2π lies below √σ/2π, and none
        whose frequency equals it (module docstring, items 1–5).
    """
    global _compiled
    if _compiled is None:
        _compiled = jit(_kernel)
    sigmas = as_argument(sigmas, float)
    count = np.zeros((len(c_hat), len(sigmas)), dtype=np.int64)
    proven = np.zeros((len(c_hat), len(sigmas)), dtype=np.bool_)
    if len(c_hat):
        _compiled(
            as_argument(c_hat, float),
            sigmas,
            _EPS,
            EIGEN_ERROR_FACTOR,
            count,
            proven,
        )
    return count, proven


def isolation_by_inertia(
    c_hat: np.ndarray, windows_hz: list[tuple[float, float]]
) -> tuple[np.ndarray, np.ndarray]:
    """Isolation of each design from every closed window, where it can be proven.

    Parameters
    ----------
    c_hat : numpy.ndarray
        Whitened stiffness of each design, (D, n, n) [1/s²].
    windows_hz : list of (float, float)
        Forbidden natural-frequency windows [f_lo, f_hi] [Hz].

    Returns
    -------
    tuple of numpy.ndarray
        ``ok`` (D,): no natural frequency in any window, and ``proven`` (D,): where False the
        verdict is undecided and must come from the eigenvalues.
    """
    edges = np.array([(2 * np.pi * f) ** 2 for window in windows_hz for f in window], float)
    count, sure = negative_pivots(c_hat, edges)
    ok = np.all(count[:, 0::2] == count[:, 1::2], axis=1)
    return ok, sure.all(axis=1)
