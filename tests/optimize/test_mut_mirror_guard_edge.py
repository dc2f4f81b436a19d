"""The sampled mirror guard of ``group_symmetries`` at its tolerance (issue 19).

Survivor ``optimize/symmetry.group_symmetries`` mutmut_26: ``mismatch < MIRROR_TOLERANCE``
for ``<=``. The docstring's contract is that sampled designs "agree with their mirror images
to MIRROR_TOLERANCE", the module's other comparisons (``_close``) and solve's mirror guard
accept a difference equal to it, and so must this one. A computed mismatch is never exactly
1e-9, so the guard's value is planted.

Reference: ``small_problems.symmetric_data``, symmetric about x = 0 and z = 0 by construction,
whose three permutations (z mirror, x mirror, half turn) the data checks accept.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space, symmetry
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import MIRROR_TOLERANCE, group_symmetries

from .small_problems import load, symmetric_data

#: The four mounts M1 (+,+), M2 (+,−), M3 (−,+), M4 (−,−): z mirror, x mirror, half turn.
MIRRORS = [[1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]]


def _found(monkeypatch, mismatch: float) -> list[list[int]]:
    space = design_space(load(symmetric_data()))
    evaluator = LayoutEvaluator(space)
    monkeypatch.setattr(symmetry, "mirror_mismatch", lambda *args: mismatch)
    return sorted(p.tolist() for p in group_symmetries(space, evaluator))


def test_the_machine_has_its_three_mirror_permutations():
    space = design_space(load(symmetric_data()))
    found = group_symmetries(space, LayoutEvaluator(space))  # the real guard, ~1e-15
    assert sorted(p.tolist() for p in found) == MIRRORS


@pytest.mark.parametrize(
    ("mismatch", "kept"),
    [
        (0.0, True),
        (MIRROR_TOLERANCE, True),  # equal to the tolerance: agreement
        (float(np.nextafter(MIRROR_TOLERANCE, np.inf)), False),  # one ulp above
        (np.inf, False),  # a quantity finite for a design and not for its image
    ],
)
def test_a_sampled_mismatch_up_to_the_tolerance_keeps_each_mirror(monkeypatch, mismatch, kept):
    assert _found(monkeypatch, mismatch) == (MIRRORS if kept else [])
