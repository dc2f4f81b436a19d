"""The scripts in examples/ run end to end, and what they print and write is checked.

Each script is run as a user runs it (``python examples/NAME.py --out DIR``, in-process with
``runpy``); its summary file is checked against a second route: the CLI on an edited file,
the CLI's sweep file filtered by brute force, and a rigid-body model built here.
"""

from __future__ import annotations

import itertools
import json
import re
import runpy
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.linalg

import mountopt

from ..sweep.test_pareto import brute_force
from .conftest import LATHE, LATHE_SELECT, ROOT, cli_json, edited_copy, set_in_mount

EXAMPLES = ROOT / "examples"
PNG = b"\x89PNG\r\n\x1a\n"


def _run_example(name: str, out: Path, monkeypatch) -> None:
    monkeypatch.setattr(sys, "argv", [str(EXAMPLES / name), "--out", str(out)])
    runpy.run_path(str(EXAMPLES / name), run_name="__main__")


def _is_png(path: Path) -> bool:
    return path.read_bytes()[:8] == PNG and path.stat().st_size > 10_000


@pytest.fixture(scope="module")
def lathe_summary(tmp_path_factory) -> tuple[dict, str]:
    out = tmp_path_factory.mktemp("lathe-study")
    with pytest.MonkeyPatch.context() as mp:
        _run_example("lathe_study.py", out, mp)
    return json.loads((out / "summary.json").read_text()), str(out)


def test_lathe_study_analyses_equal_the_cli(lathe_summary, tmp_path):
    summary, _ = lathe_summary
    written = cli_json("analyze", LATHE_SELECT)
    assert summary["as_written"]["f1_hz"] == written["modes"][0]["frequency_hz"]
    assert summary["as_written"]["transmissibility"] == written["transmissibility"]
    edited_file = edited_copy(
        LATHE_SELECT,
        tmp_path,
        lambda t: set_in_mount(
            set_in_mount(t, "M1", "type", 'type = "ES 4x50"'), "M4", "type", 'type = "ES 4x50"'
        ),
    )
    edited = cli_json("analyze", edited_file)
    assert summary["edited"]["f1_hz"] == edited["modes"][0]["frequency_hz"]
    assert summary["edited"]["transmissibility"] == edited["transmissibility"]


def test_lathe_study_front_equals_brute_force_on_the_cli_sweep(lathe_summary, tmp_path):
    summary, _ = lathe_summary
    out = tmp_path / "sweep.csv"
    cli_json("sweep", LATHE_SELECT, "--out", out, "--quiet")
    table = pd.read_csv(out)
    feasible = table[table["feasible"]]
    assert (summary["designs"], summary["feasible"]) == (len(table), len(feasible))
    values = feasible[["transmissibility", "deflection_max_m"]].to_numpy(float)
    assert sorted(summary["front"]) == sorted(feasible["design"][brute_force(values)])


def test_lathe_study_tolerance_rows_and_the_chosen_design(lathe_summary):
    summary, _out = lathe_summary
    problem = mountopt.load_problem(LATHE_SELECT)
    table = mountopt.sweep(problem)
    front = table[table["design"].isin(summary["front"])]
    best3 = front.sort_values("transmissibility").head(3)["design"].tolist()
    study = summary["study"]
    assert [row["design"] for row in study] == best3
    assert all(0.0 <= row["feasible_share"] <= 1.0 for row in study)
    ranked = sorted(study, key=lambda r: (-r["feasible_share"], r["worst_objective"]))
    assert summary["chosen"]["design"] == ranked[0]["design"]
    chosen = table.set_index("design").loc[summary["chosen"]["design"]]
    assert summary["chosen"]["types"] == {m: chosen[m] for m in ("M1", "M2", "M3", "M4")}
    assert summary["chosen"]["transmissibility"] == pytest.approx(
        chosen["transmissibility"], rel=1e-9
    )  # analyze (numpy kernel) against the sweep's batched kernel
    assert _is_png(Path(summary["figure"]))


def _rigid_frequencies(problem: mountopt.Problem, result: mountopt.AnalysisResult) -> np.ndarray:
    """The six suspension frequencies of the lathe taken as ONE rigid body [Hz].

    Built here from the problem file's boxes (parallel-axis theorem) and the mounts'
    operating stiffness, C = Σ Gᵀ K G with G = [E | −[r]×]: independent of mountopt's
    assembly and eigen-solver.
    """
    data = tomllib.loads(LATHE.read_text())
    masses, centres, inertias = [], [], []
    for body in data["bodies"]:
        a = np.array(body["box"]["size"])
        m = body["density"] * a.prod()
        masses.append(m)
        centres.append(np.array(body["box"]["center"]))
        inertias.append(
            m / 12 * np.diag([a[1] ** 2 + a[2] ** 2, a[0] ** 2 + a[2] ** 2, a[0] ** 2 + a[1] ** 2])
        )
    mass = sum(masses)
    cog = sum(m * c for m, c in zip(masses, centres, strict=True)) / mass
    inertia = sum(
        i + m * ((c - cog) @ (c - cog) * np.eye(3) - np.outer(c - cog, c - cog))
        for m, c, i in zip(masses, centres, inertias, strict=True)
    )
    M = scipy.linalg.block_diag(mass * np.eye(3), inertia)
    C = np.zeros((6, 6))
    for mount, static in zip(problem.mounts, result.mounts, strict=True):
        r = np.array(mount.at) - cog
        cross = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        G = np.hstack([np.eye(3), -cross])
        C += G.T @ np.diag(static.operating_stiffness_n_per_m) @ G
        C[3:, 3:] += np.diag(problem.mount_type(mount).rotational_stiffness)
    return np.sqrt(scipy.linalg.eigh(C, M, eigvals_only=True)) / (2 * np.pi)


def test_rocking_study_against_a_rigid_body_model(tmp_path, monkeypatch):
    _run_example("rocking_vs_spacing.py", tmp_path, monkeypatch)
    document = json.loads((tmp_path / "rocking.json").read_text())
    rows = document["rows"]
    assert [r["half_spacing_m"] for r in rows] == pytest.approx(np.linspace(0.55, 1.0, 10))
    assert _is_png(Path(document["figure"]))
    frequencies = [r["frequency_hz"] for r in rows]
    assert all(b > a for a, b in itertools.pairwise(frequencies))  # wider: stiffer
    problem = mountopt.load_problem(LATHE)
    sys.path.insert(0, str(EXAMPLES))
    try:
        from rocking_vs_spacing import at_half_spacing
    finally:
        sys.path.remove(str(EXAMPLES))
    for row in rows[::3]:
        moved = at_half_spacing(problem, row["half_spacing_m"])
        result = mountopt.analyze(moved)
        assert result.modes[row["mode"] - 1].frequency_hz == row["frequency_hz"]
        rigid = _rigid_frequencies(moved, result)[row["mode"] - 1]
        # Rigid joints constrain the five-body model, so by Courant–Fischer no frequency can
        # fall; the joints (1e9 N/m) are ~1000 times the mounts: within 1e-3 (measured 3e-4).
        assert row["frequency_hz"] * (1 - 1e-12) <= rigid <= row["frequency_hz"] * (1 + 1e-3)


def test_the_code_of_docs_api_runs(tmp_path, monkeypatch):
    """Every ```python block of docs/api.md, in order, in one namespace (as a reader would)."""
    text = (ROOT / "docs" / "api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL)
    assert len(blocks) >= 8
    for name in ("problems", "catalogs"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "docs/api.md", "exec"), namespace)
    assert namespace["same"] == namespace["problem"]
    assert namespace["solution"].status == "optimal"
    assert _is_png(tmp_path / "force-ratio.png")
    assert namespace["with_mine"].mount("M2").type == "X1"
