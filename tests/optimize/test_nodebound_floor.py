"""The node bound on the ``floor_force`` objective (:mod:`mountopt.optimize.nodebound`,
section "The floor force").

The floor force is max over the speeds and excitations of peak(f) = max_t |Re(f e^{iΩt})|
(:func:`mountopt.dynamics.excitation.peak_force`), not A·T, so the bound is its own:
peak(f) ≥ max(|Re f₁|, |Im f₁|) − ‖r‖. What is proven:

- peak is a norm with |v|/√2 ≤ peak(v) ≤ |v| and peak(v) ≥ max(|Re v|, |Im v|), the three
  facts the proof uses, on 20,000 random complex vectors;
- the bound never exceeds the smallest floor force of a node's completions, each completion's
  floor force computed by the engine as ``analyze`` reads it (all 101 speeds of the running
  case), on thousands of random partial assignments of the machines of ``test_nodebound``
  (one body and two, one or two excitations, damped mounts) and on every node of the coupled
  machines of ``test_nodebound_remainder``, where the first-order term alone is too large;
- it is not vacuous (positive on most one-body nodes), and the search with the
  ``floor_force`` objective returns enumeration's optimum while the bound cuts nodes (the
  same search with the floor bound switched off cuts fewer);
- the docstring's counterexample for the displacement (no node bound there) holds.
"""

from __future__ import annotations

import copy
import itertools
import time

import numpy as np
import pytest

from mountopt.dynamics.excitation import peak_force
from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .random_nodes import random_machine
from .test_nodebound_remainder import DECISIVE_SEEDS, _coupled_machine

#: The engine's floor force against itself in other batch shapes: 1e-12 relative.
RTOL = 1e-12


def test_peak_force_facts_the_bound_uses():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(20000, 3)) + 1j * rng.normal(size=(20000, 3)) * rng.uniform(0, 3, 1)
    u = rng.normal(size=(20000, 3)) + 1j * rng.normal(size=(20000, 3))
    peak, norm = peak_force(v), np.linalg.norm(v, axis=1)
    # 1e-12: the closed-form eigenvalue against norms of the same floats
    assert np.all(peak <= norm * (1 + 1e-12))
    assert np.all(peak >= norm / np.sqrt(2) * (1 - 1e-12))
    largest = np.maximum(np.linalg.norm(v.real, axis=1), np.linalg.norm(v.imag, axis=1))
    assert np.all(peak >= largest * (1 - 1e-12))
    assert np.all(peak_force(v + u) <= (peak + peak_force(u)) * (1 + 1e-12))  # triangle
    # and it is the cycle's maximum (sampled at 2,000 phases: below it by at most ~1e-6)
    t = np.linspace(0, 2 * np.pi, 2000)
    sampled = np.linalg.norm(np.einsum("di,t->dti", v[:50], np.exp(1j * t)).real, axis=2)
    assert np.allclose(sampled.max(axis=1), peak[:50], rtol=1e-5)


def _nodes(evaluator, prefixes):
    """(floor-force bound, min floor force over the completions) of each prefix, (N,) each."""
    search = TypeSearch(evaluator, SearchOptions("floor_force"))
    assert search.force.floor_active
    sizes = [int(n) for n in search.sizes]
    depth = prefixes.shape[1]
    lo, hi = search._ranges(prefixes, search.k_lo, search.k_hi)
    b_lo, b_hi = search._ranges(prefixes, search.b, search.b)
    lam = np.linalg.eigvalsh(evaluator._stiffness(hi, whitened=True))[:, -1]
    bound = search.force.lower_bound(lo, hi, b_lo, b_hi, lam, "floor_force")
    rest = np.array(list(itertools.product(*map(range, sizes[depth:]))), dtype=np.int64)
    designs = np.hstack(
        [np.repeat(prefixes, len(rest), axis=0), np.tile(rest, (len(prefixes), 1))]
    ).astype(np.int64)
    force = evaluator.floor_force(designs)
    return bound, force.reshape(len(prefixes), len(rest)).min(axis=1)


@pytest.mark.parametrize("seed", range(9))
def test_floor_force_bound_never_exceeds_the_best_completion(seed):
    problem, rng = random_machine(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    sizes = evaluator.space.group_sizes
    positive = checked = 0
    for depth in (1, 2, 3, 4):
        prefixes = np.unique(
            np.stack([rng.integers(0, sizes[g], 300) for g in range(depth)], axis=1), axis=0
        )
        bound, truth = _nodes(evaluator, prefixes)
        assert np.all(bound <= truth * (1 + RTOL)), (seed, depth, (bound / truth).max())
        positive += int((bound > 0).sum())
        checked += len(bound)
    # two bodies: the joints' modes lie above the band, the bound is off there (its limits)
    assert seed % 3 == 2 or positive > 0.5 * checked


@pytest.mark.parametrize("seed", DECISIVE_SEEDS)
def test_floor_force_bound_holds_on_every_node_where_the_remainder_decides(seed):
    evaluator = _coupled_machine(seed)
    sizes = [int(n) for n in evaluator.space.group_sizes]
    for depth in range(1, len(sizes)):
        prefixes = np.array(list(itertools.product(*map(range, sizes[:depth]))), dtype=np.int64)
        bound, truth = _nodes(evaluator, prefixes)
        assert np.all(bound <= truth * (1 + RTOL)), (seed, depth, (bound / truth).max())


def _search(evaluator, floor_bound: bool):
    search = TypeSearch(evaluator, SearchOptions("floor_force", batch=16))
    if not floor_bound:
        search.force = copy.copy(search.force)
        search.force.floor_active = False
    return search.run(search.roots(), time.perf_counter())


def test_search_with_the_floor_force_bound_equals_enumeration_and_cuts():
    gained = 0
    for seed in range(6):
        problem, _ = random_machine(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        found = _search(evaluator, floor_bound=True)
        without = _search(evaluator, floor_bound=False)
        plain = search_types(
            evaluator, "floor_force", keep=10**6, use_bounds=False, use_symmetry=False
        )
        assert plain.best is not None
        # same solves in other batch shapes: 1e-12 relative
        assert found.objective == pytest.approx(plain.objective, rel=1e-12, abs=0.0)
        best = [tuple(c) for v, c in plain.ranked if v <= plain.objective * (1 + 1e-12)]
        assert tuple(found.best) in best
        assert found.evaluated + found.pruned + found.orbits_skipped == evaluator.space.size
        gained += found.pruned - without.pruned
    assert gained > 0  # the floor-force bound cuts nodes the other bounds leave


def test_displacement_counterexample_of_the_docstring_holds():
    # nodebound's docstring: above every mode |u| is not monotone in the stiffness, so the
    # displacement gets no node bound. Vertical translation and pitch of one body, plain numpy.
    mass, inertia, arm = 100.0, 10.0, 0.5
    omega = 2 * np.pi * 33.9
    force, point = np.array([1.0, 0.726]), np.array([1.0, 0.0829])  # (y, θ) components

    def response(k1, k2):
        coupling = (k2 - k1) * arm
        k = np.array([[k1 + k2, coupling], [coupling, (k1 + k2) * arm**2]])
        m = np.diag([mass, inertia])
        top = np.sqrt(np.linalg.eigvals(np.linalg.solve(m, k)).real.max()) / (2 * np.pi)
        return abs(point @ np.linalg.solve(k - omega**2 * m, force)), top

    soft, top_soft = response(5.19e5, 1.17e4)
    stiff, top_stiff = response(8.97e5, 1.37e4)
    mass_line = abs(point @ (force / [mass, inertia])) / omega**2
    assert top_soft < top_stiff < 33.9  # both above every mode
    assert stiff < 0.5 * soft < soft < mass_line  # stiffer in every spring, and less motion
