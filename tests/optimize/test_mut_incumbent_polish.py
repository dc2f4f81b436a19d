"""The seeds of the type search value a bounded number of designs (issue 19).

Written for a mutant that polished every finite design found instead of the best ``keep``
(``_polish(values, sizes, None, memo)``): the seeds stayed sound, so no test noticed, but the
work of the polish step grew from ``POLISH·keep`` neighbourhoods to one per design found.

Reference: the module docstring's steps, counted by hand. On ``n`` groups of ``m`` choices a
one-group neighbourhood holds ``1 + n(m − 1)`` designs; at most ``VALUED`` samples, ``STARTS``
descents of ``STEPS`` neighbourhoods and ``POLISH`` rounds of ``keep`` neighbourhoods are
valued. The objective is separable and convex per group, so a brute-force minimum is known in
closed form (every group at its target) and the descent must reach it.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import incumbent

SIZES = np.array([10, 10, 10, 10, 10])
TARGET = np.array([7, 2, 9, 4, 5])


@pytest.mark.parametrize("keep", [1, 3])
def test_seeds_value_at_most_the_samples_descents_and_keep_polished_neighbourhoods(keep):
    valued = []

    def values(designs):
        valued.append(len(designs))
        return ((designs - TARGET) ** 2 @ np.arange(1.0, 6.0)).astype(float)

    every = lambda d: np.ones(len(d), dtype=bool)  # noqa: E731 (feasible and canonical)
    found = incumbent.seeds(values, every, every, SIZES, keep)
    hood = 1 + int(np.sum(SIZES - 1))
    limit = incumbent.VALUED + (incumbent.STARTS * incumbent.STEPS + incumbent.POLISH * keep) * hood
    assert sum(valued) <= limit
    # Each design valued once (the memo), and every one returned with its own value.
    assert sum(valued) == len(found)
    for value, design in found:
        assert value == float((design - TARGET) ** 2 @ np.arange(1.0, 6.0))
    np.testing.assert_array_equal(found[0][1], TARGET)  # the closed-form minimum, value 0
    assert found[0][0] == 0.0
    # The best `keep` designs' neighbourhoods were all valued (the polish step's promise).
    seen = {tuple(int(v) for v in d) for _, d in found}
    for _, design in found[:keep]:
        for other in incumbent._neighbours(design, SIZES):
            assert tuple(int(v) for v in other) in seen
