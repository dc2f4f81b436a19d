"""Property: under the ``cost`` objective the bounded type search finds the cheapest feasible
design that plain enumeration finds, on 2,000 random priced instances (issue 19).

The cost bound (``optimize/discrete.TypeSearch._cost_bound_data`` and ``_cost_cut``) cuts a
node when its chosen prices plus the cheapest completion of the groups still open exceed the
best cost known. Survivor ``_cost_bound_data`` mutmut_20 summed the cheapest prices of the
first groups instead of the last (``cumsum(cheapest[::+1])[::-1]``): the same bound when
every group's cheapest price is equal, as on every box of the suite, and an over-estimate,
so an unsound cut, otherwise.

Instances: the 600 kg box of ``small_problems`` with four types at random integer prices
(5–29 per mount: ties are common, and sums are exact in floating point), each mount offering
a random subset of them (so the groups' cheapest prices differ), a random running-speed
range (about a third of the instances have no feasible design), and a random batch size.
Reference: the same search with ``use_bounds=False``, which screens every design (the
screen's feasibility is checked against the kernel elsewhere: ``test_solve.py``); the costs
must be equal exactly.
"""

from __future__ import annotations

import numpy as np

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .small_problems import TYPES, box_problem, catalog

FIRM = ([3.0e5, 6.0e5, 3.6e5], [300.0, 900.0, 300.0], [1000.0, 5000.0], 13.0)
NAMES = (*TYPES, "firm")


def _instance(rng):
    prices = rng.integers(5, 30, size=len(NAMES)).astype(float)
    base = {**TYPES, "firm": FIRM}
    types = {n: (*base[n][:3], float(p)) for n, p in zip(NAMES, prices, strict=True)}
    low = float(rng.uniform(8.0, 40.0))
    speed = (low, low * float(rng.uniform(1.2, 3.0)))
    data = box_problem(objective="cost", speed=speed, types=types).model_dump()
    for mount in data["mounts"]:
        offered = rng.choice(len(NAMES), size=int(rng.integers(1, 5)), replace=False)
        mount["types"] = [NAMES[i] for i in sorted(offered)]
    return load_problem_dict(data, catalog=catalog(types))


def test_the_cost_search_equals_enumeration_on_random_instances():
    rng = np.random.default_rng(20261224)
    feasible = 0
    for _ in range(2000):
        problem = _instance(rng)
        options = {"objective": "cost", "keep": 1, "use_symmetry": False}
        batch = int(rng.choice([1, 2, 7, 4096]))
        found = search_types(
            LayoutEvaluator(design_space(problem)), batch=batch, use_bounds=True, **options
        )
        plain = search_types(LayoutEvaluator(design_space(problem)), use_bounds=False, **options)
        assert found.objective == plain.objective
        assert (found.best is None) == (plain.best is None)
        feasible += plain.best is not None
    assert 1000 < feasible < 2000  # both outcomes are well represented
