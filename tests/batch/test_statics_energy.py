"""The energy fallback of the curve-type static point (``dynamics.nonlinear.energy_minimum``).

- On seeded random curves with nearly flat stretches (PCHIP end slopes clipped to 0), the
  kernel's damped Newton from δ = 0 fails on many designs (a singular tangent, or no
  convergence); with the fallback every symmetric design gets a verified point equal to an
  independent ``brentq`` on its one mount load, 4 F(d) = W, and every asymmetric one passes
  the kernel's element-by-element residual test, the batch engine returning the same point.
- A slope 0 on the way no longer crashes the batch solve (a singular stack), and a model
  without an equilibrium (the load beyond a curve gone flat) is named degenerate and flagged
  unsettled, never returned as a value.
- The curve's energy is the integral of its force (scipy ``quad``), so its gradient is the
  equilibrium residual the docstring's convexity argument uses.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from mountopt.analysis import build_study
from mountopt.batch import BatchEvaluator, statics
from mountopt.dynamics import nonlinear
from mountopt.dynamics.nonlinear import ForceDeflectionCurve, StaticNotConvergedError
from mountopt.dynamics.support import free_motions_of
from mountopt.model import Catalog
from mountopt.optimize import design_space

from .test_statics_verified import _flat_problem

# brentq on the one mount load converges to xtol 1e-15 m, rtol 4 ε; the kernel's point meets
# ‖r‖ ≤ 1e-12 W, i.e. a load error ≤ 1e-12 W, so d within 1e-12 W / F'(d) of the root. With
# F' ≥ ~1e-3 W/m on these curves that is ≤ 1e-9 m on d ~ 3e-3 m: 1e-10 relative would not be
# guaranteed there, so the assertion below is on the load (1e-10 relative) and on d where
# the slope allows it (the bound computed per design).
LOAD_RTOL = 1e-10
# The batch engine and the kernel solve the same equilibrium to the same residual test; two
# points that both meet it differ by at most ~1e-12 W / (smallest stiffness) in δ.
SAME_POINT_RTOL = 1e-8


def _problem(curve, cog, per_mount):
    """Four mounts of one curve type F under a box (``test_statics_verified._flat_problem``)."""
    return _flat_problem(points=curve, cog=cog, per_mount=per_mount, linear=False)


def _plateau_curve(rng):
    """Random increasing points, 40 % of the steps nearly flat (force rise × 1e-4)."""
    n = int(rng.integers(3, 6))
    d = np.r_[0.0, np.cumsum(rng.uniform(0.0005, 0.003, n))]
    rise = rng.uniform(1, 1000, n) * np.where(rng.random(n) < 0.4, 1e-4, 1.0)
    return np.c_[d, np.r_[0.0, np.cumsum(rise)]]


def _study(problem):
    space = design_space(problem)
    return build_study(problem, types=space.types_of(np.zeros(len(space.group_sizes), int)))


def _newton_alone_converges(study) -> bool:
    """The kernel's damped Newton from δ = 0 without the fallback (the old kernel)."""
    model = study.model
    balance = nonlinear._Balance(model, study.curves, model.gravity_load())
    free = free_motions_of(model)
    z = scipy.linalg.null_space(free.vectors.T) if free.count else np.eye(model.n_dofs)
    try:
        state, _ = nonlinear._newton(balance, z, 1e-12, 100)
    except nonlinear.UnderSupportedError:
        return False
    return balance.converged(state, 1e-12)


def _residual_ok(study, delta) -> bool:
    balance = nonlinear._Balance(study.model, study.curves, study.model.gravity_load())
    return balance.converged(balance.at(delta), 1e-12)


def test_symmetric_designs_damped_newton_fails_on_get_the_one_load_brentq_point():
    rng = np.random.default_rng(7)
    newton_failed = 0
    for _ in range(40):
        points = _plateau_curve(rng)
        per = points[-1, 1] * rng.uniform(0.3, 0.9999)
        study = _study(_problem(points.tolist(), [0.0, 0.3, 0.0], per))
        newton_failed += not _newton_alone_converges(study)
        point = nonlinear.operating_point(study.model, study.curves)
        assert _residual_ok(study, point.static.coordinates)
        curve = ForceDeflectionCurve(points[:, 0], points[:, 1])
        weight = np.linalg.norm(study.model.gravity_load())
        d_star = scipy.optimize.brentq(
            lambda d, c=curve, w=weight: float(c.force(d)) - w / 4,
            0.0,
            points[-1, 0],
            xtol=1e-15,
            rtol=4 * np.finfo(float).eps,
        )
        mounts = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        d = point.static.compression[mounts]
        np.testing.assert_allclose(curve.force(d), weight / 4, rtol=LOAD_RTOL)
        # d itself: within the load tolerance over the slope at the root, plus rounding
        slack = LOAD_RTOL * weight / 4 / float(curve.tangent(d_star)) + 1e-15
        np.testing.assert_allclose(d, d_star, rtol=1e-10, atol=slack)
    assert newton_failed >= 10, "the seeded curves must defeat the damped Newton often"


def test_asymmetric_designs_damped_newton_fails_on_get_a_verified_point_the_batch_agrees():
    rng = np.random.default_rng(11)
    failed = []
    while len(failed) < 12:
        points = _plateau_curve(rng)
        # loads well inside the curve, so an equilibrium exists despite the tilt
        per = points[-1, 1] * rng.uniform(0.3, 0.8)
        cog = [rng.uniform(-0.05, 0.05), 0.3, rng.uniform(-0.03, 0.03)]
        problem = _problem(points.tolist(), cog, per)
        study = _study(problem)
        if not _newton_alone_converges(study):
            failed.append(problem)
    for problem in failed:
        study = _study(problem)
        point = nonlinear.operating_point(study.model, study.curves)
        assert _residual_ok(study, point.static.coordinates)
        space = design_space(problem)
        evaluator = BatchEvaluator(space)
        choice = space.mount_indices(np.zeros((1, len(space.group_sizes)), int))
        state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
        assert not state.unsettled.any()
        mounts = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        np.testing.assert_allclose(
            state.compression[0], point.static.compression[mounts], rtol=SAME_POINT_RTOL
        )


# The last two points nearly level: PCHIP's end slope is clipped to 0, so beyond 3 mm the
# force stays at 2000.4 N and the tangent (and the curve mount's whole stiffness) is 0.
END_FLAT = [[0.0, 0.0], [0.001, 1000.0], [0.002, 2000.0], [0.003, 2000.4]]


def test_a_slope_zero_on_the_way_does_not_crash_the_batch_and_the_point_is_verified():
    problem = _problem(END_FLAT, [0.0, 0.3, 0.0], 2000.3)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    choice = space.mount_indices(np.zeros((3, len(space.group_sizes)), int))
    scale = np.array([[1.0] * 4, [1.0001] * 4, [1.0, 1.0, 1.0, 1.00005]])  # rubber factors
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice, scale)
    assert not state.unsettled.any()
    curve = ForceDeflectionCurve(*np.array(END_FLAT).T)
    np.testing.assert_allclose(curve.force(state.compression[0]), 2000.3, rtol=LOAD_RTOL)


def test_a_load_beyond_a_flat_curve_end_is_named_degenerate_and_flagged_unsettled():
    problem = _problem(END_FLAT, [0.0, 0.3, 0.0], 2000.5)  # 4 × 2000.4 N < W: no equilibrium
    study = _study(problem)
    with pytest.raises(StaticNotConvergedError, match="degenerate model") as err:
        nonlinear.operating_point(study.model, study.curves)
    assert "M1" in str(err.value) and "slope 0" in str(err.value)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    choice = space.mount_indices(np.zeros((1, len(space.group_sizes)), int))
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    assert state.unsettled.all()


def test_the_curve_energy_is_the_integral_of_its_force_inside_and_beyond_the_points():
    rng = np.random.default_rng(3)
    for _ in range(20):
        points = _plateau_curve(rng)
        curve = ForceDeflectionCurve(points[:, 0], points[:, 1])
        top = points[-1, 0]
        for d in (-0.3 * top, 0.37 * top, top, 1.6 * top):
            breaks = [p for p in points[:, 0] if min(0.0, d) < p < max(0.0, d)]
            exact, _ = scipy.integrate.quad(
                lambda x, c=curve: float(c.force(x)), 0.0, d, points=breaks or None, limit=200
            )
            # quad on a piecewise cubic with its breakpoints: exact to ~1e-14 relative
            scale = abs(float(curve.force(d)) * d) + 1e-300
            assert abs(float(curve.energy(d)) - exact) <= 1e-11 * scale


def test_a_falling_curve_is_refused_at_load_as_a_degenerate_model_naming_file_and_field():
    # the convexity argument needs F' >= 0: a snap-through curve never reaches the statics
    from mountopt.model.errors import InputError

    falling = [[0.0, 0.0], [0.001, 1000.0], [0.002, 900.0], [0.003, 2000.0]]
    kind = {"name": "F", "stiffness": [1e5, 2e5, 1e5], "force_deflection": falling}
    with pytest.raises(InputError, match="degenerate model: snap-through") as err:
        Catalog.from_data([("t.toml", {"family": "T", "types": [{**kind, "source": "x"}]})])
    assert "t.toml" in str(err.value) and "force_deflection[2]" in str(err.value)
