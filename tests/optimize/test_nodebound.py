"""The node bound on T above the suspension modes (:mod:`mountopt.optimize.nodebound`).

What is proven, on random machines whose running band lies above their suspension modes
(one body, and two bodies joined by damped joints; one or two excitations; damped mounts):

- the identity f = Q(K̂ + iΩB̂)y the bound rests on: |Q(F̂ + Ω²y)| with y from an independent
  dense solve equals the engine's floor force at random speeds (1e-9 relative: two direct
  solves of well-conditioned systems);
- the bound never exceeds the smallest T of the node's completions, each completion's T
  computed by the engine on all 101 speeds, on thousands of random partial assignments
  (strictly: bound ≤ min T, 1e-12 relative for the engine's own rounding);
- it is not vacuous on one body (positive on most nodes, within a factor of the truth at the
  leaves; with two bodies the joints' internal modes lie above the band and the bound is
  off there, by its limits), and the search using it returns enumeration's optimum while
  cutting nodes by it.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.batch.candidates import per_mount
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.nodebound import ForceBound, resultant_operator

from .small_problems import box_problem, catalog, symmetric_data
from .test_parallel import _random_types


def _machine(seed: int):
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


def test_identity_of_the_floor_force_holds_on_random_designs():
    for seed in range(6):
        problem, rng = _machine(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        q = resultant_operator(evaluator)
        assert q is not None
        lay = evaluator.layout
        sizes = evaluator.space.group_sizes
        choices = rng.integers(0, sizes, size=(20, len(sizes)))
        screen = evaluator.screen(choices)
        b = per_mount(evaluator.candidates.b, screen.choice)
        k_hat = lay.c0_hat + np.einsum("dsa,saij->dij", screen.stiffness, lay.basis_hat)
        b_hat = lay.b0_hat + np.einsum("dsa,saij->dij", b, lay.basis_hat)
        for index in rng.integers(0, 101, 4):
            omega = evaluator.speed_omega[index]
            force, _ = evaluator.responses(choices, screen=screen, speeds=[index])
            z = k_hat + 1j * omega * b_hat - omega**2 * np.eye(lay.n)
            y = np.linalg.solve(z[:, None], lay.loads_hat[None, :, :, None])[..., 0]  # (d, E, n)
            f = np.einsum("bi,dei->deb", q, lay.loads_hat[None] + omega**2 * y)
            ratio = (np.linalg.norm(f, axis=2) / lay.amplitudes).max(axis=1)
            np.testing.assert_allclose(ratio, force, rtol=1e-9)


def _bounds_and_truth(evaluator, depth: int, count: int, rng):
    search = TypeSearch(evaluator, SearchOptions("transmissibility"))
    sizes = search.sizes
    prefixes = np.unique(
        np.stack([rng.integers(0, sizes[g], count) for g in range(depth)], axis=1), axis=0
    )
    lo, hi = search._ranges(prefixes, search.k_lo, search.k_hi)
    b_lo, b_hi = search._ranges(prefixes, search.b, search.b)
    lam = np.linalg.eigvalsh(evaluator._stiffness(hi, whitened=True))[:, -1]
    bound = search.force.lower_bound(lo, hi, b_lo, b_hi, lam)
    rest = np.array(list(itertools.product(*[range(int(n)) for n in sizes[depth:]])))
    designs = np.hstack(
        [np.repeat(prefixes, len(rest), axis=0), np.tile(rest, (len(prefixes), 1))]
    ).astype(np.int64)
    force, _ = evaluator.responses(designs)
    return bound, force.reshape(len(prefixes), len(rest)).min(axis=1)


@pytest.mark.parametrize("seed", range(9))
def test_node_bound_never_exceeds_the_best_completion(seed):
    problem, rng = _machine(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    assert ForceBound(evaluator).active
    positive = checked = 0
    for depth in (1, 2, 3, 4):
        bound, truth = _bounds_and_truth(evaluator, depth, 300, rng)
        assert np.all(bound <= truth * (1 + 1e-12)), (seed, depth)
        positive += int((bound > 0).sum())
        checked += len(bound)
        if depth == 4 and seed % 3 != 2:  # complete: the bound is within a factor of T
            # (weak near the modes, σ ≪ Ω²; 0.2–0.9 well above them)
            assert np.median(bound / truth) > 0.05
    # Two bodies: the joints' internal modes lie above the band, where the bound does not
    # apply (its limits), so only soundness is asserted there.
    assert seed % 3 == 2 or positive > 0.5 * checked


def test_search_with_the_node_bound_equals_enumeration_and_cuts():
    pruned = 0
    for seed in range(6):
        problem, _ = _machine(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        found = search_types(evaluator, "transmissibility", batch=16)
        plain = search_types(
            evaluator, "transmissibility", keep=10**6, use_bounds=False, use_symmetry=False
        )
        assert plain.best is not None
        # same solves in other batch shapes: 1e-12 relative
        assert found.objective == pytest.approx(plain.objective, rel=1e-12, abs=0.0)
        assert found.evaluated + found.pruned + found.orbits_skipped == evaluator.space.size
        pruned += found.pruned
    assert pruned > 0
