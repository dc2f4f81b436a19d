"""Explanations of infeasible problems are exact (findings 5 and 7 of issue 12).

Reference: every design analysed by the kernel (``reference.py``); for each constraint, the
best value among the designs meeting every other constraint.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import solve

from .reference import enumerate_designs
from .small_problems import box_problem, soft_joint_problem


def _reach(frequency_hz, speed):
    lo, hi = speed
    f = np.maximum(frequency_hz, 1e-300)
    return float(np.maximum(lo / f, f / hi).min())


def _best_with_others(problem, key, value_of, larger=False):
    """Best value of one constraint over the designs meeting every other constraint."""
    best = None
    for _, values in enumerate_designs(problem):
        others = [ok for name, ok in values["checks"].items() if name != key]
        if all(others):
            v = value_of(values)
            if best is None or (v > best if larger else v < best):
                best = v
    return best


def _problem(**design):
    data = box_problem().model_dump()
    data["design"].update(design)
    from mountopt.model.loading import load_problem_dict

    from .small_problems import catalog

    return load_problem_dict(data, catalog=catalog())


def test_deflection_diagnosis_is_the_best_deflection_with_every_other_constraint_met():
    # Today's main named the amount of an arbitrary design (6.87 mm where 3.64 mm was
    # achievable) or called it a "combination".
    free = _problem()
    best = _best_with_others(free, "static deflection", lambda v: v["compression"])
    problem = _problem(max_static_deflection=0.9 * best)
    assert _best_with_others(problem, "static deflection", lambda v: v["compression"]) == best
    result = solve(problem)
    assert result.status == "infeasible"
    text = f"raise max_static_deflection to {1e3 * best:.2f} mm"
    assert text in result.infeasibility.relax, result.infeasibility
    if result.infeasibility.constraint == "static deflection":
        # 1e-9: the evaluator's batched static solve against the kernel's.
        assert result.infeasibility.shortfall == pytest.approx(0.1 * best, rel=1e-6)


def test_tilt_diagnosis_is_the_best_tilt_with_every_other_constraint_met():
    free = _problem()
    best = _best_with_others(free, "tilt", lambda v: v["tilt"])
    problem = _problem(max_tilt=0.8 * best)
    result = solve(problem)
    assert result.status == "infeasible"
    assert f"raise max_tilt to {best:.3g} rad (or level with shims)" in (
        result.infeasibility.relax
    ), result.infeasibility


def test_the_named_constraint_is_the_smallest_single_relaxation():
    # Deflection and isolation limits both set: each blocking constraint is listed with its
    # exact best value.
    free = _problem()
    deflection = _best_with_others(free, "static deflection", lambda v: v["compression"])
    problem = _problem(max_static_deflection=0.97 * deflection, isolation_ratio=1.6)
    speed = problem.operation.speed_range
    candidates = {
        "static deflection": (
            _best_with_others(problem, "static deflection", lambda v: v["compression"]),
            0.97 * deflection,
        ),
        "isolation": (
            _best_with_others(
                problem, "isolation", lambda v: _reach(v["frequency_hz"], speed), larger=True
            ),
            1.6,
        ),
    }
    result = solve(problem)
    assert result.status == "infeasible"
    # The [design] limit the user added is named first; every blocking constraint is listed
    # with its exact relaxation.
    assert result.infeasibility.constraint == "static deflection"
    value, _ = candidates["static deflection"]
    assert f"raise max_static_deflection to {1e3 * value:.2f} mm" in result.infeasibility.relax
    ratio, _ = candidates["isolation"]
    if ratio is not None:
        assert f"accept isolation_ratio below {ratio:.4g}" in result.infeasibility.relax


def test_internal_joint_mode_in_the_window_is_named_not_blamed_on_the_mounts():
    # Soft joints (2e6 N/m) under a 200 kg head: an internal mode near 30 Hz sits in the
    # window [17.7, 84.9] Hz whatever the mounts. The message names the mode, its bodies and
    # joints and says no mount choice can move it, without certifying suspension modes.
    problem = soft_joint_problem()
    result = solve(problem)
    assert result.status == "infeasible"
    inf = result.infeasibility
    assert inf.constraint == "isolation"
    assert "internal mode" in inf.message and "J0" in inf.message and "J1" in inf.message
    assert "head" in inf.message
    assert "No mount choice can move it" in inf.message
    assert "semidefinite" not in inf.message and "softest assignment" not in inf.message
