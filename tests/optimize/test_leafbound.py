"""The search's leaf cascade (:mod:`mountopt.optimize.leafbound`): sound on every objective.

What is proven, on thousands of random designs of machines with constant forces, with every
excitation kind over two operating ranges (the running cases), and with a floor excitation:

- every quantity's maximum over a random subset of its grid is at most its full maximum
  (transmissibility, displacement, floor_force, floor_transmissibility, floor_motion);
- the cascade never cuts a design whose full value is at most the threshold or within a
  response bound (so it never removes a design of the best few, nor a feasible one), and it
  does cut (the test would notice a cascade that silently cut nothing);
- the learnt worst point of an incumbent is the argmax of its full profile, and the
  engine's speed profile's max equals the objective.

Tolerances: subsets and full values are the same solves in other batch shapes, so they agree
to a few ulp; 1e-12 relative is far above that and far below any physical difference.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.leafbound import GRID_POINTS, LeafBound, subset_values

from ..excitations.test_engine_running import running_box
from .small_problems import box_problem, catalog

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1e-12  # same solves in other batch shapes (module docstring)


def _point_box(max_t=None, max_u=None):
    data = box_problem().model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    if max_t is not None:
        data["design"]["max_transmissibility"] = max_t
    if max_u is not None:
        data["design"]["max_displacement"] = max_u
    return load_problem_dict(data, catalog=catalog())


def _full(evaluator, choices) -> dict:
    """Every quantity over the whole grid, by the engine's ordinary entry points."""
    running = evaluator.running_responses(choices)
    force, disp = evaluator.responses(choices)
    ratio, motion = evaluator.floor_responses(choices)
    return {
        "transmissibility": force,
        "displacement": disp,
        "floor_force": running.floor_force,
        "floor_transmissibility": ratio,
        "floor_motion": motion,
    }


CASES = {
    "constant forces, point": (
        lambda: _point_box(),
        ["transmissibility", "displacement", "floor_force"],
    ),
    "running cases, two ranges": (
        lambda: running_box("loss"),
        ["transmissibility", "displacement", "floor_force"],
    ),
    "floor excitation": (
        lambda: mountopt.load_problem(ROOT / "problems" / "precision-machine-tram.toml"),
        ["floor_transmissibility", "floor_motion"],
    ),
}


def _designs(evaluator, count, rng):
    sizes = np.array(evaluator.space.group_sizes)
    return rng.integers(0, sizes, size=(count, len(sizes)))


@pytest.mark.parametrize("case", list(CASES))
def test_the_maximum_over_any_subset_of_the_grid_is_at_most_the_objective(case):
    # 1,000 random designs per machine, each in 8 random subsets of its grid of 101 points.
    build, quantities = CASES[case]
    evaluator = LayoutEvaluator(design_space(build()))
    rng = np.random.default_rng(11)
    choices = _designs(evaluator, 1000, rng)
    full = _full(evaluator, choices)
    for _ in range(8):
        points = np.sort(rng.choice(GRID_POINTS, size=int(rng.integers(1, 20)), replace=False))
        part = subset_values(evaluator, choices, set(quantities), points)
        for q in quantities:
            finite = np.isfinite(full[q])
            assert finite.any(), q
            assert np.all(part[q][finite] <= full[q][finite] * (1 + RTOL)), (q, points)
    # The subset holding every point is the objective itself.
    part = subset_values(evaluator, choices[:50], set(quantities), np.arange(GRID_POINTS))
    for q in quantities:
        np.testing.assert_allclose(part[q], full[q][:50], rtol=RTOL)


@pytest.mark.parametrize(
    "objective",
    ["transmissibility", "displacement", "floor_force", "floor_transmissibility", "floor_motion"],
)
def test_the_cascade_cuts_only_designs_above_the_threshold_and_does_cut(objective):
    # 1,500 random designs (600 of the slower floor machine); thresholds at random quantiles
    # of the true values; incumbents learnt from random designs (any choice of first points
    # must be sound).
    floor = objective.startswith("floor_t") or objective == "floor_motion"
    problem = (
        mountopt.load_problem(ROOT / "problems" / "precision-machine-tram.toml")
        if floor
        else _point_box()
    )
    evaluator = LayoutEvaluator(design_space(problem))
    rng = np.random.default_rng(5)
    choices = _designs(evaluator, 600 if floor else 1500, rng)
    true = _full(evaluator, choices)[objective]
    screen = evaluator.screen(choices)
    bound = LeafBound(evaluator, objective)
    cut_any = False
    for trial in range(3 if floor else 6):
        incumbents = choices[rng.choice(len(choices), size=5, replace=False)]
        bound.learn(incumbents)
        ranked = [(0.0, c) for c in incumbents] if trial % 2 else []
        threshold = float(np.quantile(true, rng.uniform(0.05, 0.6)))
        cut = bound.cut(choices, screen, threshold, ranked)
        assert np.all(true[cut] > threshold), objective
        cut_any |= bool(cut.any())
    assert cut_any


def test_response_bounds_cut_only_infeasible_designs_even_before_an_incumbent():
    rng = np.random.default_rng(9)
    probe = LayoutEvaluator(design_space(_point_box()))
    choices = _designs(probe, 1500, rng)
    force, disp = probe.responses(choices)
    max_t, max_u = float(np.median(force)), float(np.quantile(disp, 0.7))
    evaluator = LayoutEvaluator(design_space(_point_box(max_t, max_u)))
    bound = LeafBound(evaluator, "cost")
    cut = bound.cut(choices, evaluator.screen(choices), np.inf, [])
    infeasible = (force > max_t) | (disp > max_u)
    assert not np.any(cut & ~infeasible)
    assert cut.sum() > 0.5 * infeasible.sum()  # most are found at one or 16 speeds


def test_learnt_point_is_the_argmax_of_the_profile_and_the_profile_max_is_the_objective():
    evaluator = LayoutEvaluator(design_space(_point_box()))
    choices = _designs(evaluator, 40, np.random.default_rng(2))
    force, disp = evaluator.responses(choices)
    f_profile, u_profile = evaluator.responses(choices, profile=True)
    assert f_profile.shape == (40, GRID_POINTS)
    np.testing.assert_allclose(f_profile.max(axis=1), force, rtol=RTOL)
    np.testing.assert_allclose(u_profile.max(axis=1), disp, rtol=RTOL)
    bound = LeafBound(evaluator, "transmissibility")
    bound.learn(choices)
    columns = [
        subset_values(evaluator, choices, {"transmissibility"}, np.array([p]))["transmissibility"]
        for p in range(GRID_POINTS)
    ]
    per_point = np.stack(columns, axis=1)
    for c, row in zip(choices, per_point, strict=True):
        point = bound.worst[tuple(int(x) for x in c)]
        assert row[point] == pytest.approx(row.max(), rel=RTOL)
    # the first stage takes the incumbents' most frequent worst points
    ranked = [(0.0, c) for c in choices[:5]]
    first = bound.first_points(ranked)
    assert 1 <= len(first) <= 2
    assert set(first) <= {bound.worst[tuple(int(x) for x in c)] for c in choices[:5]}
