"""Plausibility of a problem: modelling errors refused, implausible values warned about.

Run when a problem is loaded. A body that no joint and no mount attaches to anything is a
modelling error (its motion is undetermined: "singular matrix" or 0 Hz modes downstream) and
is refused with its name. The warnings catch the slips of writing a file by hand: a point
far outside the body it belongs to, running speeds written in rpm but read as Hz, a bare
number taken as SI metres where millimetres were meant.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["OUTSIDE_MARGIN", "check_connected", "plausibility_warnings"]

#: A point more than this many times the body's largest dimension (and at least 0.5 m)
#: outside the body's box is reported.
OUTSIDE_MARGIN = 1.0
MIN_MARGIN_M = 0.5
#: Highest running speed taken as plausible without comment [Hz].
MAX_SPEED_HZ = 1000.0
#: Length limits of [design] above which a bare number was probably meant in millimetres [m].
_LENGTH_LIMITS = {
    "max_static_deflection": 0.5,
    "max_displacement": 0.1,
    "max_floor_motion": 0.1,
}


def check_connected(problem: Problem, file: str) -> None:
    """Refuse a body that no joint and no mount attaches to anything.

    Raises
    ------
    InputError
        Naming the body (field ``bodies[i]``).
    """
    attached = {m.body for m in problem.mounts}
    for joint in problem.joints:
        attached.update(joint.bodies)
    for i, body in enumerate(problem.bodies):
        if body.name not in attached:
            raise InputError(
                file,
                f"bodies[{i}]",
                f"body {body.name!r} is connected to nothing: no joint and no mount attaches "
                "it, so its motion is undetermined; add a [[joints]] entry to another body or "
                "a mount under it, or remove it",
            )


def _extent(body) -> tuple[np.ndarray, np.ndarray]:
    """Centre and edge lengths of the body: its box, or the uniform box of its inertia [m]."""
    if body.box is not None:
        return np.asarray(body.box.center, float), np.asarray(body.box.size, float)
    inertia = np.diag(np.asarray(body.inertia, float))
    squares = 6.0 / body.mass * (inertia.sum() - 2.0 * inertia)  # a_x² = 6(I_yy+I_zz−I_xx)/m
    return np.asarray(body.cog, float), np.sqrt(np.clip(squares, 0.0, None))


def _outside(body, point) -> float:
    """How far a point lies outside the body's box [m] (0 inside)."""
    centre, size = _extent(body)
    excess = np.abs(np.asarray(point, float) - centre) - 0.5 * size
    return float(np.linalg.norm(np.clip(excess, 0.0, None)))


def _points(problem: Problem):
    yield from ((f"mount {m.name!r}", m.body, m.at) for m in problem.mounts)
    yield from ((f"excitation {e.name!r}", e.body, e.at) for e in problem.excitations)
    yield from ((f"location {loc.name!r}", loc.body, loc.at) for loc in problem.locations)
    design = problem.design
    if design.point is not None:
        yield ("design.point", design.point_body, design.point)


def plausibility_warnings(problem: Problem) -> list[str]:
    """Warnings about implausible values of a valid problem (empty when nothing is odd)."""
    warnings: list[str] = []
    bodies = {b.name: b for b in problem.bodies}
    for what, name, point in _points(problem):
        body = bodies.get(name)
        if body is None or point is None:
            continue
        size = float(_extent(body)[1].max())
        distance = _outside(body, point)
        if distance > max(OUTSIDE_MARGIN * size, MIN_MARGIN_M):
            where = ", ".join(f"{v:g}" for v in point)
            warnings.append(
                f"{what} at ({where}) m lies {distance:.3g} m outside body {name!r} "
                f"(about {size:.3g} m across): check its position and units (bare numbers are "
                "metres)"
            )
    for operation in problem.operations:
        lo, hi = operation.speed_range
        band = problem.analysis.band
        if hi > MAX_SPEED_HZ or lo > band[1]:
            several = len(problem.operations) > 1
            named = f" of operation {operation.name!r}" if several else ""
            warnings.append(
                f"speed_range{named} {lo:g}–{hi:g} Hz lies above the analysis band {band[0]:g}–"
                f"{band[1]:g} Hz{' and above 1 kHz' if hi > MAX_SPEED_HZ else ''}: if these are "
                f'revolutions per minute, write them as "{lo:g} rpm" (= {lo / 60:.4g} Hz)'
            )
    for field, ceiling in _LENGTH_LIMITS.items():
        value = getattr(problem.design, field)
        if value is not None and value > ceiling:
            warnings.append(
                f"design.{field} = {value:g} m is implausibly large: bare numbers are SI "
                f'(metres); write "{1e3 * value:g} mm" if millimetres were meant'
            )
    return warnings
