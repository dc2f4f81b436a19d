"""Free motions decided from the structure (dynamics/support.py), against layouts whose free
motions are known by construction, over stiffness and mass ranges of 10⁻² to 10¹².

Each random case builds a layout with a known number of free motions (its null space written
down from the geometry) and scales every stiffness and mass by decades drawn from that range;
the structural count must equal the constructed one on every case, and C must vanish on the
returned vectors while the remaining modes are positive.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mountopt.dynamics import (
    ElasticElement,
    Model,
    RigidBody,
    assemble,
    combine_bodies,
    free_motions_of,
    undamped_modes,
    undamped_modes_with_free,
)
from mountopt.dynamics.support import free_motions_by_pattern, solve_on_complement

from .reference_models import two_bodies_on_mounts


def _body(mass_decade: float, inertia_decade: float, cog=(0.0, 0.3, 0.0)) -> RigidBody:
    inertia = 10.0**inertia_decade * np.diag([1.0, 1.3, 0.8])
    return RigidBody("box", 10.0**mass_decade, np.array(cog, float), inertia)


def _mount(name, at, k):
    return ElasticElement(name, 0, None, tuple(at), stiffness=tuple(k))


def _case(kind: str, decades: list[float], mass_decade: float, inertia_decade: float):
    """A single body with a known number of free motions, and that number."""
    k = [10.0 ** decades[i % len(decades)] for i in range(12)]
    body = _body(mass_decade, inertia_decade)
    if kind == "plane":  # four mounts off a line, full translational stiffness: none free
        points = [(-0.5, 0.0, -0.4), (0.6, 0.0, -0.3), (0.4, 0.0, 0.5), (-0.45, 0.0, 0.35)]
        mounts = [_mount(f"M{i}", p, k[3 * i : 3 * i + 3]) for i, p in enumerate(points)]
        return Model((body,), tuple(mounts)), 0
    if kind == "line":  # three mounts on a line through the CoG's vertical: rotation about it
        points = [(-0.5, 0.0, -0.25), (0.1, 0.0, 0.05), (0.7, 0.0, 0.35)]
        mounts = [_mount(f"M{i}", p, k[3 * i : 3 * i + 3]) for i, p in enumerate(points)]
        return Model((body,), tuple(mounts)), 1
    if kind == "point":  # one mount: all three rotations about its point
        return Model((body,), (_mount("M", (0.1, 0.0, -0.2), k[:3]),)), 3
    if kind == "no_x":  # no stiffness along x anywhere: translation along x
        points = [(-0.5, 0.0, -0.4), (0.6, 0.0, -0.3), (0.4, 0.0, 0.5)]
        mounts = [
            _mount(f"M{i}", p, (0.0, k[3 * i + 1], k[3 * i + 2])) for i, p in enumerate(points)
        ]
        return Model((body,), tuple(mounts)), 1
    raise AssertionError(kind)


RANDOM_CASES = 2000  # each about 5 ms: 10 s in all


def test_structural_count_equals_the_constructed_one_on_random_scales():
    # 2000 random cases: every stiffness 10^U(−2, 12) N/m (drawn per mount and axis, so one
    # layout mixes 14 decades), mass 10^U(−2, 12) kg, inertia 10^U(−9, 12) kg m².
    rng = np.random.default_rng(20261216)
    kinds = ["plane", "line", "point", "no_x"]
    for case in range(RANDOM_CASES):
        kind = kinds[case % len(kinds)]
        decades = list(rng.uniform(-2.0, 12.0, 12))
        model, expected = _case(kind, decades, rng.uniform(-2, 12), rng.uniform(-9, 12))
        free = free_motions_of(model)
        assert free.count == expected, (kind, decades)
        if expected:
            c = assemble(model).stiffness
            # C F = 0 to the accuracy of computed null vectors, ε / (smallest genuine scaled
            # singular value) ≈ 1e-16 / 1e-6 here: ‖C F‖ ≤ 1e-9 ‖C‖ (unit-length vectors).
            assert np.linalg.norm(c @ free.vectors) <= 1e-9 * np.linalg.norm(c, 2)


def test_line_free_motion_is_the_rotation_about_that_line():
    model, _ = _case("line", [5.0], 2.0, 1.0)
    (vector,) = free_motions_of(model).vectors.T
    direction = np.array([1.2, 0.0, 0.6]) / np.linalg.norm([1.2, 0.0, 0.6])
    # A rotation θ about the line moves the body's CoG by θ × (C − P) and turns it by θ.
    rotation = vector[3:] / np.linalg.norm(vector[3:])
    assert abs(abs(rotation @ direction) - 1.0) < 1e-12


@pytest.mark.parametrize("joint", [1e9, 1e10, 1e12])
def test_a_small_stiff_sensor_does_not_turn_real_modes_into_free_motions(joint):
    # A 10 g sensor on three stiff joints on top of a skid: the skid's suspension modes must
    # stay, and equal those of the skid with the sensor merged into it. Tolerance: the
    # eigen-solver's floor ε ω²_max on ω² (ω_max of the sensor on its joints: 1e4 rad/s at
    # 1e9 N/m, 1e5 at 1e12) relative to ω² ≈ 500 (rad/s)², plus k_mount / k_joint ≤ 1e-3.
    skid = two_bodies_on_mounts(joint_stiffness=1e9)
    sensor = RigidBody("sensor", 0.01, np.array([0.3, 0.52, 0.0]), 1e-7 * np.eye(3))
    joints = tuple(
        ElasticElement(f"S{i}", 2, 0, p, stiffness=(joint,) * 3)
        for i, p in enumerate([(0.28, 0.5, 0.02), (0.32, 0.5, 0.02), (0.3, 0.5, -0.03)])
    )
    model = Model((*skid.bodies, sensor), skid.elements + joints)
    assert free_motions_of(model).count == 0
    a = assemble(model)
    f = undamped_modes_with_free(a.mass, a.stiffness, free_motions_of(model).vectors)
    merged = Model((combine_bodies("m", list(model.bodies)),), model.mounts)
    b = assemble(merged)
    f_merged = undamped_modes(b.mass, b.stiffness).frequency_hz
    omega_max2 = f.omega[-1] ** 2
    rtol = 1e-3 + 100 * np.finfo(float).eps * omega_max2 / f.omega[0] ** 2
    np.testing.assert_allclose(f.frequency_hz[:6], f_merged, rtol=rtol)
    assert f.frequency_hz[0] > 3.0


def test_a_sensor_on_one_joint_point_has_its_rotations_free():
    # One joint point without rotational stiffness: the sensor turns freely about it (three
    # mechanism motions), whatever the joint's stiffness; the skid's modes are unaffected.
    skid = two_bodies_on_mounts(joint_stiffness=1e9)
    sensor = RigidBody("sensor", 0.01, np.array([0.3, 0.52, 0.0]), 1e-7 * np.eye(3))
    joint = ElasticElement("S", 2, 0, (0.3, 0.5, 0.0), stiffness=(1e10,) * 3)
    model = Model((*skid.bodies, sensor), (*skid.elements, joint))
    free = free_motions_of(model)
    assert free.count == 3
    assert all("of body 'sensor'" in d and d.startswith("rotation") for d in free.descriptions)


def test_inertia_of_1e_9_does_not_make_a_free_motion():
    model, _ = _case("plane", [5.0], 2.0, -9.0)
    a = assemble(model)
    modes = undamped_modes_with_free(a.mass, a.stiffness, free_motions_of(model).vectors)
    assert free_motions_of(model).count == 0 and np.all(modes.omega > 0)


def test_modes_with_free_motions_equal_the_plain_eigensolution():
    # Second method: on a well-scaled model eigh alone resolves the zero and the real modes;
    # the deflated solution must agree with it (frequencies to 1e-9 relative, and exactly 0
    # where free), and its shapes must be M-orthonormal.
    model, expected = _case("line", [5.0, 5.3, 4.8], 2.5, 1.2)
    a = assemble(model)
    deflated = undamped_modes_with_free(a.mass, a.stiffness, free_motions_of(model).vectors)
    plain = undamped_modes(a.mass, a.stiffness)
    assert np.all(deflated.omega[:expected] == 0.0)
    np.testing.assert_allclose(deflated.omega[expected:], plain.omega[expected:], rtol=1e-9)
    shapes = deflated.shapes
    np.testing.assert_allclose(shapes.T @ a.mass @ shapes, np.eye(6), atol=1e-10)


def test_static_solve_on_the_complement_solves_the_full_system():
    # Mounts on a line along x under the CoG: gravity does no work on the free rotation about x,
    # so C δ = F_g has solutions; the one returned must satisfy it to round-off.
    model, _ = _case("line", [5.0], 2.0, 1.0)
    body = replace(model.bodies[0], cog=np.array([0.1, 0.3, 0.05]))  # on the line's vertical
    model = replace(model, bodies=(body,))
    c = assemble(model).stiffness
    free = free_motions_of(model)
    load = model.gravity_load()
    assert len(free.loaded_by(load)) == 0
    delta = solve_on_complement(c[None], load, free.vectors)[0]
    np.testing.assert_allclose(c @ delta, load, atol=1e-9 * np.linalg.norm(load))


def test_patterns_share_free_motions():
    model, _ = _case("plane", [5.0], 2.0, 1.0)
    k6 = np.array([e.stiffness6 for e in model.elements])
    designs = np.stack([k6, 3.0 * k6, np.where(np.arange(6) == 0, 0.0, k6)])
    pattern, bases = free_motions_by_pattern(model, designs)
    assert pattern[0] == pattern[1] != pattern[2]
    assert bases[pattern[0]].shape[1] == 0 and bases[pattern[2]].shape[1] == 1
