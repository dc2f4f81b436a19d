"""Stiff joints condensed (dynamics/condensation.py): the low modes without the ε ω²_max floor.

Three references, each independent of the condensed iteration:

1. **The merged-body model** (the jointed bodies as one rigid body, ``combine_bodies``): the
   limit k_J → ∞. The written model differs from it by about k_M / k_J (relative, on ω), so
   the condensed modes must approach it at that rate as the joints stiffen, where the full
   eigen-solver stalls at its floor (0.3 % at 10¹² N/m with a 10 g, 10⁻⁷ kg m² sensor; a
   mode reported as 0 Hz at 10¹⁴).
2. **The full eigen-solver on a well-conditioned model** (floor ε ω²_max / ω² ≤ 1e-9): the
   iteration is exact, not Guyan's approximation, so the two agree to that floor.
3. **Guyan alone** (the iteration's start) bounds the frequencies from above.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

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
from mountopt.dynamics.condensation import undamped_modes_condensed

from .reference_models import two_bodies_on_mounts

EPS = np.finfo(float).eps


def skid_with_sensor(skid_joint: float, sensor_joint: float) -> Model:
    """The asymmetric two-body skid with a 10 g, 1e-7 kg m² sensor on three joints."""
    skid = two_bodies_on_mounts(joint_stiffness=skid_joint)
    sensor = RigidBody("sensor", 0.01, np.array([0.3, 0.52, 0.0]), 1e-7 * np.eye(3))
    joints = tuple(
        ElasticElement(f"S{i}", 2, 0, p, stiffness=(sensor_joint,) * 3)
        for i, p in enumerate([(0.28, 0.5, 0.02), (0.32, 0.5, 0.02), (0.3, 0.5, -0.03)])
    )
    return Model((*skid.bodies, sensor), skid.elements + joints)


def _merged_hz(model: Model) -> np.ndarray:
    merged = Model((combine_bodies("m", list(model.bodies)),), model.mounts)
    b = assemble(merged)
    return undamped_modes(b.mass, b.stiffness).frequency_hz


def _condensed(model: Model):
    a = assemble(model)
    return undamped_modes_condensed(model, a, free_motions_of(model).vectors)


@pytest.mark.parametrize("joint", [1e12, 1e13, 1e14, 1e15])
def test_condensed_modes_approach_the_merged_body_model_as_k_mount_over_k_joint(joint):
    model = skid_with_sensor(joint, joint)
    modes, replaced = _condensed(model)
    assert replaced == 6
    merged = _merged_hz(model)
    # The written model is not the merged one: they differ by about k_M / k_J (mounts ~1e6
    # N/m), measured 9.5e-8 at 1e12. Tolerance 1e6 / k_J covers that with a margin of 10.
    np.testing.assert_allclose(modes.frequency_hz[:6], merged, rtol=1e6 / joint)


def test_the_full_solver_alone_misses_the_merged_model_by_its_floor():
    # Why the condensation: the same comparison with the full solver fails by ~0.3 %.
    model = skid_with_sensor(1e12, 1e12)
    a = assemble(model)
    full = undamped_modes_with_free(a.mass, a.stiffness, free_motions_of(model).vectors)
    error = np.max(np.abs(full.frequency_hz[:6] / _merged_hz(model) - 1.0))
    assert error > 1e-3


def test_condensed_modes_equal_the_full_solver_where_it_is_accurate():
    # The skid alone with joints of 1e9 N/m: floor ε ω²_max / ω² ≈ 4e-11, contraction
    # λ / μ_min ≤ 5e-4, so the iteration runs (FLOOR_SKIP is overridden) and must agree with
    # the full solver to 1e-9 (the floor, with margin): the exact eigenproblem, not Guyan's.
    import mountopt.dynamics.condensation as condensation

    model = two_bodies_on_mounts(joint_stiffness=1e9)
    a = assemble(model)
    full = undamped_modes_with_free(a.mass, a.stiffness, free_motions_of(model).vectors)
    floor = EPS * full.omega[-1] ** 2 / full.omega[0] ** 2
    assert floor < 1e-10
    skip, condensation.FLOOR_SKIP = condensation.FLOOR_SKIP, 0.0
    try:
        modes, replaced = _condensed(model)
    finally:
        condensation.FLOOR_SKIP = skip
    assert replaced == 6
    np.testing.assert_allclose(modes.omega, full.omega, rtol=1e-9)
    # the shapes too: |MAC| = 1 against the full solver's, and M-orthonormal
    mac = (modes.shapes.T @ a.mass @ full.shapes) ** 2
    np.testing.assert_allclose(np.diag(mac)[:6], 1.0, atol=1e-9)
    np.testing.assert_allclose(modes.shapes.T @ a.mass @ modes.shapes, np.eye(12), atol=1e-8)


def test_guyan_is_an_upper_bound_close_to_the_exact_modes():
    # Guyan's static condensation alone (the start of the iteration) is a Rayleigh–Ritz
    # approximation: every frequency from above. With S the M-orthogonal complement its
    # error is second order in k_M / k_J (measured 6e-11 at 1e9 N/m joints), which is why the
    # iteration converges in a few steps; it is still an approximation and is not returned.
    from mountopt.dynamics.condensation import condense_joints
    from mountopt.dynamics.support import joint_motions

    model = two_bodies_on_mounts(joint_stiffness=1e9)
    a = assemble(model)
    c_m = assemble(Model(model.bodies, model.mounts)).stiffness
    condensed = condense_joints(a.mass, c_m, a.stiffness - c_m, joint_motions(model))
    guyan = np.sqrt(scipy.linalg.eigh(condensed.k_r, condensed.m_r, eigvals_only=True))
    full = undamped_modes(a.mass, a.stiffness).omega[:6]
    assert np.all(guyan >= full * (1 - 1e-12))
    np.testing.assert_allclose(guyan, full, rtol=1e-8)


def test_free_motions_stay_at_zero_and_first():
    # A sensor hinged on two joint points (a free rotation about the line through them):
    # the free motion keeps its exact 0 and the refined modes follow it.
    skid = two_bodies_on_mounts(joint_stiffness=1e12)
    sensor = RigidBody("sensor", 0.01, np.array([0.3, 0.52, 0.0]), 1e-7 * np.eye(3))
    joints = tuple(
        ElasticElement(f"S{i}", 2, 0, p, stiffness=(1e12,) * 3)
        for i, p in enumerate([(0.28, 0.52, 0.0), (0.32, 0.52, 0.0)])
    )
    model = Model((*skid.bodies, sensor), skid.elements + joints)
    free = free_motions_of(model)
    assert free.count == 1
    modes, replaced = _condensed(model)
    assert modes.omega[0] == 0.0 and replaced == 6
    merged = _merged_hz(Model((*skid.bodies, sensor), skid.elements + joints))
    np.testing.assert_allclose(modes.frequency_hz[1:7], merged, rtol=1e-5)
