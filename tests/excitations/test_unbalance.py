"""A rotating unbalance against the closed form of a mass with a rotating unbalance.

A machine of mass m on a spring k and damper c, with an unbalance U = m_e·e turning at ω:
its vertical force is U ω² sin ωt, and y = U ω² / (k − mω² + icω) · (−i) (the textbook
rotating-unbalance response, |y| m / U = r² / √((1 − r²)² + (2ζr)²), r = ω/ω_n).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt import analyze
from mountopt.dynamics.excitation import rotating_force_vector
from mountopt.model import InputError

from .machines import C_VERTICAL, K_VERTICAL, MASS, natural_hz, sdof

U = 0.02  # kg m


def _unbalance(**extra):
    spec = {
        "name": "rotor",
        "kind": "unbalance",
        "body": "b",
        "at": [0.0, 0.5, 0.0],
        "axis": [0.0, 0.0, 1.0],
        "mass_radius": U,
    }
    return spec | extra


def _closed_form(speed_hz: np.ndarray, unbalance: float) -> np.ndarray:
    """Complex vertical displacement y(Ω) of the rotating-unbalance SDOF [m]."""
    omega = 2 * np.pi * speed_hz
    return -1j * unbalance * omega**2 / (K_VERTICAL - MASS * omega**2 + 1j * C_VERTICAL * omega)


def test_response_over_speed_is_the_closed_form_to_1e_10():
    result = analyze(sdof([_unbalance()], {"speed_range": [2.0, 40.0]}))
    response = result.responses[0]
    speed = np.asarray(response.speed_hz)
    np.testing.assert_allclose(speed, np.linspace(2.0, 40.0, 301), rtol=0, atol=1e-12)
    np.testing.assert_allclose(response.frequency_hz, speed, rtol=1e-15)
    expected = _closed_form(speed, U)
    y = np.asarray(response.mounts[0].displacement_m["y"])
    # Round-off only: the modal sum of a 1-coordinate model is one partial fraction.
    np.testing.assert_allclose(y, np.abs(expected), rtol=1e-10)
    phase = np.asarray(response.mounts[0].phase_deg["y"])
    np.testing.assert_allclose(
        np.exp(1j * np.radians(phase)), expected / np.abs(expected), rtol=0, atol=1e-9
    )
    # The textbook dimensionless form, as a second statement of the same curve.
    r = speed / natural_hz()
    zeta = C_VERTICAL / (2 * math.sqrt(K_VERTICAL * MASS))
    np.testing.assert_allclose(
        y * MASS / U, r**2 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2), rtol=1e-10
    )
    # Amplitude m e Ω² and the floor force (k + icΩ) y along y (one direction: peak = |f|).
    omega = 2 * np.pi * speed
    np.testing.assert_allclose(response.amplitude, U * omega**2, rtol=1e-14)
    floor = np.abs((K_VERTICAL + 1j * C_VERTICAL * omega) * expected)
    np.testing.assert_allclose(response.floor_force_n, floor, rtol=1e-10)
    # Ratios divide by the amplitude U Ω² (DESIGN §5's "excitation amplitude").
    np.testing.assert_allclose(
        response.mounts[0].force_ratio["y"], floor / (U * omega**2), rtol=1e-10
    )
    np.testing.assert_allclose(response.total_force_ratio, floor / (U * omega**2), rtol=1e-10)


def test_it_is_not_the_constant_force_curve():
    # A constant force of the unbalance's amplitude at resonance gives a different curve: the
    # unbalance's response grows with Ω² below resonance and tends to U/m above it.
    f_res = natural_hz()
    constant = {
        "name": "rotor",
        "body": "b",
        "at": [0.0, 0.5, 0.0],
        "direction": [0.0, 1.0, 0.0],
        # a flat table: the same amplitude at every speed, reported on the same speed grid
        "amplitude_table": {
            "speed_hz": [2.0, 40.0],
            "amplitude": [U * (2 * np.pi * f_res) ** 2] * 2,
        },
    }
    speeds = [2.0, 40.0]
    a = analyze(sdof([_unbalance()], {"speed_range": speeds})).responses[0]
    b = analyze(sdof([constant], {"speed_range": speeds})).responses[0]
    assert a.speed_hz == b.speed_hz
    ya = np.asarray(a.mounts[0].displacement_m["y"])
    yb = np.asarray(b.mounts[0].displacement_m["y"])
    at_resonance = np.argmin(np.abs(np.asarray(a.speed_hz) - f_res))
    assert ya[0] < 0.05 * yb[0]  # at 2 Hz: (2/11.25)² ≈ 0.03 of the constant force's
    assert ya[-1] == pytest.approx(U / MASS, rel=0.1)  # high speed: |y| → U/m
    assert ya[at_resonance] == pytest.approx(yb[at_resonance], rel=0.03)


def test_balance_grade_gives_mass_radius_from_iso_1940():
    # ISO 1940: e_per = G / Ω_max; G6.3 at 1500 rpm (25 Hz) for a 200 kg rotor:
    # U = 200 · 0.0063 / (2π · 25) = 8.02e-3 kg m.
    grade = _unbalance(mass_radius=None) | {"balance_grade": "G6.3", "rotor_mass": 200.0}
    del grade["mass_radius"]
    problem = sdof([grade], {"speed_range": ["600 rpm", "1500 rpm"]})
    response = analyze(problem).responses[0]
    expected_u = 200.0 * 0.0063 / (2 * np.pi * 25.0)
    speed = np.asarray(response.speed_hz)
    np.testing.assert_allclose(
        response.amplitude, expected_u * (2 * np.pi * speed) ** 2, rtol=1e-12
    )
    explicit = grade | {"service_speed": "3000 rpm"}
    response = analyze(sdof([explicit], {"speed_range": [10.0, 25.0]})).responses[0]
    np.testing.assert_allclose(
        response.amplitude[0],
        200.0 * 0.0063 / (2 * np.pi * 50.0) * (2 * np.pi * 10.0) ** 2,
        rtol=1e-12,
    )


def test_a_second_order_unbalance_acts_at_twice_the_speed():
    problem = sdof([_unbalance(order=2.0)], {"speed_range": [2.0, 20.0]})
    response = analyze(problem).responses[0]
    speed = np.asarray(response.speed_hz)
    np.testing.assert_allclose(response.frequency_hz, 2 * speed, rtol=1e-15)
    y = np.asarray(response.mounts[0].displacement_m["y"])
    np.testing.assert_allclose(y, np.abs(_closed_form(2 * speed, U)), rtol=1e-10)


def test_rotating_vector_turns_by_the_right_hand_rule():
    # Re[(u − iv) e^{iωt}]: along u at t = 0, along a × u a quarter period later, for random
    # axes; real and imaginary parts orthonormal and perpendicular to the axis.
    rng = np.random.default_rng(7)
    for _ in range(2000):
        axis = rng.normal(size=3)
        a = axis / np.linalg.norm(axis)
        w = rotating_force_vector(axis)
        u, quarter = w.real, (w * np.exp(1j * np.pi / 2)).real
        assert np.allclose(
            [u @ u, quarter @ quarter, u @ quarter, u @ a, quarter @ a], [1, 1, 0, 0, 0], atol=1e-12
        )
        np.testing.assert_allclose(quarter, np.cross(a, u), atol=1e-12)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"axis": None}, "excitations[0].axis"),
        ({"mass_radius": None}, "excitations[0].mass_radius"),
        ({"balance_grade": "G2.5"}, "excitations[0].mass_radius"),
        ({"mass_radius": None, "balance_grade": "G2.5"}, "excitations[0].rotor_mass"),
        ({"direction": [0.0, 1.0, 0.0]}, "excitations[0].direction"),
        ({"amplitude": 3.0}, "excitations[0].amplitude"),
        ({"mass_radius": "3 kg"}, "excitations[0].mass_radius"),
        ({"mass_radius": -1.0}, "excitations[0].mass_radius"),
        ({"order": 0.0}, "excitations[0].order"),
        ({"order": 2.0}, "excitations[0].order"),  # not among the operation's orders
    ],
)
def test_bad_unbalance_names_the_field(change, field):
    spec = _unbalance()
    for key, value in change.items():
        if value is None:
            spec.pop(key)
        else:
            spec[key] = value
    with pytest.raises(InputError) as info:
        sdof([spec], {"speed_range": [2.0, 40.0], "orders": [1]})
    assert info.value.field == field, str(info.value)
