"""Mode shapes of frequency-table designs (``natural_modes(vectors=True)`` through the
own-frequency iteration): each returned shape solves the eigen-equation of the stiffness at
its own mode's frequency, Ĉ(ω_r) v_r = ω_r² v_r with |v_r| = 1, and the frequencies equal
those computed without shapes. Written for issue 19: no selected test asked for the shapes of
a tabled design.
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes, stiffness_at
from mountopt.optimize import design_space

from .cases import box


def test_tabled_shapes_solve_the_eigen_equation_at_their_own_frequency():
    evaluator = BatchEvaluator(design_space(box("tables", point=False, speed=(20.0, 40.0))))
    layout, tables = evaluator.layout, evaluator.candidates
    choices = np.array(list(itertools.product(range(3), repeat=4)))[::5]
    mounts = evaluator.space.mount_indices(choices)
    tabled = tables.has_table(mounts).any(axis=1)
    assert tabled.any() and not tabled.all()  # both paths in one batch (Ĉ(ω) = Ĉ untabled)
    k = evaluator.operating_point(choices).stiffness
    factor = np.ones(mounts.shape)
    w2, _ = natural_modes(layout, tables, mounts, k, factor)
    w2v, v = natural_modes(layout, tables, mounts, k, factor, vectors=True)
    # eigh and eigvalsh of the same matrices, iterated to 1e-12: 1e-11 relative
    np.testing.assert_allclose(w2v, w2, rtol=1e-11, atol=0.0)
    n = w2.shape[1]
    for d in range(len(choices)):
        omega = np.sqrt(w2v[d])
        freq = (omega / (2 * np.pi))[None, :]
        k_at = stiffness_at(tables, mounts[d : d + 1], k[d : d + 1], factor[d : d + 1], freq)
        c_at = layout.stiffness(k_at[0])  # (n, n, n): Ĉ at each mode's own frequency
        for r in range(n):
            vec = v[d, :, r]
            assert abs(np.linalg.norm(vec) - 1.0) <= 1e-12
            # The shape is the eigenvector at the previous iterate (≤ 1e-12 relative away in
            # ω); the tables are smooth, so the residual is ~1e-12 |Ĉ|: 1e-9 leaves margin.
            scale = np.abs(c_at[r]).max()
            np.testing.assert_allclose(c_at[r] @ vec, w2v[d, r] * vec, atol=1e-9 * scale)
