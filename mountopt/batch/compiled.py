"""Compiled direct solves of Z(Ω) y = L⁻¹F, one design and speed at a time (numba, optional).

For the small systems of a mount model a compiled loop over designs and speeds beats every
batched numpy formulation: per system, Z = K̂ + iĤ − Ω²I + iΩB̂ (complex symmetric) is
factorised Z = L D Lᵀ without pivoting, solved for each excitation, and the solution is
verified by its residual: the normwise backward error ‖Zy − f‖ / (n ‖Z‖max ‖y‖ + ‖f‖) (max-norms
of |re| + |im|)
must be at most :data:`BACKWARD_TOL` (LAPACK's pivoted solve reaches ~1e-16). A design with
any system that fails (a tiny pivot; never seen on damped designs) is reported, and the caller
solves it again with ``numpy.linalg.solve`` (partial pivoting): every value returned is the
exact solution of a system within a relative 1e-12 of the model's, as for LAPACK.

``numba`` is optional: without it :data:`available` is False and the engine uses its numpy
methods. The function is compiled on first use and cached next to this file.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BACKWARD_TOL", "available", "direct_responses"]

BACKWARD_TOL = 1e-12

try:  # pragma: no cover - exercised where numba is installed
    import numba
except ImportError:  # pragma: no cover
    numba = None

available = numba is not None


def _nanmax(a, b):  # pragma: no cover
    """max that propagates nan (Python's max(0.0, nan) is 0.0)."""
    return b if not b <= a else a


def _kernel(kh, hh, bh, pk, pb, point, loads, omega, force, disp, ok):  # pragma: no cover
    d, n = kh.shape[0], kh.shape[1]
    n_exc = loads.shape[0]
    n_freq = omega.shape[0]
    has_point = point.shape[0] > 0
    z = np.empty((n, n), dtype=np.complex128)
    a = np.empty((n, n), dtype=np.complex128)
    inv = np.empty(n, dtype=np.complex128)
    y = np.empty(n, dtype=np.complex128)
    for i in range(d):
        good = True
        for f in range(n_freq):
            w = omega[f]
            zmax = 0.0  # max-norms below are |re| + |im| (within √2 of the modulus)
            for r in range(n):
                for c in range(r + 1):
                    v = complex(kh[i, r, c], hh[i, r, c] + w * bh[i, r, c])
                    if r == c:
                        v -= w * w
                    z[r, c] = v
                    z[c, r] = v
                    a[r, c] = v
                    zmax = _nanmax(zmax, abs(v.real) + abs(v.imag))
            for k in range(n):  # L D Lᵀ: L below the diagonal of a, 1/D in inv
                p = a[k, k]
                den = p.real * p.real + p.imag * p.imag  # 0 → inf/nan, caught by the check
                inv[k] = complex(p.real / den, -p.imag / den)
                for r in range(k + 1, n):  # rows below: a_rc −= a_rk l_ck (a_ck scaled for c ≤ r)
                    a_rk = a[r, k]
                    a[r, k] = a_rk * inv[k]
                    for c in range(k + 1, r + 1):
                        a[r, c] -= a_rk * a[c, k]
            for e in range(n_exc):
                fmax = 0.0
                for r in range(n):
                    y[r] = loads[e, r]
                    fmax = _nanmax(fmax, abs(loads[e, r]))
                for r in range(n):
                    for c in range(r):
                        y[r] -= a[r, c] * y[c]
                for r in range(n):
                    y[r] *= inv[r]
                for r in range(n - 1, -1, -1):
                    for c in range(r + 1, n):
                        y[r] -= a[c, r] * y[c]
                ymax = 0.0
                rmax = 0.0
                for r in range(n):
                    ymax = _nanmax(ymax, abs(y[r].real) + abs(y[r].imag))
                    s = -loads[e, r] + 0j
                    for c in range(n):
                        s += z[r, c] * y[c]
                    rmax = _nanmax(rmax, abs(s.real) + abs(s.imag))
                if not rmax <= BACKWARD_TOL * (n * zmax * ymax + fmax):
                    good = False
                total = 0.0
                for comp in range(3):
                    s = 0j
                    for c in range(n):
                        s += (pk[i, comp, c] + 1j * w * pb[i, comp, c]) * y[c]
                    total += s.real * s.real + s.imag * s.imag
                force[i, f, e] = np.sqrt(total)
                if has_point:
                    total = 0.0
                    for comp in range(3):
                        s = 0j
                        for c in range(n):
                            s += point[comp, c] * y[c]
                        total += s.real * s.real + s.imag * s.imag
                    disp[i, f, e] = np.sqrt(total)
        ok[i] = good


_compiled = None


def direct_responses(k_hat, h_hat, b_hat, pk, pb, point_hat, loads_hat, omega):
    """|Σ f| and |u(point)| per design, speed and excitation by compiled verified solves.

    Parameters
    ----------
    k_hat, h_hat, b_hat : numpy.ndarray
        Whitened stiffness, hysteretic (zeros without loss factors) and damping, (D, n, n).
    pk, pb : numpy.ndarray
        Floor-force operators on k and on b, (D, 3, n) (complex).
    point_hat : numpy.ndarray or None
        Whitened design-point Jacobian, (3, n).
    loads_hat : numpy.ndarray
        L⁻¹F per excitation, (E, n).
    omega : numpy.ndarray
        (F,) [rad/s].

    Returns
    -------
    tuple of numpy.ndarray
        |Σ_s f_s| (D, F, E) [N] (not yet divided by the amplitude), |u(point)| (D, F, E) or
        None, and ok (D,): every system of the design passed the backward-error check.
    """
    global _compiled
    if _compiled is None:
        jit = numba.njit(cache=True, nogil=True, error_model="numpy")
        globals()["_nanmax"] = jit(_nanmax)
        _compiled = jit(_kernel)
    d = len(k_hat)
    n_exc = len(loads_hat)
    force = np.empty((d, len(omega), n_exc))
    disp = np.empty((d, len(omega), n_exc))
    ok = np.empty(d, dtype=np.bool_)
    point = np.zeros((0, k_hat.shape[1])) if point_hat is None else np.ascontiguousarray(point_hat)
    _compiled(
        np.ascontiguousarray(k_hat, dtype=float),
        np.ascontiguousarray(h_hat, dtype=float),
        np.ascontiguousarray(b_hat, dtype=float),
        np.ascontiguousarray(pk, dtype=complex),
        np.ascontiguousarray(pb, dtype=complex),
        point.astype(float),
        np.ascontiguousarray(loads_hat, dtype=float),
        np.ascontiguousarray(omega, dtype=float),
        force,
        disp,
        ok,
    )
    return force, (None if point_hat is None else disp), ok
