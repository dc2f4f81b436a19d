"""Convex frequency-window certificates (cvxpy + Clarabel) against brute force with the kernel.

Tolerances, and why:

- A "feasible" answer is re-checked here with ``scipy.linalg.eigh`` on C(w) to a relative 1e-8
  in ω² (:data:`VERIFY_RTOL`): Clarabel's default gap and feasibility tolerances are 1e-8 on
  whitened data of order one.
- A vertex is "feasible" by the same 1e-8 rule. "infeasible" rests on a weak-duality bound that
  is exact for any PSD dual matrix, so it must never contradict a feasible vertex, even with a
  vertex exactly on the window edge.
- softest_reachable_frequency is a certified lower bound: ≤ the brute-force minimum up to
  1e-12 relative (round-off); equal to it within 1e-7 relative in Hz when the candidates are
  totally ordered (the solver's accuracy, 1e-8 in ω², plus the bisection bracket 1e-8).
- Lathe mode counts: random windows closer than 1e-6 relative to a natural frequency are
  skipped (a mode on the edge is within solver tolerance: "unknown" is then a fair answer).
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

pytest.importorskip("cvxpy")
pytest.importorskip("clarabel")

import mountopt
from mountopt.analysis import build_study
from mountopt.dynamics import (
    ElasticElement,
    Model,
    assemble,
    box_body,
    undamped_modes,
)
from mountopt.optimize.convex import (
    SOLVER_STATUSES,
    VERIFY_RTOL,
    ConvexResult,
    WindowBound,
    frequency_window_certificate,
    softest_reachable_frequency,
)

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"
TWO_PI = 2.0 * np.pi

#: three types that are not ordered (soft vertically / soft laterally / in between)
UNORDERED = np.array([[1.0e5, 6.0e5, 1.0e5], [3.0e5, 2.0e5, 3.0e5], [2.0e5, 4.0e5, 2.0e5]])
#: three types in Loewner order (1x, 2x, 3x the same element)
ORDERED = np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]) * [2.0e5, 5.0e5, 3.0e5]


def box_model() -> Model:
    """An asymmetric box on four mounts (centre of mass off the mounts' centroid)."""
    body = box_body("box", (1.2, 0.6, 0.8), (0.05, 0.5, -0.03), 2000.0)
    points = [(0.5, 0.0, 0.3), (0.55, 0.0, -0.3), (-0.5, 0.0, 0.32), (-0.45, 0.0, -0.3)]
    mounts = [
        ElasticElement(f"M{i + 1}", 0, None, p, stiffness=(2e5, 5e5, 3e5))
        for i, p in enumerate(points)
    ]
    return Model((body,), tuple(mounts))


def stiffness_of(model: Model, mounts, ks) -> np.ndarray:
    """Kernel stiffness with the given mounts' translational stiffness replaced by ks."""
    elements = list(model.elements)
    for s, k in zip(mounts, ks, strict=True):
        e = elements[s]
        elements[s] = ElasticElement(
            e.name, e.first_body, None, e.position, e.axes, k, e.damping, e.rotational_stiffness
        )
    return assemble(Model(model.bodies, tuple(elements), model.dofs, model.vertical)).stiffness


def vertex_eigenvalues(model: Model, mounts, candidates, fixed=None):
    """ω² of every vertex assignment completing ``fixed``: dict assignment → eigenvalues."""
    mass = model.mass_matrix()
    fixed = fixed or {}
    choices = [[fixed[p]] if p in fixed else range(len(c)) for p, c in enumerate(candidates)]
    out = {}
    for combo in itertools.product(*choices):
        ks = [candidates[p][t] for p, t in enumerate(combo)]
        out[combo] = scipy.linalg.eigh(stiffness_of(model, mounts, ks), mass, eigvals_only=True)
    return out


def vertex_feasible(lam, n_suspension, omega_max, omega_min=None) -> bool:
    ok = lam[n_suspension - 1] <= omega_max**2 * (1.0 + VERIFY_RTOL)
    if omega_min is not None:
        ok = ok and lam[0] >= omega_min**2 * (1.0 - VERIFY_RTOL)
    return bool(ok)


def relaxed_eigenvalues(model: Model, mounts, candidates, result: ConvexResult):
    ks = [w @ c for w, c in zip(result.weights, candidates, strict=True)]
    return scipy.linalg.eigh(
        stiffness_of(model, mounts, ks), model.mass_matrix(), eigvals_only=True
    )


def assert_consistent(model, mounts, candidates, result, omega_max, omega_min, vertices, n_s):
    """feasible ⇒ kernel-verified relaxed point; infeasible ⇒ no vertex feasible."""
    assert result.solver_status in SOLVER_STATUSES
    assert result.status in ("feasible", "infeasible", "unknown")
    any_vertex = any(vertex_feasible(v, n_s, omega_max, omega_min) for v in vertices.values())
    if result.status == "infeasible":
        assert not any_vertex
        assert result.margin_bound < 0.0
    if any_vertex:
        assert result.status != "infeasible"
    if result.status == "feasible":
        for w, c in zip(result.weights, candidates, strict=True):
            assert w.shape == (len(c),)
            assert np.all(w >= 0.0) and w.sum() == pytest.approx(1.0, abs=1e-12)
        lam = relaxed_eigenvalues(model, mounts, candidates, result)
        assert vertex_feasible(lam, n_s, omega_max, omega_min)
        assert result.margin_verified >= -1e-7
        assert result.margin_hz >= -1e-6


@pytest.fixture(scope="module")
def box():
    return box_model()


# ---------------------------------------------------------------- single body, brute force


@pytest.mark.parametrize("types", [UNORDERED, ORDERED], ids=["unordered", "ordered"])
@pytest.mark.parametrize("factor", [0.8, 0.99, 0.999, 1.0, 1.001, 1.01, 1.2])
def test_single_body_certificate_against_81_vertices(box, types, factor):
    mounts = [0, 1, 2, 3]
    candidates = [types] * 4
    vertices = vertex_eigenvalues(box, mounts, candidates)
    assert len(vertices) == 81
    threshold = min(np.sqrt(v[-1]) for v in vertices.values())  # rad/s
    omega_max = factor * threshold
    result = frequency_window_certificate(box, mounts, candidates, omega_max)
    assert_consistent(box, mounts, candidates, result, omega_max, None, vertices, 6)
    if factor >= 1.0:
        assert result.status == "feasible"  # a vertex is feasible, a fortiori the hull
    if factor <= 0.8:
        assert result.status == "infeasible"
    if types is ORDERED and factor < 1.0:
        # totally ordered: the relaxation is exact, the softest vertex is the optimum
        assert result.status == "infeasible"


@pytest.mark.parametrize("low", [0.3, 0.6, 0.9, 0.97])
@pytest.mark.parametrize("factor", [0.95, 1.0, 1.05, 1.3])
def test_two_sided_window_against_81_vertices(box, low, factor):
    mounts = [0, 1, 2, 3]
    candidates = [UNORDERED] * 4
    vertices = vertex_eigenvalues(box, mounts, candidates)
    threshold = min(np.sqrt(v[-1]) for v in vertices.values())
    omega_max = factor * threshold
    lowest = max(np.sqrt(v[0]) for v in vertices.values())
    omega_min = low * lowest
    if omega_min >= omega_max:
        pytest.skip("empty window")
    result = frequency_window_certificate(box, mounts, candidates, omega_max, omega_min)
    assert_consistent(box, mounts, candidates, result, omega_max, omega_min, vertices, 6)
    if any(vertex_feasible(v, 6, omega_max, omega_min) for v in vertices.values()):
        assert result.status == "feasible"


def test_two_sided_infeasible_by_lower_edge(box):
    """A window above what the stiffest assignment reaches: certified infeasible."""
    mounts = [0, 1, 2, 3]
    candidates = [UNORDERED] * 4
    vertices = vertex_eigenvalues(box, mounts, candidates)
    top = max(np.sqrt(v[0]) for v in vertices.values())
    result = frequency_window_certificate(box, mounts, candidates, 10.0 * top, 1.5 * top)
    assert result.status == "infeasible"
    assert result.margin < 0.0 and result.margin_bound < 0.0
    assert result.margin_hz < 0.0


def test_partial_assignments_in_window_bound(box):
    """Every partial assignment: infeasible ⇒ no completion feasible; feasible verified."""
    mounts = [0, 1, 2, 3]
    candidates = [UNORDERED] * 4
    every = vertex_eigenvalues(box, mounts, candidates)
    threshold = min(np.sqrt(v[-1]) for v in every.values())
    omega_max = 1.02 * threshold
    bound = WindowBound(box, mounts, candidates, omega_max)
    rng = np.random.default_rng(3)
    statuses = set()
    for _ in range(40):
        size = int(rng.integers(0, 5))
        which = rng.choice(4, size=size, replace=False)
        fixed = {int(p): int(rng.integers(0, 3)) for p in which}
        result = bound.check(fixed)
        statuses.add(result.status)
        sub = {k: v for k, v in every.items() if all(k[p] == t for p, t in fixed.items())}
        assert_consistent(box, mounts, candidates, result, omega_max, None, sub, 6)
        for p, t in fixed.items():
            assert result.weights[p][t] == 1.0
        # the re-solve agrees with a fresh build
        fresh = frequency_window_certificate(box, mounts, candidates, omega_max, fixed=fixed)
        assert fresh.status == result.status
        assert fresh.margin == pytest.approx(result.margin, abs=1e-6)
    assert statuses >= {"feasible", "infeasible"}


def test_subset_of_mounts_keeps_the_others(box):
    """Two mounts chosen, two keep the model's stiffness."""
    mounts = [1, 3]
    candidates = [UNORDERED, ORDERED]
    vertices = vertex_eigenvalues(box, mounts, candidates)
    assert len(vertices) == 9
    threshold = min(np.sqrt(v[-1]) for v in vertices.values())
    for factor in (0.9, 0.999, 1.0, 1.1):
        result = frequency_window_certificate(box, mounts, candidates, factor * threshold)
        assert_consistent(box, mounts, candidates, result, factor * threshold, None, vertices, 6)


# ---------------------------------------------------------------- softest reachable


def test_softest_is_a_lower_bound_unordered(box):
    mounts = [0, 1, 2, 3]
    candidates = [UNORDERED] * 4
    vertices = vertex_eigenvalues(box, mounts, candidates)
    brute_hz = min(np.sqrt(v[-1]) for v in vertices.values()) / TWO_PI
    softest = softest_reachable_frequency(box, mounts, candidates)
    assert softest <= brute_hz * (1.0 + 1e-12)
    # and it is reached by the relaxation: an edge just above it is feasible
    result = frequency_window_certificate(box, mounts, candidates, TWO_PI * softest * 1.0001)
    assert result.status == "feasible"
    just_below = frequency_window_certificate(box, mounts, candidates, TWO_PI * softest * 0.9999)
    assert just_below.status == "infeasible"


@pytest.mark.parametrize("fixed", [None, {0: 2}, {1: 1, 3: 2}, {0: 0, 1: 1, 2: 2, 3: 0}])
def test_softest_equals_softest_vertex_when_ordered(box, fixed):
    mounts = [0, 1, 2, 3]
    candidates = [ORDERED] * 4
    vertices = vertex_eigenvalues(box, mounts, candidates, fixed)
    brute_hz = min(np.sqrt(v[-1]) for v in vertices.values()) / TWO_PI
    softest = softest_reachable_frequency(box, mounts, candidates, fixed=fixed)
    assert softest <= brute_hz * (1.0 + 1e-12)
    assert softest == pytest.approx(brute_hz, rel=1e-7)


# ---------------------------------------------------------------- multi-body: the lathe


def load_lathe(name: str):
    model = build_study(mountopt.load_problem(PROBLEMS / name)).model
    mounts = [i for i, e in enumerate(model.elements) if e.is_mount]
    n_suspension = len(model.dofs)  # kept coordinates of the pedestal
    return model, mounts, n_suspension


@pytest.fixture(scope="module")
def lathe():
    return load_lathe("lathe.toml")


@pytest.mark.parametrize(("name", "f_top"), [("lathe.toml", 40.0), ("lathe-3dof.toml", 200.0)])
def test_lathe_condensation_matches_mode_count(name, f_top):
    """Fixed point (one candidate per mount): LMI feasible ⇔ the lowest n_b modes below f.

    In lathe-3dof (y, rx, rz kept per body) only one mode is a suspension mode (5.5 Hz): with
    x and z of every centre of mass held at zero the stiff joints resist the rocking, which
    lands at 164 and 343 Hz, above the pedestal-clamped internal modes (234 Hz, derived in
    test_lathe_3dof_refuses_edges_above_clamped_internal_modes). Below 200 Hz
    the condensation is still exact, and it must answer "infeasible" throughout.
    """
    model, mounts, n_s = load_lathe(name)
    mass = model.mass_matrix()
    base = [model.elements[s].stiffness for s in mounts]
    rng = np.random.default_rng(11)
    checked = agree_feasible = 0
    for _ in range(40):
        ks = [k * rng.uniform(0.1, 4.0, 3) for k in base]
        f_max = rng.uniform(2.0, f_top)
        f_min = rng.uniform(0.2, 3.0) if rng.random() < 0.5 else None
        freq = undamped_modes(mass, stiffness_of(model, mounts, ks)).frequency_hz
        edges = [f_max] + ([] if f_min is None else [f_min])
        if any(np.min(np.abs(freq / e - 1.0)) < 1e-6 for e in edges):
            continue
        expected = np.count_nonzero(freq < f_max) >= n_s
        if f_min is not None:
            expected = expected and freq[0] > f_min
        result = frequency_window_certificate(
            model,
            mounts,
            [k[None, :] for k in ks],
            TWO_PI * f_max,
            None if f_min is None else TWO_PI * f_min,
        )
        assert result.status == ("feasible" if expected else "infeasible"), (f_max, freq[:7])
        assert result.highest_suspension_hz == pytest.approx(freq[n_s - 1], rel=1e-9)
        checked += 1
        agree_feasible += expected
    assert checked >= 30
    if name == "lathe.toml":
        assert 0 < agree_feasible < checked  # both answers were exercised
    else:
        assert agree_feasible == 0


def clamped_internal_hz(model: Model, body: int) -> float:
    """Lowest natural frequency with ``body`` held fixed: eigh of the other bodies' blocks."""
    labels = model.coordinate_labels
    name = model.bodies[body].name
    free = [i for i, label in enumerate(labels) if not label.startswith(name + ".")]
    matrices = assemble(model)
    lam = scipy.linalg.eigh(
        matrices.stiffness[np.ix_(free, free)],
        matrices.mass[np.ix_(free, free)],
        eigvals_only=True,
    )
    return float(np.sqrt(lam[0]) / TWO_PI)


def test_lathe_3dof_refuses_edges_above_clamped_internal_modes():
    model, mounts, _ = load_lathe("lathe-3dof.toml")
    candidates = [model.elements[s].stiffness[None, :] for s in mounts]
    # the 234 Hz of the message, derived here: the pedestal (the mounts' body) clamped, the
    # lowest mode of the rest on its joints
    pedestal = model.elements[mounts[0]].first_body
    expected = clamped_internal_hz(model, pedestal)
    assert 200.0 < expected < 300.0
    with pytest.raises(ValueError, match=r"clamped start at ([\d.]+) Hz") as err:
        frequency_window_certificate(model, mounts, candidates, TWO_PI * 300.0)
    reported = float(re.search(r"clamped start at ([\d.]+) Hz", str(err.value)).group(1))
    assert reported == pytest.approx(expected, rel=1e-5)  # the message prints 6 digits
    # just below that edge the condensation is exact and allowed
    frequency_window_certificate(model, mounts, candidates, TWO_PI * expected * 0.999)


def test_lathe_catalogue_brute_force(lathe):
    """ES 1x50 / ES 3x50 (+ a random third type) per mount: certificate vs 16..81 vertices."""
    model, mounts, n_s = lathe
    es3 = [model.elements[s].stiffness for s in mounts]
    rng = np.random.default_rng(5)
    candidates = [np.array([k / 3.0, k, k * rng.uniform(0.2, 1.2, 3)]) for k in es3]
    vertices = vertex_eigenvalues(model, mounts, candidates)
    threshold = min(np.sqrt(v[n_s - 1]) for v in vertices.values())
    bound = WindowBound(model, mounts, candidates, threshold)
    assert bound.check().status == "feasible"
    for factor in (0.7, 0.97, 0.999, 1.0, 1.01, 1.3):
        omega_max = factor * threshold
        result = frequency_window_certificate(model, mounts, candidates, omega_max)
        assert_consistent(model, mounts, candidates, result, omega_max, None, vertices, n_s)
    softest = softest_reachable_frequency(model, mounts, candidates)
    assert softest <= threshold / TWO_PI * (1.0 + 1e-12)
    ordered = [c[:2] for c in candidates]  # ES 1x50 < ES 3x50 axis by axis
    vertices = vertex_eigenvalues(model, mounts, ordered)
    brute_hz = min(np.sqrt(v[n_s - 1]) for v in vertices.values()) / TWO_PI
    softest = softest_reachable_frequency(model, mounts, ordered)
    assert softest <= brute_hz * (1.0 + 1e-12)
    assert softest == pytest.approx(brute_hz, rel=1e-7)


def test_condensation_refused_below_internal_modes():
    """Soft joints: internal modes with the base clamped below the edge → clear ValueError."""
    base = box_body("base", (1.6, 0.5, 0.7), (0.0, 0.25, 0.0), 3500.0)
    head = box_body("head", (0.6, 0.5, 0.5), (-0.4, 0.75, 0.0), 3000.0)
    points = [(-0.75, 0.0, 0.3), (-0.7, 0.0, -0.32), (0.72, 0.0, 0.31), (0.78, 0.0, -0.3)]
    mounts = [
        ElasticElement(f"M{i}", 0, None, p, stiffness=(4e5, 1e6, 6e5)) for i, p in enumerate(points)
    ]
    joints = [
        ElasticElement(f"J{i}", 0, 1, (x, 0.5, z), stiffness=[1e6] * 3)
        for i, (x, z) in enumerate([(-0.65, 0.2), (-0.65, -0.2), (-0.15, 0.2), (-0.15, -0.2)])
    ]
    model = Model((base, head), tuple(mounts + joints))
    candidates = [np.array([[4e5, 1e6, 6e5]])] * 4
    with pytest.raises(ValueError, match="internal modes"):
        frequency_window_certificate(model, [0, 1, 2, 3], candidates, TWO_PI * 200.0)
    # well below the clamped internal modes (8.28 Hz) the condensation applies, and with one
    # candidate per mount the hull is a point: the certificate must agree with that vertex
    for scale, edge_hz in ((1.0, 8.0), (0.25, 8.0), (0.25, 3.0)):
        ks = [c * scale for c in candidates]
        lam = next(iter(vertex_eigenvalues(model, [0, 1, 2, 3], ks).values()))
        result = frequency_window_certificate(model, [0, 1, 2, 3], ks, TWO_PI * edge_hz)
        expected = "feasible" if vertex_feasible(lam, 6, TWO_PI * edge_hz) else "infeasible"
        assert result.status == expected, (scale, edge_hz, np.sqrt(lam[:6]) / TWO_PI)


def test_bad_input(box):
    with pytest.raises(ValueError, match="not a mount"):
        WindowBound(box, [7], [UNORDERED], 50.0)
    with pytest.raises(ValueError, match="candidate lists"):
        WindowBound(box, [0, 1], [UNORDERED], 50.0)
    with pytest.raises(ValueError, match="omega_min"):
        WindowBound(box, [0], [UNORDERED], 50.0, 60.0)
    with pytest.raises(ValueError, match="3 candidates"):
        WindowBound(box, [0], [UNORDERED], 50.0).check({0: 3})
