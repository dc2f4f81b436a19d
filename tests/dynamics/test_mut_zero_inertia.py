"""The zero inertia tensor is refused with its own message (``dynamics/mass.check_inertia``).

Survivors mutmut_22 and _23 replaced the message "inertia must be positive definite, got the
zero matrix" (by None, by another text): the tests of ``check_inertia`` give non-physical
tensors that are not zero, and the problem-file loader refuses an all-zero inertia itself
(docs/problem-file.md, "Checks on inertia"), so the kernel's message is what a library user
building a ``RigidBody`` reads. Reference: the rule as the docstring states it (symmetric,
positive definite; zero is the degenerate case named as such).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.mass import InertiaError, RigidBody, check_inertia


def test_the_zero_tensor_is_named_as_such():
    with pytest.raises(InertiaError) as caught:
        check_inertia(np.zeros((3, 3)))
    assert str(caught.value) == "inertia must be positive definite, got the zero matrix"


def test_a_body_with_zero_inertia_gives_the_same_message():
    with pytest.raises(InertiaError) as caught:
        RigidBody("b", 10.0, np.zeros(3), np.zeros((3, 3)))
    assert str(caught.value) == "inertia must be positive definite, got the zero matrix"


def test_a_tiny_but_physical_tensor_is_accepted():
    check_inertia(np.diag([1e-300, 1e-300, 1e-300]))  # scale > 0: not the zero matrix
