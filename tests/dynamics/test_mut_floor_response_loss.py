"""Passive isolation with hysteretic (loss-factor) mounts: ``dynamics/base_excitation``'s
``floor_response`` against the closed form and the receptance written out.

The complex stiffness of a lossy mount is k(1 + iη) on both sides of the equation of motion:
in the dynamic stiffness C + iH − Ω²M + iΩB and in the load the floor passes on,
Σ Gᵀ (k(1 + iη) + iΩb) R d. With viscous damping as well, a flipped sign of H changes the
magnitude of the response (|k − Ω²m + i(Ωb − kη)| ≠ |k − Ω²m + i(Ωb + kη)|); without it, only
the phase, so the complex value is compared.

Written for issue 19 (a mutant that wrote C − iH in the dynamic stiffness survived: the
passive tests had no loss factor).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mountopt.dynamics import assemble
from mountopt.dynamics.base_excitation import floor_load, floor_response

from .reference_models import box_on_four_mounts, two_bodies_on_mounts


def _lossy(model, loss):
    """The model with every mount given the loss factors ``loss`` (3,) [-]."""
    elements = tuple(
        replace(e, loss_factor=np.asarray(loss, dtype=float)) if e.is_mount else e
        for e in model.elements
    )
    return replace(model, elements=elements)


def test_heave_of_a_lossy_symmetric_box_is_the_complex_sdof_transmissibility():
    # CoG in the mount plane (h = 0): vertical floor motion drives the heave alone, a single
    # degree of freedom with 4 mounts in parallel:
    #   u / u_f = (4k(1 + iη) + iΩ 4b) / (4k(1 + iη) − Ω² m + iΩ 4b),
    # complex (phase included). Both sides are one 6 × 6 solve in floats on a well-conditioned
    # system (κ ≈ 10 at most): 1e-10 relative is far above their rounding and far below any
    # dropped or sign-flipped term (order η = 0.15).
    k, b, eta = 5.0e5, 900.0, 0.15
    model = box_on_four_mounts(height=0.0, stiffness=(2e5, k, 3e5), damping=(300.0, b, 400.0))
    model = _lossy(model, [0.1, eta, 0.2])
    m = model.bodies[0].mass
    omega = np.sqrt(4 * k / m) * np.linspace(0.1, 3.0, 60)
    delta = floor_response(model, assemble(model), np.array([0.0, 1.0, 0.0]), omega)
    u = delta @ model.point_jacobian(0, model.bodies[0].cog).T
    z = 4 * k * (1 + 1j * eta) + 1j * omega * 4 * b
    want = z / (z - omega**2 * m)
    np.testing.assert_allclose(u[:, 1], want, rtol=1e-10)
    np.testing.assert_allclose(np.abs(u[:, [0, 2]]), 0.0, atol=1e-12)
    # without viscous damping the magnitude alone cannot tell the sign of η; the phase can
    undamped = _lossy(box_on_four_mounts(height=0.0, stiffness=(2e5, k, 3e5)), [0.1, eta, 0.2])
    delta = floor_response(undamped, assemble(undamped), np.array([0.0, 1.0, 0.0]), omega)
    u = delta @ undamped.point_jacobian(0, undamped.bodies[0].cog).T
    z = 4 * k * (1 + 1j * eta)
    np.testing.assert_allclose(u[:, 1], z / (z - omega**2 * m), rtol=1e-10)


def test_floor_response_of_a_lossy_two_body_machine_is_the_receptance_times_the_floor_load():
    # δ(Ω) = Z(Ω)⁻¹ F(Ω) with Z = C + iH − Ω²M + iΩB written out here from the assembled
    # matrices (numpy.linalg.solve per frequency), on an asymmetric machine with inclined
    # mounts, unequal loss factors and a travelling wave. Two LU solves of the same 12 × 12
    # system: 1e-9 of the largest component (κ up to ~1e4 near the modes).
    model = two_bodies_on_mounts(joint_stiffness=5e7)
    rng = np.random.default_rng(4)
    elements = tuple(
        replace(e, loss_factor=rng.uniform(0.05, 0.25, 3)) if e.is_mount else e
        for e in model.elements
    )
    model = replace(model, elements=elements)
    matrices = assemble(model)
    assert np.abs(matrices.hysteretic).max() > 0  # the loss factors reach H
    omega = 2 * np.pi * np.array([1.5, 4.0, 9.0, 17.0, 35.0])
    direction = np.array([0.3, 1.0, -0.2]) / np.linalg.norm([0.3, 1.0, -0.2])
    delays = np.array([0.0, 2e-3, 5e-3, 1e-3])
    got = floor_response(model, matrices, direction, omega, delays)
    load = floor_load(model, direction, omega, delays)
    for f, w in enumerate(omega):
        z = (
            matrices.stiffness
            + 1j * matrices.hysteretic
            - w**2 * matrices.mass
            + 1j * w * matrices.damping
        )
        want = np.linalg.solve(z, load[f])
        np.testing.assert_allclose(got[f], want, rtol=0, atol=1e-9 * np.abs(want).max())
