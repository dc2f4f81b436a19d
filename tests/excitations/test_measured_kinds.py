"""Measured-data comparisons name the excitation kinds they do not read.

A measured FRF is the response to a force of constant amplitude at one point (shaker or
hammer), read at every frequency; an unbalance, a torque, an amplitude over speed or another
order acts at a frequency set by the running speed. ``compare`` and ``calibrate`` pick the
force; on a problem without one they name what it has instead of saying it has none.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountopt.analysis import build_study
from mountopt.cli.app import app
from mountopt.measured.model import select_excitation

from .machines import sdof

ROOT = Path(__file__).resolve().parents[2]
FORCE = {
    "name": "shaker",
    "body": "b",
    "at": [0.0, 0.5, 0.0],
    "direction": [0, 1, 0],
    "amplitude": 50.0,
}
UNBALANCE = {
    "name": "rotor",
    "kind": "unbalance",
    "body": "b",
    "at": [0.0, 0.5, 0.0],
    "axis": [1.0, 0.0, 0.0],
    "mass_radius": 1e-3,
}
TORQUE = {
    "name": "firing",
    "kind": "torque",
    "body": "b",
    "at": [0.0, 0.5, 0.0],
    "axis": [1.0, 0.0, 0.0],
    "amplitude": 20.0,
    "order": 3,
}
OPERATION = {"speed_range": [5.0, 15.0]}


def test_only_an_unbalance_is_named_not_called_missing():
    study = build_study(sdof([UNBALANCE], OPERATION))
    with pytest.raises(ValueError) as info:
        select_excitation(study)
    message = str(info.value)
    assert "'rotor' (unbalance)" in message and "no [[excitations]]" not in message
    assert 'kind "force"' in message and "constant amplitude" in message


def test_every_kind_and_order_is_described():
    study = build_study(sdof([UNBALANCE, TORQUE], {"speed_range": [5.0, 15.0]}))
    with pytest.raises(ValueError, match=r"'firing' \(torque, order 3\)"):
        select_excitation(study)


def test_the_force_is_chosen_beside_other_kinds():
    study = build_study(sdof([UNBALANCE, FORCE], OPERATION))
    assert select_excitation(study).name == "shaker"  # the first force, not the first entry
    assert select_excitation(study, "shaker").name == "shaker"
    with pytest.raises(ValueError, match=r"'rotor' \(unbalance\) is not a force of constant"):
        select_excitation(study, "rotor")
    with pytest.raises(ValueError, match=r"no excitation 'wind'.*'rotor', 'shaker'"):
        select_excitation(study, "wind")


def test_compare_on_an_unbalance_only_problem_exits_2_naming_it(tmp_path):
    text = (ROOT / "problems" / "lathe-3dof.toml").read_text()
    start = text.index("[[excitations]]")
    end = text.index("[operation]")
    unbalance = (
        '[[excitations]]\nname = "spindle"\nkind = "unbalance"\nbody = "carriage"\n'
        "at = [0.2, 0.9, 0.0]\naxis = [1.0, 0.0, 0.0]\nmass_radius = 0.002\n\n"
    )
    problem = tmp_path / "spindle.toml"
    problem.write_text(
        (text[:start] + unbalance + text[end:]).replace("../catalogs", str(ROOT / "catalogs"))
    )
    measured = ROOT / "problems" / "lathe-measured.csv"
    done = CliRunner().invoke(app, ["compare", str(problem), "--measured", str(measured)])
    assert done.exit_code == 2, done.output
    assert done.stderr.startswith(f"error: {problem}: excitations: the problem's excitations")
    assert "'spindle' (unbalance)" in done.stderr and done.stderr.count("\n") == 1
