"""A frequency-table design with free motions: the own-frequency iteration starts from the
eigen-solver's ω², which round-off makes slightly negative (about −1e-13 here) for a free
motion; those modes must come back as 0 to round-off, not NaN, and the others as fixed points
of their own frequency.

Machine: the 600 kg box of ``batch/cases.box("tables")`` with one mount kept (the other three
scaled to zero stiffness by ``factor`` and ``k``): a single three-axis spring at a point holds
the three translations, so the three rotations about that point are free motions (ω = 0).
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes, stiffness_at
from mountopt.optimize import design_space

from .cases import box


def test_free_motions_of_a_tabled_design_come_back_zero_and_the_others_fixed_points():
    evaluator = BatchEvaluator(design_space(box("tables", point=False, speed=(20.0, 40.0))))
    layout, tables = evaluator.layout, evaluator.candidates
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    mounts = evaluator.space.mount_indices(choices)
    k = evaluator.operating_point(choices).stiffness
    factor = np.zeros(mounts.shape)
    factor[:, 3] = 1.0  # only the fourth mount carries stiffness
    k = k * factor[:, :, None]
    start = np.linalg.eigvalsh(layout.stiffness(k))
    rows = np.flatnonzero(tables.has_table(mounts)[:, 3] & (start[:, 0] < 0.0))
    assert rows.size  # the case this test is about: round-off below zero on a tabled design
    w2, _ = natural_modes(layout, tables, mounts[rows], k[rows], factor[rows])
    assert np.all(np.isfinite(w2)) and np.all(w2 >= 0.0)
    # free: round-off of eigvalsh, ≈ ε ω²_max (measured ≤ 1e-12 of it); 1e-9 of ω²_max
    assert np.all(w2[:, :3] <= 1e-9 * w2[:, -1:])
    assert np.all(w2[:, 3:] > 100.0)  # the held motions (≥ 168 here) [rad²/s²]
    for d, row in enumerate(rows):
        for w in np.sqrt(w2[d, 3:]):  # fixed points ω = √λ_j(Ĉ(ω)), as the iteration stops
            freq = np.array([[w / (2 * np.pi)]])
            k_at = stiffness_at(
                tables, mounts[row : row + 1], k[row : row + 1], factor[row : row + 1], freq
            )[:, 0]
            roots = np.sqrt(np.clip(np.linalg.eigvalsh(layout.stiffness(k_at))[0], 0, None))
            assert np.min(np.abs(roots - w)) <= 1e-10 * w
