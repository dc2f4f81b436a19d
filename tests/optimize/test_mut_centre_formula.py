"""The centre bound computes the formula its docstring proves, node by node.

``test_centrebound.py`` proves the bound is sound (never above the best completion) and that
each term is needed. A term that is computed too small (a wrong norm, a wrong power) keeps it
sound on those nodes and passes there, and the bound is then unproven. This test recomputes
the bound of :mod:`mountopt.optimize.centrebound` (module docstring, steps 1–4) for every
node and speed with plain numpy, one node at a time, from the whitened Jacobian rows ĝ_j
rather than the layout's contracted basis, and with ``numpy.linalg.norm(…, "fro")`` for
‖QG₀‖_F. It is written from the docstring, not from the vectorised code.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.centrebound import ROUNDING, SIGMA_MIN, SPEEDS, centre_bound
from mountopt.optimize.evaluate import LayoutEvaluator

from .random_nodes import random_machine, random_nodes
from .test_centrebound import REST_DECIDES
from .test_nodebound_remainder import _coupled_machine


def _reference(evaluator, q, boxes, lam) -> tuple[np.ndarray, np.ndarray, int]:
    """(bound, the size of its largest term, how many (node, speed, excitation) had a
    remainder above 1e-6 of |f₀|) of every node, T, from the docstring's steps."""
    lay = evaluator.layout
    g = (lay.jacobians @ lay.whiten.T).reshape(-1, lay.n)  # ĝ_j, (J, n)
    k_lo, k_hi, b_lo, b_hi = (np.reshape(b, (len(b), -1)) for b in boxes)
    best, scale, remainders = np.zeros(len(k_lo)), np.zeros(len(k_lo)), 0
    for i in range(len(k_lo)):
        k0, h = 0.5 * (k_lo[i] + k_hi[i]), 0.5 * (k_hi[i] - k_lo[i])
        b0, d = 0.5 * (b_lo[i] + b_hi[i]), 0.5 * (b_hi[i] - b_lo[i])
        stiff0 = lay.c0_hat + (g.T * k0) @ g  # K̂₀ = Ĉ₀ + Σ_j k₀_j ĝ_jĝ_jᵀ
        damp0 = lay.b0_hat + (g.T * b0) @ g
        spread_k = np.linalg.eigvalsh((g.T * h) @ g)[-1]  # λ_max(Ĥ)
        spread_b = np.linalg.eigvalsh((g.T * d) @ g)[-1]  # λ_max(D̂)
        for index in SPEEDS:
            if index >= len(evaluator.speed_omega):
                continue
            omega = float(evaluator.speed_omega[index])
            sigma = omega**2 - lam[i]  # step 1
            if sigma < SIGMA_MIN * omega**2:
                continue
            g0 = np.linalg.inv(omega**2 * np.eye(lay.n) - stiff0 - 1j * omega * damp0)
            rho = spread_k + omega * spread_b  # step 2: ‖Δ‖ ≤ ρ
            q_norm = np.linalg.norm(q @ g0, "fro")  # ‖QG₀‖_F
            for e, load in enumerate(lay.loads_hat):
                f0 = q @ load - omega**2 * (q @ (g0 @ load))  # the centre's floor force
                size = np.linalg.norm(f0)
                if size == 0:
                    continue
                u = f0 / size
                v = -(omega**2) * (q @ g0 @ g.T) * (g @ g0 @ load)  # v_j, (3, J)
                along = u.conj() @ v  # uᴴv_j
                linear = h @ np.abs(along.real) + omega * (d @ np.abs(along.imag))  # step 3
                response = np.linalg.norm(load) / sigma  # ‖GF̂‖ ≤ ‖F̂‖/σ
                if rho < sigma:  # or the centre's response / (1 − ρ/σ)
                    response = min(response, np.linalg.norm(g0 @ load) / (1 - rho / sigma))
                rest = omega**2 * q_norm * rho**2 * response / sigma  # ‖R‖'s bound
                remainders += rest > 1e-6 * size
                terms = size + linear + rest
                value = (size - linear - rest - ROUNDING * terms) / lay.amplitudes[e]
                best[i] = max(best[i], value)
                scale[i] = max(scale[i], terms / lay.amplitudes[e])
    return best, scale, remainders


def _machines():
    for seed in range(4):
        problem, rng = random_machine(seed)
        yield f"random {seed}", LayoutEvaluator(design_space(problem)), rng
    for seed in REST_DECIDES[:2]:
        yield f"coupled {seed}", _coupled_machine(seed), np.random.default_rng(seed)


@pytest.mark.parametrize("depth_from_leaves", [1, 2])
def test_the_centre_bound_is_its_docstring_formula(depth_from_leaves):
    positive = remainders = 0
    for name, evaluator, rng in _machines():
        depth = len(evaluator.space.group_sizes) - depth_from_leaves
        if depth < 1:
            continue
        search, boxes, lam, _, _ = random_nodes(evaluator, depth, 40, rng)
        q = search.force.q
        bound = centre_bound(evaluator, q, boxes, lam)
        expected, scale, used = _reference(evaluator, q, boxes, lam)
        # the same terms summed in another order, and inv against solve: rounding of the
        # order of 1e-13 of the largest term (6 × 6 complex systems with σ ≥ 1e-3 Ω²)
        assert np.all(np.abs(bound - expected) <= 1e-10 * scale + 1e-300), name
        positive += int(np.sum(expected > 0))
        remainders += used
    # not vacuous: bounds that hold, and remainders large enough that a wrong norm shows
    assert positive > 50
    assert remainders > 100
