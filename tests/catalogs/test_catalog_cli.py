"""`mountopt catalog list` and `mountopt catalog show` through the command line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ES = ROOT / "catalogs" / "es.toml"
HARDNESS = ROOT / "catalogs" / "es-hardness.toml"
BAD = ROOT / "tests" / "model" / "bad_catalogs"
FIELDS = {
    "name",
    "stiffness",
    "damping",
    "loss_factor",
    "rotational_stiffness",
    "rotational_damping",
    "rotational_loss_factor",
    "load_range",
    "force_deflection",
    "frequency_table",
    "dynamic_ratio",
    "shore_a",
    "price",
    "source",
    "family",
    "catalog_file",
    "parallel_of",
}


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path}  # the package is imported from the repository
    return subprocess.run(
        [sys.executable, "-m", "mountopt.cli", "catalog", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
    )


def assert_bad_input(done: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert done.stdout == ""
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    for fragment in fragments:
        assert fragment in lines[0]


def test_list_default_reads_every_shipped_catalogue(tmp_path: Path) -> None:
    done = run("list", cwd=tmp_path)  # found next to the package, whatever the cwd
    assert done.returncode == 0, done.stderr
    names = ("ES 1x50", "ES 2x50", "ES 3x50", "ES 4x50", "ES 1x50 / 40 ShA", "ES 3x50 / 70 ShA")
    for name in names:
        assert name in done.stdout
    assert "kN/mm" in done.stdout and "3 × ES 1x50" in done.stdout
    assert "0.8 / 1.5 / 1" in done.stdout  # ES 3x50 in kN/mm


def test_list_given_files_only() -> None:
    done = run("list", str(ES))
    assert done.returncode == 0, done.stderr
    assert "ES 3x50" in done.stdout and "ShA" not in done.stdout


def test_list_json_is_one_document_in_si_units() -> None:
    done = run("list", "--json")
    assert done.returncode == 0, done.stderr
    types = json.loads(done.stdout)
    assert isinstance(types, list)
    assert len([t for t in types if t["family"] == "ES"]) == 10  # and EM: the genset example's
    assert all(set(t) == FIELDS for t in types)
    es3 = next(t for t in types if t["name"] == "ES 3x50")
    assert es3["stiffness"] == pytest.approx([8e5, 1.5e6, 1e6], rel=1e-12)
    assert es3["damping"] == pytest.approx([1500.0, 4000.0, 1500.0], rel=1e-12)
    assert es3["parallel_of"] == {"type": "ES 1x50", "count": 3}
    assert es3["family"] == "ES" and Path(es3["catalog_file"]).name == "es.toml"
    es1 = next(t for t in types if t["name"] == "ES 1x50")
    assert es1["parallel_of"] is None and es1["price"] is None
    assert len(es1["force_deflection"]) == 10 and es1["force_deflection"][0] == [0.0, 0.0]


def test_list_catalog_option_and_argument_combine() -> None:
    done = run("list", str(ES), "--catalog", str(HARDNESS), "--json")
    assert done.returncode == 0, done.stderr
    assert len(json.loads(done.stdout)) == 10
    done = run("list", "--catalog", str(ES), "--json")
    assert [t["name"] for t in json.loads(done.stdout)] == [
        "ES 1x50",
        "ES 2x50",
        "ES 3x50",
        "ES 4x50",
    ]


def test_show_prints_everything() -> None:
    done = run("show", "ES 3x50")
    assert done.returncode == 0, done.stderr
    out = " ".join(done.stdout.split())  # the source may wrap
    assert "3 × ES 1x50" in out
    assert "derived there, not given by the paper." in out  # the end of the full source
    assert "17576.7" in out  # load range and last-but-one curve point, N
    assert "23691.7" in out  # last curve point, N
    assert "deflection [mm]" in out and "force [kN]" in out


def test_show_json() -> None:
    done = run("show", "ES 1x50 / 60 ShA", "--json")
    assert done.returncode == 0, done.stderr
    t = json.loads(done.stdout)
    assert set(t) == FIELDS
    assert t["name"] == "ES 1x50 / 60 ShA" and t["shore_a"] == 60.0
    assert Path(t["catalog_file"]).name == "es-hardness.toml"
    assert "Gent" in t["source"]


def test_show_with_catalog_option() -> None:
    done = run("show", "ES 4x50", "--catalog", str(ES), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["parallel_of"] == {"type": "ES 1x50", "count": 4}
    assert_bad_input(run("show", "ES 1x50 / 40 ShA", "--catalog", str(ES)), "did you mean")


def test_show_unknown_type_exits_2_with_suggestion() -> None:
    assert_bad_input(
        run("show", "ES 3x5"), "unknown mount type 'ES 3x5'", "did you mean", "'ES 3x50'"
    )
    assert_bad_input(run("show", "ES 3x5", "--json"), "did you mean")


@pytest.mark.parametrize(
    "name", ["malformed_toml.toml", "damping_and_loss_factor.toml", "parallel_unknown_type.toml"]
)
def test_bad_catalogue_exits_2(name: str) -> None:
    path = BAD / name
    assert_bad_input(run("list", str(path)), str(path))
    assert_bad_input(run("list", str(path), "--json"), str(path))
    assert_bad_input(run("show", "ES 3x50", "--catalog", str(path)), str(path))


def test_missing_catalogue_exits_2(tmp_path: Path) -> None:
    missing = tmp_path / "nope.toml"
    assert_bad_input(run("list", str(missing)), "file not found")
