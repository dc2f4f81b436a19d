"""The CasADi model against the numpy kernel it mirrors.

Values agree to 1e-10 relative (the two compute the same sums and solves in a different
order, so they differ by round-off only); derivatives agree with central finite differences.
"""

from __future__ import annotations

import dataclasses
import functools
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

import mountopt
from mountopt.analysis.build import build_study
from mountopt.dynamics import (
    ElasticElement,
    Model,
    assemble,
    box_body,
    combine_bodies,
    element_force,
    response_direct,
    static_state,
)
from mountopt.symbolic import SymbolicMounts

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1e-10


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew


def asymmetric_single_body() -> tuple[Model, list[int]]:
    """One body with products of inertia on five mounts (four free, one fixed).

    Rotated mount axes, unequal stiffness and damping, a loss factor and rotational
    stiffness on a free mount: every term of the assembly is exercised.
    """
    parts = [
        box_body("base", (1.4, 0.5, 0.9), (0.05, 0.25, -0.03), 2500.0),
        box_body("head", (0.5, 0.4, 0.4), (-0.35, 0.7, 0.15), 3000.0),
    ]
    body = combine_bodies("machine", parts)
    spots = [(-0.62, -0.38), (-0.58, 0.41), (0.66, 0.35), (0.6, -0.4), (0.02, 0.0)]
    rng = np.random.default_rng(3)
    mounts = []
    for i, (x, z) in enumerate(spots):
        axes = _rotation(rng.normal(size=3), 0.25 * (i + 1)) if i % 2 else np.eye(3)
        mounts.append(
            ElasticElement(
                f"M{i + 1}",
                0,
                None,
                (x, -0.01 * i, z),
                axes,
                np.array([3e5, 8e5, 4e5]) * rng.uniform(0.7, 1.4, 3),
                np.array([700.0, 2000.0, 900.0]) * rng.uniform(0.5, 2.0, 3),
                rotational_stiffness=[2e3, 0.0, 1e3] if i in (1, 2) else [0.0, 0.0, 0.0],
                loss_factor=[0.05, 0.1, 0.05] if i == 2 else [0.0, 0.0, 0.0],
            )
        )
    return Model((body,), tuple(mounts)), [0, 1, 2, 3]


def _lathe(name: str) -> tuple[Model, list[int], tuple]:
    study = build_study(mountopt.load_problem(ROOT / "problems" / name))
    free = [i for i, e in enumerate(study.model.elements) if e.is_mount]
    return study.model, free, study.excitations


@functools.cache
def _case(name: str):
    if name == "single":
        model, free = asymmetric_single_body()
        body = 0
        loads = [
            (
                model.point_load(body, np.array([0.3, 0.9, 0.2]), np.array([30.0, -80.0, 50.0])),
                100.0,
            )
        ]
    else:
        model, free, excitations = _lathe(f"{name}.toml")
        loads = [(model.point_load(e.body, e.point, e.force), e.amplitude) for e in excitations] + [
            (model.point_load(3, np.array([0.8, 1.0, 0.1]), np.array([0.0, 0.0, 50.0])), 50.0)
        ]
    return name, model, free, loads, SymbolicMounts(model, free)


@pytest.fixture(scope="module", params=["single", "lathe", "lathe-3dof"])
def case(request):
    return _case(request.param)


@pytest.fixture(scope="module", params=["single", "lathe"])
def slack_case(request):
    """lathe-3dof is left out: holding every body's x and z at its own centre of mass makes
    the stiff joints resist rocking, so it has one suspension mode (5.5 Hz) and the next at
    164 Hz, and "the design body's 3 modes ≤ ω_max" cannot hold below the clamped 234 Hz."""
    return _case(request.param)


def _design(model: Model, free, p, k, b) -> Model:
    elements = list(model.elements)
    for j, s in enumerate(free):
        elements[s] = dataclasses.replace(
            elements[s],
            position=p[3 * j : 3 * j + 3],
            stiffness=k[3 * j : 3 * j + 3],
            damping=b[3 * j : 3 * j + 3],
        )
    return Model(model.bodies, tuple(elements), model.dofs, model.vertical, model.gravity)


def _designs(symbolic: SymbolicMounts):
    """The nominal design and a perturbed one (positions moved, stiffness and damping scaled)."""
    p0 = symbolic.positions0.ravel()
    k0 = symbolic.stiffness0.ravel()
    b0 = symbolic.damping0.ravel()
    rng = np.random.default_rng(11)
    yield p0, k0, b0
    p1 = p0 + rng.uniform(-0.08, 0.08, p0.shape) * np.tile([1.0, 0.2, 1.0], len(p0) // 3)
    yield p1, k0 * rng.uniform(0.6, 1.6, k0.shape), b0 * rng.uniform(0.5, 2.0, b0.shape)


def _kernel_ratio(model: Model, load, amplitude, omega) -> np.ndarray:
    matrices = assemble(model)
    coordinates = response_direct(matrices, load, omega)
    total = sum(element_force(model, e, coordinates, omega) for e in model.mounts)
    return np.linalg.norm(total, axis=1) / amplitude


def _rel(actual, expected) -> float:
    actual, expected = np.asarray(actual), np.asarray(expected)
    return float(np.max(np.abs(actual - expected)) / np.max(np.abs(expected)))


def test_stiffness_and_damping_match_kernel(case):
    _, model, free, _, symbolic = case
    for p, k, b in _designs(symbolic):
        matrices = assemble(_design(model, free, p, k, b))
        assert _rel(symbolic.stiffness(p, k), matrices.stiffness) < RTOL
        assert _rel(symbolic.damping(p, b), matrices.damping) < RTOL


def test_static_state_and_loads_match_kernel(case):
    _, model, free, _, symbolic = case
    for p, k, b in _designs(symbolic):
        design = _design(model, free, p, k, b)
        state = static_state(design, assemble(design))
        delta, load = (np.array(v).ravel() for v in symbolic.static(p, k))
        assert _rel(delta, state.coordinates) < RTOL
        k_y = np.array([e.stiffness[1] for e in design.elements])
        assert _rel(load, state.load(k_y)[free]) < RTOL
        mounts = [i for i, e in enumerate(design.elements) if e.is_mount]
        compression = np.array(symbolic.compression(p, k)).ravel()
        assert _rel(compression, state.compression[mounts]) < RTOL


@pytest.mark.parametrize("method", ["ldl", "qr"])
def test_floor_force_ratio_matches_kernel(case, method):
    _, model, free, loads, symbolic = case
    # Through the suspension resonances and up to 60 Hz.
    omega = 2.0 * np.pi * np.concatenate([np.linspace(0.5, 12.0, 24), np.linspace(14, 60, 8)])
    for p, k, b in _designs(symbolic):
        design = _design(model, free, p, k, b)
        for q, amplitude in loads:
            ratio, ratio_sq = symbolic.floor_force_ratio(q, amplitude, omega, method)(p, k, b)
            expected = _kernel_ratio(design, q, amplitude, omega)
            np.testing.assert_allclose(np.array(ratio).ravel(), expected, rtol=RTOL)
            np.testing.assert_allclose(np.array(ratio_sq).ravel(), expected**2, rtol=3 * RTOL)


def _central_difference(fun, x0: np.ndarray, steps: np.ndarray) -> np.ndarray:
    columns = []
    for i, h in enumerate(steps):
        up, down = x0.copy(), x0.copy()
        up[i] += h
        down[i] -= h
        columns.append((fun(up) - fun(down)) / (2.0 * h))
    return np.column_stack(columns)


def test_jacobians_match_central_differences(case):
    """CasADi's exact Jacobians against central differences.

    Steps: 1e-6 m on positions (machine dimensions are ~1 m) and 1e-6 relative on stiffness
    and damping. The truncation error of a central difference is O(h²) ~ 1e-12 relative and
    its round-off ~ ε/h ~ 1e-10 relative, so the comparison holds to 1e-6 of each Jacobian
    block's largest entry with a wide margin, while any missing term would show at O(1).
    """
    name, _, _, loads, symbolic = case
    p0, k0, b0 = next(iter(_designs(symbolic)))
    m3 = len(p0)
    x0 = np.concatenate([p0, k0, b0])
    steps = np.concatenate([np.full(m3, 1e-6), 1e-6 * np.abs(k0), 1e-6 * np.abs(b0)])
    omega = 2.0 * np.pi * np.array([3.0, 7.5, 12.0, 30.0])
    q, amplitude = loads[0]
    ratio = symbolic.floor_force_ratio(q, amplitude, omega)
    x = ca.MX.sym("x", 3 * m3)
    parts = (x[:m3], x[m3 : 2 * m3], x[2 * m3 :])
    outputs = {
        "ratio_sq": ratio(*parts)[1],
        "load": symbolic.static(parts[0], parts[1])[1],
        "slack": ca.vec(symbolic.frequency_slack(2 * np.pi * 6.0)(parts[0], parts[1])),
        "stiffness": ca.vec(symbolic.stiffness(parts[0], parts[1])),
    }
    for key, expr in outputs.items():
        value = ca.Function("v", [x], [expr])
        jacobian = np.array(ca.Function("j", [x], [ca.jacobian(expr, x)])(x0))
        numeric = _central_difference(lambda v, f=value: np.array(f(v)).ravel(), x0, steps)
        for block in (slice(0, m3), slice(m3, 2 * m3), slice(2 * m3, 3 * m3)):
            exact, approx = jacobian[:, block], numeric[:, block]
            scale = np.max(np.abs(exact))
            if scale == 0.0:
                assert np.max(np.abs(approx)) < 1e-8, (name, key)
                continue
            assert np.max(np.abs(exact - approx)) <= 1e-6 * scale, (name, key, block)


def _suspension_omega(model: Model, count: int | None) -> np.ndarray:
    matrices = assemble(model)
    eigenvalues = scipy.linalg.eigh(matrices.stiffness, matrices.mass, eigvals_only=True)
    omega = np.sqrt(np.maximum(eigenvalues, 0.0))
    return omega if count is None else omega[:count]


def test_frequency_slack_is_the_frequency_limit(slack_case):
    """min eig A ≥ 0 exactly when the highest suspension frequency ≤ ω_max (random designs).

    Stronger, by Sylvester's law of inertia: the number of negative eigenvalues of A equals
    the number of suspension modes above ω_max.
    """
    _, model, free, _, symbolic = slack_case
    count = len(symbolic.design_coordinates) if symbolic.condensed else None
    p0, k0, b0 = next(iter(_designs(symbolic)))
    omega_max = float(_suspension_omega(model, count)[-1])
    slack = symbolic.frequency_slack(omega_max)
    rng = np.random.default_rng(5)
    outcomes = []
    for _ in range(150):
        k = k0 * np.exp(rng.uniform(-0.8, 0.8, k0.shape) + rng.uniform(-0.8, 0.4))
        p = p0 + rng.uniform(-0.1, 0.1, p0.shape) * np.tile([1.0, 0.0, 1.0], len(p0) // 3)
        omega = _suspension_omega(_design(model, free, p, k, b0), count)
        ratio = omega / omega_max - 1.0
        if np.min(np.abs(ratio)) < 1e-8:
            continue  # on the boundary to round-off: either answer is right
        eigenvalues = np.linalg.eigvalsh(np.array(slack(p, k)))
        feasible = omega[-1] <= omega_max
        assert (eigenvalues.min() >= 0.0) == feasible
        assert np.sum(eigenvalues < 0.0) == np.sum(omega > omega_max)
        outcomes.append(feasible)
    assert 20 < sum(outcomes) < len(outcomes) - 20  # both sides were visited


def test_frequency_slack_rejects_low_internal_modes():
    model, free, _ = _lathe("lathe.toml")
    symbolic = SymbolicMounts(model, free)
    with pytest.raises(ValueError, match="internal mode"):
        symbolic.frequency_slack(2 * np.pi * 2000.0)


def test_frequency_slack_with_mounts_on_two_bodies_bounds_every_mode():
    base = box_body("base", (1.2, 0.4, 0.8), (0.0, 0.2, 0.0), 3000.0)
    head = box_body("head", (0.5, 0.4, 0.5), (0.2, 0.7, 0.0), 3000.0)
    mounts = [
        ElasticElement(f"M{i}", 0, None, (x, 0.0, z), stiffness=[2e5, 5e5, 3e5])
        for i, (x, z) in enumerate([(-0.5, -0.3), (-0.5, 0.3), (0.5, 0.3), (0.5, -0.3)])
    ]
    stay = ElasticElement("S", 1, None, (0.45, 0.5, 0.0), stiffness=[1e5, 1e5, 1e5])
    joint = ElasticElement(
        "J", 0, 1, (0.2, 0.4, 0.0), stiffness=[1e6, 1e6, 1e6], rotational_stiffness=[1e5, 1e5, 1e5]
    )
    model = Model((base, head), (*mounts, stay, joint))
    symbolic = SymbolicMounts(model, [0, 1, 2, 3, 4])
    assert len(symbolic.design_bodies) == 2 and not symbolic.condensed
    omega = _suspension_omega(model, None)
    for omega_max in (0.5 * (omega[-2] + omega[-1]), 1.01 * omega[-1], 0.99 * omega[0]):
        p, k = symbolic.positions0.ravel(), symbolic.stiffness0.ravel()
        eigenvalues = np.linalg.eigvalsh(np.array(symbolic.frequency_slack(omega_max)(p, k)))
        assert np.sum(eigenvalues < 0.0) == np.sum(omega > omega_max)


def test_free_must_be_distinct_mounts():
    model, free, _ = _lathe("lathe.toml")
    with pytest.raises(ValueError, match="not a mount"):
        SymbolicMounts(model, [0])  # a joint
    with pytest.raises(ValueError, match="distinct"):
        SymbolicMounts(model, [free[0], free[0]])
    with pytest.raises(ValueError, match="at least one"):
        SymbolicMounts(model, [])


def test_casadi_only_in_the_symbolic_package():
    package = ROOT / "mountopt"
    importers = [
        path.relative_to(ROOT).as_posix()
        for path in package.rglob("*.py")
        if any(
            line.strip().startswith(("import casadi", "from casadi"))
            for line in path.read_text(encoding="utf-8").splitlines()
        )
    ]
    assert sorted(importers) == [
        "mountopt/symbolic/algebra.py",
        "mountopt/symbolic/factor.py",
        "mountopt/symbolic/focal.py",
        "mountopt/symbolic/model.py",
        "mountopt/symbolic/running.py",
    ]
    code = (
        "import sys, mountopt, mountopt.dynamics, mountopt.analysis, "
        "mountopt.optimize.positions, mountopt.optimize.angles, mountopt.optimize.roll; "
        "assert 'casadi' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# -- floor force with free tilt angles -------------------------------------------------------
_TILT_AXES = [np.array([1.0, 0.0, 0.0]), None, np.array([0.3, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])]


def _tilted_design(model: Model, free, p, k, b, t) -> Model:
    """The kernel model with free mount j's axes R_j Rot(a_j, t_j)ᵀ (written here)."""
    design = _design(model, free, p, k, b)
    elements = list(design.elements)
    for j, s in enumerate(free):
        if _TILT_AXES[j] is not None:
            turned = elements[s].axes @ _rotation(_TILT_AXES[j], t[j]).T
            elements[s] = dataclasses.replace(elements[s], axes=turned)
    return Model(design.bodies, tuple(elements), design.dofs, design.vertical, design.gravity)


@functools.cache
def _tilted_case():
    model, free = asymmetric_single_body()
    load = model.point_load(0, np.array([0.3, 0.9, 0.2]), np.array([30.0, -80.0, 50.0]))
    return model, free, load, SymbolicMounts(model, free, tilt_axes=_TILT_AXES)


@pytest.mark.parametrize("method", ["ldl", "qr"])
def test_tilted_floor_force_ratio_matches_kernel(method):
    # the floor force follows the angle: against the kernel with the axes turned by hand
    model, free, load, symbolic = _tilted_case()
    omega = 2.0 * np.pi * np.concatenate([np.linspace(0.5, 12.0, 16), np.linspace(14, 60, 6)])
    ratio = symbolic.floor_force_ratio(load, 100.0, omega, method)
    rng = np.random.default_rng(5)
    for p, k, b in _designs(symbolic):
        for t in (np.zeros(4), rng.uniform(-0.7, 0.7, 4)):
            got = np.array(ratio(p, k, b, t)[0]).ravel()
            expected = _kernel_ratio(_tilted_design(model, free, p, k, b, t), load, 100.0, omega)
            np.testing.assert_allclose(got, expected, rtol=RTOL)


def test_tilted_floor_force_angle_derivatives_match_central_differences():
    """d(ratio²)/d(p, t) of the tilted model: CasADi's exact Jacobian against central
    differences of the numpy kernel itself (steps 1e-6 m and 1e-6 rad; truncation O(h²) and
    round-off ~ε/h keep the comparison at 1e-6 of the block's largest entry)."""
    model, free, load, symbolic = _tilted_case()
    p0, k0, b0 = next(iter(_designs(symbolic)))
    t0 = np.array([0.2, 0.0, -0.3, 0.4])
    omega = 2.0 * np.pi * np.array([3.0, 7.5, 12.0, 30.0])
    ratio_sq = symbolic.floor_force_ratio(load, 100.0, omega)
    m3 = len(p0)
    x = ca.MX.sym("x", m3 + 4)
    expr = ratio_sq(x[:m3], ca.DM(k0), ca.DM(b0), x[m3:])[1]
    jacobian = np.array(ca.Function("j", [x], [ca.jacobian(expr, x)])(np.concatenate([p0, t0])))

    def kernel(v):
        design = _tilted_design(model, free, v[:m3], k0, b0, v[m3:])
        return _kernel_ratio(design, load, 100.0, omega) ** 2

    numeric = _central_difference(kernel, np.concatenate([p0, t0]), np.full(m3 + 4, 1e-6))
    for block in (slice(0, m3), slice(m3, m3 + 4)):
        exact, approx = jacobian[:, block], numeric[:, block]
        scale = np.max(np.abs(exact))
        assert scale > 0.0
        assert np.max(np.abs(exact - approx)) <= 1e-6 * scale
    assert np.all(jacobian[:, m3 + 1] == 0.0)  # mount 2 has no tilt axis


def test_tilted_stiffness_turns_the_rotational_stiffness_too():
    # mount 3 (index 2) has rotational stiffness and a tilt axis: its rotational part must turn
    model, free, _, symbolic = _tilted_case()
    t = np.array([0.3, 0.0, -0.5, 0.2])
    for p, k, b in _designs(symbolic):
        matrices = assemble(_tilted_design(model, free, p, k, b, t))
        assert _rel(symbolic.stiffness(p, k, t), matrices.stiffness) < RTOL
        assert _rel(symbolic.damping(p, b, t), matrices.damping) < RTOL
