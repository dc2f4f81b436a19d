"""Problems from Python: round trips and edits, each against the CLI on an edited TOML file.

The second route throughout is the command line reading a file: an edit made in Python must
give the JSON that ``mountopt analyze --json`` gives for the same edit written in the file,
and a bad edit the error the file gives.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt import Catalog, InputError, Problem

from .conftest import (
    LATHE,
    PROBLEMS,
    ROOT,
    cli_error,
    cli_json,
    edited_copy,
    set_in_mount,
    to_toml,
)

SHIPPED_PROBLEMS = sorted(PROBLEMS.glob("*.toml"))


def _analysis(problem: Problem) -> dict:
    return mountopt.analyze(problem).to_dict()


def _edited_lathe(tmp_path: Path, edit) -> Path:
    return edited_copy(LATHE, tmp_path, edit)


# --- round trip ------------------------------------------------------------------------


@pytest.mark.parametrize("path", SHIPPED_PROBLEMS, ids=lambda p: p.name)
def test_round_trip_gives_the_same_model_from_any_folder(path, tmp_path, monkeypatch):
    problem = mountopt.load_problem(path)
    data = problem.to_dict()
    monkeypatch.chdir(tmp_path)  # absolute paths in the data: the folder does not matter
    again = Problem.from_dict(data)
    assert again == problem
    assert again.to_dict() == data
    assert _analysis(again) == _analysis(problem)


@pytest.mark.parametrize("path", SHIPPED_PROBLEMS, ids=lambda p: p.name)
def test_to_dict_written_as_toml_gives_the_cli_the_same_result(path, tmp_path):
    problem = mountopt.load_problem(path)
    out = tmp_path / "written.toml"
    out.write_text(to_toml(problem.to_dict()))
    assert cli_json("analyze", out) == _analysis(problem)


def test_a_changed_model_is_not_equal(lathe):
    assert lathe.with_types({"M1": "ES 1x50"}) != lathe
    assert lathe.with_stiffness_scale({"M1": 1.0 + 1e-12}) != lathe
    assert lathe.with_stiffness_scale({"M1": 1.0}) == lathe


# --- edits against edited files --------------------------------------------------------


def test_with_types_equals_the_edited_file(lathe, tmp_path):
    edited = lathe.with_types({"M1": "ES 1x50", "M3": "ES 4x50"})
    file = _edited_lathe(
        tmp_path,
        lambda t: set_in_mount(
            set_in_mount(t, "M1", "type", 'type = "ES 1x50"'), "M3", "type", 'type = "ES 4x50"'
        ),
    )
    assert cli_json("analyze", file) == _analysis(edited)
    assert edited.mount("M1").type == "ES 1x50" and edited.mount("M2").type == "ES 3x50"
    assert edited.mount("M1").types == lathe.mount("M1").types  # the freedom is kept
    assert lathe.mount("M1").type == "ES 3x50"  # the original is untouched


def test_with_positions_equals_the_edited_file(lathe, tmp_path):
    edited = lathe.with_positions({"M2": (0.8, 0.0, -0.25)})
    file = _edited_lathe(tmp_path, lambda t: set_in_mount(t, "M2", "at", "at = [0.8, 0.0, -0.25]"))
    assert cli_json("analyze", file) == _analysis(edited)


def test_with_stiffness_scale_equals_the_edited_file(lathe, tmp_path):
    edited = lathe.with_stiffness_scale({"M4": 1.3})
    file = _edited_lathe(
        tmp_path, lambda t: set_in_mount(t, "M4", "stiffness_scale", "stiffness_scale = 1.3")
    )
    assert cli_json("analyze", file) == _analysis(edited)


def test_stiffness_scale_equals_explicit_stiffness_of_a_linear_mount():
    """Second route: a linear type scaled by s = explicit stiffness s·k with the same damping.

    The undamped modes must agree to round-off (1e-9 relative: the two routes multiply the
    same floats in a different order).
    """
    base = {
        "name": "box on four",
        "catalogs": [
            Catalog.from_dict(
                {
                    "family": "T",
                    "types": [
                        {
                            "name": "T1",
                            "stiffness": [2e5, 4e5, 3e5],
                            "damping": [300.0, 800.0, 300.0],
                            "rotational_stiffness": [50.0, 60.0, 70.0],
                            "source": "made up for this test",
                        }
                    ],
                }
            )
        ],
        "bodies": [
            {
                "name": "box",
                "mass": 400.0,
                "cog": [0.1, 0.5, 0.0],
                "inertia": [[60.0, 2.0, 0.0], [2.0, 80.0, 1.0], [0.0, 1.0, 70.0]],
            }
        ],
        "mounts": [
            {"name": f"M{i}", "body": "box", "at": at, "type": "T1"}
            for i, at in enumerate([[-0.5, 0, -0.4], [0.6, 0, -0.4], [0.6, 0, 0.4], [-0.5, 0, 0.4]])
        ],
    }
    factors = {"M0": 0.7, "M1": 1.0, "M2": 1.45, "M3": 2.0}
    scaled = Problem.from_dict(base).with_stiffness_scale(factors)
    explicit = dict(base, catalogs=[])
    explicit["mounts"] = [
        {
            "name": m["name"],
            "body": "box",
            "at": m["at"],
            "stiffness": [factors[m["name"]] * k for k in (2e5, 4e5, 3e5)],
            "damping": [300.0, 800.0, 300.0],
            "rotational_stiffness": [factors[m["name"]] * k for k in (50.0, 60.0, 70.0)],
        }
        for m in base["mounts"]
    ]
    a = mountopt.analyze(scaled)
    b = mountopt.analyze(Problem.from_dict(explicit))
    fa = np.array([m.frequency_hz for m in a.modes])
    fb = np.array([m.frequency_hz for m in b.modes])
    np.testing.assert_allclose(fa, fb, rtol=1e-9)
    unscaled = mountopt.analyze(Problem.from_dict(base))
    assert not np.allclose(fa, [m.frequency_hz for m in unscaled.modes], rtol=1e-3)


@pytest.mark.parametrize(
    ("edit", "mount", "key", "line"),
    [
        (lambda p: p.with_types({"M2": "ES 9x50"}), "M2", "type", 'type = "ES 9x50"'),
        (
            lambda p: p.with_positions({"M3": (0.9, float("nan"), 0.2)}),
            "M3",
            "at",
            "at = [0.9, nan, 0.2]",
        ),
        (lambda p: p.with_positions({"M3": (0.9, 0.0)}), "M3", "at", "at = [0.9, 0.0]"),
        (
            lambda p: p.with_stiffness_scale({"M1": 0.0}),
            "M1",
            "stiffness_scale",
            "stiffness_scale = 0.0",
        ),
        (
            lambda p: p.with_stiffness_scale({"M1": -2.0}),
            "M1",
            "stiffness_scale",
            "stiffness_scale = -2.0",
        ),
        (
            lambda p: p.with_stiffness_scale({"M1": float("inf")}),
            "M1",
            "stiffness_scale",
            "stiffness_scale = inf",
        ),
    ],
    ids=[
        "unknown-type",
        "nan-position",
        "short-position",
        "zero-scale",
        "negative-scale",
        "inf-scale",
    ],
)
def test_a_bad_edit_raises_the_error_of_the_edited_file(lathe, tmp_path, edit, mount, key, line):
    with pytest.raises(InputError) as info:
        edit(lathe)
    err = info.value
    assert err.file == str(LATHE)  # named as the problem the edit was made to
    file = _edited_lathe(tmp_path, lambda t: set_in_mount(t, mount, key, line))
    code, stderr = cli_error("analyze", file)
    assert code == 2
    assert stderr.strip() == f"error: {file}: {err.field}: {err.message}"
    with pytest.raises(InputError) as from_file:
        mountopt.load_problem(file)
    assert (from_file.value.field, from_file.value.message) == (err.field, err.message)


def test_an_unknown_mount_is_named(lathe):
    with pytest.raises(InputError) as info:
        lathe.with_types({"M7": "ES 1x50"})
    assert info.value.field == "mounts"
    assert "unknown mount 'M7'" in info.value.message and "'M1'" in info.value.message
    with pytest.raises(TypeError, match="mapping"):
        lathe.with_positions([("M1", (0, 0, 0))])


# --- catalogues: shipped names, objects, direct construction --------------------------


def test_shipped_catalogue_by_name_equals_the_file(lathe):
    data = lathe.to_dict()
    data["catalogs"] = ["es"]
    by_name = Problem.from_dict(data)
    assert by_name == lathe
    assert by_name.to_dict()["catalogs"] == ["es"]
    assert _analysis(by_name) == _analysis(lathe)
    assert set(mountopt.shipped_catalogs()) >= {"es", "es-hardness"}


def test_catalogue_objects_stand_in_the_list(lathe):
    data = lathe.to_dict()
    data["catalogs"] = [mountopt.load_catalog("es")]
    from_object = Problem.from_dict(data)
    assert from_object == lathe
    assert from_object.to_dict()["catalogs"] == data["catalogs"]
    assert _analysis(from_object) == _analysis(lathe)
    data["catalogs"] = ["es", mountopt.load_catalog(ROOT / "catalogs" / "es.toml")]
    with pytest.raises(InputError, match="duplicate mount type"):
        Problem.from_dict(data)


def test_a_catalogue_given_to_load_problem_dict_survives_an_edit(lathe):
    # load_problem_dict(data, catalog=...) binds further types; every edited copy
    # (with_types, with_positions, with_stiffness_scale) is rebuilt from to_dict() and must
    # keep them, or with_types fails with "lists no catalogues".
    from mountopt.model.loading import load_problem_dict

    data = lathe.to_dict()
    data["catalogs"] = []
    problem = load_problem_dict(data, catalog=mountopt.load_catalog("es"))
    assert problem == lathe
    mount = problem.mounts[0].name
    edited = problem.with_types({mount: "ES 2x50"})
    assert {m.name: m.type for m in edited.mounts}[mount] == "ES 2x50"
    assert edited.with_types({mount: problem.mounts[0].type}) == lathe
    assert _analysis(problem.with_stiffness_scale({mount: 1.0})) == _analysis(lathe)


def test_unknown_catalogue_name_is_a_missing_file(lathe):
    data = lathe.to_dict()
    data["catalogs"] = ["es", "acme"]
    with pytest.raises(InputError) as info:
        Problem.from_dict(data)
    assert (info.value.file, info.value.field) == ("<problem>", "catalogs[1]")
    assert "not found" in info.value.message


def test_relative_catalogue_paths_resolve_against_base_dir(lathe, tmp_path, monkeypatch):
    data = lathe.to_dict()
    data["catalogs"] = ["../catalogs/es.toml"]
    monkeypatch.chdir(tmp_path)
    assert Problem.from_dict(data, base_dir=PROBLEMS) == lathe
    with pytest.raises(InputError, match="not found"):
        Problem.from_dict(data)  # relative to the current folder: not there


def test_a_problem_built_directly_binds_its_catalogues(lathe, monkeypatch):
    data = lathe.to_dict()
    data["catalogs"] = ["catalogs/es.toml"]
    monkeypatch.chdir(ROOT)
    direct = Problem(**data)
    assert direct == lathe and len(direct.catalog) == len(lathe.catalog)
    assert _analysis(direct) == _analysis(lathe)
    with pytest.raises(InputError) as info:
        Problem(**{**data, "catalogs": ["nowhere.toml"]})
    assert (info.value.file, info.value.field) == ("<problem>", "catalogs[0]")
