"""Frequency-table modes each at its own frequency, to the iteration's own tolerance (issue 19).

`batch/test_tables.py` compares the batched frequencies with ``analyze``; a mutant that
stopped the fixed-point iteration ω ← ω_j(C(ω)) as soon as one (design, mode) was left
(instead of none) passed, the last mode left one or more steps short. Checked here on
each design alone (so one mode is often the last one iterating): every returned ω is a
fixed point, ω = √λ_j(Ĉ(ω)) for its mode j, to 1e-10 relative (the iteration stops at a
step of 1e-12 relative; the contraction of these tables is far below 1, so a converged
mode's residual is near that).
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes, stiffness_at
from mountopt.optimize import design_space

from .cases import box


def test_every_tabled_mode_is_a_fixed_point_of_its_own_frequency():
    problem = box("tables", point=False, speed=(20.0, 40.0))
    evaluator = BatchEvaluator(design_space(problem))
    layout, tables = evaluator.layout, evaluator.candidates
    worst = 0.0
    for choice in itertools.product(range(3), repeat=4):
        mounts = evaluator.space.mount_indices(np.array([choice]))
        k = evaluator.operating_point(np.array([choice])).stiffness
        factor = np.ones(mounts.shape)
        omega2, _ = natural_modes(layout, tables, mounts, k, factor)
        omega = np.sqrt(omega2[0])
        for w in omega:
            k_at = stiffness_at(tables, mounts, k, factor, np.array([[w / (2 * np.pi)]]))[:, 0]
            roots = np.sqrt(np.clip(np.linalg.eigvalsh(layout.stiffness(k_at))[0], 0.0, None))
            worst = max(worst, float(np.min(np.abs(roots - w)) / w))
    assert worst <= 1e-10, worst
