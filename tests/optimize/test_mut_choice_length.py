"""A design is one candidate index per mount group; an array of another length is refused by
name, not truncated or padded (``optimize/space.DesignSpace.mount_indices``; issue 19).

Survivor ``DesignSpace.types_of`` mutmut_7 (``zip(..., strict=None)``) showed the lengths were
never checked where they enter: ``mount_indices`` read the first n_groups entries of a longer
array and ignored the rest, so the zip in ``types_of`` always saw equal lengths. The check now
sits in ``mount_indices``, which every batch passes through. Reference: the box of
``small_problems`` with M1 and M3 paired (3 groups over 4 mounts).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space

from .small_problems import box_problem


@pytest.fixture(scope="module")
def space():
    return design_space(box_problem(pairs=[("M1", "M3")]))


def test_one_index_per_group_gives_one_per_mount(space):
    assert len(space.groups) == 3 and len(space.mounts) == 4
    np.testing.assert_array_equal(space.mount_indices([2, 0, 1]), [2, 0, 2, 1])
    types = space.types_of(np.array([2, 0, 1]))
    assert [t.name for t in types.values()] == ["hard", "soft", "hard", "medium"]
    batch = space.mount_indices(np.array([[0, 1, 2], [1, 1, 0]]))
    np.testing.assert_array_equal(batch, [[0, 1, 0, 2], [1, 1, 1, 0]])


@pytest.mark.parametrize(
    "choice",
    [[0, 1], [0, 1, 2, 0], [[0, 1, 2, 0]], 1],
    ids=["too short", "one per mount", "batch too long", "scalar"],
)
def test_another_length_is_refused(space, choice):
    message = r"one candidate index per mount group \(3\); got an array of shape"
    with pytest.raises(ValueError, match=message):
        space.mount_indices(choice)
    with pytest.raises(ValueError, match=message):
        space.types_of(np.asarray(choice))
