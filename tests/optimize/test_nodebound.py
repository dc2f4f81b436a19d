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

import numpy as np
import pytest

from mountopt.batch.candidates import per_mount
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.nodebound import ForceBound, resultant_operator

from .random_nodes import random_machine, random_nodes, searched_against_enumeration


def test_identity_of_the_floor_force_holds_on_random_designs():
    for seed in range(6):
        problem, rng = random_machine(seed)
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
    search, boxes, lam, designs, n_rest = random_nodes(evaluator, depth, count, rng)
    bound = search.force.lower_bound(*boxes, lam)
    force, _ = evaluator.responses(designs)
    return bound, force.reshape(-1, n_rest).min(axis=1)


@pytest.mark.parametrize("seed", range(9))
def test_node_bound_never_exceeds_the_best_completion(seed):
    problem, rng = random_machine(seed)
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
        _, found = searched_against_enumeration(seed)
        pruned += found.pruned
    assert pruned > 0
