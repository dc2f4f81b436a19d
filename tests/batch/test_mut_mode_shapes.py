"""The batched mode shapes (``batch/modes.natural_modes(vectors=True)``, used for the
decoupling limit) against the frequencies alone and the eigen-equation.
Written for issue 19: no selected test asked for the shapes (a mutant returning None there
survived)."""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem


def test_the_whitened_shapes_solve_the_eigen_equation_of_the_frequencies_alone():
    evaluator = BatchEvaluator(design_space(box_problem()))
    choices = np.array(list(itertools.product(range(3), repeat=4)))[::3]
    mounts = evaluator.space.mount_indices(choices)
    k = evaluator.operating_point(choices).stiffness
    factor = np.ones(mounts.shape)
    layout, tables = evaluator.layout, evaluator.candidates
    w2, none = natural_modes(layout, tables, mounts, k, factor)
    w2v, v = natural_modes(layout, tables, mounts, k, factor, vectors=True)
    assert none is None
    # eigh and eigvalsh of the same matrices: the same LAPACK reduction, 1e-12 relative
    np.testing.assert_allclose(w2v, w2, rtol=1e-12, atol=1e-12 * np.abs(w2).max())
    c_hat = layout.stiffness(k)
    for d in range(len(choices)):  # C v = v diag(w2), v orthonormal; scale 1e-10 of |C|
        np.testing.assert_allclose(v[d].T @ v[d], np.eye(6), atol=1e-12)
        scale = np.abs(c_hat[d]).max()
        np.testing.assert_allclose(c_hat[d] @ v[d], v[d] * w2v[d], atol=1e-10 * scale)
