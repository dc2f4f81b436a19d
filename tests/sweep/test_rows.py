"""Sweep rows against the numpy kernel (design by design) and against ``solve``."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mountopt
from mountopt.analysis import analyze_study, build_study
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.discrete import _objective
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.solve import _checked

from ..optimize.small_problems import box_problem, catalog
from .conftest import ROOT


def _variant(**design):
    data = box_problem().model_dump()
    data["design"].update(design)
    return load_problem_dict(data, catalog=catalog())


def _best(table, maximise=False):
    feasible = table[table["feasible"]]
    return feasible.sort_values(["objective", "design"], ascending=[not maximise, True]).iloc[0]


def test_every_box_design_agrees_with_the_kernel():
    # 81 designs: feasibility and T of each row against the kernel's full analysis.
    problem = box_problem()
    table = mountopt.sweep(problem, chunk=20)
    space = design_space(problem)
    assert list(table["design"]) == list(range(81))
    assert list(table.columns[:8]) == [
        "design",
        "M1",
        "M2",
        "M3",
        "M4",
        "feasible",
        "objective",
        "isolation_ratio",
    ]
    for i, choice in enumerate(itertools.product(range(3), repeat=4)):
        types = space.types_of(np.array(choice))
        row = table.iloc[i]
        assert [row[m] for m in ("M1", "M2", "M3", "M4")] == [types[m].name for m in types]
        result = analyze_study(build_study(problem, types=types))
        assert bool(row["feasible"]) == _checked(result, problem), i
        assert row["transmissibility"] == pytest.approx(result.transmissibility, rel=1e-9)
        assert row["objective"] == row["transmissibility"]
        np.testing.assert_allclose(
            row[[f"f{k}_hz" for k in range(1, 7)]].to_numpy(float),
            [m.frequency_hz for m in result.modes],
            rtol=1e-9,
        )
        np.testing.assert_allclose(
            row[[f"load_{m}_n" for m in types]].to_numpy(float),
            [m.static_load_n for m in result.mounts],
            rtol=1e-9,
        )
        assert row["cost"] == pytest.approx(sum(t.price for t in types.values()))


@pytest.mark.parametrize("objective", ["transmissibility", "cost"])
def test_best_row_equals_solve_and_brute_force(objective):
    problem = box_problem(objective=objective)
    table = mountopt.sweep(problem, chunk=16)
    best = _best(table)
    result = solve(problem)
    assert best["objective"] == pytest.approx(result.objective, rel=1e-9)
    # brute force through the kernel
    space = design_space(problem)
    values = []
    for choice in itertools.product(range(3), repeat=4):
        types = space.types_of(np.array(choice))
        result_k = analyze_study(build_study(problem, types=types))
        if _checked(result_k, problem):
            values.append(
                result_k.transmissibility
                if objective == "transmissibility"
                else sum(t.price for t in types.values())
            )
    assert best["objective"] == pytest.approx(min(values), rel=1e-9)
    if objective == "transmissibility":
        assert {m: best[m] for m in ("M1", "M2", "M3", "M4")} == {
            m.name: m.type for m in result.mounts
        }


def test_response_bounds_and_displacement_objective_match_the_search_objective():
    # With a floor-force bound and the displacement objective, objective and feasibility of
    # every screen-feasible row equal discrete._objective (the search's own definition).
    problem = _variant(
        objective="displacement", point=[0.5, 0.9, 0.2], point_body="box", max_transmissibility=0.2
    )
    table = mountopt.sweep(problem)
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    groups = np.array(list(itertools.product(range(3), repeat=4)))
    screen = evaluator.screen(groups)
    values, within = _objective(evaluator, groups[screen.feasible], "displacement")
    rows = table[screen.feasible]
    np.testing.assert_allclose(rows["objective"], values, rtol=1e-9)
    np.testing.assert_array_equal(rows["feasible"], within)
    assert not table[~screen.feasible]["feasible"].any()
    assert _best(table)["objective"] == pytest.approx(solve(problem).objective, rel=1e-9)


def test_mirror_pairs_fill_both_columns():
    problem = box_problem(pairs=[("M1", "M2"), ("M3", "M4")])
    table = mountopt.sweep(problem)
    assert len(table) == 9
    assert (table["M1"].astype(str) == table["M2"].astype(str)).all()
    assert (table["M3"].astype(str) == table["M4"].astype(str)).all()
    assert _best(table)["objective"] == pytest.approx(solve(problem).objective, rel=1e-9)


def test_fixed_mounts_have_no_type_column():
    problem = box_problem()
    data = problem.model_dump()
    data["mounts"][0]["types"] = ["medium"]
    table = mountopt.sweep(load_problem_dict(data, catalog=catalog()))
    assert "M1" not in table.columns and "M2" in table.columns
    assert len(table) == 27


def test_compressor_skid_best_row_equals_solve(skid_table, skid_problem):
    assert len(skid_table) == 15_625
    assert skid_table["design"].is_unique
    best = _best(skid_table)
    result = solve(skid_problem)
    assert best["objective"] == pytest.approx(result.objective, rel=1e-9)
    assert {m.name: m.type for m in result.mounts} == {
        m: best[m] for m in ("A1", "A2", "B1", "B2", "C1", "C2")
    }
    # responses only for the feasible rows
    assert skid_table.loc[~skid_table["feasible"], "objective"].isna().all()


def test_lathe_pairs_best_row_equals_solve():
    problem = mountopt.load_problem(ROOT / "problems" / "lathe-select.toml")
    table = mountopt.sweep(problem, modes=6)
    assert len(table) == 64 and "f7_hz" not in table.columns
    assert _best(table)["objective"] == pytest.approx(solve(problem).objective, rel=1e-9)


@pytest.mark.parametrize("problem_name", ["box", "skid"])
def test_modal_and_direct_responses_agree(problem_name, skid_problem):
    # The two exact methods of the engine (tests/batch compares both with the per-design
    # kernel); 1e-9: both are exact, the modal sum is checked against a solve at 1e-7.
    problem = box_problem() if problem_name == "box" else skid_problem
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    rng = np.random.default_rng(1)
    groups = np.stack([rng.integers(0, n, 40) for n in space.group_sizes], axis=1)
    screen = evaluator.screen(groups)
    reference, _ = evaluator.responses(screen=screen, method="direct")
    force, _ = evaluator.responses(screen=screen, method="modal")
    np.testing.assert_allclose(force, reference, rtol=1e-9)
    np.testing.assert_allclose(evaluator.responses(groups)[0], reference, rtol=1e-9)


def test_bad_options_name_the_option():
    problem = box_problem()
    with pytest.raises(mountopt.InputError, match="--modes"):
        mountopt.sweep(problem, modes=7)
    with pytest.raises(mountopt.InputError, match="--responses"):
        mountopt.sweep(problem, responses="none")
    with pytest.raises(mountopt.InputError, match="--resume"):
        mountopt.sweep(problem, resume=True)
    with pytest.raises(mountopt.InputError, match="--limit"):
        from mountopt.sweep import api

        old = api.MAX_ROWS
        api.MAX_ROWS = 50
        try:
            mountopt.sweep(problem)
        finally:
            api.MAX_ROWS = old
    assert len(mountopt.sweep(problem, limit=10)) == 10
