"""The explanation of a problem that only the stiffness tolerance makes infeasible (issue 19).

Two survivors in ``optimize/diagnose.explain``: the constraint ``"robustness"`` replaced by
None, and the shortfall ``1 − share`` read with an unknown share as 1 instead of 0 (so a
nominal optimum that no sampled mount set keeps feasible would report a shortfall of 0, "no
loss", while its message says 0.0 %). No selected test solved a robust problem that has no
robust design.

Reference: the box of ``small_problems`` with its isolation ratio at 0.999 of the best ratio
any design within the load ratings reaches, found by enumerating its 81 assignments with
the numpy kernel (``reference.enumerate_designs``). Every nominally feasible design is
checked at the stiff corner of the ±5 % box by the kernel (``reference.evaluate`` with
every stiffness × 1.05): it fails there, and a robust design is nominally feasible, so no
robust design exists; the soft corner (× 0.95) keeps it feasible, so its yield lies
strictly between 0 and 1.
"""

from __future__ import annotations

import functools
import re

import pytest

from mountopt.optimize import design_space, solve
from mountopt.optimize.diagnose import explain
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .reference import enumerate_designs, evaluate
from .small_problems import box_problem
from .test_diagnose import _reach

TOLERANCE = 0.05
SHARE = re.compile(r"stays feasible for (?P<percent>[0-9.]+) % of sampled")


@functools.cache
def _edge_problem():
    """The box at 0.999 of its best reachable isolation ratio, and the designs meeting it."""
    plain = box_problem()
    speed = plain.operation.speed_range
    rows = list(enumerate_designs(plain))
    reach = [_reach(v["frequency_hz"], speed) for _, v in rows]
    rated = [r for r, (_, v) in zip(reach, rows, strict=True) if v["checks"]["load range"]]
    ratio = 0.999 * max(rated)
    problem = box_problem(ratio=ratio)
    # A mode on the window's edge counts as inside: a design meets the ratio when its reach
    # is strictly above it.
    feasible = [
        (v["transmissibility"], names)
        for r, (names, v) in zip(reach, rows, strict=True)
        if v["checks"]["load range"] and r > ratio
    ]
    return problem, tuple(sorted(feasible, key=lambda row: row[0]))


def _corner(problem, names, factor) -> bool:
    """Whether one assignment is feasible with every mount stiffness × factor (kernel)."""
    types = {m: problem.catalog.lookup(t) for m, t in names.items()}
    return evaluate(problem, types, scale=dict.fromkeys(types, factor))["feasible"]


def test_a_nominal_optimum_lost_to_the_tolerance_is_explained_as_robustness():
    problem, feasible = _edge_problem()
    assert feasible  # nominally feasible
    for _, names in feasible:  # ... but none at the stiff corner of the box
        assert not _corner(problem, names, 1.0 + TOLERANCE), names
    _, optimum = feasible[0]
    assert _corner(problem, optimum, 1.0 - TOLERANCE)  # the soft corner keeps it
    result = solve(problem, robust=TOLERANCE)
    assert result.status == "infeasible"
    reason = result.infeasibility
    assert reason.constraint == "robustness", reason
    meet = "1 design meets" if len(feasible) == 1 else f"{len(feasible)} designs meet"
    assert reason.message.startswith(
        f"{meet} every constraint at nominal stiffness, but none for "
        f"every mount stiffness within ±{100 * TOLERANCE:.0f} %; the nominal optimum "
        f"({', '.join(optimum.values())}) stays feasible for "
    ), reason.message
    # The shortfall is the share of sampled mount sets the nominal optimum loses: strictly
    # inside (0, 1) by the two corners above, and the message's percentage of the share kept
    # (printed to 0.1 %: half a unit of its last digit).
    assert 0.0 < reason.shortfall < 1.0
    kept = float(SHARE.search(reason.message)["percent"])
    assert abs(kept - 100 * (1.0 - reason.shortfall)) <= 0.05 + 1e-9
    assert reason.relax[0] == f"accept a smaller tolerance than ±{100 * TOLERANCE:.0f} %"


@pytest.mark.parametrize("share", [0.0, None])
def test_a_nominal_optimum_no_sampled_mount_set_keeps_has_the_whole_share_as_shortfall(share):
    # A yield of 0 (or none estimated, printed as 0.0 %) loses every sampled mount set: the
    # shortfall is 1 − 0 = 1, as the message's 0.0 % says.
    problem, _ = _edge_problem()
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    search = search_types(evaluator, use_bounds=False, diagnose=True)
    assert search.best is not None
    reason = explain(space, evaluator, search, TOLERANCE, search, share)
    assert reason.constraint == "robustness"
    assert "stays feasible for 0.0 % of sampled mount sets" in reason.message
    assert reason.shortfall == 1.0
