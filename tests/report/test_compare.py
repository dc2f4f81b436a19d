"""`compare`: measured against computed peaks in the layout of the paper's Table 1."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mountopt
from mountopt.measured import MeasuredData, MeasuredFRF, ModelFRF, compare, read_measured
from mountopt.report.units import DisplayUnits

from .conftest import LATHE_3DOF, LATHE_MEASURED
from .peaks_reference import true_vertical_peaks

TABLE_1_COLUMNS = [
    "value",
    "measuring point",
    "designation",
    "measured",
    "computed",
    "relative deviation [%]",
]


@pytest.fixture(scope="module")
def lathe_result(lathe):
    return mountopt.analyze(lathe)


def test_lathe_table_1_layout(lathe_result, lathe_study):
    table = compare(lathe_result, read_measured(LATHE_MEASURED))
    columns, rows = table.layout(DisplayUnits("mm"))
    assert columns == TABLE_1_COLUMNS
    assert len(rows) == 8  # 4 supports × (vertical movement, eigenfrequency), as in Table 1
    assert rows[0][0].startswith("peak vertical movement") and rows[0][0].endswith("[mm]")
    assert rows[4][0] == "eigenfrequency (peak) [Hz]"
    assert [r[0] for r in rows].count("") == 6
    assert [r[1] for r in rows] == ["1 (M1)", "2 (M2)", "3 (M3)", "4 (M4)"] * 2
    assert [r[3] for r in rows] == ["0.179", "0.159", "0.178", "0.188", "5.3", "5.25", "6", "5.6"]
    # computed: the model's peak vertical displacement and its frequency at each mount
    for row in table.block("amplitude"):
        response = lathe_result.responses[0]
        disp = np.array(next(m for m in response.mounts if m.name == row.mount).displacement_m["y"])
        assert row.computed == pytest.approx(disp.max(), rel=2e-3)
        assert row.deviation == pytest.approx((row.measured - row.computed) / row.computed)
    # computed frequency: the peak of the vertical displacement at each mount, derived here
    # by a second method (kernel direct solve, eq. 28 not used, maximised on a continuous
    # frequency by scipy) instead of the 5.49 Hz once written here. compare picks the peak on
    # the 0.1 Hz grid of the analysis and refines it by a parabola: within 5 mHz of the true
    # peak for a resonance about 1 Hz wide.
    peaks = true_vertical_peaks(lathe_study)
    for row in table.block("frequency"):
        assert row.computed == pytest.approx(peaks[row.mount], abs=5e-3)
        assert row.computed == pytest.approx(5.49, abs=0.02)  # the model's bounce, not 5.37
    # the largest deviation is the measured 6 Hz of support 3 against the computed peak, or
    # an amplitude row: recomputed from the rows' measured values and the independent peaks
    deviations = [
        abs(r.measured - peaks[r.mount]) / peaks[r.mount] for r in table.block("frequency")
    ]
    deviations += [abs(r.deviation) for r in table.block("amplitude")]
    assert table.max_abs_deviation == pytest.approx(max(deviations), rel=2e-3)


def test_unperturbed_synthetic_measurement_matches(lathe, lathe_study, lathe_result):
    model = ModelFRF(lathe_study)
    freq = np.linspace(2.0, 20.0, 181)
    u = model.displacement(freq)
    frfs = tuple(
        MeasuredFRF(m.name, "y", freq, np.abs(u[:, k, 1]), None, "displacement", "m")
        for k, m in enumerate(lathe_study.mounts)
    )
    table = compare(lathe_result, MeasuredData("synthetic", "csv-frf", frfs=frfs))
    assert table.max_abs_deviation < 2e-3


def test_per_newton_data_needs_the_force(lathe_result, perturbed_frfs):
    data = MeasuredData("x", "uff58", frfs=tuple(perturbed_frfs))
    with pytest.raises(ValueError, match="force_n"):
        compare(lathe_result, data)
    table = compare(lathe_result, data, force_n=100.0)
    # damping ×0.8 raises the peak more than stiffness ×1.1 lowers it
    assert all(r.deviation > 0.1 for r in table.block("amplitude"))
    assert all(r.deviation > 0.03 for r in table.block("frequency"))  # stiffness ×1.1


def test_cli_prints_table_1(run):
    done = run("compare", LATHE_3DOF, "--measured", LATHE_MEASURED)
    assert done.exit_code == 0, done.output
    for text in ("measuring point", "designation", "relative deviation [%]", "ymax,M1", "f0,M4"):
        assert text in done.stdout
    assert "0.179" in done.stdout and "5.25" in done.stdout


@pytest.fixture()
def drawn(monkeypatch):
    """The comparison figures the CLI draws, captured as it makes them (the files are
    rendered from these): the data tests below read their lines back."""
    import mountopt.report.plots as plots

    figures = []
    original = plots.comparison_figure

    def capture(*args, **kwargs):
        figures.append(original(*args, **kwargs))
        return figures[-1]

    monkeypatch.setattr(plots, "comparison_figure", capture)
    return figures


def _panels(figure) -> dict:
    return {ax.get_title(): ax for ax in figure.axes if ax.get_title().startswith("mount ")}


def _lines(ax) -> dict:
    return {line.get_label(): line for line in ax.get_lines()}


def test_cli_json_md_and_figure_hold_the_librarys_comparison(run, tmp_path, drawn, lathe_result):
    """``compare --json --out``: the JSON rows, the Markdown table and the figure's lines are
    the library's ``compare`` of the same files (equal: the same floats, formatted the same
    way; the figure's model curve is analyze's vertical displacement in mm to 1e-12)."""
    done = run("compare", LATHE_3DOF, "-m", LATHE_MEASURED, "--json", "--out", tmp_path)
    assert done.exit_code == 0, done.output
    document = json.loads(done.stdout)
    # the CLI passes the hammer's force, the lathe's excitation amplitude (100 N)
    table = compare(lathe_result, read_measured(LATHE_MEASURED), force_n=100.0)
    assert document == json.loads(table.to_json())
    assert document["excitation"] == "impact hammer" and document["force_n"] == 100.0
    columns, cells = table.layout(DisplayUnits("mm"))
    rows = [
        [cell.strip() for cell in line.strip().strip("|").split("|")]
        for line in (tmp_path / "comparison.md").read_text().splitlines()
        if line.startswith("|")
    ]
    assert rows[0] == columns and rows[2:] == cells  # header, rule, then the library's cells
    (figure,) = drawn
    panels = _panels(figure)
    response = {m.name: m for m in lathe_result.responses[0].mounts}
    amplitude = {r.mount: r.measured for r in table.block("amplitude")}
    peak_hz = {r.mount: r.measured for r in table.block("frequency")}
    assert sorted(panels) == [f"mount {n}, y" for n in sorted(amplitude)]
    for name in amplitude:
        lines = _lines(panels[f"mount {name}, y"])
        np.testing.assert_allclose(
            lines["model"].get_ydata(),
            1e3 * np.asarray(response[name].displacement_m["y"]),
            rtol=1e-12,
        )
        star = lines["measured peak"]
        assert star.get_xdata()[0] == peak_hz[name]
        assert star.get_ydata()[0] == pytest.approx(1e3 * amplitude[name], rel=1e-12)
    assert "<path" in (tmp_path / "comparison.svg").read_text()
    assert (tmp_path / "comparison.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_overlays_measured_frfs(run, tmp_path, perturbed_frfs, drawn, lathe_result):
    """Receptances (m/N) in a UFF: each panel's measured curve is the channel times the
    hammer's 100 N, in mm, on the channel's own frequencies. Frequencies to 1e-12; values to
    1e-10: the file keeps the real and imaginary parts as ASCII numbers of about 12 digits,
    and the magnitude read back differs by up to 5e-12 relative."""
    from mountopt.measured import write_uff58

    write_uff58(tmp_path / "m.uff", perturbed_frfs)
    done = run("compare", LATHE_3DOF, "-m", tmp_path / "m.uff", "--out", tmp_path / "out")
    assert done.exit_code == 0, done.output
    (figure,) = drawn
    panels = _panels(figure)
    assert len(panels) == len(perturbed_frfs)
    for frf in perturbed_frfs:
        lines = _lines(panels[f"mount {frf.channel}, y"])
        np.testing.assert_allclose(lines["measured"].get_xdata(), frf.frequency_hz, rtol=1e-12)
        np.testing.assert_allclose(
            lines["measured"].get_ydata(), 1e3 * 100.0 * frf.magnitude, rtol=1e-10
        )
    assert "<path" in (tmp_path / "out" / "comparison.svg").read_text()


@pytest.mark.parametrize(
    ("content", "suffix", "fragment"),
    [
        ("mount,peak frequency [Hz]\nM9,5\n", ".csv", "channel 'M9': no mount of that name"),
        ("frequency [Hz],M1.y magnitude [m]\n1,1\n", ".csv", "at least 3 rows"),
        ("mount,peak amplitude [mm]\nM1,abc\n", ".csv", "line 2, column 'peak amplitude [mm]'"),
        ("garbage\n", ".uff", "no dataset 58"),
    ],
)
def test_cli_bad_measured_file_exits_2(run, tmp_path, content, suffix, fragment):
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    for command in ("compare", "calibrate"):
        done = run(command, LATHE_3DOF, "--measured", path)
        assert done.exit_code == 2, done.output
        assert done.stdout == ""
        assert done.stderr.startswith(f"error: {path}: ") and fragment in done.stderr
        assert done.stderr.count("\n") == 1


def test_cli_problem_without_excitation_exits_2(run, tmp_path):
    text = LATHE_3DOF.read_text()
    start = text.index("[[excitations]]")
    end = text.index("[operation]")
    problem = tmp_path / "quiet.toml"
    problem.write_text(
        (text[:start] + text[end:]).replace("../catalogs", str(LATHE_3DOF.parents[1] / "catalogs"))
    )
    done = run("compare", problem, "--measured", LATHE_MEASURED)
    assert done.exit_code == 2
    assert done.stderr.startswith(f"error: {problem}: excitations: the problem has no")
    done = run("compare", LATHE_3DOF, "--measured", LATHE_MEASURED, "--excitation", "wind")
    assert done.exit_code == 2
    assert done.stderr.startswith("error: --excitation: no excitation 'wind'")
