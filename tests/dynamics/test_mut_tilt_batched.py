"""``largest_tilt`` on a batch of static states, as its docstring promises ((..., n) → (...)).

Reference: per design and per body, the tilt written out as the hypotenuse of the body's two
horizontal rotations (numpy.hypot, one rotation when the other is held), the largest over the
bodies; exact up to the rounding of a 2-norm (1e-15 relative, asserted at 1e-14).
"""

import numpy as np

from mountopt.dynamics.tilt import largest_tilt

ROWS = [[3, 5], [10], []]  # body 1: rotations about x and z; body 2: one kept; body 3: none


def _plain(state: np.ndarray) -> float:
    first = float(np.hypot(state[3], state[5]))
    second = abs(float(state[10]))
    return max(first, second)


def test_a_batch_of_states_gives_each_its_own_largest_tilt():
    rng = np.random.default_rng(11)
    states = rng.standard_normal((7, 12)) * 1e-3  # 7 designs, 12 kept coordinates
    tilt = largest_tilt(states, ROWS)
    assert tilt.shape == (7,)
    expected = np.array([_plain(s) for s in states])
    np.testing.assert_allclose(tilt, expected, rtol=1e-14, atol=0.0)
    # the designs differ, so a tilt taken over the whole batch would not match
    assert np.ptp(expected) > 0.1 * expected.max()


def test_a_grid_of_states_keeps_its_leading_shape_and_one_state_gives_a_scalar():
    rng = np.random.default_rng(12)
    grid = rng.standard_normal((3, 4, 12))
    tilt = largest_tilt(grid, ROWS)
    assert tilt.shape == (3, 4)
    np.testing.assert_allclose(tilt[2, 1], _plain(grid[2, 1]), rtol=1e-14, atol=0.0)
    one = largest_tilt(grid[0, 0], ROWS)
    assert np.shape(one) == ()
    assert float(one) == float(tilt[0, 0])
    # no body with rows: zero tilt of the batch's shape
    none = largest_tilt(grid, [[]])
    assert none.shape == (3, 4)
    np.testing.assert_array_equal(none, np.zeros((3, 4)))
