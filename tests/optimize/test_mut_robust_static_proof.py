"""`optimize/robust.static_over_box`: the whole-box proof of the loads only without a tilt
or decoupling limit (issue 19).

Its docstring: the enclosures on sub-boxes prove the load ratings and the static deflection
(linear mounts, *no tilt or decoupling limit*); the enclosure bounds loads and compressions,
not the tilt or the decoupling, so with either limit the vertex check stays what it is and
the verdict must say it rests on the vertices. A mutant requiring both limits before
declining (``or`` → ``and``) survived: `test_solve_assumed` has neither limit. Reference:
the same problem without the limit is proven over the box (`test_solve_assumed`), so the
limit alone decides; both limits are set far from binding (the chosen design is the same).
"""

from __future__ import annotations

import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve

from .small_problems import box_problem, catalog
from .test_solve_assumed import PRICED

TOL = 0.15


@pytest.mark.parametrize(("limit", "value"), [("max_tilt", 1.0), ("min_decoupling", 0.01)])
def test_a_tilt_or_decoupling_limit_keeps_the_robust_loads_a_vertex_check(limit, value):
    data = box_problem(objective="cost", types=PRICED).model_dump()
    data["design"][limit] = value
    problem = load_problem_dict(data, catalog=catalog(PRICED))
    free = solve(box_problem(objective="cost", types=PRICED), robust=TOL)
    assert free.margins["robust"]["proven"] is True  # without the limit: proven over the box
    result = solve(problem, robust=TOL)
    assert result.status == "optimal", result.message
    assert [m.type for m in result.mounts] == [m.type for m in free.mounts]  # not binding
    robust = result.margins["robust"]
    assert robust["proven"] is False
    assert "proven over the whole box" not in robust["static"]
    assumed = result.search["assumed"]
    assert any("loads and compressions checked at the 2^4 = 16 vertices" in a for a in assumed)
    assert all(f"assumed {a}" in result.message for a in assumed)
