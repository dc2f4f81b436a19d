"""The floor-band warning (issue 14.8) in every command, through the one ``model_warnings``.

Under a constant floor velocity from 0.2 Hz the table's largest floor motion is the grid's
lowest frequency's (the machine follows an 80 µm floor): ``analyze`` carries the warning in its
result, ``model_warnings`` gives the same line (so ``sweep`` and ``solve`` print it on
stderr), and it names the design as written. With an ``objective_band`` or a floor
displacement amplitude there is none. The words after "as written" are the engine's, which
``solve`` gives for the design it chooses (compared here, so the two cannot drift apart).
"""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import mountopt
from mountopt.analysis.support import model_warnings
from mountopt.cli.app import app
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator

from ..api.conftest import to_toml
from ..optimize.test_objective_band import _problem


def _band_lines(lines):
    return [w for w in lines if "lower end" in w]


def test_analyze_carries_the_warning_and_model_warnings_gives_the_same_line():
    problem = _problem()
    result = mountopt.analyze(problem)
    (line,) = _band_lines(result.warnings)
    assert line.startswith("floor excitation 'tram': as written, the largest floor motion")
    assert "lower end, 0.2 Hz" in line and "objective_band" in line
    assert _band_lines(model_warnings(problem)) == [line]


def test_the_words_are_the_engines_for_the_same_design():
    problem = _problem()
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    written = np.zeros(len(space.group_sizes), dtype=int)  # candidate 0: ES 2x50, as written
    assert {t.name for t in space.types_of(written).values()} == {"ES 2x50"}
    (engine,) = evaluator.floor_band_warnings(written)
    (line,) = _band_lines(mountopt.analyze(problem).warnings)
    assert line.replace("as written, the", "the") == engine


@pytest.mark.parametrize("case", ["band", "displacement"])
def test_no_warning_with_a_band_or_a_displacement_amplitude(case):
    problem = _problem(band=[15.0, 60.0]) if case == "band" else _problem(quantity="displacement")
    assert _band_lines(mountopt.analyze(problem).warnings) == []
    assert _band_lines(model_warnings(problem)) == []


def test_no_warning_when_floor_motion_is_not_judged():
    data = _problem().to_dict()
    data["design"]["objective"] = "transmissibility"
    problem = mountopt.Problem.from_dict(data)
    assert _band_lines(mountopt.analyze(problem).warnings) == []


def test_the_cli_analyze_and_sweep_print_it(tmp_path):
    problem = _problem()
    path = tmp_path / "table.toml"
    path.write_text(to_toml(problem.to_dict()))
    runner = CliRunner()
    shown = runner.invoke(app, ["analyze", str(path)])
    assert shown.exit_code == 0, shown.output
    assert "as written, the largest floor motion" in shown.output
    swept = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "s.csv")])
    assert swept.exit_code == 0, swept.output
    assert "warning: floor excitation 'tram': as written" in swept.output


def test_one_text_names_the_case_and_warns_only_at_the_lower_end():
    """The shared text of analyze and the engine: a warning only when the maximum is the
    grid's first point, "as written" only for the design as written."""
    from types import SimpleNamespace

    from mountopt.analysis.support import floor_band_warning

    case = SimpleNamespace(name="tram", quantity="velocity")
    freq = np.array([0.2, 1.0, 5.0])
    assert floor_band_warning(case, freq, np.array([1.0, 3.0, 2.0]), as_written=True) is None
    assert floor_band_warning(case, freq, np.array([1.0, 2.0, 3.0]), as_written=False) is None
    chosen = floor_band_warning(case, freq, np.array([3.0, 2.0, 1.0]), as_written=False)
    written = floor_band_warning(case, freq, np.array([3.0, 2.0, 1.0]), as_written=True)
    assert chosen.startswith("floor excitation 'tram': the largest floor motion")
    assert "lower end, 0.2 Hz" in chosen and "constant velocity" in chosen
    assert written == chosen.replace("'tram': the", "'tram': as written, the")
