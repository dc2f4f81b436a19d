"""Tests written for the fresh planted bugs and mutants of issue 19 that the suite let through.

Each compares the kernel with a closed form written out here (no mountopt code in the
reference), on random instances.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.modes import damped_modes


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
