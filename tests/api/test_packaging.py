"""Packaging: the wheel carries the shipped catalogues and runs from a fresh environment.

The wheel test builds ``pip wheel`` from a copy of the source tree, installs it with
``--no-deps`` into a new venv that sees the test environment's packages (numpy, typer, ...)
but not the source tree, and runs ``mountopt catalog list`` and ``mountopt analyze`` on a
problem that names ``ES 3x50`` from the shipped catalogue ``"es"``, without a path.
Marked ``wheel`` (about 30 s): ``pytest -m "not wheel"`` skips it.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import mountopt
from mountopt.model.shipped import shipped_catalog_dir

from .conftest import ROOT, cli_json

REPO = Path(__file__).resolve().parents[2]

SMALL_PROBLEM = """\
name = "Block on four ES 3x50, shipped catalogue by name"
catalogs = ["es"]

[[bodies]]
name = "block"
box = { size = [1.2, 0.6, 0.8], center = [0.0, 0.3, 0.0] }
density = 7800.0

[[mounts]]
name = "A"
body = "block"
at = [-0.5, 0.0, -0.3]
type = "ES 3x50"

[[mounts]]
name = "B"
body = "block"
at = [0.5, 0.0, -0.3]
type = "ES 3x50"

[[mounts]]
name = "C"
body = "block"
at = [0.5, 0.0, 0.3]
type = "ES 3x50"

[[mounts]]
name = "D"
body = "block"
at = [-0.5, 0.0, 0.3]
type = "ES 3x50"

[analysis]
points = 51

[[excitations]]
name = "vertical force"
body = "block"
at = [0.2, 0.6, 0.0]
direction = [0.0, 1.0, 0.0]
amplitude = 100.0

[operation]
speed_range = [20.0, 40.0]
"""


def test_every_package_of_the_source_tree_is_listed_in_pyproject():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "mountopt").rglob("__init__.py")
    }
    assert set(config["packages"]) == found | {"mountopt.catalogs"}
    assert config["package-dir"] == {"mountopt.catalogs": "catalogs"}
    assert config["package-data"] == {"mountopt.catalogs": ["*.toml"]}


def test_the_source_tree_reads_the_top_level_catalogs_folder():
    assert shipped_catalog_dir() == ROOT / "catalogs"
    assert set(mountopt.shipped_catalogs()) == {p.stem for p in (ROOT / "catalogs").glob("*.toml")}


def _copy_source(to: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for name in ("mountopt", "catalogs"):
        shutil.copytree(ROOT / name, to / name, ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, to / name)


def _run(*args: str | Path, cwd: Path, env: dict[str, str]) -> str:
    done = subprocess.run(
        [str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, f"{args}: {done.stdout}\n{done.stderr}"
    return done.stdout


@pytest.mark.wheel
def test_the_wheel_carries_the_catalogues_and_runs(tmp_path):
    source, dist, venv, work = (tmp_path / n for n in ("src", "dist", "venv", "work"))
    source.mkdir()
    work.mkdir()
    _copy_source(source)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    _run(
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "--no-build-isolation",
        "--no-deps",
        "--no-index",
        "-q",
        "-w",
        dist,
        source,
        cwd=tmp_path,
        env=env,
    )
    (wheel,) = dist.glob("mountopt-*.whl")
    # A venv made from the test venv sees the *base* interpreter's packages with
    # --system-site-packages, not the test venv's; a .pth line adds the latter (its own .pth
    # files, such as an editable install of mountopt, are not processed from there).
    _run(
        sys.executable,
        "-m",
        "venv",
        "--without-pip",
        "--system-site-packages",
        venv,
        cwd=tmp_path,
        env=env,
    )
    python = venv / "bin" / "python"
    purelib = _run(
        python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))", cwd=work, env=env
    ).strip()
    Path(purelib, "_test_environment.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    _run(
        sys.executable,
        "-m",
        "pip",
        "--python",
        python,
        "install",
        "--no-deps",
        "--no-index",
        "-q",
        wheel,
        cwd=tmp_path,
        env=env,
    )

    where = _run(python, "-c", "import mountopt; print(mountopt.__file__)", cwd=work, env=env)
    assert Path(where.strip()).is_relative_to(venv)  # the installed copy, not the source tree
    installed = _run(
        python, "-c", "import mountopt; print(list(mountopt.shipped_catalogs()))", cwd=work, env=env
    )
    # every catalogue of the source tree's catalogs/ folder, and nothing else
    shipped = sorted(path.stem for path in (REPO / "catalogs").glob("*.toml"))
    assert json.loads(installed.replace("'", '"')) == shipped

    mountopt_cli = venv / "bin" / "mountopt"
    listed = json.loads(_run(mountopt_cli, "catalog", "list", "--json", cwd=work, env=env))
    here = cli_json("catalog", "list")
    for t in listed:  # read from the installed package data
        assert Path(t.pop("catalog_file")).parent == Path(purelib) / "mountopt" / "catalogs"
    for t in here:
        assert Path(t.pop("catalog_file")).parent == ROOT / "catalogs"
    assert listed == here  # otherwise the same types as the source tree's
    assert "ES 3x50" in [t["name"] for t in listed]

    problem = work / "block.toml"
    problem.write_text(SMALL_PROBLEM)
    analysed = json.loads(_run(mountopt_cli, "analyze", problem, "--json", cwd=work, env=env))
    expected = mountopt.analyze(mountopt.load_problem(problem)).to_dict()
    assert analysed == expected
    assert analysed["mounts"][0]["type"] == "ES 3x50"
