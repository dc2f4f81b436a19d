"""Kinetic-energy distribution, elastic centre and torque-roll axis against hand calculations."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import assemble, kinetic_energy_shares, undamped_modes
from mountopt.dynamics.decoupling import elastic_centre, ked_by_coordinate, torque_roll_axis

from .reference_models import box_on_four_mounts


def _ked(model):
    m = assemble(model)
    modes = undamped_modes(m.mass, m.stiffness)
    return modes, ked_by_coordinate(model, kinetic_energy_shares(m.mass, modes.shapes))


def test_elastic_centre_at_cog_gives_six_decoupled_modes():
    # Symmetric layout, CoG in the mount plane: the elastic centre is the CoG and every
    # mode is a pure coordinate (100 % kinetic energy, to round-off).
    model = box_on_four_mounts(height=0.0)
    centre = elastic_centre(model)
    np.testing.assert_allclose(centre.point, model.bodies[0].cog, atol=1e-12)
    assert centre.residual_coupling < 1e-12
    _, ked = _ked(model)
    dominant = np.max(np.array(list(ked.values())), axis=0)
    np.testing.assert_allclose(dominant, 1.0, atol=1e-12)


def test_coupled_translation_rocking_pair_against_hand_calculation():
    # h = 0.5 m: x couples with rz. 2-DOF hand calculation: K = [[4kx, 4kx h],
    # [4kx h, 4kx h² + 4ky a²]], M = diag(m, Iz); for each root ω², the shape (1, ρ) with
    # ρ = (ω² m − Kxx)/Kxφ; KED share of x = m / (m + Iz ρ²).
    kx, ky, h, a = 2.0e5, 5.0e5, 0.5, 0.5
    model = box_on_four_mounts(height=h, half_span=(a, 0.3), stiffness=(kx, ky, 3.0e5))
    body = model.bodies[0]
    m, iz = body.mass, body.inertia[2, 2]
    kxx, kxp, kpp = 4 * kx, 4 * kx * h, 4 * kx * h**2 + 4 * ky * a**2
    roots = np.linalg.eigvals(np.linalg.solve(np.diag([m, iz]), [[kxx, kxp], [kxp, kpp]]))
    modes, ked = _ked(model)
    for w2 in roots:
        rho = (w2 * m - kxx) / kxp
        share_x = m / (m + iz * rho**2)
        r = int(np.argmin(np.abs(modes.omega**2 - w2)))
        assert ked["x"][r] == pytest.approx(share_x, rel=1e-9)
        assert ked["rz"][r] == pytest.approx(1 - share_x, rel=1e-9)


def test_elastic_centre_below_a_tall_machine():
    # Four identical mounts in a plane: the elastic centre lies in that plane, under the
    # CoG, whatever the CoG height.
    model = box_on_four_mounts(height=0.8)
    centre = elastic_centre(model)
    np.testing.assert_allclose(centre.point, [0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.sort(centre.stiffness), np.sort(4 * np.array([2e5, 5e5, 3e5])))


def test_torque_roll_axis_is_the_inertia_weighted_axis():
    # A torque about x on a body with principal axes along x, y, z rolls it about x; with a
    # product of inertia the axis tilts towards I⁻¹ a.
    model = box_on_four_mounts()
    direction, _ = torque_roll_axis(model, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(direction, [1.0, 0.0, 0.0], atol=1e-14)


def test_kinetic_energy_shares_of_the_asymmetric_machine_against_a_second_eigen_solver():
    # The raised off-centre machine with products of inertia and 30° mounts (test_closed_form):
    # no mode is pure. Reference: eigenvectors of M⁻¹C by numpy's unsymmetric eig, scaled to
    # φᵀMφ = 1, and E_jr = φ_jr (M φ_r)_j written out; shares may be negative where products
    # of inertia couple rotations, but each mode's sum to 1. Sign-free, so eig's arbitrary
    # signs do not matter.
    from .test_closed_form import _asymmetric_model, _reference_mass, _reference_stiffness

    model = _asymmetric_model()
    modes, ked = _ked(model)
    mass, stiffness = _reference_mass(), _reference_stiffness()
    values, vectors = np.linalg.eig(np.linalg.solve(mass, stiffness))
    order = np.argsort(values.real)
    vectors = vectors[:, order].real
    vectors /= np.sqrt(np.einsum("ir,ij,jr->r", vectors, mass, vectors))
    reference = vectors * (mass @ vectors)
    for j, name in enumerate(("x", "y", "z", "rx", "ry", "rz")):
        # well-separated modes: eig and eigh agree on the shapes to ~1e-10
        np.testing.assert_allclose(ked[name], reference[j], atol=1e-8)
    np.testing.assert_allclose(np.array(list(ked.values())).sum(axis=0), 1.0, atol=1e-12)
    assert np.max(np.array(list(ked.values()))) < 0.99  # really coupled
    assert np.all(np.diff(modes.omega) > 1e-3 * modes.omega[-1])  # separated, shapes unique
