"""The report's figures plot the analysis, and the CLI's JSON holds the library's values.

Checks of a figure's size or pixel variation pass for a figure of the wrong curve; these read
the line data back from the matplotlib figures and compare them with `mountopt.analyze`, and
the plotted magnitudes with a direct solve of the kernel (a second method, DESIGN §2).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.dynamics import assemble, response_direct

pytest.importorskip("matplotlib")

from mountopt.report.plots import ReportCase, bode_figure, force_ratio_figure
from mountopt.report.units import DisplayUnits

from .machines import machine

ROOT = Path(__file__).resolve().parents[2]
LATHE_3DOF = ROOT / "problems" / "lathe-3dof.toml"


@pytest.fixture(scope="module")
def case() -> ReportCase:
    problem = mountopt.load_problem(LATHE_3DOF)
    return ReportCase("as written", mountopt.analyze(problem))


def _lines(ax):
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 2]


def test_bode_magnitude_lines_are_the_vertical_displacement_in_mm(case):
    fig = bode_figure([case], DisplayUnits("mm"))
    magnitude, phase = fig.axes[0], fig.axes[1]
    response = case.result.responses[0]
    freq = np.asarray(response.frequency_hz)
    lines = _lines(magnitude)
    # a curve that coincides with an earlier one is labelled "M4 (= M1)" (report figures)
    labels = [line.get_label().split(" (= ")[0] for line in lines]
    assert labels == [m.name for m in response.mounts]
    for line, mount in zip(lines, response.mounts, strict=True):
        np.testing.assert_array_equal(line.get_xdata(), freq)
        expected = 1e3 * np.asarray(mount.displacement_m["y"])  # m → mm
        np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-12)
    for line, mount in zip(_lines(phase), response.mounts, strict=True):
        np.testing.assert_allclose(line.get_ydata(), mount.phase_deg["y"], rtol=1e-12)


def test_plotted_magnitude_equals_a_direct_solve():
    # second method: δ = Z(Ω)⁻¹ F by direct solve, u_y(P_s) = J(P_s) δ (eq. 30), on the
    # linear asymmetric machine (the lathe's mounts are nonlinear: analyze linearises them
    # about the static operating point first)
    problem = machine()
    case = ReportCase("as written", mountopt.analyze(problem))
    fig = bode_figure([case], DisplayUnits("mm"))
    model = case.study.model
    (excitation,) = case.study.excitations
    freq = np.asarray(case.result.responses[0].frequency_hz)
    delta = response_direct(
        assemble(model),
        model.point_load(excitation.body, excitation.point, excitation.force),
        2 * np.pi * freq,
    )
    for line, element in zip(_lines(fig.axes[0]), model.mounts, strict=True):
        row = model.point_jacobian(element.first_body, element.position)[model.vertical]
        direct_mm = 1e3 * np.abs(delta @ row)
        # modal sum vs direct solve agree to ~1e-10 on the lathe (tests/dynamics)
        np.testing.assert_allclose(line.get_ydata(), direct_mm, rtol=1e-8, atol=1e-12)


def test_force_ratio_lines_are_the_mount_and_total_ratios(case):
    fig = force_ratio_figure([case])
    response = case.result.responses[0]
    lines = _lines(fig.axes[0])
    assert len(lines) == len(response.mounts) + 1
    for line, mount in zip(lines[:-1], response.mounts, strict=True):
        np.testing.assert_allclose(line.get_ydata(), mount.force_ratio["y"], rtol=1e-12)
    np.testing.assert_allclose(lines[-1].get_ydata(), response.total_force_ratio, rtol=1e-12)


def _assert_same(a, b, path="$"):
    """Equal JSON documents, floats to 1e-12 relative (BLAS threads may reorder sums)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), path
        for key in a:
            _assert_same(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=1e-12, abs=1e-300), path
    else:
        assert a == b, path


def test_cli_json_values_equal_the_library_analysis():
    done = subprocess.run(
        [sys.executable, "-m", "mountopt.cli", "analyze", str(LATHE_3DOF), "--json"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    library = json.loads(mountopt.analyze(mountopt.load_problem(LATHE_3DOF)).to_json())
    _assert_same(library, json.loads(done.stdout))
