"""Random machines and random nodes of the type search, for the node-bound tests.

``test_nodebound.py``, ``test_centrebound.py`` and ``test_nodebound_floor.py`` test bounds on
the same random machines (one body, or two bodies on damped joints; one or two excitations;
bands from near the suspension modes to far above them) at the same random nodes: prefixes
of ``depth`` groups drawn from the seeded generator, the node's stiffness and damping boxes,
λ_max(K̂_hi), and every completion of each prefix (to be judged by the engine).
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .small_problems import box_problem, catalog, symmetric_data
from .test_parallel import _random_types


def random_machine(seed: int):
    """A random box (or two bodies on joints), its band from near its modes to far above."""
    rng = np.random.default_rng(seed)
    types = _random_types(rng, int(rng.integers(4, 7)))
    if seed % 3 == 2:
        data = symmetric_data(two_bodies=True)
        data["bodies"][0]["cog"] = [float(rng.uniform(-0.2, 0.2)), 0.45, 0.05]
        for mount in data["mounts"]:
            mount["types"] = list(types)
    else:
        data = box_problem(
            x0=float(rng.uniform(-0.2, 0.2)), candidates=tuple(types), types=types
        ).model_dump()
    low = float(rng.uniform(18.0, 120.0)) if seed % 4 else float(rng.uniform(18.0, 30.0))
    data["operation"] = {"speed_range": [low, low * float(rng.uniform(1.2, 3.0))]}
    data["design"]["objective"] = "transmissibility"
    data["design"]["isolation_ratio"] = 1.2
    if seed % 2:
        body = data["bodies"][-1]["name"]
        data["excitations"] = [
            *data["excitations"],
            {
                "name": "g",
                "body": body,
                "at": [-0.3, 0.5, 0.2],
                "direction": [1.0, 0.3, -0.4],
                "amplitude": 40.0,
            },
        ]
    return load_problem_dict(data, catalog=catalog(types)), rng


def node_boxes(search: TypeSearch, prefixes: np.ndarray):
    """The nodes' boxes (k_lo, k_hi, b_lo, b_hi) and λ_max(K̂_hi) of each prefix."""
    lo, hi = search._ranges(prefixes, search.k_lo, search.k_hi)
    b_lo, b_hi = search._ranges(prefixes, search.b, search.b)
    lam = np.linalg.eigvalsh(search.evaluator._stiffness(hi, whitened=True))[:, -1]
    return (lo, hi, b_lo, b_hi), lam


def random_nodes(evaluator, depth: int, count: int, rng):
    """``count`` random prefixes of ``depth`` groups (unique, sorted) of a T search.

    Returns
    -------
    tuple
        The search, the boxes and λ_max of :func:`node_boxes`, every completion of every
        prefix (prefix by prefix, lexicographic; (P·R, groups) int64) and R, the number of
        completions of one prefix.
    """
    search = TypeSearch(evaluator, SearchOptions("transmissibility"))
    sizes = search.sizes
    prefixes = np.unique(
        np.stack([rng.integers(0, sizes[g], count) for g in range(depth)], axis=1), axis=0
    )
    boxes, lam = node_boxes(search, prefixes)
    rest = np.array(list(itertools.product(*[range(int(n)) for n in sizes[depth:]])))
    designs = np.hstack(
        [np.repeat(prefixes, len(rest), axis=0), np.tile(rest, (len(prefixes), 1))]
    ).astype(np.int64)
    return search, boxes, lam, designs, len(rest)


def searched_against_enumeration(seed: int):
    """The T search (bounds on, batches of 16) on random machine ``seed``, checked against
    enumeration (bounds and symmetry off): the same optimum to 1e-12 relative (the same
    solves in other batch shapes) and every design evaluated, cut or skipped as a mirror.

    Returns
    -------
    tuple
        The evaluator and the bounded search's result.
    """
    problem, _ = random_machine(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    found = search_types(evaluator, "transmissibility", batch=16)
    plain = search_types(
        evaluator, "transmissibility", keep=10**6, use_bounds=False, use_symmetry=False
    )
    assert plain.best is not None
    assert abs(found.objective - plain.objective) <= 1e-12 * abs(plain.objective), seed
    assert found.evaluated + found.pruned + found.orbits_skipped == evaluator.space.size, seed
    return evaluator, found
