"""The sampled mirror guard measures natural frequencies as eigenvalues (f²), relative to the
largest (``optimize/symmetry.mirror_mismatch``; issue 19).

Survivor ``symmetry._outputs`` mutmut_6 compared f³ instead of f²: no test pinned the value of
the mismatch, only which side of the tolerance it falls on. The guard's threshold,
``MIRROR_TOLERANCE`` = 1e-9, is set for eigenvalues, whose round-off is relative to the
largest; a cube (or the frequencies themselves) scales every relative difference by 3/2 (or
1/2) and moves that threshold.

Reference: the kernel's natural frequencies of both designs (``reference.evaluate``, through
``analyze``), which share no code with the batched screen. The two types have the same
vertical stiffness, so on the doubly symmetric box every design carries W/4 per mount with
the same compression and no tilt: the frequencies are the only output that differs, and the
mismatch is theirs alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import mirror_image, mirror_mismatch

from .reference import evaluate
from .small_problems import load, symmetric_data

#: Same vertical stiffness 4e5 N/m, lateral stiffness 1e5 or 3e5 N/m; priced (cost defined).
TYPES = {
    "A": ([1.0e5, 4.0e5, 1.0e5], [200.0, 500.0, 200.0], [100.0, 6000.0], 10.0),
    "B": ([3.0e5, 4.0e5, 3.0e5], [200.0, 500.0, 200.0], [100.0, 6000.0], 12.0),
}


def test_the_mismatch_is_the_largest_relative_eigenvalue_difference():
    data = symmetric_data()
    for mount in data["mounts"]:
        mount["types"] = ["A", "B"]
    data["design"].update(objective="cost")  # the screen's outputs only: no response
    problem = load(data, types=TYPES)
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    # A on M1 and M4 (a diagonal) against A on M2 and M4 (one side): no symmetry of the
    # rectangle maps one onto the other, so their frequencies differ.
    choice = np.array([[0, 1, 1, 0]])
    perm = np.array([1, 0, 2, 3])  # swap the choices of M1 and M2
    image = mirror_image(choice, perm)
    assert image.tolist() == [[1, 0, 1, 0]]
    f_a, f_b = (evaluate(problem, space.types_of(c))["frequency_hz"] for c in (choice[0], image[0]))
    # every other output of the screen is the same on both: loads W/4, no tilt (checked)
    for c in (choice[0], image[0]):
        values = evaluate(problem, space.types_of(c))
        np.testing.assert_allclose(values["loads"], 600.0 * 9.80665 / 4, rtol=1e-12)  # g_n
        assert values["tilt"] == pytest.approx(0.0, abs=1e-12)
    expected = np.abs(f_a**2 - f_b**2).max() / (f_a**2).max()
    assert expected > 1e-3  # a clear difference, far above round-off
    # 1e-9: the batched screen's and the kernel's eigenvalues agree to ~1e-12 relative
    assert mirror_mismatch(evaluator, choice, perm) == pytest.approx(expected, rel=1e-9)
