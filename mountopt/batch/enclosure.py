"""A proof that one linear design's static loads and compressions stay within their limits for
every mount stiffness in the tolerance box, not only at its vertices.

For mounts stiff on several axes the static loads are rational functions of the factors
a ∈ [1 − TOL, 1 + TOL]ᵐ of higher degree and need not peak at a vertex
(:mod:`mountopt.batch.tolerance`). Here the box is covered by sub-boxes B (centre c,
half-widths h) and on each the loads are enclosed:

C(a) = C_c + ΔC with ΔC = Σ_t (a_t − c_t) K_t, K_t = G_tᵀ diag(k_t) G_t ⪰ 0 mount t's static
stiffness, and δ(a) = C(a)⁻¹ F_g. With M = C_c⁻¹ (symmetric),

    δ(a) − δ_c = −M ΔC δ(a),  so  ‖δ(a)‖ ≤ ‖δ_c‖ / (1 − ρ),  ρ = Σ_t h_t ‖M K_t‖₂ < 1,

and mount s's load-axis displacement u_s = g_sᵀ δ obeys (ΔC, M symmetric)

    |u_s(a) − u_s(c)| = |(ΔC M g_s)ᵀ δ(a)| ≤ Σ_t h_t ‖K_t M g_s‖ · ‖δ_c‖ / (1 − ρ) =: r_s.

Its compression −u_s then lies in [−u_s(c) − r_s, −u_s(c) + r_s] and its load
a_s k_sy (−u_s) in the product of that interval with [c_s − h_s, c_s + h_s]. A sub-box whose
enclosure meets every limit is proven; one that does not is bisected along the factor with
the largest h_t ‖M K_t‖, up to a budget. The floats carry a relative error of order
κ(C_c) ε; the enclosure is widened by 64 n κ(C_c) ε of each value, and a sub-box with
κ(C_c) ε > 1e-8 is not proven.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .candidates import per_mount

if TYPE_CHECKING:
    from .engine import BatchEvaluator

__all__ = ["BOX_BUDGET", "enclosure", "mount_matrices", "static_box_proof"]

#: Sub-boxes examined at most per design (each one n × n factorisation).
BOX_BUDGET = 1000


def mount_matrices(evaluator: BatchEvaluator, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """C₀ (joints, n × n) and every mount's static stiffness K_t (m, n, n) of one design."""
    layout = evaluator.layout
    m = len(k)
    c0 = layout.stiffness(np.zeros((1, m, 6)), whitened=False)[0]
    single = np.zeros((m, m, 6))
    single[np.arange(m), np.arange(m)] = k
    return c0, layout.stiffness(single, whitened=False) - c0


def static_box_proof(
    evaluator: BatchEvaluator,
    group_choice: np.ndarray,
    tolerance: float,
    broken: list | None = None,
) -> int | None:
    """Prove the load ratings and ``max_static_deflection`` of one design over the whole
    tolerance box (module docstring).

    Parameters
    ----------
    evaluator : BatchEvaluator
        Positions and design space (linear mounts only: no force–deflection curves).
    group_choice : numpy.ndarray
        The design's per-group candidate indices, (n_groups,).
    tolerance : float
        Relative stiffness tolerance TOL [-].
    broken : list, optional
        Receives the stiffness factors (m,) of a sub-box centre where a limit is broken, a
        counterexample inside the box (the vertices may all hold).

    Returns
    -------
    int or None
        The number of sub-boxes that proved it, or None when not proven (a limit broken
        inside the box, or the budget spent, or curves, or a singular stiffness).
    """
    broken = [] if broken is None else broken
    if evaluator.candidates.curves:
        return None
    choice = evaluator.space.mount_indices(np.atleast_2d(group_choice))[0]
    k = per_mount(evaluator.candidates.k, choice[None])[0]
    limits = per_mount(evaluator.candidates.load_range, choice[None])[0]
    deflection = evaluator.space.problem.design.max_static_deflection
    c0, mounts = mount_matrices(evaluator, k)
    g = evaluator.layout.jacobians[:, 1]  # (m, n): load-axis rows
    boxes = [(np.ones(len(k)), np.full(len(k), tolerance))]
    proven = examined = 0
    while boxes:
        centre, half = boxes.pop()
        examined += 1
        if examined > BOX_BUDGET:
            return None
        verdict, split = _enclose(
            c0, mounts, g, k, evaluator.layout.gravity, centre, half, limits, deflection
        )
        if verdict == "broken":
            broken.append(centre)
            return None
        if verdict is False:
            return None
        if verdict:
            proven += 1
            continue
        for sign in (-1.0, 1.0):
            h = half.copy()
            h[split] /= 2
            c = centre.copy()
            c[split] += sign * h[split]
            boxes.append((c, h))
    return proven


def enclosure(c0, mounts, g, k, gravity, centre, half):
    """Enclosures of every mount's compression [m] and load [N] over one sub-box.

    Returns
    -------
    dict or None
        ``compression`` and ``load`` at the centre (m,), their enclosures ``compression_lo``,
        ``compression_hi``, ``load_lo``, ``load_hi`` (m,) (None when ρ ≥ 1/2: not
        enclosed), and ``split``, the factor to bisect; None when C_c is not positive
        definite or too ill-conditioned for the floats (κ ε > 1e-8).
    """
    c = c0 + np.tensordot(centre, mounts, axes=1)
    try:
        factor = np.linalg.cholesky(c)
    except np.linalg.LinAlgError:
        return None
    eigen = np.linalg.eigvalsh(c)
    kappa, eps = eigen[-1] / eigen[0], np.finfo(float).eps
    if not kappa * eps <= 1e-8:
        return None
    inv = np.linalg.inv(factor)
    m_inv = inv.T @ inv  # C_c⁻¹
    delta = m_inv @ gravity
    spread = half * np.linalg.norm(m_inv @ mounts, ord=2, axis=(1, 2))  # h_t ‖M K_t‖
    rho = spread.sum()
    compression = -(g @ delta)
    out = {
        "compression": compression,
        "load": centre * k[:, 1] * compression,
        "split": int(np.argmax(spread)),
        "compression_lo": None,
        "compression_hi": None,
        "load_lo": None,
        "load_hi": None,
    }
    if rho >= 0.5:
        return out
    # r_s = Σ_t h_t ‖K_t M g_s‖ ‖δ_c‖ / (1 − ρ), plus the float pad
    km_g = np.einsum("tij,jk,sk->tsi", mounts, m_inv, g)  # K_t M g_s, (m, m, n)
    r = half @ np.linalg.norm(km_g, axis=2) * np.linalg.norm(delta) / (1 - rho)
    r += 64 * len(delta) * kappa * eps * (np.abs(compression) + np.linalg.norm(delta))
    lo, hi = compression - r, compression + r
    ends = np.stack([(centre + s * half) * k[:, 1] * d for s in (-1, 1) for d in (lo, hi)])
    out.update(compression_lo=lo, compression_hi=hi, load_lo=ends.min(0), load_hi=ends.max(0))
    return out


def _enclose(c0, mounts, g, k, gravity, centre, half, limits, deflection):
    """One sub-box: (True, _) proven, (False, _) not provable in floats, ("broken", _) a
    limit broken at its centre (a counterexample), (None, t) undecided, split factor t."""
    box = enclosure(c0, mounts, g, k, gravity, centre, half)
    if box is None:
        return False, 0
    load, compression = box["load"], box["compression"]
    if np.any(load < limits[:, 0]) or np.any(load > limits[:, 1]):
        return "broken", box["split"]
    if deflection is not None and np.any(compression > deflection):
        return "broken", box["split"]
    if box["load_lo"] is None:
        return None, box["split"]
    ok = (box["load_lo"] >= limits[:, 0]) & (box["load_hi"] <= limits[:, 1])
    if deflection is not None:
        ok &= box["compression_hi"] <= deflection
    return (True, box["split"]) if ok.all() else (None, box["split"])
