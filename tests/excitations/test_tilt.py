"""Inclined mounts: the focal point of a V-mounting against the textbook formula, static loads on
the tilted load axis, and the ``tilt`` field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.dynamics import assemble
from mountopt.dynamics.inclination import rotation_about
from mountopt.model import InputError
from mountopt.model.loading import load_problem_dict

A = 0.45  # m: half the spacing of the V
B = 0.35  # m: half the spacing front to rear
K_P, K_Q = 6.0e5, 1.0e5  # N/m: compression (load axis) and shear stiffness, r = 6
MASS = 600.0
COG_Y = 0.25


def v_mounting(angle_deg: float, *, dofs=None, extra=None) -> dict:
    """A body on four mounts at (±A, 0, ±B), each leaning towards the centre plane x = 0 by
    the angle (a V in the x-y plane): the right mounts turn by +θ about z, the left by −θ
    (their mirrored axis −z)."""
    mounts = []
    for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        mounts.append(
            {
                "name": f"M{i}",
                "body": "b",
                "at": [sx * A, 0.0, sz * B],
                "stiffness": [K_Q, K_P, K_Q],
                "tilt": {"axis": [0.0, 0.0, float(sx)], "angle": f"{angle_deg} deg"}
                | (extra or {}),
            }
        )
    data = {
        "name": "V",
        "bodies": [
            {
                "name": "b",
                "mass": MASS,
                "cog": [0.0, COG_Y, 0.0],
                "inertia": [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 50.0]],
            }
        ],
        "mounts": mounts,
    }
    if dofs is not None:
        data["analysis"] = {"dofs": dofs}
    return data


def focal_height_formula(angle: float, a: float = A, r: float = K_P / K_Q) -> float:
    """Height of the focal point above the mounts of a symmetric V (textbook, e.g. Harris'
    Shock and Vibration Handbook, inclined isolators): h = a (r − 1) tan θ / (1 + r tan² θ).

    Derived independently here: a lateral force at height h causes no rotation when the
    mounts' moment a (k_p − k_q) sin θ cos θ balances h (k_p sin² θ + k_q cos² θ).
    """
    t = math.tan(angle)
    return a * (r - 1.0) * t / (1.0 + r * t * t)


def focal_height_of_model(data: dict) -> float:
    """Height at which a lateral x force gives pure translation, from the assembled C on
    (x, y, rz): y_F = y_C − C[rz, x] / C[x, x]."""
    c = assemble(build_study(load_problem_dict(data)).model).stiffness
    return COG_Y - c[2, 0] / c[0, 0]


@pytest.mark.parametrize("angle_deg", [0.0, 5.0, 15.0, 25.0, 35.0, 45.0, 60.0])
def test_focal_point_follows_the_textbook_formula(angle_deg):
    data = v_mounting(angle_deg, dofs=["x", "y", "rz"])
    expected = focal_height_formula(math.radians(angle_deg))
    # Round-off of a 3 × 3 assembly: 1e-12 of the spacing.
    assert focal_height_of_model(data) == pytest.approx(expected, abs=1e-12 * A)


def test_focal_point_formula_with_other_stiffness_ratios():
    rng = np.random.default_rng(5)
    for _ in range(200):
        kp, kq = rng.uniform(1e4, 1e6, 2)
        angle = rng.uniform(0.0, math.radians(70))
        data = v_mounting(math.degrees(angle), dofs=["x", "y", "rz"])
        for m in data["mounts"]:
            m["stiffness"] = [kq, kp, kq]
        expected = focal_height_formula(angle, r=kp / kq)
        assert focal_height_of_model(data) == pytest.approx(expected, abs=1e-11 * A)


def test_static_load_lies_on_the_tilted_load_axis():
    # Symmetric V under gravity: pure vertical sinking v; each mount is compressed by v cos θ
    # and sheared by v sin θ, carrying W/4 vertically: v = W / (4 (k_p cos²θ + k_q sin²θ)).
    angle = math.radians(30.0)
    result = analyze(load_problem_dict(v_mounting(30.0)))
    weight = MASS * 9.80665
    v = weight / (4 * (K_P * math.cos(angle) ** 2 + K_Q * math.sin(angle) ** 2))
    for mount in result.mounts:
        assert mount.static_deflection_m == pytest.approx(v * math.cos(angle), rel=1e-10)
        assert mount.static_load_n == pytest.approx(K_P * v * math.cos(angle), rel=1e-10)
        assert -mount.static_force_n[1] == pytest.approx(weight / 4, rel=1e-10)


def test_tilted_axes_are_the_rotated_frame():
    study = build_study(load_problem_dict(v_mounting(30.0)))
    right, left = study.model.mounts[0], study.model.mounts[2]
    t = math.radians(30.0)
    np.testing.assert_allclose(right.axes[1], [-math.sin(t), math.cos(t), 0.0], atol=1e-15)
    np.testing.assert_allclose(left.axes[1], [math.sin(t), math.cos(t), 0.0], atol=1e-15)
    rng = np.random.default_rng(1)
    for _ in range(1000):
        axis, angle = rng.normal(size=3), rng.uniform(-3, 3)
        rot = rotation_about(axis, angle)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        np.testing.assert_allclose(rot @ axis, axis, atol=1e-13)


def test_angle_override_replaces_the_design_angle():
    problem = load_problem_dict(v_mounting(10.0))
    a = build_study(problem, angles={"M0": math.radians(40.0)}).model.mounts[0].axes
    b = build_study(load_problem_dict(v_mounting(40.0))).model.mounts[0].axes
    np.testing.assert_allclose(a, b, atol=1e-15)
    with pytest.raises(ValueError, match="no tilt"):
        build_study(
            load_problem_dict(
                {
                    **v_mounting(0.0),
                    "mounts": [
                        {k: v for k, v in m.items() if k != "tilt"}
                        for m in v_mounting(0.0)["mounts"]
                    ],
                }
            ),
            angles={"M0": 0.1},
        )


@pytest.mark.parametrize(
    ("tilt", "field"),
    [
        ({"axis": [0, 1, 0]}, "mounts[0].tilt.axis"),  # not horizontal
        ({"axis": [1, 0, 0], "angle": 30}, "mounts[0].tilt.angle"),  # 30 rad
        ({"axis": [1, 0, 0], "min": 0.0}, "mounts[0].tilt.max"),
        ({"axis": [1, 0, 0], "min": "10 deg", "max": "5 deg"}, "mounts[0].tilt.min"),
        ({"axis": [1, 0, 0], "min": 0, "max": "20 deg", "angle": "30 deg"}, "mounts[0].tilt.angle"),
        ({"axis": [1, 0, 0], "angles": ["10 deg", "10 deg"]}, "mounts[0].tilt.angles[1]"),
        ({"axis": [1, 0, 0], "angles": [0, 15]}, "mounts[0].tilt.angles[1]"),
        ({"axis": [1, 0, 0], "angle": "3 kg"}, "mounts[0].tilt.angle"),
        ({"angle": "3 deg"}, "mounts[0].tilt.axis"),
        ({"axis": [1, 0, 0], "speed": 1}, "mounts[0].tilt.speed"),
    ],
)
def test_bad_tilt_names_the_field(tilt, field):
    data = v_mounting(0.0)
    data["mounts"][0]["tilt"] = tilt
    with pytest.raises(InputError) as info:
        load_problem_dict(data)
    assert info.value.field == field, str(info.value)


def test_design_angle_defaults():
    data = v_mounting(0.0)
    data["mounts"][0]["tilt"] = {"axis": [0, 0, 1], "min": "10 deg", "max": "20 deg"}
    data["mounts"][1]["tilt"] = {"axis": [0, 0, 1], "angles": ["15 deg", "30 deg"]}
    data["mounts"][2]["tilt"] = {"axis": [0, 0, -1]}
    problem = load_problem_dict(data)
    assert [m.tilt.design_angle for m in problem.mounts[:3]] == pytest.approx(
        [math.radians(10), math.radians(15), 0.0]
    )
