"""``solve`` with mount angles free: exhaustive over listed angles, a refined scan over a range,
each against a dense scan of the same problem by ``analyze``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt import analyze
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve
from mountopt.optimize.angles import with_angles

from .test_tilt import K_P, K_Q, v_mounting

CATALOG = Catalog.from_data(
    [
        (
            "v.toml",
            {
                "family": "V",
                "types": [
                    {
                        "name": "V1",
                        "stiffness": [K_Q, K_P, K_Q],
                        "damping": [150.0, 600.0, 150.0],
                        "source": "test",
                    }
                ],
            },
        )
    ]
)

PAIRS = [["M0", "M1"], ["M0", "M2"], ["M0", "M3"]]


def _data(tilt: dict) -> dict:
    data = v_mounting(0.0, extra=tilt)
    for m in data["mounts"]:
        m["tilt"].pop("angle")
        del m["stiffness"]
        m["type"] = "V1"
    data["excitations"] = [
        {
            "name": "f",
            "body": "b",
            "at": [0.1, 0.6, 0.05],
            "direction": [0.6, 1.0, 0.2],
            "amplitude": 100.0,
        }
    ]
    data["operation"] = {"speed_range": [19.0, 40.0]}
    data["design"] = {"pairs": PAIRS}
    return data


def load(data):
    return load_problem_dict(data, catalog=CATALOG)


def _scan(problem, degrees):
    """(T, angle) of every isolated design at the given angles, by analyze."""
    out = []
    for deg in degrees:
        fixed = with_angles(problem, {m.name: math.radians(deg) for m in problem.mounts})
        result = analyze(fixed)
        if result.isolation.ok:
            out.append((result.transmissibility, math.radians(deg)))
    return out


def test_listed_angles_are_searched_exhaustively():
    angles = ["0 deg", "10 deg", "20 deg", "30 deg", "40 deg"]
    problem = load(_data({"angles": angles}))
    result = solve(problem)
    scan = _scan(problem, [0, 10, 20, 30, 40])
    assert scan, "the test needs a feasible angle"
    best_t, best_angle = min(scan)
    assert result.status == "optimal"
    assert result.objective == pytest.approx(best_t, rel=1e-9)
    assert [m.tilt_rad for m in result.mounts] == pytest.approx([best_angle] * 4)
    assert result.search["angles"]["solved"] == 5


def test_free_angle_matches_a_dense_scan():
    problem = load(_data({"min": "0 deg", "max": "40 deg"}))
    result = solve(problem)
    scan = _scan(problem, np.arange(0.0, 40.0001, 0.25))
    best_t, best_angle = min(scan)
    assert result.status == "feasible"  # a refined scan, not a proof
    assert "not proven" in result.message
    (chosen,) = {round(m.tilt_rad, 12) for m in result.mounts}
    # The refined answer is at least as good as a 0.25° scan, and lies within a scan step
    # of its best point (Brent's tolerance 0.01°). Below about 22° the rz mode breaks the
    # isolation window: the scan and solve both skip those angles.
    assert result.objective <= best_t * (1 + 1e-9)
    assert abs(chosen - best_angle) <= math.radians(0.25) + 1e-9
    # what solve returned is the kernel's figure for that angle
    again = analyze(with_angles(problem, {m.name: chosen for m in problem.mounts}))
    assert again.transmissibility == pytest.approx(result.objective, rel=1e-9)


def test_paired_mounts_must_declare_the_same_freedom():
    data = _data({"min": "0 deg", "max": "40 deg"})
    data["mounts"][1]["tilt"]["max"] = "30 deg"
    with pytest.raises(ValueError, match="same tilt"):
        solve(load(data))
