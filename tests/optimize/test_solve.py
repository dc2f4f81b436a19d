"""`mountopt solve` against brute force, and its honesty on infeasible problems."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.analysis import analyze_study, build_study
from mountopt.optimize import design_space, solve
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .plain_reference import BoxCase, every_design
from .small_problems import box_problem

ROOT = Path(__file__).resolve().parents[2]


def brute_force(case: BoxCase, objective="transmissibility"):
    """Best feasible design by the plain reference (shares no code with the search)."""
    feasible = [d for d in every_design(case) if d.feasible]
    if not feasible:
        return np.inf, None
    best = min(feasible, key=lambda d: getattr(d, objective))
    return getattr(best, objective), dict(zip(("M1", "M2", "M3", "M4"), best.types, strict=True))


@pytest.mark.parametrize("objective", ["transmissibility", "cost"])
def test_optimum_equals_brute_force(objective):
    problem = box_problem(objective=objective)
    value, design = brute_force(BoxCase(), objective)
    assert design is not None
    result = solve(problem)
    assert result.status == "optimal"
    assert result.objective == pytest.approx(value, rel=1e-9)
    if objective == "transmissibility":  # the cost optimum may be tied between designs
        assert {m.name: m.type for m in result.mounts} == design


def test_evaluator_matches_plain_reference_on_every_design():
    # Batched screen and objective against the plain per-design reference on all 81 designs:
    # frequencies to 1e-9 relative (batched eigvalsh of the whitened pencil vs scipy eigh),
    # static loads and T to 1e-9 (one 6×6 solve each), every feasibility verdict equal.
    problem = box_problem()
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    names = [[c.name for c in m.candidates] for m in space.mounts]
    screen = evaluator.screen(choices)
    objective = evaluator.transmissibility(choices)
    reference = every_design(BoxCase())
    assert len(reference) == len(choices)
    for i, (choice, plain) in enumerate(zip(choices, reference, strict=True)):
        assert tuple(names[s][c] for s, c in enumerate(choice)) == plain.types
        np.testing.assert_allclose(screen.frequency_hz[i], plain.frequency_hz, rtol=1e-9)
        np.testing.assert_allclose(screen.load[i], plain.load_n, rtol=1e-9)
        assert bool(screen.isolation_ok[i]) == plain.isolation_ok
        assert bool(screen.load_ok[i]) == plain.load_ok
        assert bool(screen.feasible[i]) == plain.feasible
        assert objective[i] == pytest.approx(plain.transmissibility, rel=1e-9)
    # the verdicts are not all alike, so the comparison can fail
    assert 0 < sum(d.feasible for d in reference) < len(reference)
    assert 0 < sum(d.isolation_ok for d in reference) and 0 < sum(d.load_ok for d in reference)


def test_analyze_matches_plain_reference_on_every_design():
    problem = box_problem()
    space = design_space(problem)
    for choice, plain in zip(
        itertools.product(range(3), repeat=4), every_design(BoxCase()), strict=True
    ):
        result = analyze_study(build_study(problem, types=space.types_of(np.array(choice))))
        np.testing.assert_allclose(
            [m.frequency_hz for m in result.modes], plain.frequency_hz, rtol=1e-9
        )
        np.testing.assert_allclose(
            [m.static_load_n for m in result.mounts], plain.load_n, rtol=1e-9
        )
        assert result.isolation.ok == plain.isolation_ok
        assert result.transmissibility == pytest.approx(plain.transmissibility, rel=1e-9)


def test_point_displacement_matches_kernel_direct_solve():
    # |u(P)| by the evaluator against the kernel: δ = H(Ω)F by direct solve, u = J(P) δ (eq. 30).
    from mountopt.dynamics import assemble, response_direct

    problem = box_problem()
    data = problem.model_dump()
    data["design"].update({"point": [0.5, 0.9, 0.2], "point_body": "box"})
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    problem = load_problem_dict(data, catalog=catalog())
    space = design_space(problem)
    choice = np.array([[0, 1, 2, 1]])
    _, disp = LayoutEvaluator(space).responses(choice)
    study = build_study(problem, types=space.types_of(choice[0]))
    model = study.model
    omega = 2 * np.pi * np.linspace(25.0, 60.0, 101)
    (exc,) = study.excitations
    delta = response_direct(
        assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
    )
    u = delta @ model.point_jacobian(0, np.array([0.5, 0.9, 0.2])).T
    assert disp[0] == pytest.approx(np.linalg.norm(u, axis=1).max(), rel=1e-10)


def test_bounds_and_symmetry_do_not_change_the_optimum():
    # Compressor skid (15 625 designs, mirror-symmetric): pruned + orbit-reduced search gives
    # the same optimum as plain enumeration of every design.
    problem = mountopt.load_problem(ROOT / "problems" / "compressor-skid.toml")
    evaluator = LayoutEvaluator(design_space(problem))
    fast = search_types(evaluator)
    plain = search_types(evaluator, use_bounds=False, use_symmetry=False)
    assert plain.evaluated == 15625 and fast.evaluated < plain.evaluated / 5
    assert fast.orbits_skipped > 0 and fast.pruned > 0
    assert fast.objective == pytest.approx(plain.objective, rel=1e-12)


def test_mirror_pairs_take_the_same_type():
    problem = box_problem(pairs=(("M1", "M2"), ("M3", "M4")))
    result = solve(problem)
    types = {m.name: m.type for m in result.mounts}
    assert types["M1"] == types["M2"] and types["M3"] == types["M4"]
    # brute force over paired designs only (the space already ties them)
    paired = [
        d
        for d in every_design(BoxCase())
        if d.feasible and d.types[0] == d.types[1] and d.types[2] == d.types[3]
    ]
    value = min(d.transmissibility for d in paired)
    assert result.objective == pytest.approx(value, rel=1e-9)
    assert result.search["designs"] == 9


def test_infeasible_isolation_is_explained():
    # Running speeds from 5 Hz with ratio 2.5 need every mode ≤ 2 Hz: even the softest type
    # gives a bounce of √(4·2e5/600)/2π = 5.8 Hz.
    problem = box_problem(speed=(5.0, 40.0), ratio=2.5)
    result = solve(problem)
    assert result.status == "infeasible"
    inf = result.infeasibility
    assert inf.constraint == "isolation"
    assert "≤ 2.00 Hz" in inf.message and inf.shortfall > 3.0
    assert inf.relax


def test_infeasible_load_range_is_explained():
    types = {"soft": ([1.0e5, 2.0e5, 1.2e5], [150.0, 400.0, 150.0], [100.0, 900.0], 10.0)}
    problem = box_problem(candidates=("soft",), types=types)
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.infeasibility.constraint == "load range"
    assert "outside the rating [100, 900] N" in result.infeasibility.message


def test_solve_json_contract():
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "mountopt.cli",
            "solve",
            str(ROOT / "problems" / "lathe-select.toml"),
            "--json",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert doc["status"] == "optimal"
    for key in ("objective", "mounts", "modes", "isolation"):
        assert key in doc
    assert set(doc["mounts"][0]) >= {"name", "type", "at"}
    assert doc["isolation"]["ok"] is True
    assert doc["objective"] <= doc["objective_as_written"]


def test_displacement_objective_and_response_bounds_against_brute_force():
    # Minimise the motion of a point on the machine; bound the floor-force ratio. Reference:
    # the evaluator's responses are checked against the kernel above; here brute force over
    # all 81 designs with the kernel's feasibility plus the bound.
    problem = box_problem()
    data = problem.model_dump()
    data["design"].update(
        {
            "objective": "displacement",
            "point": [0.5, 0.9, 0.2],
            "point_body": "box",
            "max_transmissibility": 0.2,
        }
    )
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    problem = load_problem_dict(data, catalog=catalog())
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    best = np.inf
    for choice, plain in zip(
        itertools.product(range(3), repeat=4), every_design(BoxCase()), strict=True
    ):
        if not plain.feasible or plain.transmissibility > 0.2:
            continue
        best = min(best, float(evaluator.responses(np.array([choice]))[1][0]))
    solved = solve(problem)
    assert np.isfinite(best)
    assert solved.status == "optimal"
    assert solved.objective == pytest.approx(best, rel=1e-9)


def test_regions_improve_on_fixed_positions_and_pass_the_kernel_check():
    # Mounts free to move ±0.15 m in x and ±0.1 m in z (pairs: 9 assignments, so that every
    # one gets an IPOPT search): the optimum is at least as good as the best fixed-position
    # design, and the kernel re-analysis accepts it (status optimal, positions locally optimal
    # by IPOPT, said so).
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    problem = box_problem(pairs=(("M1", "M2"), ("M3", "M4")))
    data = problem.model_dump()
    for m in data["mounts"]:
        x, _, z = m["at"]
        m["region"] = {"min": [x - 0.15, 0.0, z - 0.1], "max": [x + 0.15, 0.0, z + 0.1]}
    free = load_problem_dict(data, catalog=catalog())
    fixed = solve(problem)
    moved = solve(free)
    assert moved.status == "optimal", moved.message
    assert "locally optimal" in moved.message
    assert moved.search["position_searches"] == 9
    assert moved.objective <= fixed.objective * (1 + 1e-9)
    for m, spec in zip(moved.mounts, data["mounts"], strict=True):
        assert np.all(np.array(m.at) >= np.array(spec["region"]["min"]) - 1e-9)
        assert np.all(np.array(m.at) <= np.array(spec["region"]["max"]) + 1e-9)


def test_time_limit_reports_the_best_so_far_never_optimal():
    # A zero time limit stops before any design: status time_limit, nothing proven (not
    # "infeasible", which would claim a proof).
    stopped = solve(box_problem(), time_limit=0.0)
    assert stopped.status == "time_limit"
    assert stopped.infeasibility is None and stopped.mounts == ()
    assert "time limit" in stopped.message and stopped.search["proven"] is False
    assert json.loads(stopped.to_json())["status"] == "time_limit"
    # A short limit on the 15 625-design skid: a search cut short is never called optimal
    # (it may finish within the limit on a fast machine, and then it is).
    problem = mountopt.load_problem(ROOT / "problems" / "compressor-skid.toml")
    partial = solve(problem, time_limit=0.05)
    if partial.status == "optimal":
        assert "time limit" not in partial.message
    else:
        assert "time limit" in partial.message


def test_speed_subset_bound_never_exceeds_the_objective():
    # Property of the leaf bound of the search (issue 13): the floor-force ratio and the
    # point displacement on the subset BOUND_SPEEDS of the 101 speeds are at most their max
    # over all 101, on 3 000 designs of four machines (one multi-body, one with curves).
    # Equality is allowed (the subset holds the ends); 1e-12 relative: the same solves.
    from mountopt.optimize.discrete import speed_subset_bound

    from .small_problems import load, row_data, symmetric_data

    problems = [
        box_problem(),
        load(symmetric_data(two_bodies=True)),
        load(row_data(6, 0.2)),
        mountopt.load_problem(ROOT / "problems" / "compressor-skid.toml"),
    ]
    data = box_problem().model_dump()
    data["design"].update({"point": [0.5, 0.9, 0.2], "point_body": "box"})
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    problems.append(load_problem_dict(data, catalog=catalog()))
    rng = np.random.default_rng(3)
    checked = 0
    for problem in problems:
        evaluator = LayoutEvaluator(design_space(problem))
        sizes = np.array(evaluator.space.group_sizes)
        choices = rng.integers(0, sizes, size=(600, len(sizes)))
        low_force, low_disp = speed_subset_bound(evaluator, choices)
        force, disp = evaluator.responses(choices)
        assert np.all(low_force <= force * (1 + 1e-12))
        finite = np.isfinite(disp)
        assert np.all(low_disp[finite] <= disp[finite] * (1 + 1e-12))
        checked += len(choices)
    assert checked == 3000


def test_quiet_solve_writes_nothing_on_stderr_and_the_progress_display_renders():
    import io

    from rich.console import Console
    from typer.testing import CliRunner

    from mountopt.cli.app import app
    from mountopt.optimize.progress import SolveProgress

    path = str(ROOT / "problems" / "lathe-select.toml")
    quiet = CliRunner().invoke(app, ["solve", path, "--json", "--quiet"])
    assert quiet.exit_code == 0 and quiet.stderr == ""
    assert json.loads(quiet.stdout)["status"] == "optimal"
    # The display (stderr when it is a terminal) shows done/total, cut and the incumbent.
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=160)
    with SolveProgress(console) as bar:
        solve(box_problem(), report=bar)
        bar(
            {
                "done": 81,
                "total": 81,
                "evaluated": 75,
                "cut": 6,
                "incumbent": 0.0556,
                "seconds": 1.0,
            }
        )
    text = out.getvalue()
    assert "81/81" in text and "cut 6" in text and "incumbent 0.0556" in text
