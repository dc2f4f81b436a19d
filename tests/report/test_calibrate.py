"""`calibrate`: bounded least squares on mount stiffness and damping factors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.measured import (
    calibrate,
    read_csv,
    read_measured,
    read_uff58,
    write_frf_csv,
    write_uff58,
)

from .conftest import DAMPING_FACTOR, LATHE_3DOF, LATHE_MEASURED, STIFFNESS_FACTOR
from .peaks_reference import true_vertical_peaks


@pytest.fixture(scope="module")
def synthetic_files(tmp_path_factory, perturbed_frfs):
    directory = tmp_path_factory.mktemp("measured")
    uff = write_uff58(directory / "lathe.uff", perturbed_frfs, "stiffness x1.1, damping x0.8")
    csv = write_frf_csv(directory / "lathe.csv", perturbed_frfs, "stiffness x1.1, damping x0.8")
    return uff, csv


@pytest.mark.parametrize("kind", ["uff", "csv"])
def test_peaks_recover_the_perturbation_within_1_percent(lathe, synthetic_files, kind):
    path = synthetic_files[0] if kind == "uff" else synthetic_files[1]
    data = read_uff58(path) if kind == "uff" else read_csv(path)
    fit = calibrate(lathe, data)
    assert fit.success and fit.fit == "peaks" and fit.per == "type"
    stiffness, damping = fit.parameters
    assert stiffness.kind == "stiffness" and stiffness.group == "ES 3x50"
    assert stiffness.mounts == ("M1", "M2", "M3", "M4")
    assert stiffness.value == pytest.approx(STIFFNESS_FACTOR, rel=0.01)
    assert damping.value == pytest.approx(DAMPING_FACTOR, rel=0.01)
    assert stiffness.calibrated == pytest.approx(stiffness.value * 1.5e6)
    assert fit.residual_rms < 1e-3 < fit.initial_rms
    assert fit.degrees_of_freedom == 8 - 2
    assert stiffness.std_error is not None and stiffness.std_error < 1e-3
    assert stiffness.ci95[0] < stiffness.value < stiffness.ci95[1]
    assert fit.after.max_abs_deviation < 1e-3 < fit.before.max_abs_deviation
    assert fit.scale("damping", "M3") == damping.value


def test_curves_recover_the_perturbation_exactly(lathe, synthetic_files):
    fit = calibrate(lathe, read_measured(synthetic_files[0]), fit="curves")
    values = [p.value for p in fit.parameters]
    np.testing.assert_allclose(values, [STIFFNESS_FACTOR, DAMPING_FACTOR], rtol=1e-6)
    assert fit.residual_rms < 1e-8


def test_table_1_calibration_reports_confidence(lathe):
    fit = calibrate(lathe, read_measured(LATHE_MEASURED))
    assert fit.degrees_of_freedom == 6 and fit.variance > 0
    for p in fit.parameters:
        assert 0.8 < p.value < 1.25  # the paper's lathe is within its 2–13 % of the model
        assert 0.0 < p.std_error < 0.2
        assert p.ci95[0] < p.value < p.ci95[1]
    cov = np.array(fit.covariance)
    assert cov.shape == (2, 2) and np.allclose(cov, cov.T)
    assert np.allclose(np.diag(fit.correlation), 1.0)
    assert fit.residual_rms <= fit.initial_rms


def test_only_stiffness_from_frequencies(lathe, tmp_path):
    path = tmp_path / "freq.csv"
    path.write_text("mount,peak frequency [Hz]\nM1,5.3\nM2,5.25\nM3,6\nM4,5.6\n")
    fit = calibrate(lathe, read_measured(path), parameters=("stiffness",))
    assert len(fit.parameters) == 1
    # f ∝ √k: the mean measured frequency over the model's, squared. The model's (5.49 Hz)
    # is derived here: the peak of the vertical displacement at each mount by direct solve.
    computed = np.mean(list(true_vertical_peaks(build_study(lathe)).values()))
    measured = np.mean([5.3, 5.25, 6.0, 5.6])  # the file written above (Table 1)
    assert fit.parameters[0].value == pytest.approx((measured / computed) ** 2, rel=0.02)
    with_damping = calibrate(lathe, read_measured(path))
    assert any("damping factor of ES 3x50 is poorly determined" in w for w in with_damping.warnings)


def test_bad_options(lathe):
    data = read_measured(LATHE_MEASURED)
    with pytest.raises(ValueError, match="peaks only"):
        calibrate(lathe, data, fit="curves")
    with pytest.raises(ValueError, match="bounds"):
        calibrate(lathe, data, bounds=(1.5, 2.0))
    with pytest.raises(ValueError, match="parameters"):
        calibrate(lathe, data, parameters=("mass",))


def test_cli_calibrate(run):
    done = run("calibrate", LATHE_3DOF, "--measured", LATHE_MEASURED)
    assert done.exit_code == 0, done.output
    for text in ("stiffness", "damping", "95 % interval", "N/mm", "After calibration"):
        assert text in done.stdout
    done = run("calibrate", LATHE_3DOF, "--measured", LATHE_MEASURED, "--json")
    document = json.loads(done.stdout)
    assert [p["kind"] for p in document["parameters"]] == ["stiffness", "damping"]
    assert len(document["after"]["rows"]) == 8


def test_cli_calibrate_bad_input(run):
    done = run("calibrate", LATHE_3DOF, "--measured", LATHE_MEASURED, "--fit", "curves")
    assert done.exit_code == 2
    assert done.stderr.startswith(f"error: {LATHE_MEASURED}: fit='curves' needs measured FRFs")
    done = run("calibrate", LATHE_3DOF, "--measured", LATHE_MEASURED, "--per", "body")
    assert done.exit_code == 2 and done.stderr.startswith("error: --per:")
