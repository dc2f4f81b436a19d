"""What to change in a design: offending modes explained, stiffness changes found and verified.

For each natural frequency inside the forbidden window: its dominant direction by kinetic
energy and the mounts holding most of its strain energy. Then the uniform change of every
mount's stiffness (a softer or stiffer type of the same make) that moves the suspension modes
out of the window: the factor comes from the exact modal sensitivities (:mod:`.sensitivity`,
f ≈ f₀ c^g with g = ∂ln f/∂ln c), refined by re-analysis, and the result of the final
re-analysis (modes, isolation, static deflection) is what is reported, never the prediction
alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import assemble, isolation_verdict, undamped_modes
from .scaling import scaled_study
from .sensitivity import mount_scale_sensitivity, strain_energy_shares
from .statics import static_summary

if TYPE_CHECKING:
    from .build import Study
    from .checks import DesignCheck
    from .results import AnalysisResult

__all__ = [
    "INTERNAL_BELOW",
    "Advice",
    "OffendingMode",
    "StiffnessChange",
    "advise",
    "mount_energy_shares",
]

MARGIN = 1.05  # aim 5 % beyond the window's edge: the refined factor is then re-checked
MAX_FACTOR = 20.0  # changes beyond ×20 or ÷20 are not a change of type: not proposed
REFINEMENTS = 4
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
    """

    action: str
    factor: float
    frequencies_hz: tuple[float, ...]
    isolated: bool
    max_deflection_m: float | None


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
    """

    isolated: bool | None
    offending: tuple[OffendingMode, ...]
    broken: tuple[DesignCheck, ...]
    changes: tuple[StiffnessChange, ...]
    notes: tuple[str, ...]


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


def _change(study: Study, action: str) -> StiffnessChange | None:
    """The uniform factor for one direction, refined by re-analysis; None if out of reach."""
    window = (
        study.speed_range_hz[0] / study.isolation_ratio,
        study.speed_range_hz[1] * study.isolation_ratio,
    )
    factor = 1.0
    for _ in range(REFINEMENTS):
        freq, g, deflection = _reanalyse(study, factor)
        verdict = isolation_verdict(freq, study.speed_range_hz, study.isolation_ratio)
        if verdict.ok and factor != 1.0:
            break
        step = _needed(freq, g, window, action)
        if step == 1.0:
            break
        factor *= step
        if not (1 / MAX_FACTOR <= factor <= MAX_FACTOR):
            return None
    freq, _, deflection = _reanalyse(study, factor)
    verdict = isolation_verdict(freq, study.speed_range_hz, study.isolation_ratio)
    if factor == 1.0:
        return None
    return StiffnessChange(
        action, float(factor), tuple(float(v) for v in freq), bool(verdict.ok), deflection
    )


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
        softening and stiffening of the mounts that isolates it, each re-analysed.
    """
    study = result.study
    if study is None:
        raise ValueError("this analysis result holds no model: cannot advise")
    broken = tuple(c for c in result.design_checks if c.ok is False)
    notes: list[str] = []
    if result.isolation.ok is not False:
        return Advice(result.isolation.ok, (), broken, (), ())
    offending = _offending(result, study)
    changes: list[StiffnessChange] = []
    if study.tables:
        notes.append(
            "frequency-dependent mounts: no stiffness change is proposed (their tables, not "
            "one stiffness, set the modes)"
        )
    else:
        for action in ("soften", "stiffen"):
            change = _change(study, action)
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
    return Advice(False, offending, broken, tuple(changes), tuple(notes))
