"""The batched curve evaluation (``batch.curvetable``) gives each curve's own values, bit for bit.

On the random progressive catalogues of ``test_statics_curves`` (3-6 points per curve, 3-5
types, 4-6 mounts), 8 × 20,000 designs with compressions below the first point, inside,
exactly on every breakpoint and beyond the last point: F(d) and F'(d) equal
``ForceDeflectionCurve.force`` / ``.tangent`` exactly (the same floating-point operations in
the same order, so no tolerance), and the mask names exactly the curve mounts.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.batch.curvetable import CurveTable
from mountopt.optimize import design_space

from .test_statics_curves import _problem


@pytest.mark.parametrize("seed", range(8))
def test_batched_curves_equal_each_curve_bit_for_bit(seed):
    space = design_space(_problem(seed))
    tables = BatchEvaluator(space).candidates
    table = CurveTable(tables.curves, tables.k.shape[:2])
    rng = np.random.default_rng(seed)
    sizes = [len(m.candidates) for m in space.mounts]
    choice = np.stack([rng.integers(0, n, 20_000) for n in sizes], axis=1)
    compression = rng.uniform(-0.005, 0.03, choice.shape)
    for (s, t), curve in tables.curves.items():  # every breakpoint exactly, ends included
        rows = np.flatnonzero(choice[:, s] == t)[: len(curve.deflection)]
        compression[rows, s] = curve.deflection[: len(rows)]
    slope, force, curved = table.evaluate(choice, compression)
    expected_mask = np.zeros(choice.shape, dtype=bool)
    for (s, t), curve in tables.curves.items():
        sel = choice[:, s] == t
        expected_mask[sel, s] = True
        np.testing.assert_array_equal(force[sel, s], curve.force(compression[sel, s]))
        np.testing.assert_array_equal(slope[sel, s], curve.tangent(compression[sel, s]))
    np.testing.assert_array_equal(curved, expected_mask)
    assert not force[~curved].any() and not slope[~curved].any()


def test_a_space_without_curves_gives_zeros_and_no_curve_mount():
    table = CurveTable({}, (3, 2))
    slope, force, curved = table.evaluate(np.zeros((4, 3), dtype=int), np.ones((4, 3)))
    assert not curved.any() and not slope.any() and not force.any()
