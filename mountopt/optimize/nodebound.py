"""Node bounds on the floor-force ratio T and on the floor force above every suspension mode.

Notation (whitened, M = L Lᵀ, y = Lᵀδ): under the harmonic load F̂ = L⁻¹F at Ω a design moves by
(W − Ω²I)y = F̂ with W = K̂ + iΩB̂, and its total floor force is f = Σ_s R_sᵀ(k_s + iΩb_s)e_s.

**Identity.** When every stiffness and damping that is not a mount's is internal (joints
between bodies: equal and opposite forces), f = QWy for one fixed 3 × n matrix Q (the
resultant of the generalised forces). Q is found from the layout, and the identity is checked
on its arrays (Q ĝ_saĝ_saᵀ equals the force basis of every translational mount axis, is zero
for every rotational axis, and Q annihilates the joints' Ĉ₀, B̂₀, Ĥ₀); where the check fails
the bound is off. Then, since W(W − Ω²I)⁻¹ = I + Ω²(W − Ω²I)⁻¹ and
(I − X)⁻¹ = I + X(I − X)⁻¹ with X = W/Ω²,

    f = −Ω⁻² QWF̂ − Ω⁻² QW²(Ω²I − W)⁻¹F̂ = f₁ + r.

**Bound.** Every completion of a node has 0 ⪯ K̂ ⪯ K̂_hi and 0 ⪯ B̂ ⪯ B̂_hi (per-mount values
between the softest and the stiffest candidate left; each mount axis adds a positive
semi-definite term). Take a speed with σ = Ω² − λ_max(K̂_hi) > 0.

1. The remainder: for every x, ‖(Ω²I − W)x‖‖x‖ ≥ Re xᴴ(Ω²I − W)x = Ω²‖x‖² − xᴴK̂x ≥ σ‖x‖²
   (xᴴK̂x and xᴴB̂x are real), so ‖(Ω²I − W)⁻¹‖ ≤ 1/σ, and with
   ‖W‖ ≤ λ_max(K̂_hi) + Ω·λ_max(B̂_hi): ‖r‖ ≤ Ω⁻²‖Q‖‖W‖²‖F̂‖/σ.
2. The leading term is linear in the mount values: −Ω²f₁ = QWF̂ = Σ_j (k_j + iΩb_j) w_j over the
   translational mount axes j, w_j = (ĝ_jᵀF̂) r_j (r_j the axis in global coordinates), so
   Ω⁴|f₁|² = |Σ_j k_j w_j|² + Ω²|Σ_j b_j w_j|², and for any unit vector u and every c in the
   box lo ≤ c ≤ hi, |Σ_j c_j w_j| ≥ uᵀΣ_j c_j w_j ≥ Σ_j min(lo_j uᵀw_j, hi_j uᵀw_j) (u: the
   direction of the box's centre's vector; k and b are boxed independently, a superset of
   the completions).
3. Hence |f| ≥ |f₁| − ‖r‖ for every completion, and T — the maximum over the speeds and the
   excitations of |f|/A — is at least the largest of these over the speeds and excitations
   used.

**Limits.** Only speeds above every mode of the node's stiffest completion, tight only well
above them (‖r‖/|f₁| ≈ ‖W‖/σ); constant forces over one speed range (the engine's fast path);
no loss factors and no frequency tables (then the bound is off); the mounts' operating
stiffness bracketed by :meth:`~mountopt.batch.BatchEvaluator.stiffness_bounds` (curve types
included). A bound on T (the ``transmissibility`` objective and ``max_transmissibility``) and
on the floor force (below).

**Where the remainder decides.** In modal form (undamped, K̂φ_i = λ_iφ_i, c_i = Qφ_iφ_iᵀF̂)
f = −Σ_i λ_i/(Ω² − λ_i) c_i and f₁ = −Σ_i λ_i/Ω² c_i: every term is amplified by
Ω²/(Ω² − λ_i) > 1, the stiffer modes' by more. With one degree of freedom, or terms pointing
the same way, |f| > |f₁| and the remainder only loosens the bound; when a stiff mode's term
opposes the soft ones', |f| < |f₁| and without the remainder the bound is false. That
happens on inclined, anisotropic mounts under a force far from the centre of gravity with
the band just above the top mode: the first-order term alone is up to 1.8× the best
completion's T on a node there (``tests/optimize/test_nodebound_remainder.py``).

**The floor force.** The ``floor_force`` objective is max over the excitations and the speeds
of A·peak(f/A) = peak(f), peak(v) = max_t |Re(v e^{iΩt})| the semi-major axis of the
ellipse a harmonic vector traces (:func:`mountopt.dynamics.excitation.peak_force`); it is
*not* A·T: peak(v) lies between |v|/√2 and |v|. But peak is a norm on ℂ³ (a maximum of
norms of real-linear maps) with peak(v) ≤ |v|, so peak(f) ≥ peak(f₁) − |r|. With real loads
F̂ (constant forces) the vectors w_j are real, Re f₁ = −Ω⁻²Σ_j k_j w_j and
Im f₁ = −Ω⁻¹Σ_j b_j w_j, and peak(f₁) ≥ max(|Re f₁|, |Im f₁|) (the cycle at t = 0 and a
quarter period later). Hence, with step 2's box bounds,
peak(f) ≥ max(stiff, Ω·damp)/Ω² − ‖r‖'s bound, in newtons, at every speed of the grid on
which the objective is read: the running case's grid, required equal to the bound's own
(``floor_active``). ``floor_transmissibility`` is a different quantity (the motion of the
design point under floor motion) and gets no node bound from this.

**No node bound on the displacement.** Above the modes the point's motion is
u = P̂y = −Ω⁻²P̂F̂ − Ω⁻²P̂W(Ω²I − W)⁻¹F̂: its leading term, the mass line, does not depend on
the mounts at all, so the bound it gives, Ω⁻²(|P̂F̂| − ‖P̂‖‖W‖‖F̂‖/σ), is the same for every
node up to the remainder, largest where the node is softest, and below every completion's
value whenever the stiffness raises |u| (one degree of freedom: |u| = F/(mΩ² − k) > F/(mΩ²)).
|u| is not monotone in the stiffness either, so no ordering of nodes by stiffness is sound.
Counterexample (vertical translation and pitch: m = 100 kg, J = 10 kg m², two vertical
springs at x = ∓0.5 m, 1 N vertical at x = 0.726 m, point at x = 0.0829 m, 33.9 Hz):
k = (5.19e5, 1.17e4) N/m gives |u| = 2.92e-7 m, the stiffer k = (8.97e5, 1.37e4) N/m
(top mode 28.2 Hz, below the speed) gives 1.39e-7 m; the mass line is 3.53e-7 m, so both
sit below it (a stiff mode's term cancels part of it, as for f). Not used: the leaf cascade
bounds the displacement.
"""

from __future__ import annotations

import numpy as np

from ..batch.layout import contract
from .evaluate import LayoutEvaluator

__all__ = ["ForceBound", "resultant_operator"]

#: Relative agreement required of the identity's checks on the layout's arrays.
IDENTITY_RTOL = 1e-9
#: Margin taken off the bound for the rounding of its own computation, relative to the sum of
#: its terms' magnitudes (sums of products, ~1e-14 relative).
ROUNDING = 1e-9
#: Smallest σ/Ω² used (below it the remainder term swamps the bound anyway).
SIGMA_MIN = 1e-3
#: Speeds (indices into the 101) at which the bound is evaluated; any choice is sound.
SPEEDS = (0, 2, 5, 10, 20, 35, 60, 100)


def resultant_operator(evaluator: LayoutEvaluator) -> np.ndarray | None:
    """Q with f = Q(K̂ + iΩB̂)y for every design (module docstring), or None if the layout's
    arrays do not satisfy the identity.

    Q solves, in least squares, Q ĝ_saĝ_saᵀ = force basis (translational axes), = 0
    (rotational axes), Q Ĉ₀ = Q B̂₀ = Q Ĥ₀ = 0, each block scaled to unit size; every equation
    is then checked to a relative :data:`IDENTITY_RTOL`.
    """
    lay = evaluator.layout
    n = lay.n
    blocks = [
        (
            lay.basis_hat[:, :3].transpose(2, 0, 1, 3).reshape(n, -1),
            lay.force_basis_hat.transpose(2, 0, 1, 3).reshape(3, -1),
        ),
        (lay.basis_hat[:, 3:].transpose(2, 0, 1, 3).reshape(n, -1), None),
        (lay.c0_hat, None),
        (lay.b0_hat, None),
        (lay.h0_hat, None),
    ]
    xs, ys = [], []
    for x, y in blocks:
        size = float(np.abs(x).max(initial=0.0))
        if size == 0.0:
            continue
        xs.append(x / size)
        ys.append(np.zeros((3, x.shape[1])) if y is None else y / size)
    x, y = np.hstack(xs), np.hstack(ys)
    q = np.linalg.lstsq(x.T, y.T, rcond=None)[0].T  # (3, n)
    residual = np.abs(q @ x - y).max(initial=0.0)
    if not residual <= IDENTITY_RTOL * max(1.0, float(np.abs(q).max())):
        return None
    return q


class ForceBound:
    """The node bound on T of one search (module docstring); ``active`` when it applies.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The evaluator.
    """

    def __init__(self, evaluator: LayoutEvaluator) -> None:
        self.evaluator = evaluator
        lay = evaluator.layout
        self.q = None
        usable = (
            evaluator.constant_forces
            and evaluator.speed_omega is not None
            and len(lay.amplitudes) > 0
            and not evaluator.kernel.hysteretic
            and not evaluator.has_tables
            and not np.any(evaluator.candidates.b < 0)
            and not np.any(evaluator.candidates.k < 0)
        )
        if usable:
            self.q = resultant_operator(evaluator)
        self.active = self.q is not None
        # The floor force is read on the running case's grid: the bound's speeds must be on it.
        running = evaluator.running
        self.floor_active = (
            self.active
            and len(running) == 1
            and np.array_equal(running[0][1], evaluator.speed_omega)
        )
        if self.active:
            self.q_norm = float(np.linalg.norm(self.q, 2))
            # w_j per excitation, translational mount axes: (E, m·3, 3)
            w = np.einsum("sabi,ei->esab", lay.force_basis_hat, lay.loads_hat)
            self.w = w.reshape(len(lay.loads_hat), -1, 3)
            self.load_norm = np.linalg.norm(lay.loads_hat, axis=1)

    def lower_bound(
        self,
        k_lo: np.ndarray,
        k_hi: np.ndarray,
        b_lo: np.ndarray,
        b_hi: np.ndarray,
        lam_top: np.ndarray,
        quantity: str = "transmissibility",
    ) -> np.ndarray:
        """A lower bound of T (or of the floor force) over every completion of each node, (N,)
        (0 where none holds).

        Parameters
        ----------
        k_lo, k_hi : numpy.ndarray
            Per node and mount, the softest and stiffest stiffness of any completion, (N, m, 6).
        b_lo, b_hi : numpy.ndarray
            The same for the damping, (N, m, 6).
        lam_top : numpy.ndarray
            λ_max(K̂_hi) of each node, (N,) [rad²/s²].
        quantity : {"transmissibility", "floor_force"}
            T [-] (module docstring, step 3), or the ``floor_force`` objective [N] (section
            "The floor force"); the latter only where :attr:`floor_active`.
        """
        best = np.zeros(len(k_lo))
        if quantity not in ("transmissibility", "floor_force"):
            raise ValueError(f"no node bound on {quantity!r}")
        active = self.active if quantity == "transmissibility" else self.floor_active
        if not active or not len(k_lo):
            return best
        omega = self.evaluator.speed_omega
        lay = self.evaluator.layout
        top_b = np.linalg.eigvalsh(lay.b0_hat + contract(b_hi, lay.basis_hat))[:, -1]
        shape = (len(k_lo), -1)
        klo, khi = k_lo[..., :3].reshape(shape), k_hi[..., :3].reshape(shape)
        blo, bhi = b_lo[..., :3].reshape(shape), b_hi[..., :3].reshape(shape)
        amplitudes = self.evaluator.layout.amplitudes
        for e, w in enumerate(self.w):
            stiff = _box_norm_bound(klo, khi, w)  # ≤ |Σ k_j w_j| (step 2)
            damp = _box_norm_bound(blo, bhi, w)  # ≤ |Σ b_j w_j|
            for index in SPEEDS:
                if index >= len(omega):
                    continue
                w2 = omega[index] ** 2
                sigma = w2 - lam_top
                ok = sigma >= SIGMA_MIN * w2
                if quantity == "transmissibility":  # |f₁| ≥ √(stiff² + Ω²damp²)/Ω²
                    lead = np.sqrt(stiff**2 + w2 * damp**2) / w2
                else:  # peak(f₁) ≥ max(|Re f₁|, |Im f₁|) ≥ max(stiff, Ω·damp)/Ω²
                    lead = np.maximum(stiff, np.sqrt(w2) * damp) / w2
                size_w = np.maximum(lam_top, 0.0) + np.sqrt(w2) * np.maximum(top_b, 0.0)
                rest = self.q_norm * size_w**2 * self.load_norm[e] / (w2 * np.where(ok, sigma, 1.0))
                value = lead - rest - ROUNDING * (lead + rest)  # [N]
                if quantity == "transmissibility":
                    value = value / amplitudes[e]
                best = np.where(ok, np.maximum(best, value), best)
        return best


def _box_norm_bound(lo: np.ndarray, hi: np.ndarray, w: np.ndarray) -> np.ndarray:
    """A lower bound of min |Σ_j c_j w_j| over lo ≤ c ≤ hi, per row, (N,) (step 2).

    Parameters
    ----------
    lo, hi : numpy.ndarray
        (N, J) bounds of the coefficients.
    w : numpy.ndarray
        (J, 3) vectors.
    """
    centre = 0.5 * (lo + hi) @ w  # (N, 3)
    length = np.linalg.norm(centre, axis=1)
    u = centre / np.where(length > 0, length, 1.0)[:, None]
    along = u @ w.T  # (N, J): uᵀw_j
    bound = np.minimum(lo * along, hi * along).sum(axis=1)
    return np.where(length > 0, np.maximum(bound, 0.0), 0.0)
