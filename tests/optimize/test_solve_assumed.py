"""Every status of ``solve`` is a proof, or ``search.assumed`` says what it rests on (DESIGN §8).

- A robust ``optimal`` whose loads were checked only at the tolerance box's vertices (mounts
  stiff on several axes: ``margins.robust.proven`` false) lists that in ``search.assumed``,
  in the message and on the text view's status line; a vertex check that is a proof lists
  nothing.
- ``infeasible`` with designs left unjudged, or with every ranked design failing the kernel
  re-check, is not proven, and ``search.assumed`` names why; a proven ``infeasible`` and a
  plain ``optimal`` assume nothing (the list is empty, not missing).
- The text view prints each assumption right under the status.
"""

from __future__ import annotations

import importlib
import io
from pathlib import Path

import numpy as np
from rich.console import Console

from mountopt import load_problem
from mountopt.batch import statics
from mountopt.batch.tolerance import RobustCheck
from mountopt.optimize import solve
from mountopt.optimize.robust import robust_assumptions
from mountopt.report.tables import render_solve

from .small_problems import TYPES, box_problem

PRICED = {
    k: (v[0], v[1], [100.0, 6000.0], p)
    for (k, v), p in zip(TYPES.items(), [15.0, 12.0, 10.0], strict=True)
}


def _text(result) -> list[str]:
    buffer = io.StringIO()
    render_solve(result, Console(file=buffer, width=400, color_system=None))
    return buffer.getvalue().splitlines()


def test_a_robust_optimal_checked_only_at_vertices_says_so_next_to_the_status():
    # lathe-select: force-deflection curves, so neither the loads nor isolation are proven
    # beyond the tolerance box's vertices
    problem = load_problem(Path(__file__).parents[2] / "problems" / "lathe-select.toml")
    result = solve(problem, robust=0.15)
    assert result.status == "optimal"
    assert result.margins["robust"]["proven"] is False
    assumed = result.search["assumed"]
    assert any("vertices of the tolerance box only" in a for a in assumed), assumed
    assert all(f"assumed {a}" in result.message for a in assumed)  # the message says it too
    lines = _text(result)
    assert lines[0].startswith("optimal (assuming")
    assert lines[1].strip().startswith("assumed: robust:")
    assert "assumed robust" not in lines[0]  # listed once, under the status
    assert result.to_dict()["search"]["assumed"] == assumed


def test_a_robust_optimal_on_multi_axis_mounts_proven_over_the_box_assumes_nothing():
    # linear mounts stiff on three axes: the vertex check is no proof for the loads, the
    # enclosure over sub-boxes (batch.enclosure) is, so nothing is assumed
    result = solve(box_problem(objective="cost", types=PRICED), robust=0.15)
    assert result.status == "optimal"
    assert result.margins["robust"]["proven"] is True
    assert "proven over the whole box" in result.margins["robust"]["static"]
    assert result.search["assumed"] == []
    assert _text(result)[0].startswith("optimal:")


def test_the_robust_note_appears_exactly_when_the_vertex_check_is_not_a_proof():
    for exact_static in (True, False):
        for exact_isolation in (True, False):
            check = RobustCheck(16, True, exact_static, exact_isolation)
            assumed = robust_assumptions(check, 4)
            assert bool(assumed) == (not check.proven)
            assert len(assumed) == (not exact_static) + (not exact_isolation)
    assumed = robust_assumptions(RobustCheck(1026, False, True, True), 20)
    assert assumed == ["robust: sampled at 1026 vertices of the tolerance box"]


def test_a_plain_optimal_and_a_proven_infeasible_assume_nothing():
    result = solve(box_problem())
    assert result.status == "optimal" and result.search["assumed"] == []
    assert not any(line.strip().startswith("assumed:") for line in _text(result))
    tight = solve(box_problem(ratio=40.0))  # no mount soft enough: proven infeasible
    assert tight.status == "infeasible"
    assert tight.search["proven"] is True and tight.search["assumed"] == []
    assert _text(tight)[0].startswith("infeasible:")


def _failing_kernel(layout, tables, choice, factor):
    return np.full((len(choice), layout.n), np.nan), np.zeros(len(choice), dtype=bool)


def test_an_infeasible_with_unjudged_designs_names_them_as_assumed(monkeypatch):
    from tests.batch.test_statics_verified import _flat_problem

    problem = _flat_problem({"objective": "transmissibility", "isolation_ratio": 40.0})
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 0)
    monkeypatch.setattr(statics, "_SECANT_ITERATIONS", 1)
    monkeypatch.setattr(statics, "kernel_points", _failing_kernel)
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.search["proven"] is False
    assert any("designs not judged" in a for a in result.search["assumed"])
    assert "not proven, assumed:" in result.message
    lines = _text(result)
    assert lines[0].startswith("infeasible (not proven)")
    assert any("designs not judged" in line for line in lines[1:3])


def test_an_infeasible_after_failed_kernel_rechecks_is_not_proven_and_says_why(monkeypatch):
    solve_module = importlib.import_module("mountopt.optimize.solve")
    problem = box_problem()

    def reject(space, choice, positions):
        verified = real(space, choice, positions)
        verified.ok = False
        return verified

    real = solve_module._verify
    monkeypatch.setattr(solve_module, "_verify", reject)
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.search["proven"] is False
    assert any("kernel re-check" in a for a in result.search["assumed"])


def test_an_optimal_over_listed_angles_is_not_claimed_when_one_angle_was_not_proven():
    from dataclasses import replace

    from mountopt.optimize.angles import solve_over_angles
    from tests.excitations.test_solve_angles import _data, load

    problem = load(_data({"angles": ["0 deg", "10 deg", "20 deg", "30 deg", "40 deg"]}))
    honest = solve(problem)
    assert honest.status == "optimal" and honest.search["assumed"] == []
    calls = []

    def one_unproven(p, **options):
        result = solve(p, **options)
        calls.append(result)
        if len(calls) == 1 and result.objective != honest.objective:  # not the best angle
            search = {**result.search, "proven": False, "assumed": ["planted"]}
            result = replace(result, search=search)
        return result

    result = solve_over_angles(problem, one_unproven, lambda message: None)
    assert result.objective == honest.objective
    assert result.status == "feasible"
    assert result.search["proven"] is False
    assert any("1 of the 5 angle combinations" in a for a in result.search["assumed"])


def test_a_counterexample_inside_the_box_demotes_a_robust_optimal(monkeypatch):
    from mountopt.batch import enclosure

    real = enclosure.static_box_proof

    def planted(evaluator, choice, tolerance, broken=None):
        real(evaluator, choice, tolerance, broken)
        broken.append(np.full(len(choice), 1.01))  # as if a centre broke a rating
        return None

    monkeypatch.setattr(enclosure, "static_box_proof", planted)
    result = solve(box_problem(objective="cost", types=PRICED), robust=0.15)
    assert result.status == "feasible"
    assert result.margins["robust"]["broken_at"] == [1.01] * len(result.mounts)
    assert any("only at the vertices" in a for a in result.search["assumed"])
    assert "NOT robust inside the box" in result.margins["robust"]["static"]
