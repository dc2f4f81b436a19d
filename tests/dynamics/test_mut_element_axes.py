"""An element stores its local axes as a 3×3 float matrix, whatever it was given as
(``dynamics/elements.ElasticElement.__post_init__``; issue 19).

Survivor mutmut_44 kept the given dtype (``dtype=None``): integer axes (the identity written
as ``[[1, 0, 0], ...]``, or a turn by 90°) were then stored as integers. Every product with
them promotes to float today, but an element is a public value: what it holds is its contract,
as for its vectors (``test_mut_element_vectors.py``). Reference: the axes as given, as floats.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.elements import ElasticElement

QUARTER_TURN = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]  # about y: orthonormal, integer entries


@pytest.mark.parametrize(
    "axes", [np.eye(3, dtype=int).tolist(), QUARTER_TURN, np.arange(9) % 4 == 0]
)
def test_axes_are_stored_as_a_float_matrix(axes):
    element = ElasticElement("e", 0, None, position=[0.0, 0.0, 0.0], stiffness=[1e5] * 3, axes=axes)
    assert element.axes.shape == (3, 3) and element.axes.dtype == np.float64
    np.testing.assert_array_equal(element.axes, np.asarray(axes, dtype=float).reshape(3, 3))
