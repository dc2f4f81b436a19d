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


# -- machine-level KED (issue 14.4) -----------------------------------------------------------


def _machine_vs_merged(joint_stiffness):
    from mountopt.dynamics.decoupling import machine_ked

    from .reference_models import joined_and_merged

    # soft mounts (1e5 N/m largest axis): k_mount / k_joint = 1e-7, the modes' distance from
    # rigid motion of the merged body
    joined, merged = joined_and_merged(joint_stiffness)
    a, b = assemble(joined), assemble(merged)
    modes_j = undamped_modes(a.mass, a.stiffness)
    modes_m = undamped_modes(b.mass, b.stiffness)
    machine = machine_ked(joined, a.mass, modes_j.shapes[:, :6])
    reference = kinetic_energy_shares(b.mass, modes_m.shapes)  # one body: plain KED
    per_body = ked_by_coordinate(joined, kinetic_energy_shares(a.mass, modes_j.shapes[:, :6]))
    return machine, reference, np.array([per_body[c] for c in machine.names])


def test_machine_ked_with_rigid_joints_equals_the_merged_body():
    # Issue 14.4: joints at 1e12 N/m make the two bodies one rigid machine; its KED about the
    # machine CoG is the plain KED of the merged body (parallel-axis theorem), 1e-6 (the
    # shapes differ from rigid motion by about k_mount/k_joint = 1e-7).
    machine, reference, per_body = _machine_vs_merged(1e12)
    np.testing.assert_allclose(machine.shares, reference, atol=1e-6)
    np.testing.assert_allclose(machine.rigid_fit, 1.0, atol=1e-6)
    np.testing.assert_allclose(machine.shares.sum(axis=0), 1.0, atol=1e-12)
    # The per-body sum reads the same modes differently (the bug the issue reports).
    assert np.max(np.abs(per_body - reference)) > 0.05


def test_machine_ked_of_a_single_body_is_the_plain_ked():
    # One body, its CoG is the machine's: T = identity, the two figures coincide (1e-12).
    from mountopt.dynamics.decoupling import machine_ked

    model = box_on_four_mounts(height=0.5)
    modes, ked = _ked(model)
    machine = machine_ked(model, assemble(model).mass, modes.shapes)
    for j, name in enumerate(machine.names):
        np.testing.assert_allclose(machine.shares[j], ked[name], atol=1e-12)


def test_batched_worst_decoupling_equals_the_per_design_figure():
    # The optimiser's screen passes a stack of designs; each must equal its own evaluation.
    from mountopt.dynamics.decoupling import machine_ked, worst_decoupling

    from .reference_models import two_bodies_on_mounts

    model = two_bodies_on_mounts(1e9)
    m = assemble(model)
    rng = np.random.default_rng(5)
    stacks, singles = [], []
    for _ in range(5):
        c = m.stiffness + np.diag(rng.uniform(0, 1e5, m.stiffness.shape[0]))
        shapes = undamped_modes(m.mass, c).shapes
        stacks.append(shapes)
        single = machine_ked(model, m.mass, shapes[:, :6]).shares
        singles.append(single.max(axis=0).min())
    np.testing.assert_allclose(worst_decoupling(model, m.mass, np.array(stacks)), singles)


def test_machine_ked_equals_merged_body_on_random_stiffly_joined_machines():
    # 200 random machines of 2-3 boxes joined by 1e12 N/m joints (four per joined pair, not
    # coplanar-collinear), on 4 random soft mounts: the machine-level KED of the 6 suspension
    # modes equals the merged body's KED. Tolerance 1e-5, not the 1e-6 of the fixed machine
    # above: the random joints sit only 0.2-0.4 m apart (rotational rigidity k·d² about 1e-6
    # of the mounts' k·L²), and stiffer joints trade that for eigh round-off
    # ε·ω²_max/Δω² (measured: 1.3e-6 at 1e12, 2.0e-6 at 1e13). Instances with nearly repeated
    # frequencies (relative gap < 1e-3, where the shape is arbitrary) are skipped.
    from mountopt.dynamics import ElasticElement, Model, box_body, combine_bodies
    from mountopt.dynamics.decoupling import machine_ked

    rng = np.random.default_rng(1404)
    checked = 0
    for _ in range(200):
        n_bodies = int(rng.integers(2, 4))
        bodies = [
            box_body(
                f"b{i}",
                rng.uniform(0.3, 1.2, 3),
                rng.uniform(-0.5, 0.5, 3) + np.array([0.0, 0.4 + 0.5 * i, 0.0]),
                rng.uniform(1000.0, 8000.0),
            )
            for i in range(n_bodies)
        ]
        elements = []
        for i in range(1, n_bodies):
            for j, corner in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
                at = bodies[i].cog + np.array([0.2 * corner[0], 0.1 * j - 0.15, 0.2 * corner[1]])
                elements.append(ElasticElement(f"J{i}{j}", i - 1, i, at, stiffness=[1e12] * 3))
        for j in range(4):
            at = [rng.uniform(-0.8, 0.8), rng.uniform(-0.1, 0.1), rng.uniform(-0.6, 0.6)]
            k = rng.uniform(2e4, 1e5, 3)
            elements.append(ElasticElement(f"M{j}", 0, None, at, stiffness=k))
        joined = Model(tuple(bodies), tuple(elements))
        merged = Model((combine_bodies("m", bodies),), joined.mounts)
        a, b = assemble(joined), assemble(merged)
        modes_m = undamped_modes(b.mass, b.stiffness)
        gaps = np.diff(modes_m.omega) / modes_m.omega[1:]
        if np.min(gaps) < 1e-3:
            continue
        modes_j = undamped_modes(a.mass, a.stiffness)
        machine = machine_ked(joined, a.mass, modes_j.shapes[:, :6])
        reference = kinetic_energy_shares(b.mass, modes_m.shapes)
        np.testing.assert_allclose(machine.shares, reference, atol=1e-5)
        checked += 1
    assert checked > 150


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
