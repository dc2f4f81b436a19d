"""The elastic centre, its residual coupling and the elastic axes (``dynamics/decoupling.
elastic_centre``) against the block formula written out from the mounts, and a force at the
elastic centre against a direct 6×6 solve.

Written for issue 19: the residual taken from the skew part of −Q_rr⁻¹Q_rt instead of its
symmetric part survived, because every test read the residual only where −Q_rr⁻¹Q_rt = 0
(the reference at the elastic centre itself).

The reference in the test shares no code with the kernel: the mounts' stiffness about O is
summed from cross products, K_tt = Σ K_s and K_rt = Σ [p_s − O]× K_s with K_s = Rᵀ diag(k) R
(u(P) = u + φ × (P − O)), and the Schur complement of the 6×6 block inverse gives
−Q_rr⁻¹ Q_rt = K_rt K_tt⁻¹ without inverting K (Q = K⁻¹, Q_rr = S⁻¹, Q_rt = −S⁻¹ K_rt K_tt⁻¹).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mountopt.dynamics import ElasticElement, Model, box_body
from mountopt.dynamics.decoupling import elastic_centre

from .reference_models import box_on_four_mounts


def _cross(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _reference(model: Model, origin: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Elastic centre [m], residual coupling [-] and K_tt [N/m] from the block formula."""
    k_tt = np.zeros((3, 3))
    k_rt = np.zeros((3, 3))
    for e in model.mounts:
        k_s = e.axes.T @ np.diag(e.stiffness) @ e.axes
        k_tt += k_s
        k_rt += _cross(e.position - origin) @ k_s
    a = k_rt @ np.linalg.inv(k_tt)
    skew, sym = 0.5 * (a - a.T), 0.5 * (a + a.T)
    point = origin + np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    return point, float(np.linalg.norm(sym) / np.linalg.norm(a)), k_tt


def _random_machine(rng: np.random.Generator) -> Model:
    """A box on 3–6 mounts at random points, randomly rotated, with unequal stiffnesses
    and some rotational stiffness (which couples no translation: it must not matter)."""
    cog = rng.uniform(-0.3, 0.3, 3) + np.array([0.0, 0.5, 0.0])
    body = box_body("box", (1.0, 0.5, 0.7), cog, 2000.0)
    mounts = [
        ElasticElement(
            f"M{i}",
            0,
            None,
            rng.uniform(-0.8, 0.8, 3) * [1.0, 0.2, 1.0],
            Rotation.random(random_state=rng).as_matrix(),
            rng.uniform(1e5, 1e6, 3),
            rotational_stiffness=rng.uniform(0.0, 1e3, 3),
        )
        for i in range(int(rng.integers(3, 7)))
    ]
    return Model((body,), tuple(mounts))


@pytest.mark.parametrize("reference", [None, (0.4, 1.1, -0.3), (-2.0, -0.5, 1.5)])
def test_a_true_elastic_centre_away_from_the_reference_has_no_residual_coupling(reference):
    # Four identical, parallel mounts in the plane y = 0: the elastic centre is their centroid,
    # the origin, and a force there translates the machine (hand calculation: K_rt = [Σp]× K,
    # K_tt = 4K, so −Q_rr⁻¹Q_rt = [c − O]× is skew). Seen from a reference 0.8 m above it
    # (the CoG) or elsewhere the matrix is a non-zero skew matrix: the residual is 0, not 1.
    model = box_on_four_mounts(height=0.8)
    centre = elastic_centre(model, reference)
    np.testing.assert_allclose(centre.point, [0.0, 0.0, 0.0], atol=1e-12)
    # round-off of pinv on a 6×6 stiffness of condition ~10: 1e-12 absolute on a ratio
    assert centre.residual_coupling < 1e-12


def test_elastic_centre_residual_and_axes_against_the_block_formula():
    # 200 random machines and references. Tolerances: both sides invert matrices of
    # condition below ~1e4 (stiffnesses within 10× and lever arms within 3×), 1e-9 relative
    # leaves a factor 1e3 over that round-off.
    rng = np.random.default_rng(1913)
    residuals = []
    for _ in range(200):
        model = _random_machine(rng)
        origin = rng.uniform(-1.0, 1.0, 3)
        point, residual, k_tt = _reference(model, origin)
        centre = elastic_centre(model, origin)
        np.testing.assert_allclose(centre.point, point, rtol=1e-9, atol=1e-9)
        assert centre.residual_coupling == pytest.approx(residual, rel=1e-9, abs=1e-12)
        # the elastic axes and stiffnesses diagonalise K_tt (rows orthonormal)
        axes = centre.axes
        np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(axes.T @ np.diag(centre.stiffness) @ axes, k_tt, rtol=1e-9)
        residuals.append(residual)
    # the sample spans nearly decoupled and coupled layouts (the skew part's share,
    # sqrt(1 − r²), differs from r everywhere but at r = 1/√2)
    assert min(residuals) < 0.1 and max(residuals) > 0.3


def test_the_symmetric_coupling_is_the_same_from_every_reference():
    # Moving the reference by d adds −[d]× to −Q_rr⁻¹Q_rt (a skew matrix): its symmetric
    # part, residual × ‖−Q_rr⁻¹Q_rt‖, does not depend on the reference, nor does the point.
    rng = np.random.default_rng(1914)
    model = _random_machine(rng)
    centres = [elastic_centre(model, rng.uniform(-2.0, 2.0, 3)) for _ in range(5)]
    for c in centres[1:]:
        np.testing.assert_allclose(c.point, centres[0].point, rtol=1e-9, atol=1e-9)
    symmetric = []
    for origin in rng.uniform(-2.0, 2.0, (5, 3)):
        centre = elastic_centre(model, origin)
        offset = centre.point - origin  # the skew part of −Q_rr⁻¹Q_rt is [offset]×
        skew_norm = np.sqrt(2.0) * np.linalg.norm(offset)
        r = centre.residual_coupling  # ‖sym‖/‖a‖ with ‖a‖² = ‖sym‖² + ‖skew‖²
        symmetric.append(r * skew_norm / np.sqrt(1.0 - r**2))
    np.testing.assert_allclose(symmetric, symmetric[0], rtol=1e-8)


def test_a_force_at_a_true_elastic_centre_translates_the_machine():
    # The definition: a force at the elastic centre gives no rotation. The layout of the
    # first test turned by 25° about x and shifted, so no axis is special; the 6×6 stiffness
    # about the CoG is summed from the mounts and the wrench solved directly.
    turn = Rotation.from_euler("x", 25.0, degrees=True).as_matrix()
    shift = np.array([0.3, 0.2, -0.1])
    base = box_on_four_mounts(height=0.8)
    mounts = tuple(
        ElasticElement(e.name, 0, None, turn @ e.position + shift, e.axes @ turn.T, e.stiffness)
        for e in base.mounts
    )
    model = Model(base.bodies, mounts)
    centre = elastic_centre(model)
    assert centre.residual_coupling < 1e-12
    np.testing.assert_allclose(centre.point, shift, atol=1e-12)
    cog = model.bodies[0].cog
    k = np.zeros((6, 6))
    for e in mounts:
        k_s = e.axes.T @ np.diag(e.stiffness) @ e.axes
        jac = np.hstack([np.eye(3), -_cross(e.position - cog)])
        k += jac.T @ k_s @ jac
    for force in np.eye(3):
        wrench = np.concatenate([force, _cross(centre.point - cog) @ force])
        motion = np.linalg.solve(k, wrench)
        # a 6×6 solve of condition ~1e2: rotation below 1e-12 of the translation
        assert np.linalg.norm(motion[3:]) < 1e-12 * np.linalg.norm(motion[:3])
