"""Every curve-type static point the engine returns is verified, or it is flagged.

- Property: on random curve designs (single bodies and two-body gensets on stiff joints,
  ``test_statics_curves._problem``) every static point not flagged ``unsettled`` meets the
  kernel's own equilibrium test (:meth:`mountopt.dynamics.nonlinear._Balance.converged`, the
  residual of Σ G_sᵀ f_s(G_s δ) computed element by element with the curves' forces), and
  the batch's residual bound (:mod:`mountopt.batch.verify`) agrees with it.
- With Newton and the secant loop switched off, every design goes to the kernel fallback and
  gets the kernel's point.
- A constructed design the iteration cannot settle (its load falls on a nearly flat stretch
  of its curve) gets the kernel's verified answer; when the kernel fails as well the design
  is flagged, the screen calls it neither feasible nor infeasible, and ``solve`` does not
  claim ``optimal``.
- A design whose mounts cannot carry the machine is proven infeasible, not flagged.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.batch import BatchEvaluator, statics, verify
from mountopt.dynamics.nonlinear import _Balance, operating_point
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine
from mountopt.optimize import design_space, solve

from .test_statics_curves import _problem

# The kernel's acceptance test: ‖residual‖ ≤ 1e-12 ‖F_g‖ + its round-off floor (the default
# ``tol`` of ``operating_point``); the batch's bound is the same test (module verify).
KERNEL_TOL = 1e-12
# Kernel fallback vs the kernel run on the problem: the same Newton on the same model, built
# once from the batch's tables and once from the problem; they agree to rounding of the
# assembly (sums in another order), far below the residual test's 1e-12 relative.
SAME_KERNEL_RTOL = 1e-10


def _kernel_residual_ok(problem, space, groups, delta) -> bool:
    """The kernel's own test of the static point δ of the design ``groups`` (scale 1)."""
    study = build_study(problem, types=space.types_of(groups))
    balance = _Balance(study.model, study.curves, study.model.gravity_load())
    return balance.converged(balance.at(delta), KERNEL_TOL)


@pytest.mark.parametrize("seed", range(8))
def test_every_returned_curve_static_point_meets_the_kernels_residual_test(seed):
    problem = _problem(seed)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    rng = np.random.default_rng(500 + seed)
    groups = np.stack([rng.integers(0, n, 400) for n in space.group_sizes], axis=1)
    choice = space.mount_indices(groups)
    scale = rng.uniform(0.8, 1.2, size=choice.shape)
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice, scale)
    assert not state.unsettled.any()
    # the batch's bound on all 400 (with rubber scale factors), with the secant recomputed
    # from the returned compressions ...
    k_s, _ = statics._curve_values(
        evaluator.candidates, choice, scale, state.compression, state.stiffness
    )
    assert verify.equilibrium_met(evaluator.layout, k_s, state.coordinates).all()
    # ... and the kernel's own element-by-element test on designs at scale 1
    ones = statics.static_state(evaluator.layout, evaluator.candidates, choice[:40])
    for d in range(40):
        assert _kernel_residual_ok(problem, space, groups[d], ones.coordinates[d])


def test_the_residual_bound_rejects_a_point_a_little_off_equilibrium():
    problem = _problem(1)  # a two-body genset on 2e8 N/m joints
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    choice = space.mount_indices(np.zeros((1, len(space.group_sizes)), dtype=int))
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    tables = evaluator.candidates
    ok = []
    for shift in (0.0, 1e-7):  # 1e-7 relative of the static displacement
        delta = state.coordinates * (1 + shift)
        strain = delta @ evaluator.layout.jacobians[:, 1].T
        k_s, _ = statics._curve_values(
            tables, choice, np.ones(choice.shape), -strain, state.stiffness
        )
        ok.append(bool(verify.equilibrium_met(evaluator.layout, k_s, delta)[0]))
        assert ok[-1] == _kernel_residual_ok(
            problem, space, np.zeros(len(space.group_sizes), int), delta[0]
        )
    assert ok == [True, False]


def test_with_newton_and_the_secant_off_every_design_gets_the_kernels_point(monkeypatch):
    problem = _problem(3)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    rng = np.random.default_rng(3)
    groups = np.stack([rng.integers(0, n, 12) for n in space.group_sizes], axis=1)
    choice = space.mount_indices(groups)
    sent = []

    def spy(*args):
        sent.append(len(args[2]))
        return verify.kernel_points(*args)

    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)
    monkeypatch.setattr(statics, "kernel_points", spy)
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    assert sent == [len(choice)]  # one secant step from nominal settles nothing
    assert not state.unsettled.any()
    for d in range(len(choice)):
        study = build_study(problem, types=space.types_of(groups[d]))
        point = operating_point(study.model, study.curves, study.dynamic_ratios)
        mounts = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        expected = point.static.compression[mounts]
        np.testing.assert_allclose(state.compression[d], expected, rtol=SAME_KERNEL_RTOL, atol=0.0)
        assert _kernel_residual_ok(problem, space, groups[d], state.coordinates[d])


# A curve with a nearly flat stretch (slope 5e-4 N/m between 2 and 6 mm) where each mount's
# static load (~2,000 N) falls: the tangent Newton step overshoots and the secant F(d)/d
# iteration crawls, so neither settles some of the designs.
FLAT = [[0.0, 0.0], [0.002, 2000.0], [0.004, 2000.001], [0.006, 2000.002], [0.008, 8000.0]]


def _flat_problem(
    design: dict | None = None,
    curve: bool = True,
    points: list | None = None,
    cog=(0.1, 0.3, 0.05),
    per_mount: float = 2000.0005,
    linear: bool = True,
):
    """Four mounts at a box's corners, types F (curve ``points``, default FLAT) and, with
    ``linear``, L; the machine weighs 4 ``per_mount`` [N], its centre of gravity at ``cog``."""
    types = [
        {
            "name": "F",
            "stiffness": [1e5, 2e5, 1e5],
            "damping": [400.0, 1000.0, 400.0],
            "force_deflection": FLAT if points is None else points,
            "load_range": [1.0, 1e6],
            "price": 1.0,
            "source": "test",
        },
        {
            "name": "L",
            "stiffness": [1e5, 5e5, 1e5],
            "damping": [400.0, 1000.0, 400.0],
            "load_range": [1.0, 1e6],
            "price": 1.0,
            "source": "test",
        },
    ]
    corners = [(-0.9, -0.45), (-0.9, 0.45), (0.9, -0.45), (0.9, 0.45)]
    data = box_machine(
        "flat",
        4 * per_mount / 9.80665,
        list(cog),
        {f"M{i + 1}": [x, 0.0, z] for i, (x, z) in enumerate(corners)},
        inertia=[[60.0, 0, 0], [0, 150.0, 0], [0, 0, 120.0]],
        body="frame",
        types=["F", "L"] if linear else ["F"],
        speed_range=[25.0, 50.0],
        design=design or {"objective": "transmissibility"},
    )
    if not linear:
        del types[1]
    if not curve:
        del types[0]["force_deflection"]
    catalog = Catalog.from_data([("t.toml", {"family": "T", "types": types})])
    return load_problem_dict(data, catalog=catalog)


def _every_design(space) -> np.ndarray:
    grids = np.meshgrid(*[np.arange(n) for n in space.group_sizes], indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def test_a_flat_curve_the_iteration_cannot_settle_gets_the_kernels_verified_point(monkeypatch):
    problem = _flat_problem()
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    groups = _every_design(space)
    sent = []

    def spy(layout, tables, choice, factor):
        sent.extend(map(tuple, choice))
        return verify.kernel_points(layout, tables, choice, factor)

    monkeypatch.setattr(statics, "kernel_points", spy)
    choice = space.mount_indices(groups)
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    assert sent, "the constructed designs must need the fallback"
    assert not state.unsettled.any()
    for d in range(len(groups)):
        if tables_curved := evaluator.candidates.has_curve(choice[d : d + 1]).any():
            assert tables_curved
            assert _kernel_residual_ok(problem, space, groups[d], state.coordinates[d])


def _failing_kernel(layout, tables, choice, factor):
    return np.full((len(choice), layout.n), np.nan), np.zeros(len(choice), dtype=bool)


def test_when_the_kernel_fails_too_the_design_is_flagged_and_not_feasible(monkeypatch):
    problem = _flat_problem()
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    groups = _every_design(space)
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    screen = evaluator.screen(groups)
    assert screen.unjudged.any()
    assert not (screen.feasible & screen.unjudged).any()
    # the designs with only linear mounts are never unjudged (no curve, one linear solve)
    linear = ~evaluator.candidates.has_curve(screen.choice).any(axis=1)
    assert not screen.unjudged[linear].any()


def test_solve_with_an_unjudged_design_does_not_claim_optimal(monkeypatch):
    problem = _flat_problem()
    honest = solve(problem)
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    result = solve(problem)
    assert result.search["unjudged"] > 0
    assert result.search["proven"] is False
    assert result.status != "optimal"
    assert "not judged" in (result.message + str(result.infeasibility))
    if result.status == "feasible":  # the verified design found, not proven best
        assert result.objective >= honest.objective * (1 - 1e-12)
    assert honest.status == "optimal"
    assert "unjudged" not in honest.search


def test_a_design_that_cannot_carry_the_machine_is_infeasible_not_unjudged():
    problem = _problem(0)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    choice = space.mount_indices(np.zeros((2, len(space.group_sizes)), dtype=int))
    scale = np.ones(choice.shape)
    scale[1, :] = 0.0  # no stiffness at all: gravity moves the free body
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice, scale)
    assert not state.unsettled.any()
    assert np.isnan(state.load[1]).all() and np.isfinite(state.load[0]).all()


def test_a_tolerance_vertex_without_a_verified_static_point_is_never_robustly_feasible(
    monkeypatch,
):
    from mountopt.batch.tolerance import robust_screen

    problem = _flat_problem()
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    groups = _every_design(space)
    curved = evaluator.candidates.has_curve(space.mount_indices(groups)).any(axis=1)
    honest, _ = robust_screen(evaluator, groups, 0.05)
    assert honest.feasible[curved].any()  # some curve designs are robust when judged
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)  # no curve design settles
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    check, _ = robust_screen(evaluator, groups, 0.05)
    assert not check.feasible[curved].any()
    np.testing.assert_array_equal(check.feasible[~curved], honest.feasible[~curved])


def _kernel_failing_off_nominal(real):
    """The kernel fallback, failing wherever a stiffness factor is not 1 (the tolerance
    vertices) and solving the nominal designs as the real one does."""

    def kernel(layout, tables, choice, factor):
        points, solved = real(layout, tables, choice, factor)
        off = np.any(np.asarray(factor) != 1.0, axis=1)
        points = np.where(off[:, None], np.nan, points)
        return points, solved & ~off

    return kernel


def test_a_robust_verdict_left_open_by_a_vertex_is_unjudged_and_solve_does_not_claim_optimal(
    monkeypatch,
):
    """Nominal points verified, every curve vertex unsettled: the robust screen calls those
    designs unjudged (not robust, not proven non-robust), and the robust solve neither claims
    ``optimal`` nor returns a design it could not verify."""
    problem = _flat_problem()
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    groups = _every_design(space)
    curved = evaluator.candidates.has_curve(space.mount_indices(groups)).any(axis=1)
    honest = solve(problem, robust=0.05)
    assert honest.status == "optimal"
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)  # every curve point to the kernel
    monkeypatch.setattr(
        statics, "kernel_points", _kernel_failing_off_nominal(statics.kernel_points)
    )
    nominal = evaluator.screen(groups)
    assert not nominal.unjudged.any()  # the nominal points are the kernel's, verified
    check, _ = evaluator.robust_screen(groups, 0.05)
    alive = nominal.feasible & curved
    assert alive.any()
    assert check.unjudged[alive].all() and not check.feasible[alive].any()
    assert not check.unjudged[~curved].any()
    result = solve(problem, robust=0.05)
    assert result.search["unjudged"] > 0
    assert result.status != "optimal" and result.search["proven"] is False
    if result.status == "feasible":  # a design robust without a curve vertex, not proven best
        assert result.objective >= honest.objective * (1 - 1e-12)


def test_the_sweep_table_says_which_static_points_are_not_verified(monkeypatch):
    """A design the kernel could not settle is ``feasible`` False with ``static_verified``
    False (left open, not judged infeasible); every other row is verified and keeps the
    honest table's values. Linear-only spaces carry no such column."""
    from mountopt import sweep

    problem = _flat_problem()
    honest = sweep(problem, progress=False, yes=True)
    assert honest["static_verified"].all()
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)  # every curve point to the kernel
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    table = sweep(problem, progress=False, yes=True)
    curved = (table[["M1", "M2", "M3", "M4"]] == "F").any(axis=1).to_numpy()
    assert curved.any() and (~curved).any()
    assert not table["static_verified"][curved].any()
    assert not table["feasible"][curved].any()
    assert table["static_verified"][~curved].all()
    np.testing.assert_array_equal(table["feasible"][~curved], honest["feasible"][~curved])
    linear = _flat_problem(curve=False)
    assert "static_verified" not in sweep(linear, progress=False, yes=True).columns


def test_the_yield_counts_the_mount_sets_it_could_not_judge(monkeypatch):
    """``feasible_share`` of a curve design: every draw judged normally (``unjudged`` 0);
    with the kernel failing off nominal, every draw and corner is unjudged, none counted
    feasible, and the count says so."""
    from mountopt.batch.tolerance import feasible_share

    problem = _flat_problem()
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    groups = _every_design(space)
    curved = evaluator.candidates.has_curve(space.mount_indices(groups)).any(axis=1)
    design = groups[np.flatnonzero(curved & evaluator.screen(groups).feasible)[0]]
    honest = feasible_share(evaluator, design, 0.05, samples=50)
    assert honest["unjudged"] == 0 and honest["feasible_share"] > 0
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)
    monkeypatch.setattr(
        statics, "kernel_points", _kernel_failing_off_nominal(statics.kernel_points)
    )
    share = feasible_share(evaluator, design, 0.05, samples=50)
    assert share["unjudged"] == 50 + share["corners"]
    assert share["feasible_share"] == 0.0


def test_no_verified_design_with_designs_unjudged_is_not_called_proven_infeasible(monkeypatch):
    """Every linear-only design breaks the deflection limit (4 mm on 5·10⁵ N/m under 2 kN >
    3 mm) and every design with the curve type is left unjudged (kernel failing): nothing is
    proven, so ``search.proven`` is false and the text view says "infeasible (not proven)"."""
    from rich.console import Console

    from mountopt.report.tables import render_solve

    problem = _flat_problem({"objective": "transmissibility", "max_static_deflection": 0.003})
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    result = solve(problem)
    assert result.status == "infeasible" and not result.mounts
    assert result.search["proven"] is False and result.search["unjudged"] > 0
    console = Console(record=True, width=200)
    render_solve(result, console)
    assert console.export_text().startswith("infeasible (not proven): ")
