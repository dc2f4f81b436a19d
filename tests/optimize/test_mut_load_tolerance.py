"""The mirror test of force excitations measures its tolerance on the matched load.

``symmetry._loads_map`` accepts a reflection T when every force excitation q, mapped to T q,
equals some excitation q' (up to sign) within ``MIRROR_TOLERANCE`` times the size (largest
absolute component) of q'. The size is taken of the matched load, not of the larger of the
two: a mismatch just above the tolerance of q' is refused even when T q is a little larger.
These pairs sit at 1e-9 of the loads' size, far from any physical excitation; they pin the
rule so that a change of it is seen, and they check both sides of it.
"""

import numpy as np

from mountopt.optimize.symmetry import MIRROR_TOLERANCE, _loads_map

SWAP = np.array([[0.0, 1.0], [1.0, 0.0]])  # the reflection exchanging the two coordinates
AMPLITUDE = np.array([1.0])  # one running speed, the same for both excitations


def _pair(mismatch: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """q1 = [1, 0] and q2 = [c, 1 − g]: T q1 = [0, 1] misses q2 by c in its first component
    (and by g in its second), where |q2| = 1 − g < |T q1| = 1."""
    g = 0.5 * MIRROR_TOLERANCE
    c = mismatch * MIRROR_TOLERANCE * (1.0 - g)  # `mismatch` times the tolerance of q2
    return [(np.array([1.0, 0.0]), AMPLITUDE), (np.array([c, 1.0 - g]), AMPLITUDE)]


def test_a_mismatch_just_above_the_tolerance_of_the_matched_load_is_refused():
    # c = (1 + 2.5e-10)·1e-9·|q2|: above the tolerance of q2 (the rule), though below
    # 1e-9·|T q1| — the larger of the two sizes, which a rule on both would use.
    assert not _loads_map(_pair(1.0 + 2.5e-10), SWAP)


def test_a_mismatch_within_the_tolerance_of_the_matched_load_is_accepted():
    # c = 0.5·1e-9·|q2| and g = 0.5e-9 ≤ 1e-9·|q2|: within the tolerance on both components,
    # and q2 maps back onto q1 alike
    assert _loads_map(_pair(0.5), SWAP)


def test_loads_that_differ_beyond_round_off_are_not_a_mirror():
    # the plain case: T q1 = [0, 1] against q2 = [0, 0.9]
    loads = [(np.array([1.0, 0.0]), AMPLITUDE), (np.array([0.0, 0.9]), AMPLITUDE)]
    assert not _loads_map(loads, SWAP)
    assert _loads_map([(np.array([1.0, 0.0]), AMPLITUDE), (np.array([0.0, -1.0]), AMPLITUDE)], SWAP)
