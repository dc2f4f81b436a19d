"""How every command names the faults of a model it warns about: one text, one function.

The free motions of a layout are found in ``dynamics/support.py``; the plausibility checks
(points far outside their body, speeds that look like rpm, lengths that look like mm) in
``model/plausibility.py``; here, on the design as written, the static reaction of coordinates
held at zero and the floor band (the largest floor motion of the design point at the judging
grid's lower end, under a constant floor velocity or acceleration). :func:`model_warnings`
gives them all, before any solve, and is what
``solve`` and ``sweep`` print on stderr; ``analyze`` carries the same lines in its result.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import COORDINATES, Model, assemble
from ..dynamics.support import FreeMotions, free_motions_of
from ..model.plausibility import plausibility_warnings
from .build import build_study

if TYPE_CHECKING:
    from ..dynamics import SystemMatrices
    from ..model import Problem
    from .build import FloorCase, Study
    from .statics import StaticSummary

__all__ = [
    "HeldReaction",
    "banded_floor_cases",
    "floor_band_warning",
    "floor_band_warnings",
    "free_motion_warnings",
    "held_reaction",
    "held_reaction_warnings",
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
    for case in banded_floor_cases(study):
        freq, u = point_floor_motion(study, model, matrices, case)
        line = floor_band_warning(case, freq, u, as_written=True)
        if line is not None:
            out.append(line)
    return out


def banded_floor_cases(study: Study) -> list[FloorCase]:
    """The floor excitations under a constant floor velocity or acceleration (no spectrum,
    not a displacement amplitude): the only ones whose floor motion can peak at the band's
    lower end because the floor displacement grows towards 0 Hz."""
    return [
        c for c in study.floor_excitations if c.spectrum is None and c.quantity != "displacement"
    ]


def floor_band_warning(
    case: FloorCase, freq_hz: np.ndarray, motion: np.ndarray, as_written: bool
) -> str | None:
    """The floor-band warning of one floor excitation, or None when its largest floor motion
    does not lie at the grid's lowest frequency; the one text of ``analyze``, ``sweep`` and
    ``solve`` (:func:`floor_band_warnings`, the engine's ``floor_band_warnings``).

    Parameters
    ----------
    case : FloorCase
        The floor excitation (its ``name`` and ``quantity`` are named).
    freq_hz : numpy.ndarray
        The judging grid, ascending [Hz].
    motion : numpy.ndarray
        The design point's floor motion on that grid [m] (any positive multiple will do:
        only where its maximum lies matters).
    as_written : bool
        The design is the problem's as written (``analyze``, ``model_warnings``), not one
        that ``solve`` chose: the text says so.
    """
    if int(np.argmax(motion)) != 0:
        return None
    which = "as written, the" if as_written else "the"
    return (
        f"floor excitation {case.name!r}: {which} largest floor motion of the design point "
        f"lies at the band's lower end, {freq_hz[0]:g} Hz, where a constant {case.quantity} "
        "means a large floor displacement that the machine simply follows; set [design] "
        "objective_band = [f1, f2] to judge the designs where they isolate"
    )


@dataclass(frozen=True)
class HeldReaction:
    """The static reaction of the coordinates held at zero, about the centre of gravity.

    Attributes
    ----------
    force_n : numpy.ndarray
        Resultant force the constraint exerts on the machine (3,) [N].
    moment_nm : numpy.ndarray
        Its moment about the machine's centre of gravity (3,) [N m].
    weight_n : float
        The machine's weight [N].
    coordinates : tuple of str
        The held coordinates that carry it (x, y, z, rx, ry, rz).
    """

    force_n: np.ndarray
    moment_nm: np.ndarray
    weight_n: float
    coordinates: tuple[str, ...]


#: A reaction of the held coordinates is named when its force reaches this share of the
#: weight, or its moment this share of the weight times the mounts' largest lever [-].
HELD_SHARE = 1e-3


def held_reaction(study: Study, statics: StaticSummary) -> HeldReaction | None:
    """What the coordinates the analysis holds at zero carry under gravity, if anything.

    With ``analysis.dofs`` a subset, the other coordinates are held at zero: the constraint
    holding them exerts whatever generalised force the static state needs on them. That
    force is found here on every coordinate, Σ_s G_sᵀ (k_s ⊙ e_s) − F_g with the element
    deformations e_s = G_s δ of the static state (a force–deflection curve by its secant,
    load / compression), and reduced to one force and one moment about the machine's centre
    of gravity. On the kept coordinates it is zero (equilibrium; checked, else None). On the
    held ones it is what the mounts do not carry: on a machine of bodies at different
    heights joined by stiff joints, holding every body's x at zero locks the pitch, and the
    weight's moment goes into the constraint instead of into unequal mount loads.

    Parameters
    ----------
    study : Study
        The study.
    statics : StaticSummary
        Its static state (:func:`mountopt.analysis.statics.static_summary`).

    Returns
    -------
    HeldReaction or None
        None with every coordinate kept, without a static state, or when the reaction is
        below :data:`HELD_SHARE` of the weight (and of the weight times the mounts' lever).
    """
    model = study.model
    if len(model.dofs) == len(COORDINATES) or statics.state is None:
        return None
    with np.errstate(all="ignore"):  # extreme models: judged by finiteness
        return _held_reaction(study, statics)


def _held_reaction(study: Study, statics: StaticSummary) -> HeldReaction | None:
    model = study.model
    residual, weight = _generalised_residual(study, statics)
    if not (np.isfinite(residual).all() and np.isfinite(weight) and weight > 0):
        return None
    held = np.ones(residual.size, dtype=bool)
    held[model.kept] = False
    if not np.abs(residual[~held]).max(initial=0.0) < HELD_SHARE * weight:
        return None  # not an equilibrium to this accuracy: no reaction to speak of
    force, moment = _wrench(model, np.where(held, residual, 0.0))
    lever = _lever(model, np.array([e.position for e in model.mounts]))
    if np.linalg.norm(force) < HELD_SHARE * weight and (
        np.linalg.norm(moment) < HELD_SHARE * weight * lever
    ):
        return None
    carrying = sorted(
        {COORDINATES[i % 6] for i in np.flatnonzero(held & (np.abs(residual) > 1e-6 * weight))},
        key=COORDINATES.index,
    )
    return HeldReaction(force, moment, weight, tuple(carrying))


def held_reaction_warnings(study: Study, statics: StaticSummary) -> list[str]:
    """The warning of :func:`held_reaction`, if the held coordinates carry anything."""
    reaction = held_reaction(study, statics)
    if reaction is None:
        return []
    return [
        f"held coordinates carry a static reaction: with {', '.join(reaction.coordinates)} "
        f"held at zero (analysis.dofs), the constraint takes "
        f"{np.linalg.norm(reaction.force_n):.4g} N and {np.linalg.norm(reaction.moment_nm):.4g}"
        f" N m about the centre of gravity under gravity (the weight is {reaction.weight_n:.4g}"
        " N), which the mounts do not carry: their loads and the tilt are those of the "
        "constrained machine; keep every coordinate for them"
    ]


def _generalised_residual(study: Study, statics: StaticSummary) -> tuple[np.ndarray, float]:
    """Elastic forces − F_g on all 6N coordinates at the static state: the generalised force
    a constraint must exert for equilibrium [N, N m]; and the weight [N]."""
    model = study.model
    full = Model(model.bodies, model.elements, vertical=model.vertical, gravity=model.gravity)
    delta = np.zeros(6 * len(model.bodies))
    delta[model.kept] = statics.state.coordinates
    cogs = model.cogs
    mount_index = {e.name: i for i, e in enumerate(model.mounts)}
    elastic = np.zeros_like(delta)
    for s, element in enumerate(model.elements):
        jac = element.local_jacobian(cogs)
        k = element.stiffness6.copy()
        i = mount_index.get(element.name)
        if s in study.curves and statics.compression[i] > 0:  # unloaded: its linear k
            k[1] = statics.load[i] / statics.compression[i]
        elastic += jac.T @ (k * (jac @ delta))
    gravity = full.gravity_load()
    weight = float(sum(b.mass for b in model.bodies) * np.linalg.norm(model.gravity))
    return elastic - gravity, weight


def _wrench(model: Model, generalised: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-body generalised forces (force, moment at each CoG) as one force and one moment
    about the machine's centre of gravity [N, N m]."""
    cogs = model.cogs
    mass = np.array([b.mass for b in model.bodies])
    centre = (mass[:, None] * cogs).sum(0) / mass.sum()
    per_body = generalised.reshape(-1, 6)
    force = per_body[:, :3].sum(0)
    moment = (per_body[:, 3:] + np.cross(cogs - centre, per_body[:, :3])).sum(0)
    return force, moment


def _lever(model: Model, points: np.ndarray) -> float:
    """The mounts' largest horizontal distance from the centre of gravity [m] (1 m without
    mounts)."""
    mass = np.array([b.mass for b in model.bodies])
    centre = (mass[:, None] * model.cogs).sum(0) / mass.sum()
    offset = points - centre
    offset[:, int(model.vertical)] = 0.0
    return float(np.linalg.norm(offset, axis=1).max(initial=0.0)) or 1.0


def _judges_floor_band(study: Study) -> bool:
    """Whether floor motion is judged without an objective band, at a design point, under a
    constant floor velocity or acceleration."""
    design = study.design
    if design is None or design.point is None or design.objective_band is not None:
        return False
    if design.objective != "floor_motion" and design.max_floor_motion is None:
        return False
    return bool(banded_floor_cases(study))


def _written_state(study: Study) -> list[str]:
    """:func:`held_reaction_warnings` and :func:`floor_band_warnings` of the design as
    written, or none when it does not stand under gravity (that is ``analyze``'s fault to
    report; ``solve`` searches other designs)."""
    from .statics import static_summary

    held = len(study.model.dofs) < len(COORDINATES)
    if not (held or _judges_floor_band(study)):
        return []  # no static solve for nothing
    try:
        statics = static_summary(study)
        model = statics.model
        return [
            *held_reaction_warnings(study, statics),
            *floor_band_warnings(study, model, assemble(model)),
        ]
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
    return [*plausibility_warnings(problem), *free, *_written_state(study)]
