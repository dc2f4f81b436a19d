"""How every command names the free motions of a layout (found in ``dynamics/support.py``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..dynamics import assemble
from ..dynamics.support import FreeMotions, free_motions_of
from .build import build_study

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["free_motion_warnings", "layout_free_motions"]


def free_motion_warnings(free: FreeMotions) -> list[str]:
    """One warning per free motion, the same text in ``analyze``, ``solve`` and ``sweep``."""
    return [
        f"under-supported: the mounts do not restrain {motion} (a free motion, reported as "
        "0 Hz; responses at 0 Hz are undefined and left null); add or move mounts"
        for motion in free.descriptions
    ]


def layout_free_motions(problem: Problem) -> FreeMotions:
    """Free motions of the problem's layout with its types as written (before any solve).

    Whether a motion is free depends only on which stiffness entries are non-zero, so for
    catalogue types with stiffness on all three axes this holds for every design of the space.
    """
    model = build_study(problem).model
    assemble(model)  # refuses non-finite matrices, naming the elements
    return free_motions_of(model)
