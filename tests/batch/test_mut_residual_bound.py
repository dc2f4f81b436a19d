"""The batched residual bound of curve-type static points is the kernel's own test.

:func:`mountopt.batch.verify.residual_bound` is documented as the kernel's acceptance test of
:func:`mountopt.dynamics.nonlinear.operating_point` (``_Balance.converged``: ‖residual‖ ≤
tol · max(‖F_g‖, 1 N) + ``_residual_floor``) with two norms of the floor replaced by their
triangle-inequality upper bounds, ‖C‖₂ ≤ ‖C₀‖_F + Σ_sa |k_sa| ‖g_sa‖² and ‖G_sᵀ f_s‖ ≤
Σ_a |f_sa| ‖g_sa‖. Where those bounds are equalities — one loaded axis of one mount and no
joints: C = k g gᵀ has spectral norm |k| ‖g‖², and G_sᵀ f_s = f g — the batched bound must
be the kernel's to round-off. Proved here on the 600 kg box (no joints: C₀ = 0), every
mount and translational axis, random secant stiffnesses and static coordinates, against
``_residual_floor`` and ``_Balance`` called on the kernel's own quantities, and the residual
itself against ``_Balance.at`` for linear mounts (every axis loaded). Issue 19: the floor's
constant 64 n ε changed to 65 n ε passed every selected test.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.batch import BatchEvaluator, verify
from mountopt.dynamics.nonlinear import _Balance, _residual_floor
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem

# Both sides are sums of a few products of the same numbers, in another order: the spectral
# norm of the rank-one k g gᵀ (numpy's SVD) and |k| ‖g‖² agree to a few ulp, ‖f g‖ and
# |f| ‖g‖ likewise, so 1e-12 relative leaves a margin of 1000; a floor constant changed by
# one (64 → 65: 1.6 %) or a dropped term (each at least ~1e-4 of the floor here) is far out.
FLOOR_RTOL = 1e-12
# The residual: Σ_sa f_sa g_sa + C₀ δ − F_g summed per axis (batch) and per element (kernel);
# its terms are ~1e4 N and it is ~1e3–1e4 N, so round-off is ≤ 1e-15 relative of it.
RESIDUAL_RTOL = 1e-12


def _box():
    problem = box_problem()
    space = design_space(problem)
    layout = BatchEvaluator(space).layout
    assert not layout.c0.any()  # one body and no joints: C₀ = 0
    return problem, space, layout


def test_with_one_loaded_mount_axis_the_floor_is_the_kernels_round_off_floor():
    _, _, layout = _box()
    rng = np.random.default_rng(19)
    m, n = layout.jacobians.shape[0], layout.n
    checked = 0
    for s in range(m):
        for a in range(3):
            for _ in range(5):
                k = 10.0 ** rng.uniform(4, 8)
                delta = rng.normal(scale=10.0 ** rng.uniform(-5, -2), size=n)
                k_secant = np.zeros((1, m, 6))
                k_secant[0, s, a] = k
                _, floor = verify.residual_bound(layout, k_secant, delta[None], tol=0.0)
                g = layout.jacobians[s, a]
                force = k * (g @ delta)
                want = _residual_floor(
                    k * np.outer(g, g), delta, float(np.linalg.norm(force * g)), layout.gravity
                )
                assert floor[0] == pytest.approx(want, rel=FLOOR_RTOL, abs=0.0)
                checked += 1
    assert checked == m * 3 * 5


def test_the_bound_adds_the_kernels_relative_tolerance_of_the_weight():
    """tol · max(‖F_g‖, 1 N), the kernel's ``_Balance.scale``: on the box's weight (5.9 kN)
    and on the same layout with its gravity load scaled to 0.06 N (below the 1 N floor)."""
    problem, _, layout = _box()
    rng = np.random.default_rng(20)
    m, n = layout.jacobians.shape[0], layout.n
    k_secant = np.zeros((3, m, 6))
    k_secant[..., :3] = 10.0 ** rng.uniform(4, 7, size=(3, m, 3))
    delta = rng.normal(scale=1e-3, size=(3, n))
    model = build_study(problem).model
    for weight in (1.0, 1e-5):
        light = copy.copy(layout)
        light.gravity = layout.gravity * weight
        balance = _Balance(model, {}, light.gravity)
        for tol in (1e-9, 1e-6):
            _, with_tol = verify.residual_bound(light, k_secant, delta, tol=tol)
            _, floor = verify.residual_bound(light, k_secant, delta, tol=0.0)
            # the same floor (4e-9 to 8e-9 N here) added once: the difference is tol·scale
            # (≥ 1e-9 N) up to one rounding of the sum, ε·(floor + term) ≤ 3e-15 of the term
            np.testing.assert_allclose(with_tol - floor, tol * balance.scale, rtol=1e-12)
            assert (floor > 0).all()


def test_with_linear_mounts_the_residual_is_the_kernels_element_by_element_residual():
    problem, space, layout = _box()
    rng = np.random.default_rng(21)
    for _ in range(6):
        groups = np.array([rng.integers(0, size) for size in space.group_sizes])
        model = build_study(problem, types=space.types_of(groups)).model
        mounts = layout.mount_elements
        k_secant = np.zeros((1, len(mounts), 6))
        k_secant[0, :, :3] = [model.elements[s].stiffness for s in mounts]
        delta = rng.normal(scale=1e-3, size=layout.n)
        norm, _ = verify.residual_bound(layout, k_secant, delta[None])
        balance = _Balance(model, {}, model.gravity_load())
        want = np.linalg.norm(balance.at(delta).residual)
        assert norm[0] == pytest.approx(want, rel=RESIDUAL_RTOL, abs=0.0)
