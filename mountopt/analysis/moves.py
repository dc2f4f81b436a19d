"""Remedies that move mounts, each found by re-analysis and reported only as re-analysed.

Two moves, the ones a user makes on the floor:

- **Centre** (for a broken ``max_tilt`` or load rating): every mount moves by one horizontal
  shift so that the elastic centre, Σ k_s p_s / Σ k_s over the mounts' secant stiffness on
  their load axes (static load / static compression, so a force–deflection curve counts at
  its operating point), stands under the machine's centre of gravity. With the gravity load
  through the elastic centre a vertical translation balances it, so the tilt vanishes and
  mounts of one type carry equal loads. The secant stiffness depends on the load, so the
  shift is iterated on the re-analysed loads until it stops changing.
- **Spread / draw in** (isolation broken by a rotation-dominated mode): every mount's
  horizontal distance from the centre of gravity is scaled by one factor s. A rocking mode's
  rotational stiffness grows with the mounts' spacing squared (the translational modes hardly
  move), so spreading (s > 1) raises rocking modes above the forbidden window and drawing in
  (s < 1) lowers them below it. s is found by the secant rule on ln s against the distance
  of the modes from the window's edge, and kept only when the re-analysed design is isolated.

A mount with a ``region`` is kept inside it (its point is clipped to the box after every
step), so the shift or spread is then not uniform; the re-analysis is what is reported, and
the remedy names the mounts held at their region's edge. Vertical coordinates never change.
The moved design is the problem with ``Problem.with_positions`` applied to
:attr:`PositionRemedy.positions`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import Model

if TYPE_CHECKING:
    from .build import Study
    from .checks import DesignCheck
    from .results import AnalysisResult

__all__ = ["PositionRemedy", "moved_study", "position_remedies"]

CENTRING_STEPS = 6  # re-analyses of the centring shift (the secant stiffness follows the load)
CENTRED = 1e-7  # a shift below this [m] is converged
MAX_SPREAD = 3.0  # spacing changes beyond ×3 or ÷3 are not proposed
SPREAD_PROBE = 1.1  # the first step of the spread search
SPREAD_STEPS = 8
MARGIN = 1.05  # aim 5 % beyond the window's edge (then re-checked)
#: A mode with at least this share of its kinetic energy in rotations rocks [-].
ROCKING = 0.25


@dataclass(frozen=True)
class PositionRemedy:
    """Mounts moved so that one broken design check is met, as re-analysed.

    Attributes
    ----------
    constraint : str
        The check (``max_tilt``, ``load_range:M2``, ``isolation``).
    action : str
        ``centre`` (one horizontal shift puts the elastic centre under the centre of
        gravity), ``spread`` or ``draw in`` (the mounts' horizontal distances from the centre
        of gravity scaled by :attr:`spread`).
    positions : tuple of (str, (float, float, float))
        Every mount and its new point [m] (global axes), in file order: the argument of
        ``Problem.with_positions``.
    shift_m : (float, float, float) or None
        ``centre``: the shift of every mount not held by its region [m].
    spread : float or None
        ``spread`` / ``draw in``: the factor on the horizontal distances [-].
    before, after : DesignCheck
        The check as written and with the mounts moved (re-analysed).
    newly_broken : tuple of DesignCheck
        Checks met as written that the move breaks (re-analysed).
    worsened : tuple of DesignCheck
        Other checks broken as written that the move breaks further (re-analysed).
    held : tuple of str
        Mounts kept at the edge of their ``region`` (they moved less than the others).
    """

    constraint: str
    action: str
    positions: tuple[tuple[str, tuple[float, float, float]], ...]
    shift_m: tuple[float, float, float] | None
    spread: float | None
    before: DesignCheck
    after: DesignCheck
    newly_broken: tuple[DesignCheck, ...] = ()
    worsened: tuple[DesignCheck, ...] = ()
    held: tuple[str, ...] = ()


def moved_study(study: Study, positions: Mapping[str, np.ndarray]) -> Study:
    """The study with the named mounts at new points [m] (everything else as it was).

    Parameters
    ----------
    study : Study
        The study (:func:`mountopt.analysis.build_study`).
    positions : mapping
        Mount name → new point (3,) [m], global axes.
    """
    elements = tuple(
        replace(e, position=np.asarray(positions[e.name], dtype=float))
        if e.is_mount and e.name in positions
        else e
        for e in study.model.elements
    )
    model = study.model
    return replace(
        study,
        model=Model(
            model.bodies, elements, dofs=model.dofs, vertical=model.vertical, gravity=model.gravity
        ),
    )


def _written(study: Study) -> dict[str, np.ndarray]:
    return {e.name: np.array(e.position, dtype=float) for e in study.model.elements if e.is_mount}


def _horizontal(study: Study) -> np.ndarray:
    """Mask of the two horizontal axes (3,)."""
    mask = np.ones(3, dtype=bool)
    mask[int(study.model.vertical)] = False
    return mask


def _cog(study: Study) -> np.ndarray:
    """The machine's centre of gravity [m]."""
    bodies = study.model.bodies
    mass = np.array([b.mass for b in bodies], dtype=float)
    return (mass[:, None] * np.array([b.cog for b in bodies], dtype=float)).sum(0) / mass.sum()


def _clipped(study: Study, positions: dict[str, np.ndarray]) -> tuple[dict, tuple[str, ...]]:
    """Each mount with a region kept inside it; the names of those the region held."""
    out, held = {}, []
    for info in study.mounts:
        p = positions[info.name]
        if info.region is not None:
            q = np.clip(p, info.region[0], info.region[1])
            if np.any(np.abs(q - p) > 1e-12):
                held.append(info.name)
            p = q
        out[info.name] = p
    return out, tuple(held)


def _key(study: Study, positions: dict[str, np.ndarray]) -> tuple:
    return (id(study), tuple((n, tuple(map(float, p))) for n, p in sorted(positions.items())))


def _analysed(study: Study, positions: dict[str, np.ndarray]) -> AnalysisResult:
    """The analysis with the mounts at `positions` (shared within one :func:`advise` call)."""
    from .analyze import analyze_study  # analyze imports this module's callers

    key = _key(study, positions)
    if key not in _MOVED:
        _MOVED[key] = analyze_study(moved_study(study, positions))
    return _MOVED[key]


_MOVED: dict[tuple, AnalysisResult] = {}


def clear() -> None:
    """Forget the re-analyses of the last :func:`position_remedies` call."""
    _MOVED.clear()


def _elastic_centre(result: AnalysisResult, positions: dict[str, np.ndarray]) -> np.ndarray | None:
    """Σ k p / Σ k with k the mounts' secant stiffness (load / compression) [m]; None when a
    mount is unloaded or not compressed (no secant stiffness)."""
    load = np.array([m.static_load_n for m in result.mounts], dtype=float)
    squeeze = np.array([m.static_deflection_m for m in result.mounts], dtype=float)
    if not (np.isfinite(load).all() and np.isfinite(squeeze).all() and (squeeze > 0).all()):
        return None
    k = load / squeeze
    if not (k > 0).all():
        return None
    points = np.array([positions[m.name] for m in result.mounts])
    return (k[:, None] * points).sum(0) / k.sum()


def _centred(result: AnalysisResult) -> tuple | None:
    """Positions with the elastic centre under the centre of gravity, the total shift and
    the mounts their region held; ``()`` when it is there already, None when a mount has no
    secant stiffness (unloaded)."""
    study = result.study
    horizontal, cog = _horizontal(study), _cog(study)
    written = _written(study)
    positions, held, shift, current = written, (), np.zeros(3), result
    for _ in range(CENTRING_STEPS):
        centre = _elastic_centre(current, positions)
        if centre is None:
            return None
        step = np.where(horizontal, cog - centre, 0.0)
        if np.linalg.norm(step) < CENTRED:
            break
        shift = shift + step
        positions, held = _clipped(study, {n: p + step for n, p in positions.items()})
        current = _analysed(study, positions)
    if np.linalg.norm(shift) < CENTRED:
        return ()
    return positions, tuple(float(v) for v in shift), held


def _spread_positions(study: Study, s: float) -> tuple[dict, tuple[str, ...]]:
    horizontal, cog = _horizontal(study), _cog(study)
    spread = {n: np.where(horizontal, cog + s * (p - cog), p) for n, p in _written(study).items()}
    return _clipped(study, spread)


def _distance(result: AnalysisResult, window: tuple[float, float], action: str) -> float:
    """How far the modes are from leaving the window the way `action` moves them, as a log
    ratio (> 0: not yet): drawing in, the highest mode not above the window against
    lo / MARGIN; spreading, MARGIN · hi against the lowest mode not below it."""
    lo, hi = window
    freq = np.array([m.frequency_hz for m in result.modes if not m.free], dtype=float)
    if action == "draw in":
        inside = freq[(freq > 0) & (freq <= hi)]
        return float(np.log(inside.max() * MARGIN / lo)) if inside.size else -1.0
    inside = freq[freq >= lo]
    return float(np.log(hi * MARGIN / inside.min())) if inside.size else -1.0


def _spread(result: AnalysisResult, window, action: str) -> tuple[float, AnalysisResult] | None:
    """The spacing factor that isolates the machine moving the modes one way, by the secant
    rule on ln s; None if the modes do not move that way or ×/÷ MAX_SPREAD does not do it."""
    study = result.study
    sign = 1.0 if action == "spread" else -1.0
    x0, e0 = 0.0, _distance(result, window, action)
    x1 = sign * np.log(SPREAD_PROBE)
    for _ in range(SPREAD_STEPS):
        moved = _analysed(study, _spread_positions(study, float(np.exp(x1)))[0])
        if moved.isolation.ok:
            return float(np.exp(x1)), moved
        e1 = _distance(moved, window, action)
        if not e1 < e0 or abs(x1) >= np.log(MAX_SPREAD):
            return None  # the modes do not move this way, or the limit is reached
        x0, e0, x1 = x1, e1, x1 - e1 * (x1 - x0) / (e1 - e0)
        if sign * x1 <= sign * x0:
            return None
        x1 = sign * min(abs(x1), np.log(MAX_SPREAD))
    return None


def position_remedies(
    result: AnalysisResult, broken: tuple[DesignCheck, ...], window: tuple[float, float] | None
) -> tuple[list[PositionRemedy], list[str]]:
    """The verified moves of the mounts for the broken checks, and a note per check (tilt,
    rating, isolation by a rocking mode) no move meets.

    Parameters
    ----------
    result : AnalysisResult
        The analysis of the design as written (it holds its study).
    broken : tuple of DesignCheck
        The checks it breaks.
    window : (float, float) or None
        The forbidden window's hull [Hz] (None without a speed range).
    """
    remedies: list[PositionRemedy] = []
    notes: list[str] = []
    level = [c for c in broken if c.constraint == "max_tilt" or c.constraint.startswith("load_")]
    if level:
        found = _centred(result)
        for check in level:
            remedy = None if not found else _centre_remedy(result, check, *found)
            if remedy is None:
                notes.append(f"{check.constraint}: {_why_not_centred(found)}")
            else:
                remedies.append(remedy)
    iso = next((c for c in broken if c.constraint == "isolation"), None)
    if iso is not None and window is not None and _rocking(result):
        moves = [_spread_remedy(result, iso, window, a) for a in ("spread", "draw in")]
        remedies += [m for m in moves if m is not None]
        if not any(moves):
            notes.append(_why_not_spaced(result))
    return remedies, notes


def _why_not_centred(found) -> str:
    """Why no centring move meets a check: already centred, no secant stiffness, or the
    centred design still breaks it."""
    if found == ():
        return (
            "the elastic centre of the mounts already stands under the centre of gravity: "
            "moving them together does not change it"
        )
    if found is None:
        return "a mount carries no load (no secant stiffness): no centring move is proposed"
    return (
        "moving the mounts so that their elastic centre stands under the centre of gravity "
        "does not meet it"
    )


def _why_not_spaced(result: AnalysisResult) -> str:
    """The note when no spacing isolates: which modes stay in the window with the mounts
    drawn in ÷ MAX_SPREAD (re-analysed)."""
    drawn = _analysed(result.study, _spread_positions(result.study, 1.0 / MAX_SPREAD)[0])
    left = [
        f"{m.frequency_hz:.2f} Hz ({m.dominant})"
        for m in drawn.modes
        if m.frequency_hz in set(drawn.isolation.offending_hz)
    ]
    return (
        f"isolation: no spacing of the mounts within ×/÷ {MAX_SPREAD:g} of their distances "
        "from the centre of gravity isolates this machine"
        + (f" (drawn in ÷ {MAX_SPREAD:g}, {', '.join(left)} stay in the window)" if left else "")
    )


def _rocking(result: AnalysisResult) -> bool:
    """Whether a mode in the forbidden window rocks: at least :data:`ROCKING` of its
    machine-level kinetic energy is in rotations (a coupled rocking mode of a tall machine
    may still be dominated by its translation)."""
    offending = set(result.isolation.offending_hz)
    return any(
        m.frequency_hz in offending
        and sum((m.kinetic_energy or {}).get(c, 0.0) for c in ("rx", "ry", "rz")) >= ROCKING
        for m in result.modes
    )


def _positions(result: AnalysisResult, positions: dict) -> tuple:
    return tuple((m.name, tuple(float(v) for v in positions[m.name])) for m in result.mounts)


def _centre_remedy(result, check, positions, shift, held) -> PositionRemedy | None:
    from .advice import effects

    moved = _analysed(result.study, positions)
    checks = {c.constraint: c for c in moved.design_checks}
    after = checks.get(check.constraint)
    if after is None or after.ok is not True:
        return None
    newly, worse = effects(result.design_checks, checks, check.constraint)
    return PositionRemedy(
        check.constraint,
        "centre",
        _positions(result, positions),
        shift,
        None,
        check,
        after,
        newly,
        worse,
        held,
    )


def _spread_remedy(result, check, window, action: str) -> PositionRemedy | None:
    from .advice import effects

    found = _spread(result, window, action)
    if found is None:
        return None
    s, moved = found
    positions, held = _spread_positions(result.study, s)
    checks = {c.constraint: c for c in moved.design_checks}
    newly, worse = effects(result.design_checks, checks, check.constraint)
    return PositionRemedy(
        check.constraint,
        action,
        _positions(result, positions),
        None,
        s,
        check,
        checks[check.constraint],
        newly,
        worse,
        held,
    )
