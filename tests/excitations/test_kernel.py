"""The kernel's excitation helpers against brute force."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.excitation import HarmonicExcitation, peak_force


def test_peak_force_is_the_largest_magnitude_over_a_cycle():
    # Brute force: sample |Re(f e^{iωt})| over a fine grid of phases, for 2000 random
    # complex vectors (including one-directional and circular ones). The grid's error at
    # 2000 phases is at most (1 − cos(π/2000)) ≈ 1.3e-6 relative, hence the tolerance.
    rng = np.random.default_rng(11)
    f = rng.normal(size=(2000, 3)) + 1j * rng.normal(size=(2000, 3))
    f[:50] = rng.normal(size=(50, 3)) * np.exp(1j * rng.uniform(0, 6.3, (50, 1)))
    u = rng.normal(size=(50, 3))
    v = np.cross(u, rng.normal(size=(50, 3)))
    v *= np.linalg.norm(u, axis=1, keepdims=True) / np.linalg.norm(v, axis=1, keepdims=True)
    f[50:100] = u - 1j * v  # circular only if u ⟂ v and |u| = |v|, which holds here
    phases = np.exp(1j * np.linspace(0, 2 * np.pi, 2000, endpoint=False))
    brute = np.array(
        [np.linalg.norm((row[None] * phases[:, None]).real, axis=1).max() for row in f]
    )
    np.testing.assert_allclose(peak_force(f), brute, rtol=2e-6)
    assert np.all(peak_force(f) <= np.linalg.norm(f, axis=1) * (1 + 1e-12))
    np.testing.assert_allclose(peak_force(f[50:100]), np.linalg.norm(u, axis=1), rtol=1e-12)


def test_excitation_needs_exactly_one_amplitude_source():
    kwargs = dict(name="e", kind="force", body=0, point=np.zeros(3), vector=np.ones(3))
    with pytest.raises(ValueError):
        HarmonicExcitation(**kwargs)
    with pytest.raises(ValueError):
        HarmonicExcitation(**kwargs, amplitude=1.0, mass_radius=0.1)
    with pytest.raises(ValueError):
        HarmonicExcitation(**kwargs, mass_radius=0.1)  # a force with an unbalance
    with pytest.raises(ValueError):
        HarmonicExcitation(**(kwargs | {"kind": "spin"}), amplitude=1.0)
