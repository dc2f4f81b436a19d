"""``CondensedLayout.refine`` keeps the lowest ``first`` modes of each design (its free
motions) as the full solver gave them, and refines each design independently of the others.

Machine: ``small_problems.symmetric_data(two_bodies=True)`` (a head on a base through two stiff
joints). ``first`` ranges over 0 … n: with every motion
free (first = n) or at least the joint-rigid count, nothing is refined and the input comes back
unchanged, bit for bit (the documented rule: only modes from the first non-free one up are
refined, and only below the joint-rigid count).
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.condensed import condensed_layout
from mountopt.optimize import design_space

from ..optimize.small_problems import load, symmetric_data


def test_free_modes_are_kept_and_each_design_is_refined_on_its_own():
    evaluator = BatchEvaluator(design_space(load(symmetric_data(two_bodies=True))))
    layout = evaluator.layout
    condensed = condensed_layout(layout)
    assert condensed is not None
    choices = np.array(list(itertools.product(range(3), repeat=4)))[::6]
    k = evaluator.operating_point(choices).stiffness
    omega2 = np.linalg.eigvalsh(layout.stiffness(k))
    n, rigid = omega2.shape[1], condensed.rigid
    assert rigid < n
    first = np.arange(len(choices)) % (n + 1)  # every count 0 … n, in one batch
    out = condensed.refine(k, omega2, first)
    for d in range(len(choices)):
        keep = slice(0, first[d]) if first[d] < rigid else slice(0, n)
        np.testing.assert_array_equal(out[d, keep], omega2[d, keep])
        # the same design alone gives the same floats: rows do not interact
        alone = condensed.refine(k[d : d + 1], omega2[d : d + 1], first[d : d + 1])
        np.testing.assert_array_equal(out[d], alone[0])
    assert (first == n).any() and (first >= rigid).any()
