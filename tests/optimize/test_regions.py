"""Types and positions together (regions): every returned design passes the kernel, the bound
valid over the regions never excludes a feasible assignment, and ``infeasible`` is a proof
(findings 3 and 4 of issue 12).

Reference: the kernel analysis of the returned design at its positions (``reference.py``),
and random positions in the regions screened design by design.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.regions import region_slack

from .reference import enumerate_designs, evaluate
from .small_problems import box_problem, catalog


def _with_regions(problem, inward=0.4, outward=0.1, dz=0.1):
    """Each mount may move `inward` towards x = 0 and `outward` away, ±dz in z."""
    data = problem.model_dump()
    for m in data["mounts"]:
        x, _, z = m["at"]
        lo, hi = (x - outward, x + inward) if x < 0 else (x - inward, x + outward)
        m["region"] = {"min": [lo, 0.0, z - dz], "max": [hi, 0.0, z + dz]}
    return data


def _check_returned(problem, result):
    """The returned design meets every constraint by the kernel, inside its regions."""
    types = {m.name: problem.catalog.lookup(m.type) for m in result.mounts}
    at = {m.name: np.array(m.at) for m in result.mounts}
    values = evaluate(problem, types, positions=at)
    assert values["feasible"], values["checks"]
    for spec in problem.mounts:
        if spec.region is not None:
            assert np.all(at[spec.name] >= np.array(spec.region.min))
            assert np.all(at[spec.name] <= np.array(spec.region.max))
    return values


def test_written_positions_infeasible_but_moving_makes_it_feasible():
    # Centre of gravity 0.5 m towards +x: at the written positions the rear mounts carry
    # 245 N, below every rating (≥ 300 N), for all 9 assignments; moving the rear mounts
    # inwards loads them. Today's main cut every assignment at the written positions and
    # answered "infeasible" after evaluating 0 designs.
    problem = box_problem(x0=0.5, pairs=(("M1", "M2"), ("M3", "M4")))
    assert not any(v["feasible"] for _, v in enumerate_designs(problem))
    free = load_problem_dict(_with_regions(problem), catalog=catalog())
    result = solve(free, time_limit=30.0)  # IPOPT budget: the test needs one verified design
    assert result.status in ("optimal", "feasible"), result.message
    _check_returned(free, result)
    assert (
        result.status == "optimal" or "not proven" in result.message or "budget" in (result.message)
    )


def test_tilt_limit_holds_for_the_moved_design():
    # The position NLP gets max_tilt: with a limit of half the tilt of the unconstrained
    # optimum, the design returned meets it (today's main returned the untilted-limit
    # optimum, breaking max_tilt, as "feasible").
    base = box_problem(x0=0.25, pairs=(("M1", "M2"), ("M3", "M4")))
    data = _with_regions(base, inward=0.2, outward=0.05)
    free = load_problem_dict(data, catalog=catalog())
    unlimited = solve(free, time_limit=30.0)
    assert unlimited.mounts
    tilt = _check_returned(free, unlimited)["tilt"]
    assert tilt > 0
    data["design"]["max_tilt"] = 0.5 * tilt
    limited = load_problem_dict(data, catalog=catalog())
    result = solve(limited, time_limit=30.0)
    if result.mounts:
        values = _check_returned(limited, result)
        assert values["tilt"] <= 0.5 * tilt
    else:  # allowed only without a claim of proof
        assert result.status in ("infeasible", "time_limit")
        assert result.search["proven"] is False


def test_infeasible_with_regions_is_proven_over_the_regions():
    # Isolation needs every mode ≤ 2 Hz (the softest bounce is 5.8 Hz); with regions of
    # ±1 cm the bound valid over the regions excludes every assignment, so "infeasible" is
    # a proof (no IPOPT run).
    problem = box_problem(speed=(5.0, 40.0), ratio=2.5, pairs=(("M1", "M2"), ("M3", "M4")))
    free = load_problem_dict(_with_regions(problem, 0.01, 0.01, 0.01), catalog=catalog())
    result = solve(free)
    assert result.status == "infeasible"
    assert result.search["proven"] is True
    assert result.search["position_searches"] == 0


def test_region_eigenvalue_bound_holds_at_random_positions():
    # Property: for random assignments and random positions in the regions, every eigenvalue
    # of the whitened stiffness lies within ε of its value at the reference positions
    # (Weyl + the perturbation bound of regions.region_slack). 120 position sets × 81
    # assignments = 9 720 designs.
    problem = load_problem_dict(_with_regions(box_problem(), 0.3, 0.2, 0.15), catalog=catalog())
    space = design_space(problem)
    reference = {m.name: np.clip(m.at, m.region[0], m.region[1]) for m in space.mounts if m.region}
    base = LayoutEvaluator(space, reference)
    eps = region_slack(base, space)
    choices = np.array(np.meshgrid(*[range(3)] * 4, indexing="ij")).reshape(4, -1).T
    rows = np.arange(4)

    def eigenvalues(evaluator):
        k = evaluator._k[rows, space.mount_indices(choices)]
        return np.linalg.eigvalsh(evaluator._stiffness(k, whitened=True))

    lam0 = eigenvalues(base)
    rng = np.random.default_rng(4)
    worst = 0.0
    for _ in range(120):
        at = {m.name: rng.uniform(m.region[0], m.region[1]) for m in space.mounts}
        # corners of the regions too, where the bound is tightest
        if rng.random() < 0.3:
            at = {m.name: np.where(rng.random(3) < 0.5, *m.region) for m in space.mounts}
        moved = eigenvalues(LayoutEvaluator(space, at))
        worst = max(worst, float(np.abs(moved - lam0).max()))
    assert worst <= eps
    assert worst > 0.05 * eps  # the bound is not vacuous here


@pytest.mark.parametrize("objective", ["cost"])
def test_cost_with_regions_is_verified(objective):
    problem = box_problem(x0=0.5, pairs=(("M1", "M2"), ("M3", "M4")), objective=objective)
    free = load_problem_dict(_with_regions(problem), catalog=catalog())
    result = solve(free)
    assert result.status in ("optimal", "feasible"), result.message
    _check_returned(free, result)
    assert (
        result.status == "optimal" or "not proven" in result.message or "budget" in (result.message)
    )
