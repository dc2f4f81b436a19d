"""Plausibility: a body connected to nothing is refused; implausible values are warned about."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

import mountopt
from mountopt.cli import app
from mountopt.model import InputError
from mountopt.model.loading import load_problem_dict

ROOT = Path(__file__).resolve().parents[2]
INERTIA = [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 45.0]]


def _frame(**design) -> dict:
    """A 1.6 m × 0.25 m × 0.8 m frame (box) on four mounts at its underside corners."""
    mounts = [
        {"name": f"M{i + 1}", "body": "frame", "at": [x, 0.0, z], "stiffness": [2e5, 5e5, 2e5]}
        for i, (x, z) in enumerate([(-0.7, -0.35), (-0.7, 0.35), (0.7, -0.35), (0.7, 0.35)])
    ]
    return {
        "name": "genset",
        "bodies": [
            {
                "name": "frame",
                "box": {"size": [1.6, 0.25, 0.8], "center": [0.0, 0.125, 0.0]},
                "density": 2000.0,
            }
        ],
        "mounts": mounts,
        "analysis": {"band": [0.5, 100.0], "points": 20},
        "operation": {"speed_range": [60.0, 70.0]},  # isolated: no verdict warning
        "design": design,
    }


def _warnings(data: dict) -> list[str]:
    return list(mountopt.analyze(load_problem_dict(data)).warnings)


def test_nothing_to_say_about_a_plausible_machine():
    assert _warnings(_frame()) == []


def test_mount_far_from_its_body_is_named():
    data = _frame()
    data["mounts"][2]["at"] = [10.0, 0.0, 0.35]  # 10 m from a 1.6 m box
    warnings = _warnings(data)
    assert any(
        "mount 'M3' at (10, 0, 0.35) m lies 9.2 m outside body 'frame'" in w for w in warnings
    )
    assert not any("mount 'M1'" in w for w in warnings)


def test_excitation_two_metres_above_the_frame_is_named():
    data = _frame()
    data["excitations"] = [
        {
            "name": "unbalance",
            "body": "frame",
            "at": [0.0, 2.25, 0.0],
            "direction": [0, 1, 0],
            "amplitude": 100.0,
        }
    ]
    warnings = _warnings(data)
    assert any("excitation 'unbalance'" in w and "2 m outside body 'frame'" in w for w in warnings)


def test_body_given_by_inertia_uses_the_implied_extent():
    data = _frame()
    data["bodies"] = [
        {"name": "frame", "mass": 800.0, "cog": [0.0, 0.125, 0.0], "inertia": INERTIA}
    ]
    assert _warnings(data) == []  # mounts 0.7 m from the CoG: inside the generous margin
    data["mounts"][0]["at"] = [-6.0, 0.0, -0.35]
    assert any("mount 'M1'" in w for w in _warnings(data))


def test_rpm_written_as_hz_warns_with_band_and_value():
    data = _frame()
    data["operation"]["speed_range"] = [1500.0, 1800.0]
    warnings = _warnings(data)
    assert any(
        "speed_range 1500–1800 Hz lies above the analysis band 0.5–100 Hz and above 1 kHz" in w
        and '"1500 rpm" (= 25 Hz)' in w
        for w in warnings
    )


def test_bare_length_limit_in_metres_warns():
    (warning,) = _warnings(_frame(max_static_deflection=12))
    assert "design.max_static_deflection = 12 m is implausibly large" in warning
    assert '"12000 mm"' in warning
    assert _warnings(_frame(max_static_deflection="12 mm")) == []


def test_body_connected_to_nothing_is_refused_naming_it():
    data = _frame()
    data["bodies"].append(
        {
            "name": "loose",
            "mass": 10.0,
            "cog": [0, 1, 0],
            "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        }
    )
    with pytest.raises(InputError) as err:
        load_problem_dict(data)
    assert err.value.field == "bodies[1]"
    assert "body 'loose' is connected to nothing" in str(err.value)


@pytest.mark.parametrize("command", ["analyze", "solve", "sweep", "report"])
def test_every_command_exits_2_naming_the_loose_body(command, tmp_path):
    import tomllib

    text = (ROOT / "problems" / "lathe-select.toml").read_text()
    text = text.replace('"../catalogs/', f'"{ROOT / "catalogs"}/')
    text += '\n[[bodies]]\nname = "loose"\nmass = 5.0\ncog = [0, 2, 0]\n'
    text += "inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
    tomllib.loads(text)
    path = tmp_path / "loose.toml"
    path.write_text(text)
    args = [command, str(path)]
    if command == "sweep":
        args += ["--out", str(tmp_path / "s.csv")]
    if command == "report":
        args += ["--out", str(tmp_path / "r")]
    done = CliRunner().invoke(app, args)
    assert done.exit_code == 2, done.output
    assert "body 'loose' is connected to nothing" in done.output
    assert "Traceback" not in done.output
    assert not (tmp_path / "r").exists() and not (tmp_path / "s.csv").exists()


def test_warnings_are_in_the_json():
    data = copy.deepcopy(_frame(max_static_deflection=12))
    result = mountopt.analyze(load_problem_dict(data))
    assert any("implausibly large" in w for w in json.loads(result.to_json())["warnings"])
