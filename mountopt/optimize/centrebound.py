"""Node bounds on the floor-force ratio T and on the floor force, by expansion about the
node's centre completion.

Notation as in :mod:`.nodebound` (whitened, W = K̂ + iΩB̂, f = QWy, (W − Ω²I)y = F̂, Q the
resultant operator checked there). With G = (Ω²I − W)⁻¹, W(W − Ω²I)⁻¹ = I + Ω²(W − Ω²I)⁻¹
gives f = QF̂ − Ω²QGF̂: the applied force less the inertia force.

**Expansion.** Let W₀ be the node's centre: every mount axis j at the midpoint of its
stiffness box, k₀_j = (lo_j + hi_j)/2, and of its damping box, b₀_j. Every completion is
W = W₀ + Δ with Δ = Σ_j (δk_j + iΩδb_j) ĝ_jĝ_jᵀ, |δk_j| ≤ h_j = (hi_j − lo_j)/2 and
|δb_j| ≤ d_j (the damping's half-width), j over every mount axis (translational and
rotational). From G⁻¹ = G₀⁻¹ − Δ, G = G₀ + G₀ΔG, applied twice,
G = G₀ + G₀ΔG₀ + G₀ΔG₀ΔG, hence

    f = f₀ + Σ_j (δk_j + iΩδb_j) v_j + R,
    f₀ = QF̂ − Ω²QG₀F̂,  v_j = −Ω²(QG₀ĝ_j)(ĝ_jᵀG₀F̂),  R = −Ω²QG₀ΔG₀ΔGF̂.

f₀ is the centre design's floor force, exactly (G₀ is symmetric, so QG₀ = (G₀Qᵀ)ᵀ).

**Bound.** Take a speed with σ = Ω² − λ_max(K̂_hi) > 0, K̂_hi the node's stiffest completion.

1. ‖G‖ ≤ 1/σ for every completion and for the centre (both have K̂ ⪯ K̂_hi; the proof of
   :mod:`.nodebound`, step 1: Re xᴴ(Ω²I − W)x = Ω²‖x‖² − xᴴK̂x ≥ σ‖x‖², whatever B̂).
2. −Ĥ ⪯ Σ_j δk_j ĝ_jĝ_jᵀ ⪯ Ĥ with Ĥ = Σ_j h_j ĝ_jĝ_jᵀ ⪰ 0, so the stiffness part of Δ has
   norm ≤ λ_max(Ĥ); likewise the damping part ≤ λ_max(D̂), D̂ = Σ_j d_j ĝ_jĝ_jᵀ; hence
   ‖Δ‖ ≤ ρ = λ_max(Ĥ) + Ω·λ_max(D̂), and ‖R‖ ≤ Ω²‖QG₀‖_F ρ²‖GF̂‖/σ (‖QG₀‖₂ ≤ ‖QG₀‖_F),
   with ‖GF̂‖ ≤ ‖F̂‖/σ, and, from GF̂ = G₀F̂ + G₀ΔGF̂ (so ‖GF̂‖ ≤ ‖G₀F̂‖ + (ρ/σ)‖GF̂‖),
   ‖GF̂‖ ≤ ‖G₀F̂‖/(1 − ρ/σ) when ρ < σ: the centre's own response, known exactly.
   (The cheaper ρ = Σ_j (h_j + Ωd_j)‖ĝ_j‖², by the triangle inequality, is also sound but
   cut less on ``heavy``: 495 k leaves screened instead of 395 k, 1.9× the time.)
3. For the unit vector u = f₀/|f₀| and every completion,
   |f₀ + Σ_j(δk_j + iΩδb_j)v_j| ≥ Re uᴴ(…) ≥ |f₀| − Σ_j (h_j|Re uᴴv_j| + Ωd_j|Im uᴴv_j|)
   (each δ ranges over its interval independently: a superset of the completions).
4. |f| ≥ step 3 − ‖R‖'s bound, and T, the maximum over the speeds and the excitations of
   |f|/A, is at least the largest of these over the speeds and excitations used.

**The floor force.** The ``floor_force`` objective is the maximum of peak(f) =
max_t |Re(f e^{iΩt})| (:mod:`.nodebound`, "The floor force"), a norm with peak(v) ≤ |v|, so
peak(f) ≥ peak(f₀ + Σ_j(…)v_j) − ‖R‖. For every real unit u and phase θ,
peak(v) ≥ uᵀRe(e^{iθ}v) = Re ũᴴv with ũ = e^{−iθ}u (a unit vector of ℂ³). Take θ where f₀'s
ellipse has its semi-major axis (tan 2θ = −2a·b/(|a|² − |b|²), f₀ = a + ib) and u along
r = Re(e^{iθ}f₀): then Re ũᴴf₀ = |r| = peak(f₀), and step 3 applies with this ũ in place of
f₀/|f₀|, in newtons (no division by A). Any θ would be sound; this one makes the centre exact.

**Where it helps.** The bound of :mod:`.nodebound` expands about K̂ = 0 and loses the
cancellation between the applied and the inertia force (f is a few per cent of the force
for an isolated machine), so near the modes its remainder swamps it. Here the centre's
force is exact and only the node's spread enters: linearly (step 3, exact for the linear
part) and quadratically (R); tight on small boxes (deep nodes), void on wide ones. Its
limits are those of :mod:`.nodebound` (constant forces, no loss factors, no tables, the
identity checked) plus σ > 0 at the speeds used.
"""

from __future__ import annotations

import numpy as np

from ..batch.layout import contract
from .evaluate import LayoutEvaluator

__all__ = ["centre_bound"]

#: Margin taken off the bound for the rounding of its own computation, relative to the sum of
#: the magnitudes of its terms (dense 6 × 6 complex solves of systems with σ > 0, ~1e-13).
ROUNDING = 1e-9
#: Smallest σ/Ω² used.
SIGMA_MIN = 1e-3
#: Speeds (indices into the 101) at which the bound is evaluated; any choice is sound. The
#: low end of the band first: where an isolated machine's T peaks.
SPEEDS = (0, 1, 3, 6, 12, 25, 50, 100)


def centre_bound(
    evaluator: LayoutEvaluator,
    q: np.ndarray,
    boxes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    lam_top: np.ndarray,
    speeds: tuple[int, ...] = SPEEDS,
    limit: float = np.inf,
    quantity: str = "transmissibility",
) -> np.ndarray:
    """A lower bound of T (or of the floor force) over every completion of each node, (N,)
    (0 where none holds).

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The evaluator (constant forces over one range; :class:`.nodebound.ForceBound`'s
        conditions checked by the caller).
    q : numpy.ndarray
        The resultant operator Q (:func:`.nodebound.resultant_operator`), (3, n).
    boxes : tuple of numpy.ndarray
        ``(k_lo, k_hi, b_lo, b_hi)``: per node and mount axis the least and largest stiffness
        [N/m, N m/rad] and damping [N s/m, N m s/rad] of any completion, each (N, m, 6).
    lam_top : numpy.ndarray
        λ_max(K̂_hi) of each node, (N,) [rad²/s²].
    speeds : tuple of int
        Indices into the running speeds at which the bound is evaluated.
    limit : float
        A node whose bound exceeds ``limit`` at some speed is not evaluated at the later
        speeds (for a cut only the comparison with ``limit`` matters; its value is still a
        lower bound, above ``limit``).
    quantity : {"transmissibility", "floor_force"}
        T [-], or the ``floor_force`` objective [N] (section "The floor force"; only where
        :attr:`.nodebound.ForceBound.floor_active`: the bound's speeds on the objective's grid).
    """
    if quantity not in ("transmissibility", "floor_force"):
        raise ValueError(f"no centre bound on {quantity!r}")
    k_lo, k_hi, b_lo, b_hi = boxes
    best = np.zeros(len(k_lo))
    if not len(k_lo):
        return best
    lay = evaluator.layout
    omega = evaluator.speed_omega
    k0, h = 0.5 * (k_lo + k_hi), 0.5 * (k_hi - k_lo)
    b0, d = 0.5 * (b_lo + b_hi), 0.5 * (b_hi - b_lo)
    stiff0 = lay.c0_hat + contract(k0, lay.basis_hat)  # (N, n, n)
    damp0 = lay.b0_hat + contract(b0, lay.basis_hat)
    # λ_max(Ĥ), λ_max(D̂) per node, (N, 2)
    spread = np.linalg.eigvalsh(contract(np.stack([h, d], axis=1), lay.basis_hat))[..., -1]
    g = _axis_vectors(lay)  # (J, n)
    hk, db = h.reshape(len(h), -1), d.reshape(len(d), -1)  # (N, J)
    loads = lay.loads_hat  # (E, n)
    rhs = np.concatenate([loads.T, q.T], axis=1).astype(complex)  # (n, E + 3)
    n, n_loads = lay.n, len(loads)
    for index in speeds:
        if index >= len(omega):
            continue
        w2 = float(omega[index]) ** 2
        sigma = w2 - lam_top
        ok = (sigma >= SIGMA_MIN * w2) & ~(best > limit)
        if not ok.any():
            continue
        system = w2 * np.eye(n) - stiff0[ok] - 1j * np.sqrt(w2) * damp0[ok]
        solved = np.linalg.solve(system, np.broadcast_to(rhs, (int(ok.sum()), *rhs.shape)))
        g0f, g0q = solved[:, :, :n_loads], solved[:, :, n_loads:]  # G₀F̂ (N, n, E), G₀Qᵀ (N, n, 3)
        qg_axis = np.matmul(g, g0q)  # QG₀ĝ_j, (N, J, 3)
        g_load = np.matmul(g, g0f)  # ĝ_jᵀG₀F̂, (N, J, E)
        q_norm = np.sqrt((g0q.real**2 + g0q.imag**2).sum(axis=(1, 2)))  # ‖QG₀‖_F
        rho = spread[ok, 0] + np.sqrt(w2) * spread[ok, 1]
        gamma = 1.0 / sigma[ok]  # ‖G₀‖, ‖G‖ ≤ 1/σ (step 1)
        shrink = np.where(rho * gamma < 1.0, 1.0 - rho * gamma, 0.0)
        for e in range(n_loads):
            f0 = q @ loads[e] - w2 * (g0f[:, :, e] @ q.T)  # (N, 3)
            size, u = _direction(f0, quantity)
            # uᴴv_j = −Ω²(ĝ_jᵀG₀F̂)·uᴴ(QG₀ĝ_j), (N, J)
            along = -w2 * g_load[:, :, e] * np.matmul(qg_axis, u.conj()[:, :, None])[:, :, 0]
            linear = (hk[ok] * np.abs(along.real)).sum(axis=1) + np.sqrt(w2) * (
                db[ok] * np.abs(along.imag)
            ).sum(axis=1)
            # ‖GF̂‖ ≤ min(‖F̂‖/σ, ‖G₀F̂‖/(1 − ρ/σ)) (step 2)
            response = np.linalg.norm(loads[e]) * gamma
            centre = np.linalg.norm(g0f[:, :, e], axis=1)
            safe = np.where(shrink > 0, shrink, 1.0)
            response = np.minimum(response, np.where(shrink > 0, centre / safe, np.inf))
            rest = w2 * q_norm * rho**2 * gamma * response
            value = np.where(size > 0, _combine(size, linear, rest), 0.0)
            if quantity == "transmissibility":
                value = value / lay.amplitudes[e]
            best[ok] = np.maximum(best[ok], value)
    return best


def _direction(f0: np.ndarray, quantity: str) -> tuple[np.ndarray, np.ndarray]:
    """(Re ũᴴf₀, ũ) per node: ũ = f₀/|f₀| for T; for the floor force ũ = e^{−iθ}r/|r| with
    r = Re(e^{iθ}f₀) at the phase θ of the ellipse's semi-major axis, so that
    Re ũᴴf₀ = |r| = peak(f₀) (module docstring, "The floor force")."""
    if quantity == "transmissibility":
        size = np.linalg.norm(f0, axis=1)
        return size, f0 / np.where(size > 0, size, 1.0)[:, None]
    a, b = f0.real, f0.imag  # |Re(e^{iθ}f₀)|² = |a cos θ − b sin θ|², largest at θ below
    theta = 0.5 * np.arctan2(-2.0 * (a * b).sum(axis=1), (a * a).sum(axis=1) - (b * b).sum(axis=1))
    r = a * np.cos(theta)[:, None] - b * np.sin(theta)[:, None]
    size = np.linalg.norm(r, axis=1)
    u = r / np.where(size > 0, size, 1.0)[:, None] * np.exp(-1j * theta)[:, None]
    return size, u


def _combine(size: np.ndarray, linear: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """|f| ≥ |f₀| − step 3's spread − ‖R‖'s bound, less the rounding margin [N]."""
    return size - linear - rest - ROUNDING * (size + linear + rest)


def _axis_vectors(lay) -> np.ndarray:
    """ĝ_j of every mount axis j = (mount, axis), (m·6, n): the whitened Jacobian rows, whose
    outer products are the layout's basis (ĝ_jĝ_jᵀ)."""
    g_hat = lay.jacobians @ lay.whiten.T  # (m, 6, n)
    return g_hat.reshape(-1, lay.n)
