"""The node bound on T by expansion about the node's centre (:mod:`mountopt.optimize.centrebound`).

What is proven, on the random machines of ``test_nodebound.py`` (one body, and two bodies on
damped joints; one or two excitations; damped mounts; bands from near the suspension modes
to far above them):

- the bound never exceeds the smallest T of a node's completions, each completion's T
  computed by the engine on all 101 speeds, on thousands of random partial assignments
  (strictly: bound ≤ min T, 1e-12 relative for the engine's own rounding), and on every
  node of 34 inclined, anisotropic machines with the band just above their top mode
  (``test_nodebound_remainder.py``'s generator);
- each term is needed: with the linear spread (step 3) dropped the "bound" exceeds the
  truth on the random machines, with the remainder (step 2) dropped on four of the
  inclined ones (those tests fail if a term goes missing);
- it is not vacuous: positive on most random nodes;
- the search using it returns enumeration's optimum, and cuts nodes the bound about K̂ = 0
  (:mod:`mountopt.optimize.nodebound`) leaves.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.optimize import centrebound, design_space, discrete
from mountopt.optimize.centrebound import centre_bound
from mountopt.optimize.discrete import SearchOptions, TypeSearch, search_types
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.nodebound import ForceBound

from .random_nodes import (
    node_boxes,
    random_machine,
    random_nodes,
    searched_against_enumeration,
)
from .test_nodebound_remainder import _coupled_machine


def _truth(evaluator, designs, quantity: str) -> np.ndarray:
    """Each design's T, or its floor force as the objective reads it (all 101 speeds)."""
    if quantity == "floor_force":
        return evaluator.floor_force(designs)
    return evaluator.responses(designs)[0]


def _nodes(evaluator, depth: int, count: int, rng, quantity: str = "transmissibility"):
    """Random prefixes of ``depth`` groups, their boxes and λ_max(K̂_hi), and the true
    smallest T over each one's completions (every completion on all 101 speeds)."""
    search, boxes, lam, designs, n_rest = random_nodes(evaluator, depth, count, rng)
    truth = _truth(evaluator, designs, quantity).reshape(-1, n_rest).min(axis=1)
    return search, boxes, lam, truth


def _all_nodes(seeds=range(9), depths=(1, 2, 3, 4), count=500, quantity="transmissibility"):
    for seed in seeds:
        problem, rng = random_machine(seed)
        evaluator = LayoutEvaluator(design_space(problem))
        if quantity == "floor_force" and not ForceBound(evaluator).floor_active:
            continue
        for depth in depths:
            if depth > len(evaluator.space.group_sizes):
                continue
            search, boxes, lam, truth = _nodes(evaluator, depth, count, rng, quantity)
            yield seed, depth, evaluator, search, boxes, lam, truth


def test_centre_bound_never_exceeds_the_best_completion():
    checked = positive = 0
    for seed, depth, evaluator, search, boxes, lam, truth in _all_nodes():
        bound = centre_bound(evaluator, search.force.q, boxes, lam)
        # every completion's T from the engine: 1e-12 relative for its rounding
        assert np.all(bound <= truth * (1 + 1e-12)), (seed, depth, np.max(bound / truth))
        checked += len(bound)
        positive += int((bound > 0).sum())
    assert checked > 4000
    assert positive > 0.3 * checked


def _drop(monkeypatch, term: str) -> None:
    """Set the linear spread (step 3) or the remainder's bound (step 2) to zero."""
    combine = centrebound._combine
    if term == "linear":
        monkeypatch.setattr(centrebound, "_combine", lambda s, lin, r: combine(s, 0 * lin, r))
    else:
        monkeypatch.setattr(centrebound, "_combine", lambda s, lin, r: combine(s, lin, 0 * r))


def test_dropping_the_linear_spread_gives_a_false_bound(monkeypatch):
    _drop(monkeypatch, "linear")
    worst = 0.0
    for _, _, evaluator, search, boxes, lam, truth in _all_nodes(range(6), (1, 2, 3), 200):
        bound = centre_bound(evaluator, search.force.q, boxes, lam)
        worst = max(worst, float(np.max(bound / truth)))
    assert worst > 1.0 + 1e-6


def _every_node(evaluator, quantity="transmissibility"):
    """(boxes, λ_max(K̂_hi), min T over the completions) of every prefix of every depth."""
    search = TypeSearch(evaluator, SearchOptions("transmissibility"))
    sizes = [int(n) for n in search.sizes]
    everything = np.array(list(itertools.product(*map(range, sizes))), dtype=np.int64)
    force = _truth(evaluator, everything, quantity)
    for depth in range(1, len(sizes)):
        prefixes = np.array(list(itertools.product(*map(range, sizes[:depth]))), dtype=np.int64)
        boxes, lam = node_boxes(search, prefixes)
        # ``everything`` is lexicographic: the completions of a prefix are one block
        truth = force.reshape(len(prefixes), -1).min(axis=1)
        yield search, boxes, lam, truth


def test_centre_bound_holds_on_every_node_of_coupled_machines():
    """The inclined, anisotropic machines of ``test_nodebound_remainder.py`` with the band
    just above the stiffest completion's top mode: every prefix of every depth."""
    checked = 0
    for seed in (*range(30), *REST_DECIDES):
        for search, boxes, lam, truth in _every_node(_coupled_machine(seed)):
            bound = centre_bound(search.evaluator, search.force.q, boxes, lam)
            assert np.all(bound <= truth * (1 + 1e-12)), seed  # engine rounding, as above
            checked += len(bound)
    assert checked > 1000


#: Seeds of :func:`_coupled_machine` where the bound without its remainder exceeds the best
#: completion (found among seeds 0–139: 16 of them, by up to 22 %).
REST_DECIDES = (36, 60, 80, 85)


@pytest.mark.parametrize("seed", REST_DECIDES)
def test_dropping_the_remainder_gives_a_false_bound(monkeypatch, seed):
    _drop(monkeypatch, "rest")
    worst = 0.0
    for search, boxes, lam, truth in _every_node(_coupled_machine(seed)):
        bound = centre_bound(search.evaluator, search.force.q, boxes, lam)
        worst = max(worst, float(np.max(bound / truth)))
    assert worst > 1.0 + 1e-6


def test_search_with_the_centre_bound_equals_enumeration_and_cuts_more(monkeypatch):
    """Against enumeration; and with the centre bound switched off the same search cuts
    fewer designs by bounds (the centre bound is used and cuts what the other leaves)."""
    more = 0
    for seed in range(6):
        evaluator, found = searched_against_enumeration(seed)
        with monkeypatch.context() as patch:
            patch.setattr(discrete, "centre_bound", lambda ev, q, boxes, lam, **kw: 0 * lam)
            without = search_types(evaluator, "transmissibility", batch=16)
        assert without.objective == found.objective
        more += found.pruned - without.pruned
    assert more > 0


def test_floor_force_centre_bound_never_exceeds_the_best_completion():
    """The ``floor_force`` form (peak of the ellipse, in newtons) on the random machines and on
    every node of the coupled ones; and with its linear spread dropped it is false."""
    checked = positive = 0
    for seed, depth, evaluator, search, boxes, lam, truth in _all_nodes(
        range(6), quantity="floor_force", count=200
    ):
        bound = centre_bound(evaluator, search.force.q, boxes, lam, quantity="floor_force")
        # every completion's floor force from the engine: 1e-12 relative for its rounding
        assert np.all(bound <= truth * (1 + 1e-12)), (seed, depth, np.max(bound / truth))
        checked += len(bound)
        positive += int((bound > 0).sum())
    for seed in (*range(10), *REST_DECIDES):
        evaluator = _coupled_machine(seed)
        if not ForceBound(evaluator).floor_active:
            continue
        for search, boxes, lam, truth in _every_node(evaluator, "floor_force"):
            bound = centre_bound(evaluator, search.force.q, boxes, lam, quantity="floor_force")
            assert np.all(bound <= truth * (1 + 1e-12)), seed
            checked += len(bound)
    assert checked > 1500
    assert positive > 0.3 * checked


def test_floor_force_centre_bound_without_its_spread_is_false(monkeypatch):
    _drop(monkeypatch, "linear")
    worst = 0.0
    for _, _, evaluator, search, boxes, lam, truth in _all_nodes(
        range(4), (1, 2), 150, quantity="floor_force"
    ):
        bound = centre_bound(evaluator, search.force.q, boxes, lam, quantity="floor_force")
        worst = max(worst, float(np.max(bound / truth)))
    assert worst > 1.0 + 1e-6


def test_floor_force_centre_is_exact_for_a_zero_box():
    """With lo = hi (a complete design) the spread and the remainder vanish and the bound at
    the bound's speeds is the design's own peak floor force there: ≤ its objective, and
    equal to it at every speed: a wrong phase θ (a flipped sign, the real part alone) gives
    less than the ellipse's semi-major axis and fails."""
    problem, rng = random_machine(0)
    evaluator = LayoutEvaluator(design_space(problem))
    search, boxes, lam, truth = _nodes(
        evaluator, len(evaluator.space.group_sizes), 50, rng, "floor_force"
    )
    bound = centre_bound(evaluator, search.force.q, boxes, lam, quantity="floor_force")
    assert np.all(bound <= truth * (1 + 1e-12))
    every = tuple(range(len(evaluator.speed_omega)))
    full = centre_bound(evaluator, search.force.q, boxes, lam, speeds=every, quantity="floor_force")
    # the bound takes off its rounding margin (ROUNDING = 1e-9 of |f₀|); two direct solves
    # of the same well-conditioned system agree to ~1e-14
    np.testing.assert_allclose(full, truth, rtol=2 * centrebound.ROUNDING)
