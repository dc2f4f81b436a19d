"""Best-first order of the children for response objectives: the optimum is enumeration's.

What is proven, on random boxes (duplicate types, so objectives tie) with a design point, for
the transmissibility, displacement and floor_force objectives, with the children ordered at
every level above the leaves: the search's ``ranked`` equals that of the search without the
order, its optimum equals plain enumeration without bounds or symmetry (1e-12 relative: the
same solves in other batch shapes), every design is accounted for, and the order is a
permutation of the children that does differ from the plain order.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, discrete
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .small_problems import box_problem, catalog
from .test_parallel import _random_types, _ranked

OBJECTIVES = ("transmissibility", "displacement", "floor_force")


def _box(seed: int):
    rng = np.random.default_rng(100 + seed)
    types = _random_types(rng, int(rng.integers(4, 7)))
    data = box_problem(
        x0=float(rng.uniform(-0.2, 0.2)),
        speed=(float(rng.uniform(15, 35)), float(rng.uniform(40, 80))),
        ratio=float(rng.uniform(1.2, 1.6)),
        candidates=tuple(types),
        types=types,
    ).model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    data["design"]["objective"] = OBJECTIVES[seed % 3]
    problem = load_problem_dict(data, catalog=catalog(types))
    return LayoutEvaluator(design_space(problem)), OBJECTIVES[seed % 3], int(rng.integers(1, 6))


@pytest.mark.parametrize("seed", range(9))
def test_ordered_search_equals_enumeration(seed, monkeypatch):
    evaluator, objective, keep = _box(seed)
    monkeypatch.setattr(discrete, "ORDER_ABOVE", 10**6)  # no order
    unordered = search_types(evaluator, objective, keep=keep, batch=7)
    monkeypatch.setattr(discrete, "ORDER_ABOVE", 1)  # every level above the leaves
    ordered = search_types(evaluator, objective, keep=keep, batch=7)
    plain = search_types(evaluator, objective, keep=10**6, use_bounds=False, use_symmetry=False)
    assert _ranked(ordered) == _ranked(unordered)
    assert ordered.evaluated + ordered.pruned + ordered.orbits_skipped == evaluator.space.size
    if plain.best is None:
        assert ordered.best is None
        return
    assert ordered.objective == pytest.approx(plain.objective, rel=1e-12, abs=0.0)
    best = [c for v, c in _ranked(plain) if v <= plain.objective * (1 + 1e-12)]
    assert _ranked(ordered)[0][1] in best


def test_the_order_is_a_permutation_that_differs_from_the_plain_order():
    changed = 0
    for seed in range(6):
        evaluator, objective, _ = _box(seed)
        search = TypeSearch(evaluator, SearchOptions(objective))
        for depth in (1, 2):
            nodes = search.roots(depth)
            size = search.sizes[depth]
            children = np.hstack(
                [np.repeat(nodes, size, axis=0), np.tile(np.arange(size), len(nodes))[:, None]]
            )
            ordered = search._best_first(children)
            assert sorted(map(tuple, ordered)) == sorted(map(tuple, children))
            changed += int(not np.array_equal(ordered, children))
    assert changed > 0
