"""``dynamics/inclination.py`` against references that share no code with it.

Rotations against scipy's rotation vectors; the torque-roll motion against the mechanics of a
rigid rotation (zero momentum, angular momentum about G along the torque); the coupling
measures against hand-computed values. Written for issue 19: no test of the mutation
selection called this module, so all its mutants survived there.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.spatial.transform import Rotation

from mountopt.dynamics import ElasticElement, Model, RigidBody
from mountopt.dynamics.inclination import (
    roll_coupling,
    roll_motion,
    rotation_about,
    tilted_axes,
    translational_rows,
)


def _inertia(rng: np.random.Generator) -> np.ndarray:
    q = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    return q @ np.diag(rng.uniform(20.0, 40.0, 3)) @ q.T  # moments 20-40: triangle holds


def test_rotation_about_an_axis_equals_scipys_rotation_vector():
    rng = np.random.default_rng(11)
    for _ in range(200):
        axis = rng.normal(size=3) * rng.uniform(0.1, 10.0)  # not unit: normalised inside
        angle = rng.uniform(-np.pi, np.pi)
        ref = Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).as_matrix()
        # a few products of O(1) numbers: 1e-14
        np.testing.assert_allclose(rotation_about(axis, angle), ref, rtol=0, atol=1e-14)


def test_a_quarter_turn_about_z_takes_x_to_y():
    # right-hand rule, by hand
    np.testing.assert_allclose(
        rotation_about([0, 0, 2.0], np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15
    )


def test_tilted_axes_are_the_local_axes_each_turned_about_the_tilt_axis():
    rng = np.random.default_rng(12)
    for _ in range(100):
        axes = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
        axis, angle = rng.normal(size=3), rng.uniform(-1.0, 1.0)
        turned = Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).apply(axes)
        np.testing.assert_allclose(tilted_axes(axes, axis, angle), turned, atol=1e-14)


def _machine(rng: np.random.Generator, dofs=("x", "y", "z", "rx", "ry", "rz")) -> Model:
    bodies = tuple(
        RigidBody(f"b{i}", rng.uniform(50.0, 500.0), rng.normal(size=3), _inertia(rng))
        for i in range(3)
    )
    mount = ElasticElement("m", 0, None, rng.normal(size=3), stiffness=[1e5, 1e5, 1e5])
    return Model(bodies, (mount,), dofs=dofs)


def test_roll_motion_is_a_rigid_rotation_with_zero_momentum_and_angular_momentum_along_the_torque():
    rng = np.random.default_rng(13)
    for _ in range(50):
        model = _machine(rng)
        torque = rng.normal(size=3)
        psi = roll_motion(model, torque).reshape(3, 6)
        u, turn = psi[:, :3], psi[:, 3:]
        masses = np.array([b.mass for b in model.bodies])
        cogs = np.array([b.cog for b in model.bodies])
        g = masses @ cogs / masses.sum()
        t = turn[0]
        assert np.allclose(turn, t, rtol=0, atol=1e-15)  # every body turns by the same t
        assert np.linalg.norm(t) == pytest.approx(1.0, rel=1e-14)
        for i in range(3):  # rigid: body i moves with the rotation t about G
            np.testing.assert_allclose(u[i], np.cross(t, cogs[i] - g), atol=1e-13)
        # linear momentum sum m u = 0 and angular momentum about G along +a: the free machine
        # starts turning about this axis under the torque (Newton-Euler), scale 1e-12
        np.testing.assert_allclose(masses @ u, 0.0, atol=1e-11)
        h = sum(
            m * np.cross(c - g, ui) + b.inertia @ t
            for m, c, ui, b in zip(masses, cogs, u, model.bodies, strict=True)
        )
        a = torque / np.linalg.norm(torque)
        np.testing.assert_allclose(h / np.linalg.norm(h), a, atol=1e-12)


def test_roll_motion_on_held_coordinates_keeps_the_free_ones_only():
    rng = np.random.default_rng(14)
    full = _machine(rng)
    rng = np.random.default_rng(14)
    part = _machine(rng, dofs=("x", "z", "ry"))
    torque = np.array([0.3, 1.0, -0.2])
    psi_full = roll_motion(full, torque).reshape(3, 6)
    np.testing.assert_allclose(
        roll_motion(part, torque), psi_full[:, [0, 2, 4]].ravel(), rtol=0, atol=0
    )


def test_translational_rows_are_the_kept_x_y_z_positions():
    rng = np.random.default_rng(15)
    # kept per body: x, z, ry (canonical order) -> positions 0, 1 | 3, 4 | 6, 7 translational
    model = _machine(rng, dofs=("ry", "z", "x"))
    np.testing.assert_array_equal(translational_rows(model), [0, 1, 3, 4, 6, 7])
    np.testing.assert_array_equal(translational_rows(_machine(rng)), [0, 1, 2, 6, 7, 8, 12, 13, 14])


def test_focal_coupling_equals_the_hand_calculation():
    # C = diag(1, 4, 9), psi = (1, 1, 1), T = {0, 1}: C psi = (1, 4, 9), force (1, 4),
    # |force|^2 = 17, psi C psi = 14, tr C_TT = 5: 17 / 70
    c = np.diag([1.0, 4.0, 9.0])
    value = roll_coupling(c, np.eye(3), np.ones(3), np.array([0, 1]), "focal")
    assert value == pytest.approx(17.0 / 70.0, rel=1e-15)


def test_roll_coupling_equals_the_hand_calculation():
    # C = diag(1, 4), M = diag(1, 2), psi = (1, 1): psi C psi = 5, psi M psi = 3, lambda = 5/3,
    # r = (1 - 5/3, 4 - 10/3) = (-2/3, 2/3), r M^-1 r = 4/9 + 2/9 = 2/3,
    # value (2/3) / ((25/9) 3) = 2/25
    c, m = np.diag([1.0, 4.0]), np.diag([1.0, 2.0])
    value = roll_coupling(c, m, np.ones(2), np.array([0, 1]), "roll")
    assert value == pytest.approx(2.0 / 25.0, rel=1e-14)


def test_an_exact_roll_mode_and_a_force_free_roll_give_zero_coupling():
    rng = np.random.default_rng(16)
    a = rng.normal(size=(4, 4))
    m = a @ a.T + 4 * np.eye(4)
    b = rng.normal(size=(4, 4))
    c = b @ b.T + np.eye(4)
    # a generalised eigenvector of (C, M) from scipy: roll is then a mode, coupling 0 (the
    # value is a squared relative residual: eigh's 1e-15 residual gives ~1e-30)
    _, modes = eigh(c, m)
    psi = modes[:, 1] * 3.0
    assert roll_coupling(c, m, psi, np.arange(2), "roll") == pytest.approx(0.0, abs=1e-24)
    # focal: C psi with no translational part
    c2 = np.diag([2.0, 3.0, 5.0, 7.0])
    psi2 = np.array([0.0, 0.0, 1.0, 2.0])
    assert roll_coupling(c2, np.eye(4), psi2, np.arange(2), "focal") == 0.0


def test_an_unknown_coupling_kind_is_refused_by_name():
    with pytest.raises(ValueError, match="kind must be 'focal' or 'roll', got 'tra'"):
        roll_coupling(np.eye(2), np.eye(2), np.ones(2), np.arange(1), "tra")
