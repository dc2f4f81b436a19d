"""A torque about the torque-roll axis of a decoupled mount set excites pure roll.

The torque-roll axis (TRA) of a free body under a moment about a is I⁻¹a through the centre of
gravity. When the mounts are decoupled about it (the TRA rotation is a mode: C (0, t) ∝ M (0, t)),
a harmonic torque about a turns the machine about the TRA only: points on the axis stay still.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.dynamics import assemble, response_direct
from mountopt.dynamics.decoupling import torque_roll_axis
from mountopt.model.loading import load_problem_dict

COG = np.array([0.2, 0.7, -0.1])
INERTIA = np.array([[120.0, 25.0, -10.0], [25.0, 200.0, 15.0], [-10.0, 15.0, 160.0]])
MASS = 900.0
KAPPA = (2 * np.pi * 9.0) ** 2  # C = κ M: every mode at 9 Hz
BETA = 2e-3  # B = β C: proportional damping [s]
TORQUE_AXIS = np.array([1.0, 0.3, 0.2])


def _body():
    return {"name": "engine", "mass": MASS, "cog": list(COG), "inertia": INERTIA.tolist()}


def _torque(amplitude="800 N*m"):
    return {
        "name": "firing",
        "kind": "torque",
        "body": "engine",
        "at": list(COG + np.array([0.4, 0.0, 0.0])),
        "axis": list(TORQUE_AXIS),
        "amplitude": amplitude,
    }


KAPPAS = (KAPPA, (2 * np.pi * 13.0) ** 2, (2 * np.pi * 17.0) ** 2)  # rotational modes [1/s²]


def _decoupled_mount():
    """One element at the CoG whose rotational stiffness has the TRA rotation as a mode.

    C_rr = I V diag(κ) Vᵀ I with V I-orthonormal and its first column ∝ t = I⁻¹a, so that
    C_rr t = κ₁ I t; translations (r = 0) are uncoupled from rotations. Distinct κ avoid
    repeated eigenvalues.
    """
    t = _tra()
    basis = [t, np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])]
    columns = []
    for v in basis:  # Gram–Schmidt in the inner product xᵀ I y
        for c in columns:
            v = v - (c @ INERTIA @ v) * c
        columns.append(v / np.sqrt(v @ INERTIA @ v))
    vectors = np.array(columns).T
    c_rr = INERTIA @ vectors @ np.diag(KAPPAS) @ vectors.T @ INERTIA
    moments, axes = np.linalg.eigh(c_rr)
    return {
        "name": "M",
        "body": "engine",
        "at": list(COG),
        "axes": axes.T.tolist(),
        "stiffness": [KAPPA * MASS * f for f in (0.5, 1.8, 2.6)],
        "damping": [BETA * KAPPA * MASS * f for f in (0.5, 1.8, 2.6)],
        "rotational_stiffness": list(moments),
        "rotational_damping": list(BETA * moments),
    }


def _locations(direction):
    return [
        {"name": "on axis +", "body": "engine", "at": list(COG + 0.8 * direction)},
        {"name": "on axis -", "body": "engine", "at": list(COG - 0.5 * direction)},
        {"name": "off axis", "body": "engine", "at": list(COG + np.array([0.0, 0.5, 0.3]))},
    ]


def _tra() -> np.ndarray:
    t = np.linalg.solve(INERTIA, TORQUE_AXIS)
    return t / np.linalg.norm(t)


def test_rotation_follows_the_tra_and_points_on_it_stay_still():
    data = {
        "name": "torque on a decoupled suspension",
        "bodies": [_body()],
        "mounts": [_decoupled_mount()],
        "excitations": [_torque()],
        "locations": _locations(_tra()),
        "analysis": {"band": [1.0, 40.0], "points": 120, "torque_axis": list(TORQUE_AXIS)},
    }
    problem = load_problem_dict(data)
    study = build_study(problem)
    model = study.model
    direction, _ = torque_roll_axis(model, TORQUE_AXIS)
    np.testing.assert_allclose(direction, _tra(), atol=1e-14)  # independent: I⁻¹a by hand
    # The kernel's motion: translations zero, rotation a complex multiple of the TRA.
    torque = study.harmonics[0]
    assert torque.amplitude == pytest.approx(800.0)
    omega = 2 * np.pi * study.frequency_hz
    delta = response_direct(assemble(model), torque.unit_load(model) * 800.0, omega)
    rotation = delta[:, 3:]
    scale = np.abs(rotation).max()
    np.testing.assert_allclose(delta[:, :3], 0.0, atol=1e-12 * scale)
    along = rotation @ _tra()  # complex roll angle about the TRA
    np.testing.assert_allclose(rotation, along[:, None] * _tra()[None], atol=1e-12 * scale)
    # Roll angle is the SDOF response of the TRA mode: θ = a·t·T / (t·I·t (κ − ω² + iωβκ)).
    inertia_t = _tra() @ INERTIA @ _tra()
    theta = 800.0 * (TORQUE_AXIS / np.linalg.norm(TORQUE_AXIS)) @ _tra()
    theta = theta / (inertia_t * (KAPPA - omega**2 + 1j * omega * BETA * KAPPA))
    np.testing.assert_allclose(along, theta, rtol=1e-10)
    # Through analyze: the points on the TRA do not move, the one off it does.
    result = analyze(problem)
    motion = {m.name: np.asarray(m.displacement_m["total"]) for m in result.responses[0].locations}
    off = motion["off axis"]
    assert off.max() > 1e-4
    for name in ("on axis +", "on axis -"):
        np.testing.assert_allclose(motion[name], 0.0, atol=1e-10 * off.max())
    assert result.decoupling.torque_roll_axis == pytest.approx(tuple(_tra()), abs=1e-12)


def _four_mounts(height: float):
    return [
        {
            "name": f"M{i}",
            "body": "engine",
            "at": [COG[0] + sx * 0.6, height, COG[2] + sz * 0.4],
            "stiffness": [3.0e5, 6.0e5, 3.0e5],
            "damping": [300.0, 600.0, 300.0],
        }
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]


@pytest.mark.parametrize(("height", "decoupled"), [(COG[1], True), (0.0, False)])
def test_four_mounts_at_cog_height_decouple_roll_about_a_principal_axis(height, decoupled):
    # Diagonal inertia, crank along x: the TRA is x through the CoG. Mounts symmetric about
    # the CoG at its height decouple roll about x; mounts 0.7 m below it couple roll with
    # lateral translation, and then the points on the axis move (the control case).
    body = _body() | {"inertia": np.diag(np.diag(INERTIA)).tolist()}
    x = np.array([1.0, 0.0, 0.0])
    data = {
        "name": "four mounts",
        "bodies": [body],
        "mounts": _four_mounts(height),
        "excitations": [_torque(800.0) | {"axis": [1.0, 0.0, 0.0]}],
        "locations": _locations(x),
        "analysis": {"band": [1.0, 40.0], "points": 120},
    }
    result = analyze(load_problem_dict(data))
    motion = {m.name: np.asarray(m.displacement_m["total"]) for m in result.responses[0].locations}
    on_axis = max(motion["on axis +"].max(), motion["on axis -"].max())
    if decoupled:
        assert on_axis <= 1e-10 * motion["off axis"].max()
    else:
        assert on_axis > 1e-2 * motion["off axis"].max()


def test_torque_ratio_is_per_newton_metre_and_floor_force_balances_the_moment():
    # Quasi-static limit: the mounts' forces balance the moment, their sum is ~0 while each is
    # not; at 0.01 Hz the total floor force is ≪ each mount's.
    data = {
        "name": "four mounts",
        "bodies": [_body()],
        "mounts": _four_mounts(COG[1]),
        "excitations": [_torque(800.0) | {"axis": [1.0, 0.0, 0.0]}],
        "analysis": {"band": [0.01, 40.0], "points": 50},
    }
    response = analyze(load_problem_dict(data)).responses[0]
    first = response.mounts[0]
    assert response.kind == "torque"
    assert response.speed_hz is None  # constant amplitude, order 1: on the band
    peak_mount = max(first.force_n[a][0] for a in "xyz")
    assert response.floor_force_n[0] < 1e-4 * peak_mount
    np.testing.assert_allclose(first.force_ratio["y"], np.asarray(first.force_n["y"]) / 800.0)
