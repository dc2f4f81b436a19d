"""Response bounds in the diagnosis of an infeasible problem, against brute force (issue 19).

Two survivors in ``optimize/closest.diagnose_leaves``: no selected test diagnosed a problem
with a response bound (``max_transmissibility``, ``max_displacement``, ``max_floor_motion``),
so the branch that solves the responses of the designs failing at most one screened
constraint never ran (the recount of the failed flags replaced by ``sum(None)``, and the
displacement stored under another key, both passed).

Reference: the box of ``small_problems`` with a response point and a floor excitation, every
one of its 81 assignments analysed by the numpy kernel (``reference.enumerate_designs``:
``analyze_study`` for T, ``response_direct`` and ``floor_response`` per design on the same
101-point grids). For each bound alone, the best value among the designs meeting every other
constraint (isolation and the load ratings) is what the diagnosis must name; the bound is
set to 0.9 of it, so no design is feasible and this bound alone blocks.
"""

from __future__ import annotations

import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve

from .reference import enumerate_designs
from .small_problems import box_problem, catalog

#: Bound → the reference's value of it (``reference.evaluate``).
QUANTITY = {
    "max_transmissibility": "transmissibility",
    "max_displacement": "displacement",
    "max_floor_motion": "floor_motion",
}


def _problem(**limits):
    """The box with a response point on it and a vertical-ish floor excitation of 10 µm."""
    data = box_problem().model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box", **limits)
    data["floor_excitations"] = [
        {"name": "floor", "direction": [0.0, 1.0, 0.2], "displacement": 1e-5}
    ]
    return load_problem_dict(data, catalog=catalog())


@pytest.fixture(scope="module")
def best_with_others() -> dict[str, float]:
    """Per bound, its best value over the designs meeting isolation and the load ratings."""
    rows = [values for _, values in enumerate_designs(_problem())]
    others = [v for v in rows if v["checks"]["isolation"] and v["checks"]["load range"]]
    assert 0 < len(others) < len(rows)  # the other constraints bite, and leave designs
    return {key: min(v[name] for v in others) for key, name in QUANTITY.items()}


@pytest.mark.parametrize("key", list(QUANTITY))
def test_a_response_bound_below_every_design_is_diagnosed_with_the_best_reachable_value(
    key, best_with_others
):
    best = best_with_others[key]
    limit = 0.9 * best
    result = solve(_problem(**{key: limit}))
    assert result.status == "infeasible"
    reason = result.infeasibility
    assert reason.constraint == key, reason
    # The only blocking constraint: the relaxation names the brute-force best (4 digits).
    assert reason.relax == (f"raise {key} to {best:.4g}",), reason
    assert reason.message.startswith(f"{key} = {limit:.4g} cannot be met: ")
    assert reason.message.endswith(f" reaches {best:.4g}")
    # Batched responses of the search against per-design kernel solves on the same grid:
    # they agree to ~1e-12 relative; 1e-6 of the shortfall (a tenth of the value) is far
    # above that and far below the gap to the next design's value (0.09 % for the
    # displacement, 8 % and 11 % for the others).
    assert reason.shortfall == pytest.approx(best - limit, rel=1e-6)
