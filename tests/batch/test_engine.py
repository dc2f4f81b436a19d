"""The batched engine against the per-design numpy kernel (``analyze`` of each design).

Every quantity the engine computes for a batch — natural frequencies, static loads and
compressions, the isolation verdict, the DESIGN §5 floor-force objective T and the
design-point displacement — is compared design by design with ``analyze_study`` of the
design's own study (assembly, ``scipy.linalg.eigh``, the kernel's static and Newton solvers,
own-frequency iteration for tables, modal sum or direct solves per excitation), on random
designs of linear, lossy, heavily (over)damped, curve-type, multi-body and frequency-table
problems.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.batch import BatchEvaluator
from mountopt.dynamics import assemble, response_direct
from mountopt.dynamics.frequency_dependent import dynamic_stiffness_stack
from mountopt.optimize import design_space

from .cases import box, random_designs, reference, shipped

# Relative tolerances. Frequencies: two eigen-solvers of the same pencil (whitened eigvalsh
# against scipy's generalised eigh) agree to ~1e-13 of the largest eigenvalue; 1e-9 leaves
# room for the 1e9 N/m joints of the multi-body models and the 1e-12 own-frequency and
# 1e-13 secant tolerances. Responses: both sides are exact (modal sums checked against a
# solve at 1e-7, direct solves); measured agreement is ~1e-12, asserted at 1e-8.
FREQ_RTOL = 1e-9
RESPONSE_RTOL = 1e-8
LOAD_RTOL = 1e-9

CASES = {
    "box linear": lambda: box("linear"),
    "box loss factor": lambda: box("loss"),
    "box overdamped": lambda: box("overdamped"),
    "box tables": lambda: box("tables"),
    "box rising tables": lambda: box("rising"),
    "compressor skid (curves, 3 bodies)": lambda: shipped("compressor-skid.toml"),
    "lathe-select (5 bodies, pairs)": lambda: shipped("lathe-select.toml"),
}


def _point_displacement(problem, groups) -> float:
    """max |u(point)| over excitations and the 101 speeds, by the kernel's direct solve."""
    space = design_space(problem)
    study = build_study(problem, types=space.types_of(groups))
    model = static_summary(study).model
    design = problem.design
    body = [b.name for b in model.bodies].index(design.point_body)
    jac = model.point_jacobian(body, np.asarray(design.point, float))
    omega = 2 * np.pi * np.linspace(*study.speed_range_hz, 101)
    worst = 0.0
    for e in study.excitations:
        load = model.point_load(e.body, e.point, e.force)
        if study.tables:
            z = dynamic_stiffness_stack(model, study.tables, omega)
            rhs = np.broadcast_to(load.astype(complex), z.shape[:-1])[..., None]
            delta = np.linalg.solve(z, rhs)[..., 0]
        else:
            delta = response_direct(assemble(model), load, omega)
        worst = max(worst, float(np.linalg.norm(delta @ jac.T, axis=1).max()))
    return worst


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    problem = CASES[request.param]()
    count = 6 if "lathe" in request.param or "skid" in request.param else 12
    groups = random_designs(problem, count, seed=len(request.param))
    evaluator = BatchEvaluator(design_space(problem))
    return request.param, problem, groups, evaluator, evaluator.screen(groups)


def test_frequencies_static_state_and_isolation_equal_the_kernel(case):
    _, problem, groups, _, screen = case
    for d, g in enumerate(groups):
        ref = reference(problem, g)
        np.testing.assert_allclose(
            screen.frequency_hz[d], [m.frequency_hz for m in ref.modes], rtol=FREQ_RTOL
        )
        np.testing.assert_allclose(
            screen.load[d], [m.static_load_n for m in ref.mounts], rtol=LOAD_RTOL, atol=1e-9
        )
        np.testing.assert_allclose(
            screen.compression[d],
            [m.static_deflection_m for m in ref.mounts],
            rtol=LOAD_RTOL,
            atol=1e-15,
        )
        assert bool(screen.isolation_ok[d]) == ref.isolation.ok
        if ref.isolation.ratio is None:
            assert np.isnan(screen.isolation_ratio[d])
        else:
            assert screen.isolation_ratio[d] == pytest.approx(ref.isolation.ratio, rel=FREQ_RTOL)


@pytest.mark.parametrize("method", ["auto", "modal", "direct", "compiled"])
def test_transmissibility_equals_the_kernel(case, method):
    _, problem, groups, evaluator, screen = case
    force, disp = evaluator.responses(screen=screen, method=method)
    expected = [reference(problem, g).transmissibility for g in groups]
    np.testing.assert_allclose(force, expected, rtol=RESPONSE_RTOL)
    if problem.design.point is not None:
        np.testing.assert_allclose(
            disp, [_point_displacement(problem, g) for g in groups], rtol=RESPONSE_RTOL
        )


def test_responses_without_a_screen_and_in_small_chunks_are_the_same(case):
    _, _, groups, evaluator, screen = case
    # Batched products round differently from one-design ones (up to ~4e-13 measured on the
    # overdamped box and the skid): 1e-11.
    whole = evaluator.responses(screen=screen)
    np.testing.assert_allclose(evaluator.responses(groups, chunk=1)[0], whole[0], rtol=1e-11)
    np.testing.assert_allclose(evaluator.responses(groups)[0], whole[0], rtol=1e-13)


def test_a_subset_of_speeds_gives_a_lower_bound_and_all_speeds_the_value(case):
    _, _, _, evaluator, screen = case
    # The same speeds evaluated in another batch shape round differently: up to 3e-12
    # measured on the lathe (1e9 N/m joints), so the bound and the identity hold to 1e-10.
    full, _ = evaluator.responses(screen=screen)
    rng = np.random.default_rng(3)
    for _ in range(5):
        subset = np.sort(rng.choice(101, size=rng.integers(1, 30), replace=False))
        part, _ = evaluator.responses(screen=screen, speeds=subset)
        assert np.all(part <= full * (1 + 1e-10))
    np.testing.assert_allclose(
        evaluator.responses(screen=screen, speeds=np.arange(101))[0], full, rtol=1e-10
    )


def test_overdamped_case_has_real_poles():
    # The overdamped box must exercise the pairing of real poles, or the case proves nothing.
    problem = box("overdamped")
    evaluator = BatchEvaluator(design_space(problem))
    screen = evaluator.screen(random_designs(problem, 12, seed=4))
    k_hat, _, b_hat, _, _ = evaluator.kernel.operators(
        screen.stiffness,
        evaluator.candidates.b[np.arange(4), screen.choice],
        evaluator.candidates.eta[np.arange(4), screen.choice],
    )
    n = evaluator.layout.n
    state = np.zeros((len(k_hat), 2 * n, 2 * n))
    state[:, :n, :n], state[:, :n, n:], state[:, n:, :n] = -b_hat, -k_hat, np.eye(n)
    lam = np.linalg.eigvals(state)
    assert np.all(np.sum(np.abs(lam.imag) == 0, axis=1) >= 2)


def test_compiled_solver_falls_back_where_elimination_breaks_down():
    # An undamped system whose first pivot is exactly zero at one speed: L D Lᵀ without
    # pivoting divides by zero there, the backward-error check must reject the design, and
    # the engine's answer must be LAPACK's pivoted solve.
    from mountopt.batch import compiled

    omega = np.array([3.0, 5.0, 7.0])
    rng = np.random.default_rng(0)
    n = 4
    q = np.linalg.qr(rng.normal(size=(n, n)))[0]
    k_hat = q @ np.diag([4.0, 30.0, 60.0, 90.0]) @ q.T
    k_hat[0, 0] = 25.0  # Z₀₀ = k₀₀ − Ω² = 0 at Ω = 5
    zero = np.zeros((1, n, n))
    pk = rng.normal(size=(1, 3, n)).astype(complex)
    loads = rng.normal(size=(2, n))
    force, _, ok = compiled.direct_responses(
        k_hat[None], zero, zero, pk, 0 * pk, None, loads, omega
    )
    assert not ok[0]
    z = k_hat[None] - (omega**2)[:, None, None] * np.eye(n)
    y = np.linalg.solve(z[:, None], loads[None, :, :, None])[..., 0]  # (F, E, n)
    expected = np.linalg.norm(y @ pk[0].T, axis=-1)
    good = [0, 2]  # the speeds where no pivot vanishes agree; the design is re-solved anyway
    np.testing.assert_allclose(force[0, good], expected[good], rtol=1e-10)
