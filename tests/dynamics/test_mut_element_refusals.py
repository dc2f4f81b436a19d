"""An element refuses axes that are not orthonormal and a joint from a body to itself, naming
the element (``dynamics/elements.ElasticElement``; issue 19).

Survivors ``__post_init__`` mutmut_59 and _71 replaced these messages by None: the loader
refuses both cases first (naming the file), so no selected test built such an element. The
messages are what a library user reads. Reference: the rules as the docstring states them
(rows of ``axes`` orthonormal to 1e-6; ``second_body`` another body or None for the floor).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.elements import ElasticElement

K = [1e5, 1e5, 1e5]


@pytest.mark.parametrize(
    "axes",
    [
        np.diag([1.0, 1.0, 1.1]),  # a row of length 1.1
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]],  # two equal rows
        np.diag([1.0, 1.0, 1.0 + 1e-5]),  # off by more than the 1e-6 tolerance
    ],
)
def test_axes_that_are_not_orthonormal_are_refused_naming_the_element(axes):
    with pytest.raises(ValueError) as caught:
        ElasticElement("M7", 0, None, [0.0, 0.0, 0.0], axes=axes, stiffness=K)
    assert str(caught.value) == "element 'M7': rows of axes must be orthonormal"


def test_axes_within_the_tolerance_are_accepted():
    ElasticElement(
        "M7", 0, None, [0.0, 0.0, 0.0], axes=np.diag([1.0, 1.0, 1.0 + 1e-8]), stiffness=K
    )


def test_a_joint_from_a_body_to_itself_is_refused_naming_both():
    with pytest.raises(ValueError) as caught:
        ElasticElement("J1", 2, 2, [0.0, 0.0, 0.0], stiffness=K)
    assert str(caught.value) == "element 'J1' joins body 2 to itself"
    ElasticElement("J1", 2, 1, [0.0, 0.0, 0.0], stiffness=K)  # two bodies: accepted
