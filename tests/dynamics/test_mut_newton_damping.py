"""Damped Newton of the nonlinear statics (``dynamics/nonlinear._newton``) against the same
iteration written out on the one equation it reduces to, 4 F(d) = W.

Written for issue 19: accepting a step whose residual is below 2 ‖r‖ instead of
(1 − 10⁻⁴ t) ‖r‖ survived, because on every tested curve the full Newton step already
reduced the residual, or overshot so far that even twice the residual was exceeded; the
answer is the same either way, only the path (and the safety on strongly progressive
curves the docstring claims) changes.

The machine: a box centred over four identical, parallel mounts on one progressive curve.
Gravity then compresses the four mounts equally and moves nothing else, so Newton on the six
coordinates is Newton on the compression d: step s = (W − 4 F(d)) / (4 F'(d)), accepted at
the first t of 1, 1/2, 1/4, … with |4 F(d + t s) − W| < (1 − 10⁻⁴ t) |4 F(d) − W| (or t < 10⁻⁶).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.dynamics.nonlinear import ForceDeflectionCurve, _Balance, _newton, operating_point

from .reference_models import box_on_four_mounts

MODEL = box_on_four_mounts(height=0.4)
WEIGHT = MODEL.bodies[0].mass * MODEL.gravity  # [N]
K, D0 = 5.0e5, WEIGHT / 4 / 5.0e5  # F(d) = K d (1 + (d/D0)²): stiffens 2× at the static load
_D = np.linspace(0.0, 0.03, 31)
CURVE = ForceDeflectionCurve(_D, K * _D * (1.0 + (_D / D0) ** 2))


def _scalar_iterates(count: int) -> tuple[list[float], list[float]]:
    """Compressions [m] and step lengths t [-] of the damped Newton on 4 F(d) = W."""
    d, ds, ts = 0.0, [], []
    for _ in range(count):
        residual = abs(4.0 * float(CURVE.force(d)) - WEIGHT)
        step = (WEIGHT - 4.0 * float(CURVE.force(d))) / (4.0 * float(CURVE.tangent(d)))
        t = 1.0
        while abs(4.0 * float(CURVE.force(d + t * step)) - WEIGHT) >= (1 - 1e-4 * t) * residual:
            if t < 1e-6:
                break
            t *= 0.5
        d += t * step
        ds.append(d)
        ts.append(t)
    return ds, ts


def test_the_full_newton_step_from_rest_overshoots_and_is_halved():
    # The premise: from rest the tangent is the initial slope, the full step compresses the
    # mounts to W / (4 F'(0)), where the residual is 1.28 W (> W, < 2 W): a step that makes
    # the residual grow must be cut.
    full = WEIGHT / (4.0 * float(CURVE.tangent(0.0)))
    grown = abs(4.0 * float(CURVE.force(full)) - WEIGHT) / WEIGHT
    assert 1.0 < grown < 2.0
    _, ts = _scalar_iterates(1)
    assert ts == [0.5]
    balance = _Balance(MODEL, dict.fromkeys(range(4), CURVE), MODEL.gravity_load())
    state, iterations = _newton(balance, np.eye(MODEL.n_dofs), 1e-12, 1)
    assert iterations == 1
    assert np.linalg.norm(state.residual) < WEIGHT
    # the halved step, not the full one: the box sinks by half of W / (4 F'(0))
    assert -state.delta[1] == pytest.approx(0.5 * full, rel=1e-12)


def test_every_newton_iterate_follows_the_damped_scalar_iteration():
    # Stopped after k = 1 … 4 iterations (before convergence), the kernel's iterate is the
    # scalar one: the same steps, the same backtracking. Tolerance 1e-10 relative: the kernel
    # sums four mounts and solves 6×6 by Cholesky, round-off ~1e-15 per iterate, amplified at
    # most by the contraction of the iteration.
    balance = _Balance(MODEL, dict.fromkeys(range(4), CURVE), MODEL.gravity_load())
    ds, _ = _scalar_iterates(4)
    norms = [np.linalg.norm(balance.at(np.zeros(MODEL.n_dofs)).residual)]
    for k, d in enumerate(ds, start=1):
        state, iterations = _newton(balance, np.eye(MODEL.n_dofs), 1e-12, k)
        assert iterations == k
        assert -state.delta[1] == pytest.approx(d, rel=1e-10)
        others = np.delete(state.delta, 1)  # the symmetric layout moves nothing else
        assert np.abs(others).max() < 1e-12 * abs(d)
        norms.append(np.linalg.norm(state.residual))
    # and each accepted step reduced the residual (the sufficient decrease)
    assert all(b < a for a, b in itertools.pairwise(norms))


def test_the_operating_point_carries_the_weight_at_the_curves_inverse():
    # The end of the path: each mount carries W/4 at the compression the curve's inverse
    # (bracketed root, 1e-15 m) gives; 1e-10 relative covers Newton's 1e-12 ‖F_g‖ stop.
    point = operating_point(MODEL, dict.fromkeys(range(4), CURVE))
    want = CURVE.compression_at(WEIGHT / 4.0)
    np.testing.assert_allclose(point.static.compression, want, rtol=1e-10)
    np.testing.assert_allclose(
        point.static.force.sum(axis=0), [0.0, -WEIGHT, 0.0], atol=1e-9 * WEIGHT
    )
