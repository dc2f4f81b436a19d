"""The rotating-force phasor and the moment load of ``dynamics/excitation.py``, against their
definitions: Re[(u − i v) e^{iωt}] turns about the axis by the right-hand rule, u along the
global axis least aligned with it; a moment M does work Mᵀφ on the kept rotations only.
Written for issue 19: no test of the mutation selection called these functions.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import ElasticElement, Model, RigidBody
from mountopt.dynamics.excitation import moment_load, rotating_force_vector


def test_the_rotating_force_turns_about_its_axis_by_the_right_hand_rule():
    rng = np.random.default_rng(21)
    for _ in range(300):
        axis = rng.normal(size=3) * rng.uniform(0.1, 10.0)
        a = axis / np.linalg.norm(axis)
        f = rotating_force_vector(axis)
        u, v = f.real, -f.imag
        # unit, perpendicular to the axis and to each other: products of unit vectors, 1e-15
        np.testing.assert_allclose([u @ u, v @ v], 1.0, rtol=1e-14)
        np.testing.assert_allclose([u @ a, v @ a, u @ v], 0.0, atol=1e-15)
        # a quarter period later (omega t = pi/2) the force points along v = a x u
        np.testing.assert_allclose((f * np.exp(1j * np.pi / 2)).real, v, atol=1e-15)
        np.testing.assert_allclose(np.cross(u, v), a, atol=1e-14)  # right-hand: u, v, a
        # the phase reference: u lies in the plane of a and the least aligned global axis
        seed = np.eye(3)[np.argmin(np.abs(a))]
        assert np.linalg.det(np.array([seed, a, u])) == pytest.approx(0.0, abs=1e-14)
        assert u @ seed > 0


def test_a_force_turning_about_z_starts_along_x_and_then_points_along_y():
    # by hand: the axis (0, 0, 2) is least aligned with x (ties go to the first), u = x,
    # v = z x x = y: f = x - i y
    np.testing.assert_allclose(rotating_force_vector([0, 0, 2.0]), [1, -1j, 0], atol=1e-16)


def _model(dofs=("x", "y", "z", "rx", "ry", "rz")) -> Model:
    bodies = tuple(
        RigidBody(f"b{i}", 100.0 + i, [i, 0.0, 0.0], np.diag([3.0, 4.0, 5.0])) for i in range(3)
    )
    mount = ElasticElement("m", 0, None, [0, 0, 0], stiffness=[1e5, 1e5, 1e5])
    return Model(bodies, (mount,), dofs=dofs)


@pytest.mark.parametrize("body", [0, 1, 2])
def test_a_moment_loads_the_rotations_of_its_body_only(body):
    moment = np.array([1.0 + 2j, -3.0, 0.5j])
    load = moment_load(_model(), body, moment)
    expected = np.zeros(18, dtype=complex)
    expected[6 * body + 3 : 6 * body + 6] = moment  # work M . phi of that body's rotations
    np.testing.assert_array_equal(load, expected)
    assert load.dtype == complex


def test_a_moment_on_held_rotations_keeps_the_kept_ones():
    # kept per body: x, z, ry -> the ry column of body 1 is position 5; rx, rz drop out
    load = moment_load(_model(("x", "z", "ry")), 1, np.array([7.0, 8.0, 9.0]))
    np.testing.assert_array_equal(load, [0, 0, 0, 0, 0, 8.0, 0, 0, 0])


def test_a_torque_excitation_loads_its_body_rotations_with_its_vector():
    from mountopt.dynamics.excitation import HarmonicExcitation

    torque = HarmonicExcitation(
        "crank", "torque", 1, np.zeros(3), np.array([0.0, 0.0, 1.0]), order=2.0, amplitude=50.0
    )
    load = torque.unit_load(_model())
    expected = np.zeros(18, dtype=complex)
    expected[6 + 5] = 1.0  # body 1, rz: per unit amplitude [N m per N m]
    np.testing.assert_array_equal(load, expected)
    assert load.dtype == complex
