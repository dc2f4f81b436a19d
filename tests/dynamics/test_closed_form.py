"""Natural frequencies of a symmetric box on four mounts against the textbook formulas.

Reference: for a box whose principal axes are the global axes, centre of mass at height h
above four identical mounts at (±a, 0, ±c), the bounce and yaw modes decouple and the
horizontal translations couple with rocking in pairs; each pair's ω² are the roots of
m I ω⁴ − (K_tt I + K_rr m) ω² + (K_tt K_rr − K_tr²) = 0
(e.g. Harris' Shock and Vibration Handbook, ch. 30, "Vibration isolation").
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import (
    ElasticElement,
    Model,
    RigidBody,
    assemble,
    isolation_verdict,
    static_state,
    transmissibility_sdof,
    undamped_modes,
)

from .reference_models import box_on_four_mounts

RTOL = 1e-10  # eigh on a 6×6 well-conditioned pencil is accurate to ~1e-14; 1e-10 leaves margin


def _pair(k_tt, k_tr, k_rr, m, inertia):
    a = m * inertia
    b = -(k_tt * inertia + k_rr * m)
    c = k_tt * k_rr - k_tr**2
    disc = np.sqrt(b * b - 4 * a * c)
    return [(-b - disc) / (2 * a), (-b + disc) / (2 * a)]


@pytest.mark.parametrize("height", [0.0, 0.3, 0.8])
def test_box_on_four_mounts_matches_closed_form(height):
    kx, ky, kz = 2.0e5, 5.0e5, 3.0e5
    a, c = 0.5, 0.3
    model = box_on_four_mounts(height=height, half_span=(a, c), stiffness=(kx, ky, kz))
    body = model.bodies[0]
    m = body.mass
    ix, iy, iz = np.diag(body.inertia)
    expected = [
        4 * ky / m,  # bounce: √(Σk_y/m)
        4 * (kx * c**2 + kz * a**2) / iy,  # yaw about the vertical axis
        *_pair(4 * kx, 4 * kx * height, 4 * kx * height**2 + 4 * ky * a**2, m, iz),  # x + rz
        *_pair(4 * kz, -4 * kz * height, 4 * kz * height**2 + 4 * ky * c**2, m, ix),  # z + rx
    ]
    matrices = assemble(model)
    modes = undamped_modes(matrices.mass, matrices.stiffness)
    np.testing.assert_allclose(modes.omega**2, np.sort(expected), rtol=RTOL)


def test_bounce_mode_is_pure_vertical(box_model):
    matrices = assemble(box_model)
    modes = undamped_modes(matrices.mass, matrices.stiffness)
    bounce = np.argmin(np.abs(modes.omega**2 - 4 * 5.0e5 / box_model.bodies[0].mass))
    shape = modes.shapes[:, bounce]
    # Mass-normalised pure translation: φ_y = 1/√m, everything else zero.
    np.testing.assert_allclose(
        shape, [0, 1 / np.sqrt(box_model.bodies[0].mass), 0, 0, 0, 0], atol=1e-12
    )
    np.testing.assert_allclose(modes.shapes.T @ matrices.mass @ modes.shapes, np.eye(6), atol=1e-12)


def test_sdof_transmissibility_crosses_one_at_root_two():
    # T(√2) = 1 for every damping ratio (the isolation threshold of DESIGN §2).
    for zeta in (0.0, 0.05, 0.3, 1.0):
        assert transmissibility_sdof(np.sqrt(2.0), zeta) == pytest.approx(1.0, rel=1e-14)
        assert transmissibility_sdof(1.5, zeta) < 1.0 < transmissibility_sdof(1.3, zeta)


def test_isolation_verdict_window():
    # Running band 10–50 Hz, ratio √2: forbidden window [7.07, 70.7] Hz.
    ok = isolation_verdict([5.37, 6.0, 150.0], (10.0, 50.0))
    assert ok.ok and ok.ratio == pytest.approx(10.0 / 6.0)
    bad = isolation_verdict([5.37, 8.0], (10.0, 50.0))
    assert not bad.ok and bad.offending == (1,)
    assert isolation_verdict([80.0], (10.0, 50.0)).ratio is None


# -- an asymmetric machine against a hand calculation ----------------------------------------
# The box above is doubly symmetric, so a sign error in a lever arm (r × φ for φ × r), a
# transposed direction-cosine matrix or a dropped product of inertia leaves it unchanged. This
# machine has none of those symmetries: centre of gravity off-centre and raised, products of
# inertia, mounts at different heights, two inclined by 30°, one with rotational stiffness.
# The reference is written from the definitions, not from the kernel's Jacobians: the strain
# energy of the mounts for a rigid-body motion (u, φ), with u(P) = u + φ × (P − C) (eq. 30)
# computed by numpy.cross, and C by polarisation of that energy.

G = 9.80665
ASYM_MASS = 640.0
ASYM_COG = np.array([0.23, 0.71, -0.12])
ASYM_INERTIA = np.array([[95.0, -12.0, 7.5], [-12.0, 140.0, 9.0], [7.5, 9.0, 120.0]])


def _tilted(angle_deg: float, about: int) -> np.ndarray:
    """Rows = local axes of a frame rotated by angle about global axis ``about``."""
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    i, j = [a for a in range(3) if a != about]
    rot = np.eye(3)
    rot[i, i], rot[i, j], rot[j, i], rot[j, j] = c, s, -s, c
    return rot


# name, point [m], axes (rows = local x, y, z), k along local axes [N/m], rotational k [N m/rad]
ASYM_MOUNTS = (
    ("A", (0.81, 0.05, 0.44), _tilted(30.0, 2), (3.1e5, 9.0e5, 4.2e5), (0.0, 0.0, 0.0)),
    ("B", (0.66, -0.02, -0.47), np.eye(3), (2.6e5, 7.5e5, 3.3e5), (2.0e3, 5.0e3, 1.5e3)),
    ("C", (-0.52, 0.0, 0.36), _tilted(-30.0, 0), (3.8e5, 1.1e6, 2.9e5), (0.0, 0.0, 0.0)),
    ("D", (-0.71, 0.08, -0.31), _tilted(12.0, 1), (2.2e5, 6.4e5, 3.6e5), (0.0, 0.0, 0.0)),
)


def _asymmetric_model() -> Model:
    body = RigidBody("frame", ASYM_MASS, ASYM_COG, ASYM_INERTIA)
    mounts = [
        ElasticElement(name, 0, None, at, axes, k, rotational_stiffness=kr)
        for name, at, axes, k, kr in ASYM_MOUNTS
    ]
    return Model((body,), tuple(mounts))


def _mount_deformations(delta: np.ndarray):
    """Translational and rotational deformation of each mount for body motion δ = (u, φ)."""
    u, phi = delta[:3], delta[3:]
    for _, at, axes, k, kr in ASYM_MOUNTS:
        moved = u + np.cross(phi, np.asarray(at) - ASYM_COG)  # eq. (30)
        yield axes @ moved, axes @ phi, np.asarray(k), np.asarray(kr), np.asarray(axes)


def _strain_energy(delta: np.ndarray) -> float:
    return sum(0.5 * (k @ e**2 + kr @ t**2) for e, t, k, kr, _ in _mount_deformations(delta))


def _reference_stiffness() -> np.ndarray:
    unit = np.eye(6)
    c = np.empty((6, 6))
    for i in range(6):
        for j in range(6):  # E(a + b) − E(a) − E(b) = aᵀ C b for a quadratic energy
            c[i, j] = (
                _strain_energy(unit[i] + unit[j])
                - _strain_energy(unit[i])
                - _strain_energy(unit[j])
            )
    return c


def _reference_mass() -> np.ndarray:
    m = np.zeros((6, 6))
    m[:3, :3] = ASYM_MASS * np.eye(3)
    m[3:, 3:] = ASYM_INERTIA
    return m


def test_asymmetric_stiffness_matrix_equals_strain_energy_hand_calculation():
    matrices = assemble(_asymmetric_model())
    reference = _reference_stiffness()
    # polarisation differences of O(1e6) energies: rounding ~1e-16 × 1e6 per entry
    np.testing.assert_allclose(matrices.stiffness, reference, rtol=0, atol=1e-9 * 1.1e6)
    np.testing.assert_allclose(matrices.mass, _reference_mass(), rtol=1e-15)
    # the coupling terms the symmetric box leaves at zero are really there
    assert abs(reference[0, 5]) > 1e4 and abs(reference[3, 4]) > 1e3


def test_asymmetric_modes_satisfy_the_hand_calculated_eigenproblem():
    modes = undamped_modes(*(lambda m: (m.mass, m.stiffness))(assemble(_asymmetric_model())))
    stiffness, mass = _reference_stiffness(), _reference_mass()
    # second method: eigenvalues of M⁻¹C by the unsymmetric QR of numpy, not scipy's eigh
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real)
    np.testing.assert_allclose(modes.omega**2, omega2, rtol=1e-9)  # nonsymmetric eig: ~1e-12
    shapes = modes.shapes
    # every shape, with its signs, solves (C − ω² M) φ = 0 of the reference matrices and is
    # mass-normalised: a flipped coupling sign in one shape would leave a residual of O(1)
    residual = stiffness @ shapes - mass @ shapes * modes.omega**2
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(stiffness @ shapes))
    np.testing.assert_allclose(shapes.T @ mass @ shapes, np.eye(6), atol=1e-12)
    # no symmetry: no mode is pure, each has >1 % of its kinetic energy in two coordinates
    # or more, and four of the six in four or more
    energy = shapes * (mass @ shapes)
    coupled = np.sum(energy > 0.01, axis=0)
    assert np.all(coupled >= 2) and np.sum(coupled >= 4) >= 4


def test_asymmetric_static_mount_forces_equal_hand_calculation():
    model = _asymmetric_model()
    state = static_state(model, assemble(model))
    gravity = np.array([0.0, -ASYM_MASS * G, 0.0, 0.0, 0.0, 0.0])
    delta = np.linalg.solve(_reference_stiffness(), gravity)
    np.testing.assert_allclose(state.coordinates, delta, rtol=1e-9)
    forces, moments = [], []
    for e, t, k, kr, axes in _mount_deformations(delta):
        forces.append(axes.T @ (k * e))  # local force back to global axes: Rᵀ (k e)
        moments.append(axes.T @ (kr * t))
    forces, moments = np.array(forces), np.array(moments)
    np.testing.assert_allclose(state.force, forces, rtol=1e-9, atol=1e-9 * ASYM_MASS * G)
    # equilibrium of the machine: the mounts pass its weight to the floor, and no moment
    # about the centre of gravity (where the weight acts)
    np.testing.assert_allclose(
        state.force.sum(axis=0), [0.0, -ASYM_MASS * G, 0.0], atol=1e-9 * ASYM_MASS * G
    )
    arms = np.array([at for _, at, *_ in ASYM_MOUNTS]) - ASYM_COG
    moment = np.cross(arms, state.force).sum(axis=0) + moments.sum(axis=0)
    np.testing.assert_allclose(moment, 0.0, atol=1e-9 * ASYM_MASS * G)
    # the inclined mounts carry shear in global axes: R vs Rᵀ changes these
    assert abs(state.force[0, 0]) > 10.0 and abs(state.force[2, 2]) > 10.0


def _energy_matrix(values_of) -> np.ndarray:
    """Σ_s of the quadratic form ½ Σ_i v_i e_i² by polarisation, v_i = values_of(s) (6,)."""

    def energy(delta):
        total = 0.0
        for s, (e, t, *_rest) in enumerate(_mount_deformations(delta)):
            v = values_of(s)
            total += 0.5 * (v[:3] @ e**2 + v[3:] @ t**2)
        return total

    unit = np.eye(6)
    return np.array(
        [
            [energy(unit[i] + unit[j]) - energy(unit[i]) - energy(unit[j]) for j in range(6)]
            for i in range(6)
        ]
    )


def test_asymmetric_damping_and_hysteretic_matrices_equal_hand_calculation():
    damping = [(900.0, 3000.0, 1200.0), (500.0, 2100.0, 800.0), (1300.0, 4000.0, 600.0),
               (700.0, 2500.0, 1500.0)]  # fmt: skip
    rotational_damping = (20.0, 35.0, 15.0)
    loss = [(0.1, 0.15, 0.05), (0.0, 0.0, 0.0), (0.2, 0.1, 0.3), (0.05, 0.05, 0.05)]
    body = RigidBody("frame", ASYM_MASS, ASYM_COG, ASYM_INERTIA)
    mounts = [
        ElasticElement(name, 0, None, at, axes, k, b, kr, rotational_damping, eta)
        for (name, at, axes, k, kr), b, eta in zip(ASYM_MOUNTS, damping, loss, strict=True)
    ]
    matrices = assemble(Model((body,), tuple(mounts)))
    b_ref = _energy_matrix(lambda s: np.concatenate([damping[s], rotational_damping]))
    # hysteretic: η k on the translational axes only (the rotational stiffness is elastic)
    h_ref = _energy_matrix(
        lambda s: np.concatenate([np.multiply(loss[s], ASYM_MOUNTS[s][3]), np.zeros(3)])
    )
    np.testing.assert_allclose(matrices.damping, b_ref, rtol=0, atol=1e-9 * np.abs(b_ref).max())
    np.testing.assert_allclose(matrices.hysteretic, h_ref, rtol=0, atol=1e-9 * np.abs(h_ref).max())
    assert abs(b_ref[0, 5]) > 1.0 and abs(h_ref[1, 3]) > 1.0  # lever-arm terms present
    # the dynamic stiffness is C + iH − Ω²M + iΩB
    omega = 2 * np.pi * 7.3
    expected = matrices.stiffness + 1j * h_ref - omega**2 * _reference_mass() + 1j * omega * b_ref
    np.testing.assert_allclose(
        matrices.dynamic_stiffness(omega), expected, rtol=0, atol=1e-9 * np.abs(expected).max()
    )


def test_stiffness_beyond_float_range_names_the_element():
    body = RigidBody("frame", ASYM_MASS, ASYM_COG, ASYM_INERTIA)
    mounts = [
        ElasticElement("soft", 0, None, (0.5, 0.0, 0.3), stiffness=(1e5, 1e5, 1e5)),
        ElasticElement("huge", 0, None, (-1.9, 0.0, 1.3), stiffness=(1e308, 1e308, 1e308)),
    ]
    # numpy warns of the overflow on the way (counted, not an error, in the product)
    with (
        np.errstate(over="ignore", invalid="ignore"),
        pytest.raises(ValueError, match=r"the assembled stiffness matrix overflows.*huge"),
    ):
        assemble(Model((body,), tuple(mounts)))
