"""`dynamics.static_state` on its edges: singular stiffness that gravity does or does not load.

Hand calculations on a box on four vertical mounts with their load axes vertical:
- with only vertical stiffness k_y (x, z and yaw free, C singular, Cholesky refused) the box
  still sinks by W / Σk_y (the singular directions are not loaded by gravity);
- with no vertical stiffness at all the weight cannot be carried: UnderSupportedError.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import (
    ElasticElement,
    Model,
    UnderSupportedError,
    assemble,
    box_body,
    static_state,
)

G = 9.80665
POINTS = ((0.5, 0.0, 0.3), (0.5, 0.0, -0.3), (-0.5, 0.0, 0.3), (-0.5, 0.0, -0.3))


def _box(stiffness, cog_x: float = 0.0) -> Model:
    body = box_body("box", (1.2, 0.6, 0.8), (cog_x, 0.5, 0.0), 2000.0)
    mounts = [
        ElasticElement(f"M{i}", 0, None, p, stiffness=stiffness) for i, p in enumerate(POINTS)
    ]
    return Model((body,), tuple(mounts))


def test_vertical_only_mounts_carry_the_weight_by_least_squares():
    ky = 3.0e5
    model = _box((0.0, ky, 0.0))
    matrices = assemble(model)
    assert np.linalg.matrix_rank(matrices.stiffness) == 3  # y, rx, rz only: singular
    state = static_state(model, matrices)
    weight = model.bodies[0].mass * G
    # symmetric layout, CoG over the centroid: a pure sink of W / (4 k_y)
    np.testing.assert_allclose(state.compression, weight / (4 * ky), rtol=1e-12)
    np.testing.assert_allclose(state.force.sum(axis=0), [0.0, -weight, 0.0], atol=1e-9 * weight)
    np.testing.assert_allclose(state.coordinates[[0, 2, 3, 4, 5]], 0.0, atol=1e-12)
    np.testing.assert_allclose(state.load(np.full(4, ky)), weight / 4, rtol=1e-12)


def test_vertical_only_mounts_share_an_offset_weight_by_the_lever_rule():
    # CoG at x = 0.2 between mounts at x = ±0.5: front pair 0.7 W / 2 each, rear 0.3 W / 2
    ky = 3.0e5
    model = _box((0.0, ky, 0.0), cog_x=0.2)
    state = static_state(model, assemble(model))
    weight = model.bodies[0].mass * G
    expected = weight * np.array([0.35, 0.35, 0.15, 0.15])
    np.testing.assert_allclose(state.load(np.full(4, ky)), expected, rtol=1e-9)
    np.testing.assert_allclose(-state.force[:, 1], expected, rtol=1e-9)


def test_load_is_stiffness_times_compression():
    model = _box((2.0e5, 5.0e5, 3.0e5), cog_x=0.1)
    state = static_state(model, assemble(model))
    k = np.array([4.0e5, 5.0e5, 6.0e5, 7.0e5])  # any stiffness: the product, element-wise
    np.testing.assert_allclose(state.load(k), k * state.compression, rtol=1e-15)
    assert np.all(state.compression > 0.0)  # compressed under gravity
    np.testing.assert_allclose(state.compression, -state.deformation[:, 1], rtol=1e-15)


def test_no_vertical_stiffness_cannot_carry_the_weight():
    model = _box((2.0e5, 0.0, 3.0e5))
    with pytest.raises(UnderSupportedError, match="the mounts cannot carry the weight"):
        static_state(model, assemble(model))


def test_no_mounts_at_all_cannot_carry_the_weight():
    body = box_body("box", (1.2, 0.6, 0.8), (0.0, 0.5, 0.0), 2000.0)
    model = Model((body,), ())
    # the free motion gravity loads is named (dynamics.support finds it from the structure)
    with pytest.raises(
        UnderSupportedError, match="nothing restrains translation along y of body 'box'"
    ):
        static_state(model, assemble(model))


def test_no_stiffness_at_all_without_gravity_has_six_free_motions_and_a_zero_state():
    # with no gravity nothing is loaded: every rigid motion is free (found from the
    # structure, not from a singular solve) and the static state is zero, not an error
    from mountopt.dynamics.support import free_motions_of

    body = box_body("box", (1.2, 0.6, 0.8), (0.0, 0.5, 0.0), 2000.0)
    model = Model((body,), (), gravity=0.0)
    assert free_motions_of(model).vectors.shape[1] == 6
    state = static_state(model, assemble(model))
    np.testing.assert_array_equal(state.coordinates, 0.0)


def test_unloaded_singular_directions_without_gravity_give_a_zero_state():
    # nothing loads the model: the least-squares state is zero with a zero residual, which
    # is an equilibrium (the residual test is strict: 0 is not above 1e-8 × 0)
    ky = 3.0e5
    body = box_body("box", (1.2, 0.6, 0.8), (0.0, 0.5, 0.0), 2000.0)
    mounts = [
        ElasticElement(f"M{i}", 0, None, p, stiffness=(0.0, ky, 0.0)) for i, p in enumerate(POINTS)
    ]
    model = Model((body,), tuple(mounts), gravity=0.0)
    state = static_state(model, assemble(model))
    np.testing.assert_array_equal(state.coordinates, 0.0)
    np.testing.assert_array_equal(state.force, 0.0)


def test_under_support_message_is_exact():
    model = _box((2.0e5, 0.0, 3.0e5))
    with pytest.raises(
        UnderSupportedError,
        match=r"^the mounts cannot carry the weight: nothing restrains translation along y of "
        r"body 'box' \(a free motion\); add mounts or stiffness in that direction$",
    ):
        static_state(model, assemble(model))
