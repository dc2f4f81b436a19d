"""The floor load of frequency-dependent mounts (``dynamics/base_excitation.floor_load`` with
per-frequency stiffness and damping, as ``analyze`` calls it for tabled mounts).

Reference: the same load built from models whose constant mounts carry, at each frequency,
the tabled values, and by hand: F = Σ Jᵀ (Z ⊙ R d) e^(−iΩτ), J the mount point's motion in
its local axes R and Z = k(1 + iη) + iΩb per local axis.
Written for issue 19 (a mutant that dropped the given stiffness survived the selection).
"""

from __future__ import annotations

import numpy as np

from mountopt.dynamics import ElasticElement, Model, RigidBody
from mountopt.dynamics.base_excitation import floor_load


def _model(stiffness, damping, loss) -> Model:
    body = RigidBody("b", 300.0, [0.1, 0.4, -0.2], np.diag([20.0, 30.0, 25.0]))
    c, s = np.cos(0.4), np.sin(0.4)
    tilt = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    mounts = tuple(
        ElasticElement(
            f"m{i}",
            0,
            None,
            p,
            axes=tilt if i % 2 else np.eye(3),
            stiffness=stiffness[i],
            damping=damping[i],
            loss_factor=loss[i],
        )
        for i, p in enumerate([[0.5, 0, 0.4], [-0.5, 0, 0.4], [0.5, 0, -0.4], [-0.5, 0, -0.4]])
    )
    return Model((body,), mounts)


def test_tabled_stiffness_and_damping_give_the_load_of_mounts_with_those_constant_values():
    rng = np.random.default_rng(3)
    k0 = 10 ** rng.uniform(5, 6, (4, 3))
    b0 = 10 ** rng.uniform(2, 3, (4, 3))
    eta = rng.uniform(0.0, 0.2, (4, 3))
    omega = np.array([20.0, 60.0, 150.0])
    scale = 1.0 + np.array([0.3, 0.8, 1.5])[:, None, None]  # stiffening with frequency
    k_f = scale * k0[None] * (1 + 1j * eta[None])
    b_f = b0[None] / scale
    direction = np.array([0.2, 1.0, -0.3]) / np.linalg.norm([0.2, 1.0, -0.3])
    delays = np.array([0.0, 1e-3, 2e-3, 3e-3])
    base = _model(k0, b0, eta)
    got = floor_load(base, direction, omega, delays, k_f, b_f)
    for f, w in enumerate(omega):
        ref_model = _model(scale[f] * k0, b0 / scale[f], eta)
        ref = floor_load(ref_model, direction, [w], delays)[0]
        # the same products summed in the same order: rounding only, 1e-12 relative
        np.testing.assert_allclose(got[f], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    # by hand at the first frequency: the mount point moves by u + theta x (p - G), seen in
    # the mount's local axes R: J = R [E, -[p - G]x]; F = sum_s J_s^T (Z_s * R_s d) e^{-i w tau}
    hand = np.zeros(6, dtype=complex)
    for s, e in enumerate(base.elements):
        arm = e.position - base.bodies[0].cog
        cross = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]], [-arm[1], arm[0], 0]])
        jac = e.axes @ np.hstack([np.eye(3), -cross])
        z = k_f[0, s] + 1j * omega[0] * b_f[0, s]
        hand += jac.T @ (z * (e.axes @ direction)) * np.exp(-1j * omega[0] * delays[s])
    np.testing.assert_allclose(got[0], hand, rtol=1e-12, atol=1e-12 * np.abs(hand).max())
