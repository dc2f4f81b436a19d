"""Degenerate models, each against an independent reference (issue: hardening)."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import analyze_study, build_study
from mountopt.dynamics import assemble, response_direct
from mountopt.model.loading import load_problem_dict

MASS = 400.0
INERTIA = [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 40.0]]


def _box(mounts, cog=(0.0, 0.0, 0.0), inertia=INERTIA, excitation=True, speed=None):
    data = {
        "name": "degenerate",
        "bodies": [{"name": "box", "mass": MASS, "cog": list(cog), "inertia": inertia}],
        "mounts": mounts,
        "analysis": {"band": [0.5, 30.0], "points": 60},
    }
    if excitation:
        data["excitations"] = [
            {
                "name": "f",
                "body": "box",
                "at": [0.1, 0.2, 0.05],
                "direction": [0.2, 1.0, 0.1],
                "amplitude": 50.0,
            }
        ]
    if speed:
        data["operation"] = {"speed_range": list(speed)}
    return load_problem_dict(data)


def _mount(name, at, k=(2e5, 5e5, 2e5), b=(0.0, 0.0, 0.0)):
    return {"name": name, "body": "box", "at": list(at), "stiffness": list(k), "damping": list(b)}


def test_mounts_on_a_line_are_reported_as_a_free_rotation():
    # Three mounts on the x axis, CoG on it too: nothing resists rotation about x
    # (points on the axis do not move). Reference: the rigid-body null space of C.
    problem = _box([_mount(f"M{i}", (x, 0.0, 0.0)) for i, x in enumerate((-0.5, 0.0, 0.5))])
    result = analyze(problem)
    free = [m for m in result.modes if m.free]
    assert len(free) == 1 and free[0].frequency_hz == 0.0 and free[0].dominant == "rx"
    assert any("rotation about x of body 'box'" in w for w in result.warnings)
    # the other five modes are genuine frequencies
    assert all(m.frequency_hz > 1.0 for m in result.modes if not m.free)


def test_stiff_joints_next_to_soft_mounts_keep_low_modes_accurate():
    # 1e12 N/m joints, 1e5 N/m mounts: the suspension modes equal those of the merged body to
    # about k_mount/k_joint = 1e-7 (tolerance 1e-6; round-off ε·cond ≈ 1e-9).
    from mountopt.dynamics import Model, combine_bodies, undamped_modes

    from ..dynamics.reference_models import two_bodies_on_mounts

    joined = two_bodies_on_mounts(joint_stiffness=1e12)
    from dataclasses import replace

    soft = tuple(
        replace(e, stiffness=e.stiffness * 1e5 / e.stiffness.max()) if e.is_mount else e
        for e in joined.elements
    )
    joined = replace(joined, elements=soft)
    merged = Model((combine_bodies("m", list(joined.bodies)),), joined.mounts)
    a, b = assemble(joined), assemble(merged)
    f_joined = undamped_modes(a.mass, a.stiffness).frequency_hz[:6]
    f_merged = undamped_modes(b.mass, b.stiffness).frequency_hz
    np.testing.assert_allclose(f_joined, f_merged, rtol=1e-6)


def test_repeated_frequencies_give_orthogonal_stable_shapes():
    # Square layout, kx = kz and Ixx = Izz, CoG in the mount plane: x/z and rx/rz are
    # exactly repeated. Shapes must be M-orthonormal and the same on every run.
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.4))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    problem = _box(mounts)
    first, second = analyze(problem), analyze(problem)
    freqs = np.array([m.frequency_hz for m in first.modes])
    assert np.sum(np.isclose(freqs[:, None], freqs[None, :], rtol=1e-9)) > len(freqs)
    shapes = np.array([m.shape for m in first.modes]).T
    study = build_study(problem)
    mass = assemble(study.model).mass
    np.testing.assert_allclose(shapes.T @ mass @ shapes, np.eye(6), atol=1e-10)
    np.testing.assert_array_equal(shapes, np.array([m.shape for m in second.modes]).T)


def test_overdamped_bounce_is_two_real_roots_named_partners():
    # Bounce decoupled (symmetric, CoG in the mount plane) with proportional damping ζ = 2:
    # its roots are λ = −ω(ζ ± √(ζ²−1)) (closed form of the single-coordinate overdamped
    # oscillator), with one shape. DESIGN §5: each real root is an entry of its own
    # (overdamped, ζ = 1); the extension names the partner and gives √(λ₁λ₂) = ω and
    # −(λ₁+λ₂)/(2ω) = ζ. 1e-9: an eigenvalue solve of a well-conditioned 12×12 pencil.
    k_y = 5e5
    omega = np.sqrt(4 * k_y / MASS)
    b_y = 2.0 * 2 * np.sqrt(4 * k_y * MASS) / 4  # per mount, so that ζ = Σb/(2√(Σk m)) = 2
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), b=(10.0, b_y, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    result = analyze(_box(mounts))
    entries = result.damped_modes
    target = omega / (2 * np.pi)
    over = [
        (p, m)
        for p, m in enumerate(entries)
        if m.overdamped and m.pair_natural_frequency_hz == pytest.approx(target, rel=1e-6)
    ]
    expected = sorted(omega * (2.0 + np.array([-1.0, 1.0]) * np.sqrt(3.0)) / (2 * np.pi))
    np.testing.assert_allclose([m.natural_frequency_hz for _, m in over], expected, rtol=1e-9)
    (p1, slow), (p2, fast) = over
    assert (slow.partner, fast.partner) == (p2, p1)
    for m in (slow, fast):
        assert m.damping_ratio == 1.0 and m.damped_frequency_hz == 0.0
        assert m.pair_damping_ratio == pytest.approx(2.0, rel=1e-9)
    # b_y also overdamps the two rocking modes (rx, rz): 3 complex pairs + 6 real roots = 12
    real = sum(m.overdamped for m in entries)
    assert real == 6 and 2 * (len(entries) - real) + real == 12
    # every real root here has a partner, and partners name each other
    assert all(entries[m.partner].partner == p for p, m in enumerate(entries) if m.overdamped)
    # the undamped bounce is matched to one of its two roots, the others one-to-one
    matched = [m.damped_mode for m in result.modes]
    assert len(set(matched)) == 6
    bounce = min(result.modes, key=lambda m: abs(m.frequency_hz - target))
    assert bounce.damped_mode in (p1, p2) and bounce.damping_ratio == 1.0


def test_real_roots_of_different_shapes_are_not_paired():
    # Two overdamped coordinates at different frequencies (x and y bounce of a box with
    # CoG in the mount plane, rotational inertia tiny so that rotations are decoupled): four
    # real roots, each pair has its own shape; no root may be paired across coordinates.
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), k=(2e5, 5e5, 3e5), b=(2e4, 3e4, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    result = analyze(_box(mounts))
    entries = result.damped_modes
    over = [p for p, m in enumerate(entries) if m.overdamped]
    assert len(over) >= 4
    study = build_study(_box(mounts))
    matrices = assemble(study.model)
    from mountopt.dynamics import damped_modes, modal_assurance

    modes = damped_modes(matrices.mass, matrices.damping, matrices.stiffness)
    real = modes.overdamped()
    lam = np.abs(modes.eigenvalues[real])
    for p in over:
        partner = entries[p].partner
        if partner is None:
            continue
        # independent check: the partners' shapes (found by their |λ|) agree to MAC ≥ 0.99
        i = real[np.argmin(np.abs(lam - 2 * np.pi * entries[p].natural_frequency_hz))]
        j = real[np.argmin(np.abs(lam - 2 * np.pi * entries[partner].natural_frequency_hz))]
        u = modes.displacement_vectors
        assert modal_assurance(matrices.mass, u[:, [i]], u[:, [j]])[0, 0] >= 0.99
        assert entries[partner].partner == p


def test_critically_damped_mode_falls_back_to_the_direct_solve():
    # ζ = 1 exactly on the decoupled bounce: a double root with one eigenvector (defective
    # state matrix). The analysis must say so and use the direct solve, which it equals.
    k_y = 5e5
    b_y = 1.0 * 2 * np.sqrt(4 * k_y * MASS) / 4
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), b=(10.0, b_y, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    problem = _box(mounts)
    result = analyze(problem)
    assert result.responses[0].method == "direct"
    assert any("defective" in w for w in result.warnings)
    study = build_study(problem)
    model = study.model
    (exc,) = study.excitations
    omega = 2 * np.pi * np.array(result.responses[0].frequency_hz)
    delta = response_direct(
        assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
    )
    u = delta @ model.point_jacobian(0, model.elements[0].position).T
    np.testing.assert_allclose(
        result.responses[0].mounts[0].displacement_m["y"], np.abs(u[:, 1]), rtol=1e-10
    )
    analyze_study(study)  # and the lower-level entry point does not raise either
