"""`condensation.condense_joints` when the joints constrain nothing (issue 19).

Written for a mutant of the branch where the joint motions T span every coordinate (no
joint coordinate left to condense): no selected test reached it, so `float("inf")` →
`float(None)` there survived. Reference: condensing nothing leaves the model as it is —
Ψ = T, K_r = TᵀC_M T, M_r = TᵀMT, no complement, and no joint mode (λ_J = ∞).
"""

from __future__ import annotations

import numpy as np

from mountopt.dynamics.condensation import condense_joints


def test_condensing_with_joint_motions_spanning_every_coordinate_changes_nothing():
    rng = np.random.default_rng(3)
    n = 6
    a = rng.normal(size=(n, n))
    mass = a @ a.T + n * np.eye(n)
    b = rng.normal(size=(n, n))
    mounts = b @ b.T
    t, _ = np.linalg.qr(rng.normal(size=(n, n)))  # orthonormal, full rank: C_J T = 0 ⇒ C_J = 0
    out = condense_joints(mass, mounts, np.zeros((n, n)), t)
    np.testing.assert_array_equal(out.psi, t)
    assert out.complement.shape == (n, 0) and out.m_ss.shape == (0, 0)
    assert out.joint_lambda == np.inf
    # products of the same matrices: 1e-12 relative to their scale
    np.testing.assert_allclose(out.k_r, t.T @ mounts @ t, atol=1e-12 * np.abs(mounts).max())
    np.testing.assert_allclose(out.m_r, t.T @ mass @ t, atol=1e-12 * np.abs(mass).max())
