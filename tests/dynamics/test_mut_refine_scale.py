"""``dynamics/condensation.refine_low_modes`` on a two-mass chain, against its closed form, at
any unit of stiffness.

The chain: mass m₁ on a mount k_m to the ground, mass m₂ joined to m₁ by a joint k_j ≫ k_m.
Its eigenvalues solve m₁m₂λ² − (m₁k_j + m₂(k_m + k_j))λ + k_m k_j = 0; the low root, taken as
2c / (b + √(b² − 4ac)), has no cancellation. The joint motion T = (1, 1)/√2 (C_J T = 0).

Scaling every stiffness by s scales every λ and μ_min by s: the refinement rule
λ_r ≤ CONTRACTION · μ_min picks the same modes in any unit, and ω scales by √s. Written for
issue 19: a mutant that started the iteration at max(λ_Guyan, 1) instead of max(λ_Guyan, 0)
survived (every machine tested had λ ≫ 1 rad²/s²).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from mountopt.dynamics.condensation import CONTRACTION, condense_joints, refine_low_modes
from mountopt.dynamics.modes import UndampedModes

M1, M2 = 3.0, 0.5  # [kg]
K_MOUNT = 1.0e4  # [N/m]
#: k_j / k_m = 1e8, the case condensation is for (the full solver's floor ε ω²_max is 2e-8 of
#: the low λ), and 1e3, joints just stiff enough for the rule (λ / μ_min ≈ 1e-4).
K_JOINTS = (1.0e12, 1.0e7)  # [N/m]


def _chain(scale: float, joint: float):
    mass = np.diag([M1, M2])
    c_m = scale * np.array([[K_MOUNT, 0.0], [0.0, 0.0]])
    c_j = scale * joint * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return mass, c_m, c_j


def _low_root(scale: float, joint: float) -> float:
    km, kj = scale * K_MOUNT, scale * joint
    a, b, c = M1 * M2, M1 * kj + M2 * (km + kj), km * kj
    return 2 * c / (b + np.sqrt(b * b - 4 * a * c))


@pytest.mark.parametrize("joint", K_JOINTS)
@pytest.mark.parametrize("scale", [1.0, 1e-6, 1e-12])
def test_the_low_mode_is_refined_to_the_closed_form_at_any_unit_of_stiffness(scale, joint):
    mass, c_m, c_j = _chain(scale, joint)
    t = np.array([[1.0], [1.0]]) / np.sqrt(2.0)
    condensed = condense_joints(mass, c_m, c_j, t)
    lam = _low_root(scale, joint)
    # the rule's premise holds at every scale: λ / μ_min ≈ 1e-9 or 1e-4, below CONTRACTION
    assert lam <= CONTRACTION * condensed.joint_lambda
    values, shapes = scipy.linalg.eigh(c_m + c_j, mass)
    full = UndampedModes(omega=np.sqrt(np.maximum(values, 0.0)), shapes=shapes)
    modes, replaced = refine_low_modes(full, mass, condensed)
    # mode 0 passes the rule, mode 1 (the joint's own mode) is not a condensed mode (m = 1)
    assert replaced == 1
    # the fixed point is the exact eigenvalue to the 1e-14 of the iteration's stop and the
    # rounding of 2 × 2 mount-sized matrices: 1e-12 relative on ω
    assert modes.omega[0] == pytest.approx(np.sqrt(lam), rel=1e-12)
    assert modes.omega[1] == full.omega[1]  # kept as the full solver gave it
    # the shape: mass-normalised, and an eigenvector, (C − λM)φ = 0 to the rounding of C
    phi = modes.shapes[:, 0]
    assert phi @ mass @ phi == pytest.approx(1.0, rel=1e-12)
    residual = (c_m + c_j) @ phi - lam * mass @ phi
    assert np.abs(residual).max() <= 1e-12 * scale * joint * np.abs(phi).max()
