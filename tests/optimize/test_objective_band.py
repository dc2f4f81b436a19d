"""``[design] objective_band`` and the lower-end warning of the floor-motion objective
(issue 14.8), against the kernel's direct solve."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.dynamics import assemble, floor_response
from mountopt.model import InputError
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator

ROOT = Path(__file__).resolve().parents[2]
TYPES = ["ES 2x50", "ES 4x50"]


def _problem(band=None, quantity="velocity"):
    design = {"objective": "floor_motion", "point": [0.3, 1.0, 0.1], "point_body": "table"}
    if band is not None:
        design["objective_band"] = band
    data = {
        "name": "table on four mounts",
        "catalogs": ["catalogs/es.toml"],
        "bodies": [
            {
                "name": "table",
                "box": {"size": [1.6, 0.8, 1.0], "center": [0, 0.4, 0]},
                "density": 2500.0,
            }
        ],
        "mounts": [
            {
                "name": f"M{i}",
                "body": "table",
                "at": [sx * 0.7, 0.0, sz * 0.4],
                "type": "ES 2x50",
                "types": TYPES,
            }
            for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
        ],
        "analysis": {"band": [0.2, 60.0], "points": 50},
        "floor_excitations": [{"name": "tram", "direction": [0.0, 1.0, 0.2], quantity: 1e-4}],
        "design": design,
    }
    return load_problem_dict(data, base_dir=ROOT)


def _all(space, c):
    """Every mount (group) on candidate c."""
    return np.full(len(space.group_sizes), c)


def _kernel_motion(problem, types, freq):
    """max |u(point)| · floor displacement on the given grid: kernel direct solve."""
    study = build_study(problem, types=types)
    model = static_summary(study).model
    (case,) = study.floor_excitations
    delta = floor_response(model, assemble(model), case.direction, 2 * np.pi * freq)
    jac = model.point_jacobian(0, np.asarray(problem.design.point))
    return float((np.linalg.norm(delta @ jac.T, axis=1) * case.displacement(freq)).max())


def test_objective_band_sets_the_floor_grid_and_the_objective():
    problem = _problem(band=[15.0, 60.0])
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    (case,) = evaluator.study.floor_excitations
    np.testing.assert_array_equal(evaluator.floor_grid(case), np.linspace(15.0, 60.0, 101))
    for c in (0, 1):
        choice = np.full(len(space.group_sizes), c)
        types = space.types_of(choice)
        _, motion = evaluator.floor_responses(choice[None])
        # 1e-9: the same direct solve, batched versus one design at a time
        assert motion[0] == pytest.approx(
            _kernel_motion(problem, types, np.linspace(15.0, 60.0, 101)), rel=1e-9
        )


def test_without_a_band_the_constant_velocity_objective_sits_at_the_lowest_frequency():
    # v = 1e-4 m/s from 0.2 Hz: the floor displacement is v/Ω, 80 µm at 0.2 Hz, where the
    # machine follows the floor (T ≈ 1): every design scores about the same.
    problem = _problem()
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    (case,) = evaluator.study.floor_excitations
    grid = evaluator.floor_grid(case)
    assert grid[0] == pytest.approx(0.2)
    values = [evaluator.floor_responses(_all(space, c)[None])[1][0] for c in (0, 1)]
    assert abs(values[0] - values[1]) < 0.01 * values[0]
    for c in (0, 1):
        (warning,) = evaluator.floor_band_warnings(_all(space, c))
        assert "lower end, 0.2 Hz" in warning and "objective_band" in warning
    # With the band the designs separate, and no warning is given (the band is the user's).
    space = design_space(_problem(band=[15.0, 60.0]))
    banded = LayoutEvaluator(space)
    values = [banded.floor_responses(_all(space, c)[None])[1][0] for c in (0, 1)]
    assert abs(values[0] - values[1]) > 0.1 * min(values)
    assert banded.floor_band_warnings(_all(space, 0)) == []


def test_a_displacement_amplitude_gives_no_lower_end_warning():
    space = design_space(_problem(quantity="displacement"))
    evaluator = LayoutEvaluator(space)
    assert evaluator.floor_band_warnings(_all(space, 0)) == []


def test_solve_reports_the_warning_in_its_message():
    result = solve(_problem())
    assert "objective_band" in result.message


def test_objective_band_must_increase():
    with pytest.raises(InputError) as err:
        _problem(band=[30.0, 10.0])
    assert err.value.field == "design.objective_band"
