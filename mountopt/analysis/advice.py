"""What to change in a design: offending modes explained, stiffness changes found and verified.

Every other broken design check (a load rating, static deflection, tilt, floor-force ratio,
displacement, floor motion, decoupling) gets a :class:`Remedy`: the stiffness factor on every
mount, or on the one mount that needs the smallest change, that meets the check. It is found
from the check's measured response to a 20 % stiffer mount (one re-analysis per candidate),
refined by the secant rule, and reported only as re-analysed: the value the check reaches and
which other checks the change breaks.

For each natural frequency inside the forbidden window: its dominant direction by kinetic
energy and the mounts holding most of its strain energy. Then the uniform change of every
mount's stiffness (a softer or stiffer type of the same make) that moves the suspension modes
out of the window: the factor comes from the exact modal sensitivities (:mod:`.sensitivity`,
f ≈ f₀ c^g with g = ∂ln f/∂ln c), refined by re-analysis, and the result of the final
re-analysis (modes, isolation, static deflection) is what is reported, never the prediction
alone.

Where a user would move mounts instead, :mod:`.moves` gives verified moves: the elastic
centre put under the centre of gravity for a broken tilt or load rating, the mounts spread or
drawn in for isolation broken by a rocking mode (``Advice.moves``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import assemble, undamped_modes
from . import moves
from .moves import PositionRemedy, position_remedies
from .scaling import scaled_study
from .sensitivity import mount_scale_sensitivity, strain_energy_shares
from .speed import isolation_result
from .statics import static_summary

if TYPE_CHECKING:
    from collections.abc import Mapping

    from .build import Study
    from .checks import DesignCheck
    from .results import AnalysisResult

__all__ = [
    "INTERNAL_BELOW",
    "Advice",
    "OffendingMode",
    "PositionRemedy",
    "Remedy",
    "StiffnessChange",
    "advise",
    "effects",
    "mount_energy_shares",
]

MARGIN = 1.05  # aim 5 % beyond the window's edge: the refined factor is then re-checked
MAX_FACTOR = 20.0  # changes beyond ×20 or ÷20 are not a change of type: not proposed
REFINEMENTS = 4
PROBE = 1.2  # a remedy's candidates are probed with the mount(s) 20 % stiffer
TARGET = float(np.log(0.98))  # a remedy aims 2 % inside the limit (then re-checked)
#: A mode whose mounts hold less than this share of its strain energy is an internal (joint)
#: mode: the bodies deform against each other and the mounts hardly strain [-].
INTERNAL_BELOW = 0.5


@dataclass(frozen=True)
class OffendingMode:
    """A natural frequency inside the forbidden window.

    Attributes
    ----------
    number : int
        Mode number (1-based, ascending frequency).
    frequency_hz : float
        Natural frequency [Hz].
    dominant : str
        Coordinate with the largest kinetic-energy share (x, y, z, rx, ry, rz).
    dominant_share : float
        That share [-].
    mounts : tuple of (str, float)
        Mounts holding most of the mode's strain energy, with their share [-], largest first
        (until 80 % of the mounts' energy is listed, at most three).
    sensitivity_hz : tuple of (str, float)
        ∂f/∂ln c per mount [Hz]: a 10 % stiffer mount raises the frequency by about a tenth
        of this. All mounts, in file order.
    """

    number: int
    frequency_hz: float
    dominant: str
    dominant_share: float
    mounts: tuple[tuple[str, float], ...]
    sensitivity_hz: tuple[tuple[str, float], ...]


@dataclass(frozen=True)
class StiffnessChange:
    """Every mount's stiffness scaled by one factor, and what the re-analysis found.

    Attributes
    ----------
    action : str
        ``soften`` (factor < 1) or ``stiffen`` (factor > 1).
    factor : float
        Stiffness factor on every mount (translational and rotational) [-].
    frequencies_hz : tuple of float
        Natural frequencies after the change, re-analysed (suspension modes first) [Hz].
    isolated : bool
        Whether the changed design is isolated (re-analysed, not predicted).
    max_deflection_m : float or None
        Largest static compression after the change [m].
    newly_broken : tuple of DesignCheck
        Design checks met as written that the change breaks (re-analysed). The load ratings
        are those of the types as written: a uniform scale keeps the load split.
    """

    action: str
    factor: float
    frequencies_hz: tuple[float, ...]
    isolated: bool
    max_deflection_m: float | None
    newly_broken: tuple[DesignCheck, ...] = ()


@dataclass(frozen=True)
class Advice:
    """The diagnosis of a design.

    Attributes
    ----------
    isolated : bool or None
        The isolation verdict (None without a speed range).
    offending : tuple of OffendingMode
        The modes inside the forbidden window.
    broken : tuple of DesignCheck
        Every design check the design breaks.
    changes : tuple of StiffnessChange
        Verified stiffness changes (softening first); empty when isolated or not applicable.
    notes : tuple of str
        What was assumed or why no change is proposed.
    remedies : tuple of Remedy
        For each broken check other than isolation, the verified stiffness change that meets
        it (checks without one are named in ``notes``).
    moves : tuple of PositionRemedy
        Verified moves of the mounts (:mod:`.moves`): the elastic centre put under the centre
        of gravity for a broken tilt or load rating, the mounts spread or drawn in for
        isolation broken by a rocking mode.
    """

    isolated: bool | None
    offending: tuple[OffendingMode, ...]
    broken: tuple[DesignCheck, ...]
    changes: tuple[StiffnessChange, ...]
    notes: tuple[str, ...]
    remedies: tuple[Remedy, ...] = ()
    moves: tuple[PositionRemedy, ...] = ()


@dataclass(frozen=True)
class Remedy:
    """A stiffness change that meets one broken design check, as re-analysed.

    Attributes
    ----------
    constraint : str
        The check (``max_tilt``, ``load_range:M2``, ...).
    mounts : tuple of str
        The mounts whose stiffness is scaled (every mount, or one).
    factor : float
        Their stiffness factor (translational and rotational) [-]; > 1 stiffer.
    before, after : DesignCheck
        The check on the design as written and after the change (re-analysed).
    newly_broken : tuple of DesignCheck
        Checks met as written that the change breaks (re-analysed).
    worsened : tuple of DesignCheck
        Other checks broken as written that the change breaks further (re-analysed).
    """

    constraint: str
    mounts: tuple[str, ...]
    factor: float
    before: DesignCheck
    after: DesignCheck
    newly_broken: tuple[DesignCheck, ...]
    worsened: tuple[DesignCheck, ...] = ()


def _mount_names(study: Study) -> list[str]:
    return [m.name for m in study.mounts]


def mount_energy_shares(result: AnalysisResult) -> tuple[float | None, ...]:
    """Share of each mode's strain energy held by the mounts (the rest is in the joints) [-].

    Near 1 for a suspension mode, near 0 for an internal (joint) mode; None for a free motion
    (no strain energy) and for every mode when the result holds no model. Below
    :data:`INTERNAL_BELOW` a mode is internal: its machine-level kinetic-energy split (the
    ``dominant`` direction) describes the fitted rigid motion, not the mode.

    Parameters
    ----------
    result : AnalysisResult
        The analysis (:func:`mountopt.analyze`).
    """
    if result.study is None or not result.modes:
        return (None,) * len(result.modes)
    model = static_summary(result.study).model
    shapes = np.array([m.shape for m in result.modes]).T
    shares = strain_energy_shares(model, shapes)[:, [e.is_mount for e in model.elements]]
    total = shares.sum(axis=1)
    return tuple(
        None if (m.free or not np.isfinite(v)) else float(v)
        for m, v in zip(result.modes, total, strict=True)
    )


def _offending(result: AnalysisResult, study: Study) -> tuple[OffendingMode, ...]:
    model = static_summary(study).model
    shapes = np.array([m.shape for m in result.modes]).T
    freq = np.array([m.frequency_hz for m in result.modes])
    shares = strain_energy_shares(model, shapes)[:, [e.is_mount for e in model.elements]]
    sens = mount_scale_sensitivity(model, shapes, freq)
    names = _mount_names(study)
    out = []
    for f in result.isolation.offending_hz:
        r = int(np.argmin(np.abs(freq - f)))
        mode = result.modes[r]
        order = np.argsort(-shares[r])
        total = float(np.nansum(shares[r])) or 1.0
        listed, held = [], 0.0
        for s in order[:3]:
            listed.append((names[s], float(shares[r, s])))
            held += float(shares[r, s])
            if held >= 0.8 * total:
                break
        out.append(
            OffendingMode(
                r + 1,
                float(f),
                mode.dominant,
                float(mode.dominant_share),
                tuple(listed),
                tuple((n, float(v)) for n, v in zip(names, sens[r], strict=True)),
            )
        )
    return tuple(out)


def _reanalyse(study: Study, factor: float) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Frequencies, relative sensitivities g_r and largest compression with every mount × factor."""
    scaled = scaled_study(study, {n: factor for n in _mount_names(study)}, {})
    statics = static_summary(scaled)
    matrices = assemble(statics.model)
    modes = undamped_modes(matrices.mass, matrices.stiffness)
    freq = np.asarray(modes.frequency_hz, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = mount_scale_sensitivity(statics.model, modes.shapes, freq).sum(axis=1) / freq
    compression = np.asarray(statics.compression, dtype=float)
    deflection = float(np.nanmax(compression)) if np.isfinite(compression).any() else None
    return freq, g, deflection


def _needed(freq: np.ndarray, g: np.ndarray, window, action: str) -> float:
    """First-order factor (f c^g) putting every offending mode beyond the window's edge."""
    lo, hi = window
    factors = []
    for f, gr in zip(freq, g, strict=True):
        if not (f > 0 and np.isfinite(gr) and gr > 1e-6):
            continue
        if action == "soften" and f >= lo / MARGIN and f <= hi:
            factors.append((lo / MARGIN / f) ** (1.0 / gr))
        if action == "stiffen" and 0 < f <= hi * MARGIN:
            factors.append((hi * MARGIN / f) ** (1.0 / gr))
    if not factors:
        return 1.0
    return min(factors) if action == "soften" else max(factors)


def _window_hull(study: Study) -> tuple[float, float]:
    """From the lowest to the highest edge of every forbidden window [Hz] (one window per
    operation and order): a uniform change aims to move the modes out of all of it."""
    lows, highs = zip(*(r.frequency_range_hz for r in study.forcing_ranges), strict=True)
    return min(lows) / study.isolation_ratio, max(highs) * study.isolation_ratio


def _isolated(freq: np.ndarray, study: Study) -> bool:
    return bool(isolation_result(freq, study)[0].ok)


def _change(study: Study, action: str, written: tuple[DesignCheck, ...]) -> StiffnessChange | None:
    """The uniform factor for one direction, refined by re-analysis; None if out of reach."""
    window = _window_hull(study)
    factor = 1.0
    for _ in range(REFINEMENTS):
        freq, g, deflection = _reanalyse(study, factor)
        if _isolated(freq, study) and factor != 1.0:
            break
        step = _needed(freq, g, window, action)
        if step == 1.0:
            break
        factor *= step
        if not (1 / MAX_FACTOR <= factor <= MAX_FACTOR):
            return None
    freq, _, deflection = _reanalyse(study, factor)
    if factor == 1.0:
        return None
    return StiffnessChange(
        action,
        float(factor),
        tuple(float(v) for v in freq),
        _isolated(freq, study),
        deflection,
        _newly_broken(study, tuple(_mount_names(study)), factor, written),
    )


def _newly_broken(study: Study, mounts, factor: float, written) -> tuple[DesignCheck, ...]:
    """The checks met as written that the change breaks, re-analysed (isolation aside: the
    change reports its own verdict)."""
    checks = _checks_with(study, mounts, factor)
    return tuple(
        checks[c.constraint]
        for c in written
        if c.ok
        and c.constraint != "isolation"
        and c.constraint in checks
        and checks[c.constraint].ok is False
    )


def _excess(check: DesignCheck) -> float | None:
    """How far a check is from its limit, as a log ratio: > 0 broken, ≤ 0 met [-].

    ln(value/limit) for an upper limit (ln(limit/value) for a lower one): a static
    deflection ∝ 1/k or a load share then changes about linearly with ln k, which the secant
    steps on. A value or limit that is not positive falls back to the relative difference.
    """
    if check.value is None:
        return None
    value = check.value
    if check.constraint.startswith("load_range:"):
        lo, hi = check.limit  # type: ignore[misc]
        if value > hi:
            return _log_ratio(value, hi)
        return _log_ratio(lo, value)
    limit = float(check.limit)  # type: ignore[arg-type]
    if check.constraint.startswith("min_"):
        return _log_ratio(limit, value)
    return _log_ratio(value, limit)


def _log_ratio(large: float, small: float) -> float:
    """ln(large/small) when both are positive, else (large − small)/|small| (or the
    difference itself for small = 0)."""
    if large > 0 and small > 0:
        return float(np.log(large / small))
    return (large - small) / (abs(small) or 1.0)


def _checks_with(study: Study, mounts: tuple[str, ...], factor: float) -> dict[str, DesignCheck]:
    """Every design check, re-analysed with the named mounts' stiffness × factor.

    One re-analysis gives every check: within one :func:`advise` call the probes are shared
    by all broken checks (kept in ``_REANALYSED``, emptied when the call ends).
    """
    from .analyze import analyze_study  # analyze imports this module's callers

    key = (id(study), mounts, float(factor))
    if key not in _REANALYSED:
        changed = analyze_study(scaled_study(study, {n: factor for n in mounts}, {}))
        _REANALYSED[key] = {c.constraint: c for c in changed.design_checks}
    return _REANALYSED[key]


_REANALYSED: dict[tuple, dict[str, DesignCheck]] = {}


def _groups(result: AnalysisResult) -> list[tuple[str, ...]]:
    """The mounts a remedy may scale: all of them, those compressed more than the median
    (what levels a tilted machine), and each one alone."""
    names = tuple(m.name for m in result.mounts)
    compression = np.array([m.static_deflection_m for m in result.mounts], dtype=float)
    groups = [names]
    if np.isfinite(compression).all():
        sinking = tuple(
            n for n, c in zip(names, compression, strict=True) if c > np.median(compression)
        )
        if 1 < len(sinking) < len(names):
            groups.append(sinking)
    return groups + [(n,) for n in names]


def _candidates(
    study: Study, check: DesignCheck, groups: list[tuple[str, ...]]
) -> list[tuple[float, tuple[str, ...]]]:
    """(first-order ln-factor that meets the check, mounts), smallest change first.

    The check's response to each group of mounts made stiffer is measured by one
    re-analysis.
    """
    start = _excess(check)
    out = []
    for group in groups:
        probed = _excess(_checks_with(study, group, PROBE)[check.constraint])
        if probed is None or probed == start:
            continue
        step = (TARGET - start) * np.log(PROBE) / (probed - start)
        if abs(step) <= np.log(MAX_FACTOR):
            out.append((float(step), group))
    return sorted(out, key=lambda c: (abs(c[0]), -len(c[1])))


def _refined(study: Study, check: DesignCheck, step: float, group: tuple[str, ...]):
    """Secant iteration on ln factor until the re-analysed check is met; None if it is not."""
    x0, e0 = 0.0, _excess(check)
    x1 = step
    for _ in range(2 * REFINEMENTS):
        if not abs(x1) <= np.log(MAX_FACTOR):
            return None  # beyond ×/÷ MAX_FACTOR (or not a number): not analysed, not proposed
        checks = _checks_with(study, group, float(np.exp(x1)))
        e1 = _excess(checks[check.constraint])
        if e1 is None:
            return None
        if e1 <= 0:
            return float(np.exp(x1)), checks
        if e1 == e0:
            return None
        x0, e0, x1 = x1, e1, x1 + (TARGET - e1) * (x1 - x0) / (e1 - e0)
    return None


def _remedy(result: AnalysisResult, check: DesignCheck) -> Remedy | None:
    """The smallest verified stiffness change of a group of mounts that meets a broken check."""
    study, written = result.study, result.design_checks
    if _excess(check) is None:
        return None
    for step, group in _candidates(study, check, _groups(result))[:3]:
        found = _refined(study, check, step, group)
        if found is None:
            continue
        factor, checks = found
        newly, worse = effects(written, checks, check.constraint)
        after = checks[check.constraint]
        return Remedy(check.constraint, group, factor, check, after, newly, worse)
    return None


def effects(
    written: tuple[DesignCheck, ...], checks: Mapping[str, DesignCheck], constraint: str
) -> tuple[tuple[DesignCheck, ...], tuple[DesignCheck, ...]]:
    """What a change does to the other checks, re-analysed: those met as written that it
    breaks, and those broken as written (other than `constraint` and isolation) that it
    breaks further.

    Parameters
    ----------
    written : tuple of DesignCheck
        The checks of the design as written.
    checks : mapping
        Check name → the check after the change.
    constraint : str
        The check the change is for.
    """
    newly = tuple(
        checks[c.constraint]
        for c in written
        if c.ok and c.constraint in checks and checks[c.constraint].ok is False
    )
    worse = tuple(
        checks[c.constraint]
        for c in written
        if c.ok is False
        and c.constraint not in (constraint, "isolation")
        and c.constraint in checks
        and _excess(checks[c.constraint]) is not None
        and _excess(checks[c.constraint]) > _excess(c)
    )
    return newly, worse


def _remedies(result: AnalysisResult, broken: tuple[DesignCheck, ...]) -> tuple[list, list]:
    """A remedy per broken check other than isolation, and a note per check without one."""
    study = result.study
    remedies, notes = [], []
    for check in broken:
        if check.constraint == "isolation":
            continue
        remedy = None if study.tables else _remedy(result, check)
        if remedy is None:
            notes.append(
                f"{check.constraint}: no stiffness change within ×/÷ {MAX_FACTOR:g} of every "
                "mount, of the mounts compressed more than the median or of one mount meets it"
                + (" (frequency-dependent mounts are not scaled)" if study.tables else "")
            )
        else:
            remedies.append(remedy)
    return remedies, notes


def advise(result: AnalysisResult) -> Advice:
    """Diagnose an analysed design and propose verified stiffness changes.

    Parameters
    ----------
    result : AnalysisResult
        The analysis (:func:`mountopt.analyze`; it holds its model).

    Returns
    -------
    Advice
        Offending modes, broken checks and, for a design that is not isolated, the uniform
        softening and stiffening of the mounts that isolates it; for every other broken
        check the stiffness change that meets it (:class:`Remedy`); each re-analysed.
    """
    study = result.study
    if study is None:
        raise ValueError("this analysis result holds no model: cannot advise")
    try:
        return _advise(result, study)
    finally:
        _REANALYSED.clear()
        moves.clear()


def _advise(result: AnalysisResult, study: Study) -> Advice:
    """The steps of :func:`advise`."""
    broken = tuple(c for c in result.design_checks if c.ok is False)
    remedies, notes = _remedies(result, broken)
    window = _window_hull(study) if study.forcing_ranges else None
    moved, move_notes = position_remedies(result, broken, window)
    notes += move_notes
    if result.isolation.ok is not False:
        return Advice(
            result.isolation.ok, (), broken, (), tuple(notes), tuple(remedies), tuple(moved)
        )
    offending = _offending(result, study)
    changes: list[StiffnessChange] = []
    if study.tables:
        notes.append(
            "frequency-dependent mounts: no stiffness change is proposed (their tables, not "
            "one stiffness, set the modes)"
        )
    else:
        for action in ("soften", "stiffen"):
            change = _change(study, action, result.design_checks)
            if change is None:
                notes.append(
                    f"no uniform {'softening' if action == 'soften' else 'stiffening'} within "
                    f"×/÷ {MAX_FACTOR:g} isolates this machine"
                )
            else:
                changes.append(change)
    notes.append(
        "factors scale every mount's stiffness (translational and rotational) together; found "
        "from the exact modal sensitivities ∂f/∂k and confirmed by re-analysis of the modes "
        "and the static state (the linearised operating point is recomputed)"
    )
    return Advice(
        False, offending, broken, tuple(changes), tuple(notes), tuple(remedies), tuple(moved)
    )
