"""Damped modes are sorted into oscillating pairs and real poles independently of the units.

``DampedModes.oscillating`` and ``overdamped`` compare Im λ with a tolerance relative to |λ|,
so the classes do not depend on the time unit: a one-degree-of-freedom oscillator
(m = 1, b = 2ζω, k = ω²) has one complex pair for ζ < 1 and two real poles for ζ > 1, at
ω = 1e-10 rad/s as at 1e5 rad/s (the closed form λ = ω(−ζ ± √(ζ² − 1)), asserted to 1e-6
relative: the state matrix's identity block bounds the eigenvalues' absolute error at about
1e-16, which is 1e-6 of the smallest |λ| here).

An empty model has no modes, which are vacuously orthogonal: its orthogonality defect is 0.
"""

import numpy as np
import pytest

from mountopt.dynamics.modes import damped_modes


def _oscillator(omega: float, zeta: float):
    return damped_modes(np.eye(1), np.eye(1) * 2 * zeta * omega, np.eye(1) * omega**2)


@pytest.mark.parametrize("omega", [1e-10, 1e-5, 1.0, 1e5])
def test_an_underdamped_oscillator_has_one_complex_pair_at_every_time_scale(omega):
    modes = _oscillator(omega, 0.1)
    pair = modes.oscillating()
    assert len(pair) == 1 and len(modes.overdamped()) == 0
    exact = omega * complex(-0.1, np.sqrt(1 - 0.1**2))
    assert modes.eigenvalues[pair[0]] == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize("omega", [1e-10, 1e-5, 1.0, 1e5])
def test_an_overdamped_oscillator_has_two_real_poles_at_every_time_scale(omega):
    modes = _oscillator(omega, 2.0)
    assert len(modes.oscillating()) == 0
    real = modes.overdamped()
    assert len(real) == 2
    exact = omega * np.array([-2.0 + np.sqrt(3.0), -2.0 - np.sqrt(3.0)])  # ascending by |λ|
    np.testing.assert_allclose(modes.eigenvalues[real].real, exact, rtol=1e-6)


def test_an_empty_model_has_no_orthogonality_defect():
    empty = np.zeros((0, 0))
    modes = damped_modes(empty, empty, empty)
    assert modes.orthogonality_defect(empty, empty) == 0.0
