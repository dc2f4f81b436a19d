"""Shared fixtures: the lathe, synthetic measurements from a perturbed model, the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

import mountopt
from mountopt.analysis import build_study
from mountopt.cli.report import calibrate, compare, report
from mountopt.measured import MeasuredFRF, ModelFRF, scaled_study

ROOT = Path(__file__).resolve().parents[2]
LATHE_3DOF = ROOT / "problems" / "lathe-3dof.toml"
LATHE_SELECT = ROOT / "problems" / "lathe-select.toml"
LATHE_MEASURED = ROOT / "problems" / "lathe-measured.csv"

#: The perturbation the synthetic "measurement" is made with.
STIFFNESS_FACTOR = 1.1
DAMPING_FACTOR = 0.8


@pytest.fixture(scope="session")
def lathe():
    return mountopt.load_problem(LATHE_3DOF)


@pytest.fixture(scope="session")
def lathe_study(lathe):
    return build_study(lathe)


@pytest.fixture(scope="session")
def perturbed_frfs(lathe_study) -> list[MeasuredFRF]:
    """Vertical receptance at every mount of the lathe with stiffness ×1.1, damping ×0.8.

    Computed by the kernel (direct solve) on the problem's grid, 0–50 Hz in 0.1 Hz steps.
    """
    names = [m.name for m in lathe_study.mounts]
    perturbed = scaled_study(
        lathe_study,
        {n: STIFFNESS_FACTOR for n in names},
        {n: DAMPING_FACTOR for n in names},
    )
    model = ModelFRF(perturbed)
    freq = lathe_study.frequency_hz
    u = model.displacement(freq)[:, :, 1] / model.excitation.amplitude
    return [
        MeasuredFRF(n, "y", freq, np.abs(u[:, k]), np.angle(u[:, k], deg=True), "receptance", "m/N")
        for k, n in enumerate(names)
    ]


@pytest.fixture(scope="session")
def app() -> typer.Typer:
    """A local app with the three commands, as mountopt.cli registers them."""
    application = typer.Typer()
    application.command()(report)
    application.command()(compare)
    application.command()(calibrate)
    return application


@pytest.fixture()
def run(app):
    runner = CliRunner()

    def invoke(*args: str):
        return runner.invoke(app, [str(a) for a in args])

    return invoke
