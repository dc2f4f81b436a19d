"""How every command names the faults of a model it warns about: one text, one function.

The free motions of a layout are found in ``dynamics/support.py``; the plausibility checks
(points far outside their body, speeds that look like rpm, lengths that look like mm) in
``model/plausibility.py``; the floor band (the largest floor motion of the design point at
the judging grid's lower end, under a constant floor velocity or acceleration) here, on the
design as written. :func:`model_warnings` gives all three, before any solve, and is what
``solve`` and ``sweep`` print on stderr; ``analyze`` carries the same lines in its result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import assemble
from ..dynamics.support import FreeMotions, free_motions_of
from ..model.plausibility import plausibility_warnings
from .build import build_study

if TYPE_CHECKING:
    from ..dynamics import Model, SystemMatrices
    from ..model import Problem
    from .build import Study

__all__ = [
    "floor_band_warnings",
    "free_motion_warnings",
    "layout_free_motions",
    "model_warnings",
]


def free_motion_warnings(free: FreeMotions) -> list[str]:
    """One warning per free motion, the same text in ``analyze``, ``solve`` and ``sweep``."""
    return [
        f"under-supported: the mounts do not restrain {motion} (a free motion, reported as "
        "0 Hz; responses at 0 Hz are undefined and left null); add or move mounts"
        for motion in free.descriptions
    ]


def floor_band_warnings(study: Study, model: Model, matrices: SystemMatrices) -> list[str]:
    """One warning per floor excitation whose largest floor motion of the design point, on
    the design as written, lies at the judging grid's lowest frequency.

    Under a constant floor velocity or acceleration the floor displacement grows as 1/Ω or
    1/Ω² towards 0 Hz, where the machine follows the floor: the maximum is then that of the
    grid's lower end, about the same for every design, and says nothing of the isolation.
    Only where the floor motion is judged (objective ``floor_motion`` or
    ``max_floor_motion``) and no ``[design] objective_band`` is set (then the band is the
    user's choice). ``solve`` says the same of the design it chooses.

    Parameters
    ----------
    study : Study
        The study (:func:`mountopt.analysis.build_study`).
    model : Model
        Its model at the static operating point.
    matrices : SystemMatrices
        The model's matrices.
    """
    from .checks import point_floor_motion

    if not _judges_floor_band(study):
        return []
    out = []
    for case in study.floor_excitations:
        if case.spectrum is not None or case.quantity == "displacement":
            continue
        freq, u = point_floor_motion(study, model, matrices, case)
        if int(np.argmax(u)) == 0:
            out.append(
                f"floor excitation {case.name!r}: as written, the largest floor motion of the "
                f"design point lies at the band's lower end, {freq[0]:g} Hz, where a constant "
                f"{case.quantity} means a large floor displacement that the machine simply "
                "follows; set [design] objective_band = [f1, f2] to judge the designs where "
                "they isolate"
            )
    return out


def _judges_floor_band(study: Study) -> bool:
    """Whether floor motion is judged without an objective band, at a design point, under a
    constant floor velocity or acceleration."""
    design = study.design
    if design is None or design.point is None or design.objective_band is not None:
        return False
    if design.objective != "floor_motion" and design.max_floor_motion is None:
        return False
    return any(c.spectrum is None and c.quantity != "displacement" for c in study.floor_excitations)


def _written_floor_band(study: Study) -> list[str]:
    """:func:`floor_band_warnings` of the design as written, or none when it does not stand
    under gravity (that is ``analyze``'s fault to report; ``solve`` searches other designs)."""
    from .statics import static_summary

    if not _judges_floor_band(study):
        return []  # no static solve for nothing
    try:
        model = static_summary(study).model
        return floor_band_warnings(study, model, assemble(model))
    except Exception:  # a warning never stops a command
        return []


def layout_free_motions(problem: Problem) -> FreeMotions:
    """Free motions of the problem's layout with its types as written (before any solve).

    Whether a motion is free depends only on which stiffness entries are non-zero, so for
    catalogue types with stiffness on all three axes this holds for every design of the space.
    """
    return _layout(build_study(problem))


def _layout(study: Study) -> FreeMotions:
    model = study.model
    assemble(model)  # refuses non-finite matrices, naming the elements
    return free_motions_of(model)


def model_warnings(problem: Problem) -> list[str]:
    """The model's warnings, as every command shows them: plausibility, free motions, then
    the floor band of the design as written (:func:`floor_band_warnings`).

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
    study = build_study(problem)
    free = free_motion_warnings(_layout(study))
    return [*plausibility_warnings(problem), *free, *_written_floor_band(study)]
