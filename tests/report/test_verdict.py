"""The report as a decision document: the verdict first, and figures tested for content.

Figure tests read the drawn artists back (line data, shaded spans, legend entries) and
compare them with the analysis they were drawn from, so a figure that drops a mount, draws
the band in the wrong place or the wrong curve fails.
"""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest

import mountopt
from mountopt.model.loading import load_problem_dict
from mountopt.report.document import build_report
from mountopt.report.figure_base import RUNNING_GID, WINDOW_GID
from mountopt.report.plots import KINDS, figure
from mountopt.report.verdict import build_verdict

from .conftest import LATHE_3DOF, ROOT

LATHE = ROOT / "problems" / "lathe.toml"
TRAM = ROOT / "problems" / "precision-machine-tram.toml"


@pytest.fixture(scope="module")
def lathe_result():
    return mountopt.analyze(mountopt.load_problem(LATHE))


@pytest.fixture(scope="module")
def lathe_page(tmp_path_factory):
    out = tmp_path_factory.mktemp("verdict")
    build_report(mountopt.load_problem(LATHE), out, formats=("html", "md"))
    return (out / "report.html").read_text(), (out / "report.md").read_text()


def _verdict(page: str) -> str:
    start = page.index('id="verdict"')
    return page[start : page.index("</section>", start)]


def test_verdict_comes_before_any_figure(lathe_page):
    page, _ = lathe_page
    at = page.index('id="verdict"')
    assert at < page.index("<figure") and at < page.index("<svg")
    assert at < page.index("<table")  # before the tables too: the first thing read


def test_verdict_names_every_offending_mode_and_a_verified_change(lathe_page, lathe_result):
    verdict = _verdict(lathe_page[0])
    assert "NOT isolated" in verdict
    iso = lathe_result.isolation
    assert f"{iso.window_hz[0]:.2f}–{iso.window_hz[1]:.2f} Hz" in verdict
    for f in iso.offending_hz:
        r = [m.frequency_hz for m in lathe_result.modes].index(f)
        mode = lathe_result.modes[r]
        assert f"mode {r + 1} at {f:.2f} Hz: dominant {mode.dominant}" in verdict
    assert re.search(r"Soften every mount to 0\.\d+ × its stiffness .* isolated", verdict)
    assert "strain energy mostly in M" in verdict
    assert "∂f/∂k" in verdict
    assert "## Verdict" in lathe_page[1] and "NOT isolated" in lathe_page[1]


def test_isolated_machine_says_so_first(tmp_path):
    build_report(mountopt.load_problem(LATHE_3DOF), tmp_path, formats=("html",))
    verdict = _verdict((tmp_path / "report.html").read_text())
    assert "Isolated: no natural frequency lies in the forbidden window" in verdict
    assert "What to change" not in verdict


def test_broken_design_check_in_the_verdict_and_the_page(tmp_path):
    data = tomllib.loads(LATHE_3DOF.read_text())
    data["design"]["max_static_deflection"] = "2 mm"
    problem = load_problem_dict(data, base_dir=LATHE_3DOF.parent)
    result = mountopt.analyze(problem)
    check = next(c for c in result.design_checks if c.constraint == "max_static_deflection")
    assert check.ok is False
    build_report(problem, tmp_path, formats=("html",))
    verdict = _verdict((tmp_path / "report.html").read_text())
    assert "Broken design checks" in verdict
    assert f"max_static_deflection: {1e3 * check.value:.4g} mm against at most 2 mm" in verdict
    # the ES mounts are nonlinear: 1/k scaling (× 6.38) is not enough; the verified factor
    # (test_advice_applied.py applies it) is what the verdict gives
    assert re.search(
        r"max_static_deflection: raise the stiffness of every mount by [\d.]+ % \(× [\d.]+,",
        verdict,
    )


def test_report_solve_on_an_infeasible_problem_gives_the_relaxations(tmp_path):
    from mountopt.optimize import solve

    data = tomllib.loads((ROOT / "problems" / "lathe-select.toml").read_text())
    data["design"]["max_static_deflection"] = "0.5 mm"
    problem = load_problem_dict(data, base_dir=ROOT / "problems")
    solution = solve(problem)
    assert solution.status == "infeasible"
    build_report(problem, tmp_path, solve=True, formats=("html",))
    verdict = _verdict((tmp_path / "report.html").read_text())
    assert "Optimisation" in verdict and "infeasible" in verdict
    for hint in solution.infeasibility.relax:
        assert f"relax: {hint}" in verdict


def _marks(ax):
    spans = [p for p in ax.patches if p.get_gid() == RUNNING_GID]
    edges = sorted(line.get_xdata()[0] for line in ax.lines if line.get_gid() == WINDOW_GID)
    return spans, edges


@pytest.mark.parametrize("kind", ["bode", "spectra", "force_ratio"])
def test_band_and_window_on_every_frequency_axis(lathe_result, kind):
    fig = figure(lathe_result, kind)
    lo, hi = lathe_result.study.speed_range_hz
    window = lathe_result.isolation.window_hz
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert axes
    for ax in axes:
        spans, edges = _marks(ax)
        assert len(spans) == 1
        assert spans[0].get_x() == pytest.approx(lo) and spans[0].get_width() == pytest.approx(
            hi - lo
        )
        assert edges == pytest.approx(list(window))


def test_floor_response_lines_are_the_analysis_and_the_band_is_drawn():
    result = mountopt.analyze(mountopt.load_problem(TRAM))
    fig = figure(result, "floor_response")
    floor = result.floor_responses[0]
    trans_ax, abs_ax = fig.axes[0], fig.axes[1]
    by_label = {line.get_label(): line for line in trans_ax.lines}
    for loc in floor.locations:
        line = next(v for k, v in by_label.items() if k.startswith(loc.name))
        np.testing.assert_allclose(line.get_ydata(), loc.transmissibility["total"], rtol=1e-12)
        np.testing.assert_allclose(line.get_xdata(), floor.frequency_hz, rtol=1e-12)
    floor_line = next(line for line in abs_ax.lines if line.get_label() == "floor")
    np.testing.assert_allclose(
        floor_line.get_ydata(), np.asarray(floor.floor_displacement_m, float) * 1e3, rtol=1e-12
    )
    if len(fig.axes) > 2:
        labels = [t.get_text() for t in fig.axes[2].get_legend().get_texts()]
        for pair in floor.relative_motions:
            assert any(label.startswith(pair.name) for label in labels)


def test_a_legend_entry_for_every_mount_and_coinciding_curves_named():
    result = mountopt.analyze(mountopt.load_problem(LATHE_3DOF))
    names = [m.name for m in result.mounts]
    fig = figure(result, "bode")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for name in names:
        assert any(label.split(" ")[0] == name for label in labels), name
    # the 3-DOF lathe is symmetric about x–y: M4 mirrors M1 and M3 mirrors M2
    assert "M4 (= M1)" in labels and "M3 (= M2)" in labels
    lines = [line for line in fig.axes[0].lines if line.get_label().split(" ")[0] in names]
    markers = {line.get_marker() for line in lines}
    assert len(markers) == len(names)  # each mount its own marker
    starts = {line.get_markevery()[0] for line in lines}
    assert len(starts) == len(names)  # staggered: coinciding curves show both markers
    vertical = result.vertical
    for k, m in enumerate(result.responses[0].mounts):
        np.testing.assert_allclose(
            lines[k].get_ydata(), np.asarray(m.displacement_m[vertical]) * 1e3, rtol=1e-12
        )


def test_coincidence_is_claimed_exactly_for_equal_curves(lathe_result):
    labels = [t.get_text() for t in figure(lathe_result, "bode").axes[0].get_legend().get_texts()]
    curves = {
        m.name: np.asarray(m.displacement_m[lathe_result.vertical])
        for m in lathe_result.responses[0].mounts
    }
    names = list(curves)
    claimed = {}
    for label in labels:
        match = re.fullmatch(r"(\S+) \(= (\S+)\)", label)
        if match:
            claimed[match.group(1)] = match.group(2)
    for i, a in enumerate(names):
        for b in names[:i]:
            scale = max(curves[a].max(), curves[b].max())
            equal = np.allclose(curves[a], curves[b], rtol=0, atol=1e-6 * scale)
            if equal and a not in claimed:
                pytest.fail(f"{a} coincides with {b} but the legend does not say so")
            if claimed.get(a) == b:
                assert equal


def test_mode_shape_true_proportions_inclined_mount_and_torque_roll_axis():
    data = tomllib.loads(LATHE.read_text())
    c, s = np.cos(0.4), np.sin(0.4)
    data["mounts"][0]["axes"] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]  # inclined in x–y
    data.setdefault("analysis", {})["torque_axis"] = [1.0, 0.0, 0.0]
    result = mountopt.analyze(load_problem_dict(data, base_dir=LATHE.parent))
    fig = figure(result, "modes", mode=0)
    front = fig.axes[0]
    assert front.get_aspect() == 1.0  # equal scales: the machine is not distorted
    position = np.asarray(data["mounts"][0]["at"], float)
    bases = [line for line in front.lines if line.get_marker() == "^"]
    base = np.array([bases[0].get_xdata()[0], bases[0].get_ydata()[0]]) / 1e3
    direction = position[:2] - base
    assert direction / np.linalg.norm(direction) == pytest.approx([s, c], abs=1e-9)
    roll = np.asarray(result.decoupling.torque_roll_axis)
    line = next(line for line in front.lines if line.get_label() == "torque-roll axis")
    d = np.diff(np.c_[line.get_xdata(), line.get_ydata()], axis=0)[0]
    assert d / np.linalg.norm(d) == pytest.approx(roll[:2] / np.linalg.norm(roll[:2]), abs=1e-9)


def test_ked_heat_map_holds_the_kinetic_energy_shares(lathe_result):
    from mountopt.report.shapes import suspension_modes

    fig = figure(lathe_result, "ked")
    image = fig.axes[0].get_images()[0].get_array()
    rows = suspension_modes(lathe_result)
    expected = [
        [100 * lathe_result.modes[r].kinetic_energy[c] for c in lathe_result.dofs] for r in rows
    ]
    np.testing.assert_allclose(np.asarray(image), expected, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(image).sum(axis=1), 100.0, rtol=1e-9)


def test_every_kind_draws_or_says_why_not(lathe_result):
    for kind in KINDS:
        if kind == "floor_response":
            with pytest.raises(ValueError, match="no floor excitation"):
                figure(lathe_result, kind)
        else:
            assert figure(lathe_result, kind).axes
    with pytest.raises(ValueError, match="unknown figure kind 'nyquist'; choose from bode"):
        figure(lathe_result, "nyquist")


def test_study_is_not_in_the_json(lathe_result):
    document = lathe_result.to_dict()
    assert "study" not in document and "design_checks" in document


def test_several_operations_each_window_in_the_headline():
    """The genset has two operations × two orders: four windows, each in the headline with
    its edges (the report used to fail on a study without a single speed range)."""
    result = mountopt.analyze(mountopt.load_problem(ROOT / "problems" / "genset.toml"))
    verdict = build_verdict(result)
    assert len(result.isolation.ranges) == 4
    assert verdict.status == ("isolated" if result.isolation.ok else "not isolated")
    for r in result.isolation.ranges:
        assert f"{r.operation} × {r.order:g}: {r.window_hz[0]:.2f}–{r.window_hz[1]:.2f} Hz" in (
            verdict.headline
        )
