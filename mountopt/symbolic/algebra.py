"""CasADi algebra the symbolic model is built from: [r]×, scatter matrices, scaled solves.

Pure functions of CasADi expressions and numpy arrays, no model: the cross-product matrix of
a symbolic vector, the sparse matrix that scatters a block into the kept coordinates, a
diagonally scaled symbolic solve, and an LDLᵀ solve of a complex symmetric system in real
arithmetic (the symbolic receptance of :meth:`SymbolicMounts.floor_force_ratio
<mountopt.symbolic.model.SymbolicMounts.floor_force_ratio>`).
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

__all__ = ["complex_symmetric_solve", "selection", "skew", "solve_scaled"]


def skew(r: ca.SX) -> ca.SX:
    """Cross-product matrix [r]× of a symbolic 3-vector."""
    zero = ca.SX(0.0)
    return ca.vertcat(
        ca.horzcat(zero, -r[2], r[1]),
        ca.horzcat(r[2], zero, -r[0]),
        ca.horzcat(-r[1], r[0], zero),
    )


def selection(n: int, rows: np.ndarray) -> ca.DM:
    """Sparse n × len(rows) matrix P with P[rows[a], a] = 1 (scatters a block into n)."""
    sparsity = ca.Sparsity.triplet(n, len(rows), [int(r) for r in rows], list(range(len(rows))))
    return ca.DM(sparsity, 1.0)


def solve_scaled(matrix: ca.SX, rhs: ca.SX, scale: np.ndarray) -> ca.SX:
    """Solve matrix x = rhs symbolically after the diagonal scaling x = W y, W = diag(scale)."""
    w = ca.DM(scale)
    scaled = matrix * ca.mtimes(w, w.T)
    return w * ca.solve(scaled, w * rhs)


def complex_symmetric_solve(
    a_re: ca.SX,
    a_im: ca.SX,
    b_re: ca.SX,
    b_im: ca.SX,
    scale: np.ndarray,
    order: Sequence[int],
) -> tuple[ca.SX, ca.SX]:
    """Solve (A_r + iA_i)(x_r + ix_i) = b_r + ib_i, A complex symmetric, by LDLᵀ.

    Real arithmetic on (real, imaginary) pairs; the system is first scaled, A → W A W with
    W = diag(scale), then factorised in the symmetric pivot order ``order``.
    """
    n = a_re.shape[0]
    w = [float(v) for v in scale]
    perm = list(order)
    # Entries of W A W in the pivot order, as (re, im) pairs of SX scalars.
    mat = [
        [
            (
                a_re[perm[i], perm[j]] * (w[perm[i]] * w[perm[j]]),
                a_im[perm[i], perm[j]] * (w[perm[i]] * w[perm[j]]),
            )
            for j in range(n)
        ]
        for i in range(n)
    ]
    rhs = [(b_re[perm[i]] * w[perm[i]], b_im[perm[i]] * w[perm[i]]) for i in range(n)]

    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def sub(a, b):
        return (a[0] - b[0], a[1] - b[1])

    lower = [[None] * n for _ in range(n)]
    diag, inv = [None] * n, [None] * n
    for j in range(n):
        d = mat[j][j]
        for k in range(j):
            d = sub(d, mul(mul(lower[j][k], lower[j][k]), diag[k]))
        diag[j] = d
        norm = d[0] * d[0] + d[1] * d[1]
        inv[j] = (d[0] / norm, -d[1] / norm)
        for i in range(j + 1, n):
            v = mat[i][j]
            for k in range(j):
                v = sub(v, mul(mul(lower[i][k], lower[j][k]), diag[k]))
            lower[i][j] = mul(v, inv[j])
    y = list(rhs)
    for i in range(n):
        for k in range(i):
            y[i] = sub(y[i], mul(lower[i][k], y[k]))
    z = [mul(y[i], inv[i]) for i in range(n)]
    x = [None] * n
    for i in reversed(range(n)):
        v = z[i]
        for k in range(i + 1, n):
            v = sub(v, mul(lower[k][i], x[k]))
        x[i] = v
    out_re, out_im = [None] * n, [None] * n
    for i in range(n):
        out_re[perm[i]] = x[i][0] * w[perm[i]]
        out_im[perm[i]] = x[i][1] * w[perm[i]]
    return ca.vertcat(*out_re), ca.vertcat(*out_im)
