"""`optimize/convex.py`: the multi-body bisection of `softest_reachable_frequency`, the
simplex weights, the window's input check and a failed SDP solve (issue 19).

Survivors of `optimize/test_convex.py`: its multi-body call (the lathe) never bisects from
lo = 0 (its first probe already sits at the optimum) and never starts above the clamped
internal modes; `_Reduction.weights` was read only through results that do not depend on
the start weights or on a −1e-12 weight; ω_min = ω_max was not tried; no SDP solve failed.

Reference: brute force over the vertices with ``scipy.linalg.eigh`` of the assembled
stiffness (`test_convex.vertex_eigenvalues`). With candidates in Loewner order (0.25× and
s× one element) the relaxed minimum of the 6th frequency is the softest vertex, so the
certified bound must equal it: ≤ (1 + 1e-12) (a lower bound up to round-off) and within
1e-7 relative in Hz (Clarabel's 1e-8 in ω² plus the bisection bracket 1e-8, as in
`test_convex`).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("cvxpy")
pytest.importorskip("clarabel")

from mountopt.dynamics import ElasticElement, Model, box_body
from mountopt.optimize import convex
from mountopt.optimize.convex import WindowBound, softest_reachable_frequency

from .test_convex import vertex_eigenvalues

TWO_PI = 2.0 * np.pi
K = np.array([4e5, 1e6, 6e5])  # N/m, the mounts' local stiffness (x, y, z)
MOUNTS = [0, 1, 2, 3]


def two_bodies() -> Model:
    """Base and head on four joints of 1e6 N/m: the base-clamped internal modes start at
    8.28 Hz (``_Reduction.clamped_internal``), as in `test_convex`."""
    base = box_body("base", (1.6, 0.5, 0.7), (0.0, 0.25, 0.0), 3500.0)
    head = box_body("head", (0.6, 0.5, 0.5), (-0.4, 0.75, 0.0), 3000.0)
    points = [(-0.75, 0.0, 0.3), (-0.7, 0.0, -0.32), (0.72, 0.0, 0.31), (0.78, 0.0, -0.3)]
    mounts = [ElasticElement(f"M{i}", 0, None, p, stiffness=K) for i, p in enumerate(points)]
    joints = [
        ElasticElement(f"J{i}", 0, 1, (x, 0.5, z), stiffness=[1e6] * 3)
        for i, (x, z) in enumerate([(-0.65, 0.2), (-0.65, -0.2), (-0.15, 0.2), (-0.15, -0.2)])
    ]
    return Model((base, head), tuple(mounts + joints))


@pytest.mark.parametrize(
    "stiff",
    [0.5, 20.0],
    ids=["start-below-internal-modes", "start-above-internal-modes"],
)
def test_two_body_softest_reachable_frequency_is_the_softest_vertex(stiff):
    # stiff = 0.5: the uniform start (2.9 Hz) is below the internal modes; its first probe is
    # feasible, so the bisection steps from lo = 0 (a step at √(0·hi) = 0 never ends).
    # stiff = 20: the uniform start (20.6 Hz) lies above the clamped internal modes
    # (8.28 Hz), so the first edge is just below them, where the condensation still holds.
    model = two_bodies()
    candidates = [np.array([0.25 * K, stiff * K])] * 4
    vertices = vertex_eigenvalues(model, MOUNTS, candidates)
    brute_hz = min(np.sqrt(v[5]) for v in vertices.values()) / TWO_PI
    red = convex._Reduction(model, MOUNTS, candidates)
    start_hz = np.sqrt(red.eigenvalues(red.weights(None, {}))[5]) / TWO_PI
    internal_hz = np.sqrt(red.clamped_internal()) / TWO_PI
    assert internal_hz == pytest.approx(8.276, abs=1e-3)
    assert (start_hz > internal_hz) == (stiff > 1.0)  # the case the parameter names
    softest = softest_reachable_frequency(model, MOUNTS, candidates)
    assert softest <= brute_hz * (1.0 + 1e-12)
    assert softest == pytest.approx(brute_hz, rel=1e-7)


def test_the_weights_of_every_mount_lie_on_its_candidate_simplex():
    # "Split a weight vector per mount, clip it onto the simplex, one-hot for fixed": for
    # random vectors with negative entries (the solver's −1e-12), every mount's weights are
    # ≥ 0 and sum to 1 (1e-12: a sum of ≤ 4 floats); the free ones ∝ max(w, 0), the
    # fixed ones one-hot, and no vector at all gives the centre 1/T of each simplex.
    model = two_bodies()
    rng = np.random.default_rng(19)
    sizes = (1, 2, 3, 4)
    candidates = [K * rng.uniform(0.5, 2.0, (t, 3)) for t in sizes]
    red = convex._Reduction(model, MOUNTS, candidates)
    for ws, t in zip(red.weights(None, {}), sizes, strict=True):
        assert ws == pytest.approx(np.full(t, 1.0 / t), abs=1e-15)
    for _ in range(300):
        w = rng.normal(size=sum(sizes)) * rng.choice([1e-12, 1.0])
        fixed = {int(p): int(rng.integers(sizes[p])) for p in MOUNTS if rng.random() < 0.3}
        out = red.weights(w, fixed)
        for pos, (ws, sl) in enumerate(zip(out, red.slices, strict=True)):
            assert np.all(ws >= 0.0)
            assert ws.sum() == pytest.approx(1.0, abs=1e-12)
            if pos in fixed:
                assert ws == pytest.approx(np.eye(sizes[pos])[fixed[pos]], abs=0)
            elif np.any(w[sl] > 0):
                part = np.maximum(w[sl], 0.0)
                assert ws == pytest.approx(part / part.sum(), rel=1e-12, abs=1e-300)
            else:  # nothing positive to scale: the centre
                assert ws == pytest.approx(np.full(sizes[pos], 1.0 / sizes[pos]), abs=1e-15)


def test_a_lower_edge_equal_to_the_upper_edge_is_refused():
    # omega_min must lie in the open interval (0, omega_max): an empty-interior window
    with pytest.raises(ValueError, match=r"omega_min must lie in \(0, omega_max\)"):
        WindowBound(two_bodies(), MOUNTS, [np.array([K])] * 4, 50.0, 50.0)
    WindowBound(two_bodies(), MOUNTS, [np.array([K])] * 4, 50.0, 50.0 * (1 - 1e-12))


def test_a_failed_sdp_solve_answers_unknown_without_weights(monkeypatch):
    # A solver error is no certificate either way: status "unknown", solver_status
    # "error", no weights, NaN margins (never an exception from the check).
    import cvxpy as cp

    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("planted")

    model = two_bodies()
    candidates = [np.array([0.25 * K, 0.5 * K])] * 4
    bound = WindowBound(model, MOUNTS, candidates, TWO_PI * 3.0)
    monkeypatch.setattr(cp.Problem, "solve", broken)
    result = bound.check({0: 0})
    assert result.status == "unknown"
    assert result.solver_status == "error"
    assert all(w.size == 0 for w in result.weights)
    assert np.isnan(result.margin)
    assert np.isnan(result.highest_suspension_hz)
