"""``DampedModes.is_defective``: a defect equal to ``orthogonality`` is accepted.

The parameter is documented as the largest scaled off-diagonal of Φᵀ A Φ *accepted*: modes
whose :meth:`orthogonality_defect` equals it exactly are trusted, one ulp above it they are not.
A two-mass chain with non-proportional damping has well-separated poles (neither of the other
two tests of ``is_defective`` fires: asserted with the threshold at 1).
"""

import numpy as np

from mountopt.dynamics.modes import damped_modes

MASS = np.diag([2.0, 1.0])
STIFFNESS = np.array([[3.0e4, -1.0e4], [-1.0e4, 1.0e4]])
DAMPING = np.array([[30.0, 0.0], [0.0, 2.0]])  # not proportional to M or C


def test_a_defect_on_the_threshold_is_accepted_and_one_ulp_below_it_is_not():
    modes = damped_modes(MASS, DAMPING, STIFFNESS)
    defect = modes.orthogonality_defect(MASS, DAMPING)
    assert defect < 1e-9  # well-separated poles: A-orthogonal to round-off
    assert not modes.is_defective(MASS, DAMPING, orthogonality=1.0)  # tests (1), (2) quiet
    assert not modes.is_defective(MASS, DAMPING, orthogonality=defect)
    if defect > 0.0:
        assert modes.is_defective(MASS, DAMPING, orthogonality=np.nextafter(defect, 0.0))
