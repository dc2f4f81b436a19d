"""`batch/responses._pairs`: the pole pairing of the modal method, against pairings by hand.

Written for issue 19: a mutant that ignored where the pair leaders are (every design's
first n positions taken as leaders) survived, since a failed pairing only sends the design
to the direct solve, whose values are the same; the modal method was then never used.
"""

from __future__ import annotations

import numpy as np

from mountopt.batch.responses import _pairs


def test_conjugate_pairs_and_real_poles_are_paired_as_lapack_orders_them():
    a, b = complex(-1.0, 5.0), complex(-2.0, 9.0)
    lam = np.array(
        [
            [a, a.conjugate(), -3.0, -4.0, b, b.conjugate()],  # pair, two reals, pair
            [-3.0, a, a.conjugate(), -4.0, -5.0, -6.0],  # reals around a pair
            [b, b.conjugate(), a, a.conjugate(), -7.0, -8.0],
        ]
    )
    first, second, ok = _pairs(lam)
    # by hand: a leader (Im > 0) with the next position; reals paired in the order they come
    np.testing.assert_array_equal(first, [[0, 2, 4], [0, 1, 4], [0, 2, 4]])
    np.testing.assert_array_equal(second, [[1, 3, 5], [3, 2, 5], [1, 3, 5]])
    np.testing.assert_array_equal(ok, [True, True, True])


def test_a_pole_without_its_conjugate_next_to_it_fails_the_pairing():
    a = complex(-1.0, 5.0)
    lam = np.array(
        [
            [a, complex(-1.0, -4.0), -3.0, -4.0],  # the partner is not the conjugate
            [a, a.conjugate(), -3.0, -4.0],  # a good row beside it
            [-3.0, -4.0, -5.0, a],  # an odd count of leaders and first reals
        ]
    )
    _, _, ok = _pairs(lam)
    np.testing.assert_array_equal(ok, [False, True, False])
