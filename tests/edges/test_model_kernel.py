"""`dynamics.Model` bookkeeping against hand calculations: kept coordinates, loads, labels.

Each quantity is written out from its definition (DESIGN §2): a force F at P on a body with
centre C is the generalised force (F, (P − C) × F) (numpy.cross, eq. 30 transposed); gravity
is −m g on the vertical translation of every body; coordinates not kept are removed.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import ElasticElement, Model, RigidBody, assemble

INERTIA = np.array([[9.0, 1.0, -0.5], [1.0, 7.0, 0.8], [-0.5, 0.8, 8.0]])


def _two_bodies(dofs=("x", "y", "z", "rx", "ry", "rz"), vertical: int = 1) -> Model:
    a = RigidBody("a", 120.0, (0.1, 0.4, -0.2), INERTIA)
    b = RigidBody("b", 30.0, (-0.3, 0.9, 0.25), INERTIA / 4)
    mounts = [
        ElasticElement(f"M{i}", 0, None, p, stiffness=(1e5, 3e5, 2e5))
        for i, p in enumerate([(0.5, 0.0, 0.3), (0.4, 0.0, -0.4), (-0.5, 0.0, 0.2)])
    ]
    joint = ElasticElement("J", 0, 1, (-0.2, 0.7, 0.1), stiffness=(1e6, 1e6, 1e6))
    return Model((a, b), (*mounts, joint), dofs=dofs, vertical=vertical)


def test_point_load_is_force_and_moment_about_the_cog():
    model = _two_bodies()
    force, point = np.array([3.0, -20.0, 7.0]), np.array([-0.1, 1.3, 0.4])
    load = model.point_load(1, point, force)
    expected = np.zeros(12)
    expected[6:9] = force
    expected[9:12] = np.cross(point - model.bodies[1].cog, force)
    np.testing.assert_allclose(load, expected, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("vertical", [0, 1, 2])
def test_gravity_acts_on_each_bodys_vertical_translation(vertical):
    model = _two_bodies(vertical=vertical)
    expected = np.zeros(12)
    expected[vertical] = -120.0 * model.gravity
    expected[6 + vertical] = -30.0 * model.gravity
    np.testing.assert_array_equal(model.gravity_load(), expected)


def test_kept_coordinates_remove_rows_and_columns():
    full = _two_bodies()
    kept = _two_bodies(dofs=("y", "rx", "rz"))
    index = [1, 3, 5, 7, 9, 11]
    np.testing.assert_array_equal(kept.kept, index)
    assert kept.n_dofs == 6
    assert kept.coordinate_labels == ("a.y", "a.rx", "a.rz", "b.y", "b.rx", "b.rz")
    np.testing.assert_array_equal(kept.mass_matrix(), full.mass_matrix()[np.ix_(index, index)])
    np.testing.assert_allclose(
        assemble(kept).stiffness, assemble(full).stiffness[np.ix_(index, index)], rtol=1e-15
    )
    np.testing.assert_array_equal(kept.gravity_load(), full.gravity_load()[index])
    # dofs are taken in the order of COORDINATES whatever order they are written in
    assert _two_bodies(dofs=("rz", "y", "rx")).coordinate_labels == kept.coordinate_labels


def test_mounts_are_the_elements_on_the_floor():
    model = _two_bodies()
    assert [e.name for e in model.mounts] == ["M0", "M1", "M2"]
    np.testing.assert_array_equal(model.cogs, [b.cog for b in model.bodies])


def test_joint_deformation_is_first_end_minus_second_end():
    # a rigid translation of both bodies together does not deform the joint; moving body a
    # alone by +1 m in x stretches it by +1 m along its local x
    model = _two_bodies()
    jac = model.element_jacobian(model.elements[3])
    together = np.zeros(12)
    together[[0, 6]] = 1.0
    np.testing.assert_allclose(jac @ together, 0.0, atol=1e-15)
    alone = np.zeros(12)
    alone[0] = 1.0
    np.testing.assert_allclose(jac @ alone, [1, 0, 0, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(model.element_jacobians[3], jac, rtol=1e-15)


@pytest.mark.parametrize(
    ("dofs", "message"),
    [
        (("y", "q"), "dofs must be distinct names"),
        (("y", "y"), "dofs must be distinct"),
        ((), "dofs must be distinct"),
    ],
)
def test_bad_dofs_are_refused(dofs, message):
    with pytest.raises(ValueError, match=message):
        _two_bodies(dofs=dofs)


def test_element_on_a_missing_body_is_refused():
    body = RigidBody("a", 120.0, (0.1, 0.4, -0.2), INERTIA)
    joint = ElasticElement("J", 0, 3, (0.0, 0.5, 0.0), stiffness=(1e6, 1e6, 1e6))
    with pytest.raises(ValueError, match="element 'J' refers to body index 3"):
        Model((body,), (joint,))
