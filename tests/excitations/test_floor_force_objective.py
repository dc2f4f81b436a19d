"""The ``floor_force`` objective of ``solve``: the largest total floor force [N].

The search's optimum must be the best of a brute-force enumeration in which every design
is judged by ``analyze`` alone (its ``floor_force_n`` and its ``design_checks``), on a box
with a constant force, a rotating unbalance, a tabled firing torque at order 3 and a tabled
half-order force acting in two operating ranges.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt import analyze
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve

from ..batch.cases import catalog
from .test_engine_running import running_box

# solve re-checks its answer with the same kernel analyze uses: the optimum's objective is
# analyze's number to round-off; 1e-9 relative.
RTOL = 1e-9


def _box(objective: str, ratio: float) -> dict:
    """The running box with an idle range whose half order (15–18 Hz) sits above the soft
    designs' suspension modes: isolation then admits some assignments, not all."""
    data = running_box("linear", point=False).model_dump()
    data["operation"] = [
        {"name": "idle", "speed_range": [30.0, 36.0], "orders": [0.5, 1, 3]},
        {"name": "rated", "speed_range": [48.0, 62.0], "orders": [1, 3]},
    ]
    data["design"].update(objective=objective, isolation_ratio=ratio)
    return data


def _with_types(data, types):
    """The problem with each mount's type written in the file (analyze's design as written)."""
    mounts = [dict(m, type=t) for m, t in zip(data["mounts"], types, strict=True)]
    return load_problem_dict(dict(data, mounts=mounts), catalog=catalog("linear"))


def _brute_force(data):
    best = (np.inf, None)
    feasible = 0
    for types in itertools.product(*[m["types"] for m in data["mounts"]]):
        result = analyze(_with_types(data, types))
        if all(c.ok for c in result.design_checks):
            feasible += 1
            best = min(best, (result.floor_force_n, types))
    return best, feasible


@pytest.mark.parametrize(("ratio", "deflection"), [(1.1, 0.006), (1.3, None), (1.6, None)])
def test_floor_force_optimum_equals_brute_force(ratio, deflection):
    # a deflection limit rules out the softest designs: the optimum is then a mixed one
    data = _box("floor_force", ratio)
    if deflection is not None:
        data["design"]["max_static_deflection"] = deflection
    problem = load_problem_dict(data, catalog=catalog("linear"))
    (value, _), feasible = _brute_force(data)
    result = solve(problem)
    if feasible == 0:
        assert result.status == "infeasible"
        return
    assert 0 < feasible < 81  # the constraints bind: the optimum is not the unconstrained one
    assert result.status == "optimal"
    assert result.objective == pytest.approx(value, rel=RTOL)
    chosen = tuple(m.type for m in result.mounts)
    chosen_value = analyze(_with_types(data, chosen)).floor_force_n
    assert chosen_value == pytest.approx(value, rel=RTOL)


def test_floor_force_is_not_the_ratio():
    """Different objectives, different optima: the floor force weighs the Ω²-growing
    unbalance at the top speed, the ratio per unit amplitude does not."""
    by_force = solve(load_problem_dict(_box("floor_force", 1.2), catalog=catalog("linear")))
    by_ratio = solve(load_problem_dict(_box("transmissibility", 1.2), catalog=catalog("linear")))
    assert by_force.status == by_ratio.status == "optimal"
    assert by_force.objective > 1.0  # newtons, not a ratio
    assert by_ratio.objective < 10.0
