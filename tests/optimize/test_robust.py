"""Robust designs (stiffness tolerance) and decoupling constraints in solve."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from mountopt.analysis import analyze_study, build_study
from mountopt.optimize import design_space, solve
from mountopt.optimize.solve import _checked

from .small_problems import TYPES, box_problem

# Prices falling with stiffness: the cheapest feasible design sits at the isolation edge.
PRICED = {
    k: (v[0], v[1], [100.0, 6000.0], p)
    for (k, v), p in zip(TYPES.items(), [15.0, 12.0, 10.0], strict=True)
}


def _scaled_types(problem, design, factor):
    return {
        m.name: replace(
            t := problem.catalog.lookup(m.type), stiffness=tuple(factor * k for k in t.stiffness)
        )
        for m in design.mounts
    }


def test_robust_optimum_survives_the_tolerance_and_the_nominal_one_does_not():
    problem = box_problem(objective="cost", types=PRICED)
    nominal = solve(problem, yield_samples=4000, seed=1)
    robust = solve(problem, robust=0.15, yield_samples=4000, seed=1)
    assert nominal.status == robust.status == "optimal"
    assert nominal.margins["yield"]["feasible_share"] < 0.95
    assert robust.margins["yield"]["feasible_share"] == 1.0
    assert robust.objective >= nominal.objective  # robustness costs something
    assert robust.margins["robust"]["guaranteed_margin_hz"] > 0
    # Independent check with the kernel at the corners of the tolerance box: every stiffness
    # ×0.85 and ×1.15 (the extreme frequencies by Loewner monotonicity) stays isolated.
    for factor in (0.85, 1.15):
        study = build_study(problem, types=_scaled_types(problem, robust, factor))
        assert _checked(analyze_study(study), problem)
    study = build_study(problem, types=_scaled_types(problem, nominal, 1.15))
    assert not _checked(analyze_study(study), problem)


def test_min_decoupling_against_brute_force():
    # Every suspension mode must keep ≥ 87 % of its kinetic energy in one coordinate (the
    # unconstrained optimum has 39 %: the constraint binds); the
    # reference is the kernel's KED (analyze) design by design.
    problem = box_problem()
    data = problem.model_dump()
    data["design"]["min_decoupling"] = 0.87
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    problem = load_problem_dict(data, catalog=catalog())
    space = design_space(problem)
    best = np.inf
    for choice in itertools.product(range(3), repeat=4):
        result = analyze_study(build_study(problem, types=space.types_of(np.array(choice))))
        if _checked(result, problem) and result.decoupling.worst_decoupling >= 0.87:
            best = min(best, result.transmissibility)
    solved = solve(problem)
    assert np.isfinite(best)
    assert solved.objective == pytest.approx(best, rel=1e-9)
    assert solved.objective > solve(box_problem()).objective


# -- issue 12, finding 2: every vertex of the tolerance box --------------------------------

TIGHT = {
    "soft": (TYPES["soft"][0], TYPES["soft"][1], [600.0, 1900.0], 15.0),
    "medium": (TYPES["medium"][0], TYPES["medium"][1], [900.0, 2470.0], 12.0),
    "hard": (TYPES["hard"][0], TYPES["hard"][1], [1300.0, 3040.0], 10.0),
}


def test_robust_design_on_eight_mounts_holds_at_every_corner():
    # 8 mounts: 256 corners. Today's main checked 64 random corners and returned a design
    # (cost 100) that leaves a load rating by 17 N at 2 corners, with a yield of 100 %.
    import itertools

    from .reference import evaluate
    from .small_problems import load, row_data

    problem = load(row_data(8, 0.2), TIGHT)
    result = solve(problem, robust=0.15)
    assert result.status == "optimal", result.message
    assert result.margins["robust"]["static_scenarios"] == 256
    types = {m.name: problem.catalog.lookup(m.type) for m in result.mounts}
    for corner in itertools.product((0.85, 1.15), repeat=8):
        values = evaluate(problem, types, scale=dict(zip(types, corner, strict=True)))
        assert values["feasible"], (corner, values["checks"])
    share = result.margins["yield"]
    assert share["corners"] == 256 and share["corners_feasible"] == 256


def test_yield_counts_the_corners_it_knows():
    # The nominal optimum of the same machine fails at some corners: the yield must say so
    # (uniform draws alone almost never reach a corner).
    from .small_problems import load, row_data

    problem = load(row_data(8, 0.2), TIGHT)
    nominal = solve(problem, yield_samples=200)
    share = nominal.margins["yield"]
    assert share["corners"] == 256
    if share["corners_feasible"] < 256:
        assert share["feasible_share"] < 1.0


def test_above_sixteen_mounts_the_robust_guarantee_is_sampled_and_not_optimal():
    from .small_problems import load, row_data

    data = row_data(18, 0.05)
    for m in data["mounts"][1:]:
        m["types"] = ["soft"]
    problem = load(data, PRICED)
    result = solve(problem, robust=0.1)
    assert result.status == "feasible", result.message
    assert "sampled" in result.message
    assert result.margins["robust"]["proven"] is False
    assert "sampled" in result.margins["robust"]["static"]


def _one_axis_machine(rng, n_mounts):
    """A 3-coordinate (y, rx, rz) machine on n mounts stiff along the load axis only."""
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    types = {
        # 1 N/m across: those rows vanish on (y, rx, rz) with the mounts at the cog's height
        f"t{i}": ([1.0, float(k), 1.0], [1.0, 500.0, 1.0], [0.0, 1e9], 1.0)
        for i, k in enumerate(rng.uniform(1e5, 1e6, size=n_mounts))
    }
    angles = np.sort(rng.uniform(0, 2 * np.pi, size=n_mounts))
    mounts = [
        {
            "name": f"M{i}",
            "body": "m",
            "at": [float(0.8 * np.cos(a)), 0.0, float(0.6 * np.sin(a))],
            "types": [f"t{i}"],
        }
        for i, a in enumerate(angles)
    ]
    data = {
        "name": "one-axis",
        "bodies": [
            {
                "name": "m",
                "mass": 500.0,
                "cog": [float(rng.uniform(-0.2, 0.2)), 0.0, float(rng.uniform(-0.15, 0.15))],
                "inertia": [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 50.0]],
            }
        ],
        "mounts": mounts,
        "analysis": {"dofs": ["y", "rx", "rz"], "points": 11},
    }
    return load_problem_dict(data, catalog=catalog(types))


def test_loads_of_one_axis_mounts_peak_at_a_vertex_of_the_tolerance_box():
    # What robust.py proves: with each mount stiff along its load axis only, every static
    # load is monotone in each mount's factor (a Möbius function of it), so its extremes over
    # the box lie at vertices. Dense interior grid (5⁴ = 625 points) on random 4-mount
    # machines, 60 of them: no load leaves the range spanned by the 16 vertices (1e-9
    # relative: round-off of the batched static solve).
    from mountopt.batch.tolerance import _static_exact, tolerance_vertices
    from mountopt.optimize.evaluate import LayoutEvaluator

    rng = np.random.default_rng(7)
    grid = np.array(list(itertools.product(np.linspace(0.8, 1.2, 5), repeat=4)))
    vertices = 0.8 + 0.4 * tolerance_vertices(4)[0]
    for _ in range(60):
        problem = _one_axis_machine(rng, 4)
        evaluator = LayoutEvaluator(design_space(problem))
        assert _static_exact(evaluator)  # the claim applies to this machine
        zero = np.zeros((1, len(evaluator.space.groups)), dtype=int)
        inner = evaluator.screen(np.repeat(zero, len(grid), 0), grid).load
        corner = evaluator.screen(np.repeat(zero, len(vertices), 0), vertices).load
        span = np.abs(corner).max()
        assert np.all(inner <= corner.max(axis=0) + 1e-9 * span)
        assert np.all(inner >= corner.min(axis=0) - 1e-9 * span)


def test_the_guaranteed_margin_with_several_ranges_is_the_kernels_over_every_window():
    """Two forcing ranges: ``margins.robust`` lists both windows and the guaranteed margin is
    the least gap between a mode's frequency interval over the box (the kernel at every
    stiffness ×0.85 and ×1.15, Loewner order) and any window [f_lo/√2, f_hi·√2], computed
    here from the ranges by hand."""
    from mountopt import Problem

    data = box_problem(objective="cost", types=PRICED).to_dict()
    data["operation"] = [
        {"name": "low", "speed_range": [25.0, 35.0]},
        {"name": "high", "speed_range": [50.0, 60.0]},
    ]
    problem = Problem.from_dict(data, base_dir=".")
    result = solve(problem, robust=0.15)
    assert result.status == "optimal"
    robust = result.margins["robust"]
    r = np.sqrt(2.0)
    windows = [(25.0 / r, 35.0 * r), (50.0 / r, 60.0 * r)]
    np.testing.assert_allclose(robust["windows_hz"], windows, rtol=1e-12)
    soft, stiff = (
        np.array([mode.frequency_hz for mode in analyze_study(study).modes])
        for study in (
            build_study(problem, types=_scaled_types(problem, result, f)) for f in (0.85, 1.15)
        )
    )
    gap = min(np.min(np.maximum(lo - stiff, soft - hi)) for lo, hi in windows)
    assert gap > 0  # robustly isolated
    # the engine's frequencies against the kernel's: both eigvalsh of the same matrices
    np.testing.assert_allclose(robust["guaranteed_margin_hz"], gap, rtol=1e-8, atol=1e-9)
