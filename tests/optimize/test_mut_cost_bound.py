"""The cost bound of the type search: chosen prices plus the cheapest completion, applied only
when bounds are on and the objective is ``cost`` (``optimize/discrete.TypeSearch.
_cost_bound_data``; issue 19).

Survivors of ``_cost_bound_data`` (changed this round: it is skipped when a candidate has no
price): the bound switched off for ``cost`` (mutmut_4, _5 on the objective's name, _9 on the
price test) or on without bounds (mutmut_6). The optimum is the same either way, so only the
search's own counts tell them apart; no test read them under ``cost``.

Reference, by hand: the box of ``small_problems`` at 100–200 Hz with prices 10, 12 and 15 per
mount (soft, medium, hard). The cheapest design, four soft mounts at 40, is feasible (checked
against the enumeration) and every other costs at least 42. With one node expanded per step
(``batch=1``) and the cheapest child first, the walk goes down the soft branch; expanding
(soft, soft, soft) screens its three leaves at once, and from then on every other node's
chosen prices plus the cheapest completion is at least 42 > 40: all 78 other designs are cut
unevaluated. With ``use_bounds=False`` every one of the 81 designs is screened.
"""

from __future__ import annotations

import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .reference import best_design
from .small_problems import box_problem


@pytest.fixture(scope="module")
def problem():
    return box_problem(objective="cost", speed=(100.0, 200.0))


def _search(problem, use_bounds: bool):
    evaluator = LayoutEvaluator(design_space(problem))
    return search_types(
        evaluator, objective="cost", batch=1, keep=1, use_bounds=use_bounds, use_symmetry=False
    )


def test_the_cost_bound_cuts_everything_dearer_than_the_first_cheapest_design(problem):
    value, design = best_design(problem)
    assert value == 40.0 and set(design.values()) == {"soft"}  # four soft mounts, feasible
    result = _search(problem, use_bounds=True)
    assert result.objective == 40.0 and result.best.tolist() == [0, 0, 0, 0]
    assert (result.evaluated, result.pruned) == (3, 78)


def test_without_bounds_every_design_is_screened(problem):
    result = _search(problem, use_bounds=False)
    assert result.objective == 40.0
    assert (result.evaluated, result.pruned) == (81, 0)
