"""How every command names the faults of a model it warns about: one text, one function.

The free motions of a layout are found in ``dynamics/support.py``; the plausibility checks
(points far outside their body, speeds that look like rpm, lengths that look like mm) in
``model/plausibility.py``. :func:`model_warnings` gives both, before any solve, and is what
``solve`` and ``sweep`` print on stderr; ``analyze`` carries the same lines in its result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..dynamics import assemble
from ..dynamics.support import FreeMotions, free_motions_of
from ..model.plausibility import plausibility_warnings
from .build import build_study

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["free_motion_warnings", "layout_free_motions", "model_warnings"]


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


def model_warnings(problem: Problem) -> list[str]:
    """The model's warnings, as every command shows them: plausibility, then free motions.

    Parameters
    ----------
    problem : Problem
        A validated problem.

    Returns
    -------
    list of str
        One line per warning, without the ``warning:`` prefix; the same lines (in the same
        order) as in ``analyze``'s result.

    Raises
    ------
    ValueError
        When the layout's matrices cannot be built (non-finite values, named).
    """
    return [*plausibility_warnings(problem), *free_motion_warnings(layout_free_motions(problem))]
