"""Eq. (34) for a mount with a frequency table: k, η and b at the mount's own frequency.

The per-mount damping ratio ζ = b / (2√(k m)) + η / 2 (eq. 34 with the loss factor as its
equivalent viscous damping) must take the table's values at the mount's own frequency
ω = √(k(ω) / m), m the mass the mount carries, as the modes take them at theirs: not the
type's nominal stiffness and constant loss factor.

Hand calculation: a two-row table is interpolated linearly (PCHIP through two points is the
chord), so k(f) = k₁ + (k₂ − k₁)(f − f₁)/(f₂ − f₁) and m ω² = k(ω/2π) is a quadratic in ω
with one positive root.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt import analyze

from .test_frequency_dependent import K, _problem

F1, F2 = 1.0, 100.0  # Hz
STIFF = (0.5, 2.0)  # × K at F1 and F2
ETA = (0.05, 0.4)  # loss factor at F1 and F2 (the type's own is 0.1)
G = 9.80665


def _table():
    return {
        "frequency_hz": [F1, F2],
        "stiffness": [[s * k for k in K] for s in STIFF],
        "loss_factor": [[e] * 3 for e in ETA],
    }


def _hand(mass: float) -> float:
    """ζ of a mount carrying ``mass`` [kg], on its load axis y (K[1])."""
    k1, k2 = STIFF[0] * K[1], STIFF[1] * K[1]
    slope = (k2 - k1) / (F2 - F1) / (2 * np.pi)  # dk/dω [N s/m]
    offset = k1 - slope * 2 * np.pi * F1  # k at ω = 0 of the chord [N/m]
    omega = (slope + np.sqrt(slope**2 + 4 * mass * offset)) / (2 * mass)  # m ω² = offset + slope ω
    f = omega / (2 * np.pi)
    assert F1 < f < F2  # inside the table: the chord is the interpolant
    eta = ETA[0] + (ETA[1] - ETA[0]) * (f - F1) / (F2 - F1)
    return eta / 2  # no viscous damping in the type: ζ = η/2


def test_damping_ratio_of_a_tabled_mount_uses_the_table_at_its_own_frequency():
    result = analyze(_problem(_table()))
    loads = [m.static_load_n for m in result.mounts]
    assert np.ptp(loads) > 1.0  # the off-centre machine loads the mounts unequally
    for mount in result.mounts:
        expected = _hand(mount.static_load_n / G)
        # 1e-9: the fixed point is iterated to 1e-12 relative; the rest is round-off
        assert mount.damping_ratio == pytest.approx(expected, rel=1e-9)
        # and not the nominal value η/2 = 0.05 of the type
        assert abs(mount.damping_ratio - 0.05) > 1e-3


def test_a_mount_without_table_keeps_its_constant_values():
    result = analyze(_problem())
    for mount in result.mounts:
        assert mount.damping_ratio == pytest.approx(0.05, rel=1e-12)  # η/2, η = 0.1
