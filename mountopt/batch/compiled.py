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

Per design, every step runs over all speeds at once with the speeds as the innermost loop
(real and imaginary parts in separate (n, n, F) arrays), which the compiler vectorises: the
same operations in the same order per speed as one system at a time, so the same floats, at
18 µs instead of 38 µs per 6-coordinate design and 101 speeds (benchmarks/README.md).

``numba`` is optional: without it :data:`available` is False and the engine uses its numpy
methods. The function is compiled on first use and cached on disk (:func:`jit`).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BACKWARD_TOL",
    "as_argument",
    "available",
    "direct_responses",
    "direct_vectors",
    "warm_up",
]

BACKWARD_TOL = 1e-12

try:  # pragma: no cover - exercised where numba is installed
    import numba
except ImportError:  # pragma: no cover
    numba = None

available = numba is not None


def jit(function):
    """``numba.njit`` of ``function`` with numba's on-disk cache, so that a process compiles it
    only when no earlier one left it compiled (numba writes the cache next to this file, else
    under ``NUMBA_CACHE_DIR``, else in the user's cache directory); where none of these is
    writable numba refuses the cache (RuntimeError) and the function is compiled in memory,
    each process again, rather than failing."""
    options = {"nogil": True, "error_model": "numpy"}
    try:
        return numba.njit(cache=True, **options)(function)
    except RuntimeError:  # "cannot cache function …: no locator available"
        return numba.njit(cache=False, **options)(function)


def _nanmax(a, b):  # pragma: no cover
    """max that propagates nan (Python's max(0.0, nan) is 0.0)."""
    return b if not b <= a else a


def _assemble(kh, hh, bh, i, omega, zr, zi, zmax):  # pragma: no cover
    """Z(Ω) = K̂ + i(Ĥ + ΩB̂) − Ω²I of design i at every speed, (n, n, F) real and imaginary
    parts, and its max-norm per speed (|re| + |im|, nan propagating)."""
    n, n_freq = kh.shape[1], omega.shape[0]
    for f in range(n_freq):
        zmax[f] = 0.0
    for r in range(n):
        for c in range(r + 1):
            k_rc, h_rc, b_rc = kh[i, r, c], hh[i, r, c], bh[i, r, c]
            diagonal = 1.0 if r == c else 0.0
            for f in range(n_freq):
                w = omega[f]
                re = k_rc - diagonal * (w * w)
                im = h_rc + w * b_rc
                zr[r, c, f] = re
                zi[r, c, f] = im
                zr[c, r, f] = re
                zi[c, r, f] = im
                zmax[f] = _nanmax(zmax[f], abs(re) + abs(im))


def _factor(zr, zi, ar, ai, inv_r, inv_i, tr, ti):  # pragma: no cover
    """Z = L D Lᵀ without pivoting at every speed: L below the diagonal of (ar, ai), 1/D in
    (inv_r, inv_i); the speeds are the innermost loop."""
    n, n_freq = zr.shape[0], zr.shape[2]
    for r in range(n):
        for c in range(r + 1):
            for f in range(n_freq):
                ar[r, c, f] = zr[r, c, f]
                ai[r, c, f] = zi[r, c, f]
    for k in range(n):
        for f in range(n_freq):
            pr, pi = ar[k, k, f], ai[k, k, f]
            den = pr * pr + pi * pi  # 0 → inf/nan, caught by the backward-error check
            inv_r[k, f] = pr / den
            inv_i[k, f] = -pi / den
        for r in range(k + 1, n):  # rows below: a_rc −= a_rk l_ck (a_ck scaled for c ≤ r)
            for f in range(n_freq):
                tr[f], ti[f] = ar[r, k, f], ai[r, k, f]
                ar[r, k, f] = tr[f] * inv_r[k, f] - ti[f] * inv_i[k, f]
                ai[r, k, f] = tr[f] * inv_i[k, f] + ti[f] * inv_r[k, f]
            for c in range(k + 1, r + 1):
                for f in range(n_freq):
                    ar[r, c, f] -= tr[f] * ar[c, k, f] - ti[f] * ai[c, k, f]
                    ai[r, c, f] -= tr[f] * ai[c, k, f] + ti[f] * ar[c, k, f]


def _solve(ar, ai, inv_r, inv_i, load, load_i, yr, yi):  # pragma: no cover
    """y = L⁻ᵀ D⁻¹ L⁻¹ q for a load q = load + i·load_i at every speed, into (yr, yi) (n, F)."""
    n, n_freq = ar.shape[0], ar.shape[2]
    for r in range(n):
        for f in range(n_freq):
            yr[r, f] = load[r]
            yi[r, f] = load_i[r]
        for c in range(r):
            for f in range(n_freq):
                yr[r, f] -= ar[r, c, f] * yr[c, f] - ai[r, c, f] * yi[c, f]
                yi[r, f] -= ar[r, c, f] * yi[c, f] + ai[r, c, f] * yr[c, f]
    for r in range(n):
        for f in range(n_freq):
            re = yr[r, f] * inv_r[r, f] - yi[r, f] * inv_i[r, f]
            yi[r, f] = yr[r, f] * inv_i[r, f] + yi[r, f] * inv_r[r, f]
            yr[r, f] = re
    for r in range(n - 1, -1, -1):
        for c in range(r + 1, n):
            for f in range(n_freq):
                yr[r, f] -= ar[c, r, f] * yr[c, f] - ai[c, r, f] * yi[c, f]
                yi[r, f] -= ar[c, r, f] * yi[c, f] + ai[c, r, f] * yr[c, f]


def _verified(zr, zi, load, load_i, yr, yi, zmax, ymax, rmax, sr, si):  # pragma: no cover
    """Whether every speed's solution passes ‖Zy − q‖ ≤ BACKWARD_TOL (n ‖Z‖ ‖y‖ + ‖q‖)
    (max-norms of |re| + |im|; nan fails), q = load + i·load_i. ``sr``, ``si``: work arrays
    (F,)."""
    n, n_freq = zr.shape[0], zr.shape[2]
    qmax = 0.0
    for r in range(n):
        qmax = _nanmax(qmax, abs(load[r]) + abs(load_i[r]))
    for f in range(n_freq):
        ymax[f] = 0.0
        rmax[f] = 0.0
    for r in range(n):
        for f in range(n_freq):
            ymax[f] = _nanmax(ymax[f], abs(yr[r, f]) + abs(yi[r, f]))
            sr[f] = -load[r]
            si[f] = -load_i[r]
        for c in range(n):
            for f in range(n_freq):
                sr[f] += zr[r, c, f] * yr[c, f] - zi[r, c, f] * yi[c, f]
                si[f] += zr[r, c, f] * yi[c, f] + zi[r, c, f] * yr[c, f]
        for f in range(n_freq):
            rmax[f] = _nanmax(rmax[f], abs(sr[f]) + abs(si[f]))
    good = True
    for f in range(n_freq):
        if not rmax[f] <= BACKWARD_TOL * (n * zmax[f] * ymax[f] + qmax):
            good = False
    return good


def _row(op_r, op_i, opb_r, opb_i, comp, omega, yr, yi, sr, si):  # pragma: no cover
    """(sr, si) = Σ_c (P_k + iΩ P_b)[comp, c] y_c per speed: one row of the operator applied
    to the solution (F,)."""
    n, n_freq = yr.shape[0], yr.shape[1]
    for f in range(n_freq):
        sr[f] = 0.0
        si[f] = 0.0
    for c in range(n):
        kr, ki, br, bi = op_r[comp, c], op_i[comp, c], opb_r[comp, c], opb_i[comp, c]
        for f in range(n_freq):
            cr = kr - omega[f] * bi
            ci = ki + omega[f] * br
            sr[f] += cr * yr[c, f] - ci * yi[c, f]
            si[f] += cr * yi[c, f] + ci * yr[c, f]


def _projected(op_r, op_i, opb_r, opb_i, omega, yr, yi, out, e, sr, si, total):  # pragma: no cover
    """out[f, e] = |Σ_c (P_k + iΩ P_b)[·, c] y_c| per speed (Euclidean over the 3 rows).
    ``sr``, ``si``, ``total``: work arrays (F,)."""
    n_freq = yr.shape[1]
    for f in range(n_freq):
        total[f] = 0.0
    for comp in range(op_r.shape[0]):
        _row(op_r, op_i, opb_r, opb_i, comp, omega, yr, yi, sr, si)
        for f in range(n_freq):
            total[f] += sr[f] * sr[f] + si[f] * si[f]
    for f in range(n_freq):
        out[f, e] = np.sqrt(total[f])


def _components(
    op_r, op_i, opb_r, opb_i, omega, yr, yi, out_r, out_i, e, sr, si
):  # pragma: no cover
    """out[f, e, ·] = (P_k + iΩ P_b) y per speed, the complex 3-vector itself (real and
    imaginary parts into ``out_r``, ``out_i``, (F, E, 3)); the same rows as :func:`_projected`.
    ``sr``, ``si``: work arrays (F,)."""
    n_freq = yr.shape[1]
    for comp in range(op_r.shape[0]):
        _row(op_r, op_i, opb_r, opb_i, comp, omega, yr, yi, sr, si)
        for f in range(n_freq):
            out_r[f, e, comp] = sr[f]
            out_i[f, e, comp] = si[f]


def _kernel(
    kh, hh, bh, pk, pb, point, loads_r, loads_i, omega, norm_f, norm_u, f_r, f_i, u_r, u_i, ok
):  # pragma: no cover
    """Per design: assemble Z at every speed, factor it, and per excitation solve, verify and
    write the output: the norms into ``norm_f``, ``norm_u`` (D, F, E) when they have D rows,
    else the complex vectors into ``f_r``, ``f_i``, ``u_r``, ``u_i`` (D, F, E, 3); the design
    point's only with a point (``point`` (3, n), else (0, n)). ``ok`` (D,): every system of
    the design passed the backward-error check."""
    d, n = kh.shape[0], kh.shape[1]
    n_exc, n_freq = loads_r.shape[0], omega.shape[0]
    has_point = point.shape[0] > 0
    norms = norm_f.shape[0] > 0
    zr, zi = np.empty((n, n, n_freq)), np.empty((n, n, n_freq))
    ar, ai = np.empty((n, n, n_freq)), np.empty((n, n, n_freq))
    inv_r, inv_i = np.empty((n, n_freq)), np.empty((n, n_freq))
    yr, yi = np.empty((n, n_freq)), np.empty((n, n_freq))
    tr, ti, acc = np.empty(n_freq), np.empty(n_freq), np.empty(n_freq)
    zmax, ymax, rmax = np.empty(n_freq), np.empty(n_freq), np.empty(n_freq)
    zero = np.zeros((3, n))
    point_r = point if has_point else zero
    for i in range(d):
        _assemble(kh, hh, bh, i, omega, zr, zi, zmax)
        _factor(zr, zi, ar, ai, inv_r, inv_i, tr, ti)
        pk_r, pk_i = pk[i].real.copy(), pk[i].imag.copy()
        pb_r, pb_i = pb[i].real.copy(), pb[i].imag.copy()
        good = True
        for e in range(n_exc):
            _solve(ar, ai, inv_r, inv_i, loads_r[e], loads_i[e], yr, yi)
            good &= _verified(zr, zi, loads_r[e], loads_i[e], yr, yi, zmax, ymax, rmax, tr, ti)
            if norms:
                _projected(pk_r, pk_i, pb_r, pb_i, omega, yr, yi, norm_f[i], e, tr, ti, acc)
                if has_point:
                    _projected(point_r, zero, zero, zero, omega, yr, yi, norm_u[i], e, tr, ti, acc)
            else:
                _components(pk_r, pk_i, pb_r, pb_i, omega, yr, yi, f_r[i], f_i[i], e, tr, ti)
                if has_point:
                    _components(point_r, zero, zero, zero, omega, yr, yi, u_r[i], u_i[i], e, tr, ti)
        ok[i] = good


def as_argument(a, dtype) -> np.ndarray:
    """``a`` as a C-contiguous, writable array of ``dtype`` (copied only if needed): numba
    compiles (and caches) one version per array type, read-only arrays being another type, so
    every call passes the same kinds of arrays as :func:`warm_up` does."""
    return np.require(a, dtype=dtype, requirements=["C", "W"])


_HELPERS = (
    "_nanmax",
    "_assemble",
    "_factor",
    "_solve",
    "_verified",
    "_row",
    "_projected",
    "_components",
)
_compiled = None


def _compile() -> None:
    """Wrap the helpers and the kernel in :func:`jit` once (numba compiles each on its first
    call, or loads it from the cache)."""
    global _compiled
    if _compiled is None:
        for name in _HELPERS:
            globals()[name] = jit(globals()[name])
        _compiled = jit(_kernel)


def _run(k_hat, h_hat, b_hat, pk, pb, point_hat, loads, omega, norms: bool):
    """Call the kernel for the norms (``norms``) or the vectors; returns its output arrays
    (norms (D, F, E) each, or real and imaginary parts (D, F, E, 3) each; the point's empty
    without a point) and ``ok``."""
    _compile()
    d, n = k_hat.shape[0], k_hat.shape[1]
    per_design = (len(omega), len(loads))

    def rows(wanted: bool, *last: int) -> np.ndarray:  # D rows if wanted, else none
        return np.empty(((d if wanted else 0), *per_design, *last))

    point = point_hat is not None
    norm_f, norm_u = rows(norms), rows(norms and point)
    f_r, f_i = rows(not norms, 3), rows(not norms, 3)
    u_r, u_i = rows(not norms and point, 3), rows(not norms and point, 3)
    ok = np.empty(d, dtype=np.bool_)
    _compiled(
        as_argument(k_hat, float),
        as_argument(h_hat, float),
        as_argument(b_hat, float),
        as_argument(pk, complex),
        as_argument(pb, complex),
        as_argument(np.zeros((0, n)) if point_hat is None else point_hat, float),
        as_argument(loads.real, float),
        as_argument(loads.imag, float),
        as_argument(omega, float),
        norm_f,
        norm_u,
        f_r,
        f_i,
        u_r,
        u_i,
        ok,
    )
    return norm_f, norm_u, f_r, f_i, u_r, u_i, ok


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
    loads = np.asarray(loads_hat, dtype=float)
    force, disp, *_, ok = _run(k_hat, h_hat, b_hat, pk, pb, point_hat, loads, omega, True)
    return force, (None if point_hat is None else disp), ok


def direct_vectors(k_hat, h_hat, b_hat, pk, pb, point_hat, loads_hat, omega):
    """Σ f and u(point) as complex vectors per design, speed and excitation, by compiled
    verified solves (as :func:`direct_responses`, complex loads allowed).

    Parameters
    ----------
    k_hat, h_hat, b_hat, pk, pb, point_hat, omega
        As for :func:`direct_responses`.
    loads_hat : numpy.ndarray
        L⁻¹q per excitation, real or complex (a rotating unbalance), (E, n).

    Returns
    -------
    tuple of numpy.ndarray
        Σ_s f_s (D, F, E, 3) complex [N per unit load], u(point) (D, F, E, 3) complex [m per
        unit load] or None, and ok (D,): every system of the design passed the backward-error
        check (the caller re-solves the others).
    """
    loads = np.asarray(loads_hat).reshape(-1, k_hat.shape[1])
    *_, f_r, f_i, u_r, u_i, ok = _run(k_hat, h_hat, b_hat, pk, pb, point_hat, loads, omega, False)
    total = f_r + 1j * f_i
    return total, (None if point_hat is None else u_r + 1j * u_i), ok


def warm_up() -> None:
    """Compile every kernel of the engine once, with the argument types the engine passes, so
    that numba's on-disk cache holds them (``make`` runs this after installing: a user's first
    sweep or search then loads the kernels instead of compiling them, about 5 s).

    The response kernels (norms and vectors, with and without a design point, real and
    complex loads) and the inertia count (:mod:`mountopt.batch.inertia`) are called on a
    3-coordinate system. Nothing happens without numba.
    """
    if not available:
        return
    from .inertia import negative_pivots

    n = 3
    k = np.eye(n)[None] * 4.0
    zero = np.zeros((1, n, n))
    damping = zero + 0.1 * np.eye(n)
    pk = np.zeros((1, 3, n), complex)
    omega = np.array([1.0, 2.0])
    for point in (None, np.eye(3, n)):
        direct_responses(k, zero, damping, pk, pk, point, np.ones((1, n)), omega)
        direct_vectors(k, zero, damping, pk, pk, point, np.ones((1, n), complex), omega)
    negative_pivots(k, np.array([1.0, 5.0]))
