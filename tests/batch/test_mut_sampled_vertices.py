"""The yield of a design with more mounts than :data:`MAX_EXHAUSTIVE_MOUNTS` counts the
vertices of the tolerance box sampled with the caller's seed (``feasible_share(seed=...)``).

Machine: ``small_problems.row_data(18)`` (18 mounts, so 2¹⁸ vertices are sampled), all on the
soft type (feasible at nominal stiffness, partly infeasible at the vertices of ±10 %). The
reference judges each vertex of ``tolerance_vertices(18, seed)`` on its own by the eigenvalue
screen (``frequencies=True``), not by the batched inertia verdict ``feasible_share`` uses.
"""

from __future__ import annotations

import numpy as np

from mountopt.batch import BatchEvaluator, tolerance
from mountopt.optimize import design_space

from ..optimize.small_problems import load, row_data

TOL = 0.1


def test_the_sampled_vertices_are_those_of_the_given_seed():
    seed = 3  # not the default 0: a seed dropped on the way would sample other vertices
    evaluator = BatchEvaluator(design_space(load(row_data(18))))
    m = len(evaluator.space.mounts)
    assert m > tolerance.MAX_EXHAUSTIVE_MOUNTS
    choice = np.zeros(m, dtype=int)
    vertices, complete = tolerance.tolerance_vertices(m, seed)
    other, _ = tolerance.tolerance_vertices(m, 0)
    assert not complete and not np.array_equal(vertices, other)  # the seed matters
    corners = 1.0 - TOL + 2.0 * TOL * vertices
    screen = evaluator.screen(np.repeat(choice[None], len(corners), axis=0), corners)
    expected = int(screen.feasible.sum())
    assert 0 < expected < len(corners)
    got = tolerance.feasible_share(evaluator, choice, TOL, samples=0, seed=seed)
    assert got["corners"] == len(vertices)
    assert got["corners_feasible"] == expected
    assert got["feasible_share"] == expected / len(vertices)  # a share of counts: exact
