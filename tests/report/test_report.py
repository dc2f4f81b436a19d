"""`mountopt report`: headless figures, the HTML page and the Markdown tables."""

from __future__ import annotations

import io
import re
import subprocess
import sys

import numpy as np
import pytest

from mountopt.report.document import build_report, parse_formats
from mountopt.report.units import DisplayUnits, parse_units

from .conftest import LATHE_3DOF, LATHE_SELECT, ROOT


@pytest.fixture(scope="module")
def lathe_report(lathe, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return out, build_report(lathe, out)


def test_every_figure_is_written_in_both_formats(lathe_report):
    out, output = lathe_report
    assert {"bode", "spectra", "force-ratio", "frequencies", "mode-1"} <= set(output.figures)
    for name in output.figures:
        assert (out / f"{name}.svg").stat().st_size > 5_000
        assert (out / f"{name}.png").stat().st_size > 5_000
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_png_figures_are_not_blank(lathe_report):
    from matplotlib.image import imread

    out, output = lathe_report
    for name in output.figures:
        image = imread(io.BytesIO((out / f"{name}.png").read_bytes()), format="png")
        assert image.shape[0] > 200 and image.shape[1] > 400
        assert image[..., :3].std() > 0.02, name


def test_svg_figures_hold_drawn_paths(lathe_report):
    out, output = lathe_report
    for name in output.figures:
        svg = (out / f"{name}.svg").read_text()
        assert svg.count("<path") > 10, name


def test_suspension_modes_only(lathe_report):
    # the 3-DOF lathe has one suspension mode (5.5 Hz); the others strain the stiff joints
    _, output = lathe_report
    assert [f for f in output.figures if f.startswith("mode-")] == ["mode-1"]


def test_html_is_self_contained_and_references_every_figure(lathe_report):
    out, output = lathe_report
    page = (out / "report.html").read_text()
    for name in output.figures:
        assert f'id="fig-{name}"' in page
        assert f'href="{name}.svg"' in page and f'href="{name}.png"' in page
    assert page.count("<svg") == len(output.figures)  # figures inline
    assert "<?xml" not in page
    for title in ("Undamped modes", "Mounts: static state under gravity", "Summary", "Peak y"):
        assert title in page
    assert re.search(r"<td[^>]*>isolated</td>", page)


def test_markdown_has_the_tables_and_links_every_figure(lathe_report):
    out, output = lathe_report
    page = (out / "report.md").read_text()
    assert "| mount | type | load [N] | compression [mm]" in page
    assert "| # | f [Hz] |" in page
    assert "|---:|" in page
    for name in output.figures:
        assert f"({name}.svg)" in page


def test_report_with_solve_shows_both_designs(run, tmp_path):
    done = run("report", LATHE_SELECT, "--out", tmp_path, "--solve", "--formats", "html")
    assert done.exit_code == 0, done.output
    page = (tmp_path / "report.html").read_text()
    assert 'class="columns"' in page
    assert "<h3>as written</h3>" in page and "<h3>optimised</h3>" in page
    assert "Optimisation (mountopt solve)" in page
    assert 'id="fig-optimised-mode-1"' in page
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]
    assert "optimisation: optimal" in done.stdout


def test_problem_without_excitations_or_speeds(run, tmp_path):
    text = LATHE_3DOF.read_text()
    start, end = text.index("[[excitations]]"), text.index("[design]")
    catalogs = str(ROOT / "catalogs")
    problem = tmp_path / "quiet.toml"
    problem.write_text((text[:start] + text[end:]).replace("../catalogs", catalogs))
    done = run("report", problem, "--out", tmp_path / "r", "--formats", "html")
    assert done.exit_code == 0, done.output
    page = (tmp_path / "r" / "report.html").read_text()
    assert 'id="fig-mode-1"' in page and 'id="fig-frequencies"' in page
    assert "bode" not in page and "no speed range, no verdict" in page


def test_units_option_changes_the_tables(run, tmp_path):
    done = run("report", LATHE_3DOF, "--out", tmp_path, "--units", "um", "--formats", "md")
    assert done.exit_code == 0, done.output
    page = (tmp_path / "report.md").read_text()
    assert "compression [µm]" in page and "k_y [N/µm]" in page
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--units", "furlong", "error: --units: unknown length unit 'furlong'"),
        ("--formats", "pdf", "error: --formats: unknown format pdf"),
    ],
)
def test_bad_options_exit_2(run, tmp_path, option, value, message):
    done = run("report", LATHE_3DOF, "--out", tmp_path / "r", option, value)
    assert done.exit_code == 2
    assert done.stderr.startswith(message) and done.stderr.count("\n") == 1
    assert done.stdout == ""
    assert not (tmp_path / "r").exists()


def test_bad_problem_file_exits_2_and_writes_nothing(run, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[bodies]]\nname = "b"\nmass = -1.0\n')
    done = run("report", bad, "--out", tmp_path / "r")
    assert done.exit_code == 2
    assert done.stderr.startswith(f"error: {bad}: ")
    assert not (tmp_path / "r").exists()


def test_import_mountopt_does_not_import_matplotlib():
    code = "import sys, mountopt, mountopt.cli.report; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.stdout.strip() == "False", done.stderr


def test_parse_units_and_formats():
    assert parse_units("si") == DisplayUnits("m")
    assert parse_units("µm").length_label == "µm"
    assert parse_units(None).length == "mm"
    assert parse_formats("png, HTML") == ("png", "html")
    with pytest.raises(ValueError, match=r"unknown format \(none given\); choose from svg"):
        parse_formats(",")
    assert np.isclose(DisplayUnits("mm").stiffness_value(1.5e6), 1500.0)
