"""Tests written for the fresh planted bugs and mutants of issue 19 that the suite let through.

Each compares the kernel with a closed form written out here (no mountopt code in the
reference), on random instances.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import ElasticElement, Model, RigidBody
from mountopt.dynamics.modes import damped_modes
from mountopt.dynamics.response import element_force


def _uncoupled(rng: np.random.Generator, n: int, zeta: np.ndarray):
    """n uncoupled oscillators m_i, k_i, b_i = 2 ζ_i √(k_i m_i): diagonal M, B, C."""
    m = 10 ** rng.uniform(0, 3, n)
    k = 10 ** rng.uniform(3, 7, n)
    b = 2.0 * zeta * np.sqrt(k * m)
    return np.diag(m), np.diag(b), np.diag(k)


@pytest.mark.parametrize("seed", range(20))
def test_damping_ratio_of_uncoupled_oscillators_is_b_over_2_sqrt_km(seed):
    # Closed form: λ = ω_n (−ζ ± i √(1 − ζ²)) for ζ < 1, so −Re λ / |λ| = ζ exactly; for
    # ζ > 1 both real roots λ = ω_n (−ζ ± √(ζ² − 1)) are negative and −Re λ / |λ| = 1.
    # Tolerance 1e-9: eig of a 2n×2n state matrix with entries up to 1e7, relative
    # round-off ≈ 1e-12 on each λ.
    rng = np.random.default_rng(seed)
    n = 4
    zeta = np.concatenate([rng.uniform(0.01, 0.9, n - 1), [rng.uniform(1.2, 3.0)]])
    mass, damping, stiffness = _uncoupled(rng, n, zeta)
    modes = damped_modes(mass, damping, stiffness)
    pairs = modes.oscillating()
    assert len(pairs) == n - 1
    omega_n = np.sqrt(np.diag(stiffness) / np.diag(mass))
    for r in pairs:
        i = int(np.argmin(np.abs(omega_n - modes.natural_omega[r])))  # the oscillator of r
        assert modes.damping_ratio[r] == pytest.approx(zeta[i], rel=1e-9)
        assert modes.natural_omega[r] == pytest.approx(omega_n[i], rel=1e-9)
    real = modes.overdamped()
    assert len(real) == 2
    np.testing.assert_allclose(modes.damping_ratio[real], 1.0, rtol=1e-9)
    # every ratio is positive: a sign error would make every damped mode look unstable
    assert np.all(modes.damping_ratio > 0.0)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A random proper rotation (rows: local axes in global coordinates)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@pytest.mark.parametrize("seed", range(10))
def test_mount_force_on_the_floor_is_the_complex_stiffness_times_the_deformation(seed):
    # DESIGN §2: f_s = R_sᵀ (k_s (1 + iη_s) + iΩ b_s) ⊙ R_s u(P_s), u(P) = u + φ × (P − c),
    # written out here with numpy.cross for an inclined mount on an off-centre body and
    # random complex coordinates at random frequencies. The viscous term is 90° out of
    # phase with the elastic one, so a dropped i changes the force. Tolerance 1e-12
    # relative to the largest force: a few products and sums of O(1) numbers.
    rng = np.random.default_rng(seed)
    cog = rng.normal(size=3)
    body = RigidBody("b", 100.0, cog, np.diag([5.0, 6.0, 7.0]))
    axes = _rotation(rng)
    mount = ElasticElement(
        "M",
        0,
        None,
        rng.normal(size=3),
        axes=axes,
        stiffness=10 ** rng.uniform(4, 6, 3),
        damping=10 ** rng.uniform(2, 4, 3),
        loss_factor=rng.uniform(0.0, 0.3, 3),
    )
    model = Model((body,), (mount,))
    omega = rng.uniform(10.0, 500.0, 4)
    coordinates = rng.normal(size=(4, 6)) + 1j * rng.normal(size=(4, 6))
    force = element_force(model, mount, coordinates, omega)
    arm = mount.position - cog
    for f, q, w in zip(force, coordinates, omega, strict=True):
        moved = q[:3] + np.cross(q[3:], arm)  # the mount point's motion, global axes
        local = mount.stiffness * (1 + 1j * mount.loss_factor) + 1j * w * mount.damping
        expected = axes.T @ (local * (axes @ moved))
        np.testing.assert_allclose(f, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
