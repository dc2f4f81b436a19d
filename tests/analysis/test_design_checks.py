"""`design_checks` (DESIGN §8): every limit of the problem, evaluated on the design as written.

Values are checked against closed forms (static deflection of a symmetric box) and against
the optimiser's own batched evaluator (`LayoutEvaluator`, an independent implementation of
the same limits: stacked direct solves), so a check that drifts from what `solve` constrains
fails here.
"""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mountopt import analyze
from mountopt.model.loading import load_problem_dict
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.space import design_space

ROOT = Path(__file__).resolve().parents[2]
G = 9.80665
K_Y = 5.0e5
MASS = 1175.0  # a genset: W/(4 k_y) = 5.761 mm


def _genset(design: dict, extra: dict | None = None) -> dict:
    """A 1.6 m × 0.8 m × 0.9 m box on four explicit mounts at its base corners."""
    a, c = 0.7, 0.35
    size = (1.6, 0.8, 0.9)
    inertia = np.diag(
        [
            MASS / 12 * (size[1] ** 2 + size[2] ** 2),
            MASS / 12 * (size[0] ** 2 + size[2] ** 2),
            MASS / 12 * (size[0] ** 2 + size[1] ** 2),
        ]
    ).tolist()
    mounts = [
        {
            "name": f"M{i + 1}",
            "body": "genset",
            "at": [sx * a, 0.0, sz * c],
            "stiffness": [2.0e5, K_Y, 2.0e5],
            "damping": [500.0, 500.0, 500.0],
        }
        for i, (sx, sz) in enumerate([(-1, 1), (-1, -1), (1, 1), (1, -1)])
    ]
    data = {
        "name": "genset",
        "bodies": [{"name": "genset", "mass": MASS, "cog": [0.0, 0.0, 0.0], "inertia": inertia}],
        "mounts": mounts,
        "analysis": {"band": [0.5, 60.0], "points": 120},
        "operation": {"speed_range": [25.0, 30.0]},
        "excitations": [
            {
                "name": "unbalance",
                "body": "genset",
                "at": [0.2, 0.1, 0.0],
                "direction": [0.0, 1.0, 0.0],
                "amplitude": 400.0,
            }
        ],
        "design": design,
    }
    data.update(extra or {})
    return data


def _checks(result) -> dict:
    return {c.constraint: c for c in result.design_checks}


def test_static_deflection_against_the_closed_form():
    # symmetric box, CoG in the mount plane: every mount compresses W/(4 k_y)
    deflection = MASS * G / (4 * K_Y)
    limit = 0.8 * deflection
    result = analyze(load_problem_dict(_genset({"max_static_deflection": limit})))
    check = _checks(result)["max_static_deflection"]
    assert check.value == pytest.approx(deflection, rel=1e-9)  # linear static solve
    assert check.limit == limit and check.ok is False
    assert "over" in check.text() and "25 %" in check.text()  # (1/0.8 − 1) of the limit


def test_limit_met_exactly_is_ok_and_a_hair_below_is_not():
    deflection = MASS * G / (4 * K_Y)
    value = _checks(analyze(load_problem_dict(_genset({"max_static_deflection": 1.0}))))[
        "max_static_deflection"
    ].value
    at = _checks(analyze(load_problem_dict(_genset({"max_static_deflection": value}))))
    below = _checks(
        analyze(load_problem_dict(_genset({"max_static_deflection": value * (1 - 1e-9)})))
    )
    assert value == pytest.approx(deflection, rel=1e-9)
    assert at["max_static_deflection"].ok is True  # ≤, not <
    assert below["max_static_deflection"].ok is False


def test_only_the_limits_the_problem_sets_are_listed_in_order():
    result = analyze(load_problem_dict(_genset({})))
    assert [c.constraint for c in result.design_checks] == ["isolation"]  # no load ratings
    every = {
        "max_static_deflection": "12 mm",
        "max_tilt": 0.01,
        "max_transmissibility": 0.5,
        "max_displacement": "0.05 mm",
        "min_decoupling": 0.9,
        "point": [0.8, 0.45, 0.0],
        "point_body": "genset",
    }
    result = analyze(load_problem_dict(_genset(every)))
    assert [c.constraint for c in result.design_checks] == [
        "isolation",
        "max_static_deflection",
        "max_tilt",
        "max_transmissibility",
        "max_displacement",
        "min_decoupling",
    ]
    document = json.loads(result.to_json())
    for entry in document["design_checks"]:
        assert set(entry) == {"constraint", "limit", "value", "ok"}
    checks = _checks(result)
    # each ok is the comparison it names
    for name in ("max_static_deflection", "max_tilt", "max_transmissibility", "max_displacement"):
        assert checks[name].ok is (checks[name].value <= checks[name].limit)
    assert checks["min_decoupling"].ok is (checks["min_decoupling"].value >= 0.9)
    assert checks["max_transmissibility"].value == result.transmissibility
    assert checks["max_tilt"].value == result.levelling.tilt_rad
    assert checks["min_decoupling"].value == result.decoupling.worst_decoupling
    assert checks["isolation"].ok is result.isolation.ok
    assert checks["isolation"].value == result.isolation.ratio


def _as_written_choice(space) -> np.ndarray:
    written = {m.name: m.type for m in space.problem.mounts}
    return np.array(
        [
            [c.name for c in space.mounts[group[0]].candidates].index(
                written[space.mounts[group[0]].name]
            )
            for group in space.groups
        ]
    )


def _lathe_with(design: dict):
    data = tomllib.loads((ROOT / "problems" / "lathe.toml").read_text())
    data["design"] = {**data.get("design", {}), **design}
    return load_problem_dict(data, base_dir=ROOT / "problems")


def test_running_limits_agree_with_the_optimisers_evaluator():
    problem = _lathe_with(
        {
            "max_transmissibility": 0.3,
            "max_displacement": "0.01 mm",
            "point": [0.5, 0.3, 0.0],
            "point_body": "pedestal",
        }
    )
    checks = _checks(analyze(problem))
    space = design_space(problem)
    force, disp = LayoutEvaluator(space).responses(_as_written_choice(space)[None])
    # same 101 speeds, modal sum against a stacked direct solve: agreement to round-off
    assert checks["max_transmissibility"].value == pytest.approx(force[0], rel=1e-7)
    assert checks["max_displacement"].value == pytest.approx(disp[0], rel=1e-7)


def test_floor_motion_agrees_with_the_optimisers_evaluator():
    data = tomllib.loads((ROOT / "problems" / "precision-machine-tram.toml").read_text())
    data = copy.deepcopy(data)
    data["design"]["max_floor_motion"] = "0.1 um"
    problem = load_problem_dict(data, base_dir=ROOT / "problems")
    check = _checks(analyze(problem))["max_floor_motion"]
    space = design_space(problem)
    _, motion = LayoutEvaluator(space).floor_responses(_as_written_choice(space)[None])
    assert check.value == pytest.approx(motion[0], rel=1e-7)  # same grid, same solve
    assert check.value > 0 and check.ok is (check.value <= check.limit)


def test_load_rating_broken_by_a_heavier_machine():
    data = tomllib.loads((ROOT / "problems" / "lathe.toml").read_text())
    written = analyze(load_problem_dict(data, base_dir=ROOT / "problems"))
    for m, check in zip(written.mounts, written.design_checks[1:], strict=True):
        assert check.constraint == f"load_range:{m.name}"
        assert check.limit == m.load_range_n and check.value == m.static_load_n
        assert check.ok is True
    factor = 1.25 / max(m.static_load_n / m.load_range_n[1] for m in written.mounts)
    for body in data["bodies"]:  # every body a box of a given density: scale the weight
        body["density"] *= factor
    heavy = analyze(load_problem_dict(data, base_dir=ROOT / "problems"))
    broken = [c for c in heavy.design_checks if c.constraint.startswith("load_range:")]
    assert all(c.ok is (c.limit[0] <= c.value <= c.limit[1]) for c in broken)
    assert any(c.ok is False for c in broken)
    worst = max(broken, key=lambda c: c.value)
    assert "above the range" in worst.text()


def test_limits_on_running_speeds_without_speeds_are_not_evaluated():
    data = _genset({"max_transmissibility": 0.5})
    del data["operation"]
    checks = _checks(analyze(load_problem_dict(data)))
    assert "isolation" not in checks
    assert checks["max_transmissibility"].ok is None
    assert checks["max_transmissibility"].value is None


def test_human_view_prints_every_broken_check_with_the_amount():
    from rich.console import Console

    from mountopt.report.tables import render_analysis

    deflection = MASS * G / (4 * K_Y)
    design = {"max_static_deflection": 0.8 * deflection, "max_tilt": 1.0}
    result = analyze(load_problem_dict(_genset(design)))
    console = Console(record=True, width=200)
    render_analysis(result, console)
    text = console.export_text()
    broken = [line for line in text.splitlines() if line.startswith("design check BROKEN")]
    assert len(broken) == sum(1 for c in result.design_checks if c.ok is False)
    assert any("max_static_deflection" in line and "25 %" in line for line in broken)
    assert not any("max_tilt" in line for line in broken)
