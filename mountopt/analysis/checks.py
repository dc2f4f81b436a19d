"""Design checks: every limit the problem sets, evaluated on the design as written (DESIGN §8).

One entry for the isolation rule, one per mount with a load rating, and one for every
``[design]`` limit the problem sets. Each says the limit, the value the design reaches and
whether it is met; ``ok`` is None when the value cannot be evaluated (a limit on the running
speeds without a speed range, say). The definitions are those ``solve`` constrains: the
running speeds are 101 evenly spaced speeds over each operating range, every excitation kind
at its order and its amplitude at that speed (:func:`mountopt.analysis.speed.running_cases`),
displacements are the Euclidean norm of the complex displacement vector of ``design.point``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..dynamics import Model, SystemMatrices
    from ..dynamics.modes import DampedModes
    from .build import Study
    from .results import AnalysisResult

__all__ = ["SPEED_POINTS", "DesignCheck", "design_checks"]

SPEED_POINTS = 101  # DESIGN §5: limits over the running speeds are judged on 101 speeds


@dataclass(frozen=True)
class DesignCheck:
    """One limit of the problem, evaluated.

    Attributes
    ----------
    constraint : str
        The field name: ``isolation``, ``load_range:<mount>``, ``max_static_deflection``,
        ``max_tilt``, ``max_transmissibility``, ``max_displacement``, ``max_floor_motion``,
        ``min_decoupling``.
    limit : float or tuple of float
        The limit in SI (the required isolation ratio [-]; a load range [N, N]; ...).
    value : float or None
        What the design reaches, in the same unit (None when it cannot be evaluated).
    ok : bool or None
        The limit is met (None when it cannot be evaluated).
    """

    constraint: str
    limit: float | tuple[float, float]
    value: float | None
    ok: bool | None

    def text(self, length_label: str = "mm", length_factor: float = 1e-3) -> str:
        """One line for people: the constraint, value against limit, and the amount."""
        unit, factor = _UNITS.get(self.constraint.split(":")[0], ("", 1.0))
        if unit == "m":
            unit, factor = length_label, length_factor

        def show(v: float) -> str:
            if unit == "N":  # forces to the newton, never 1.49e+04 N
                return f"{v:.0f} N"
            return f"{v / factor:.4g}" + (f" {unit}" if unit else "")

        if self.constraint == "isolation":
            verdict = "ok" if self.ok else "a natural frequency lies in the forbidden window"
            ratio = "none below the running speeds" if self.value is None else f"{self.value:.4g}"
            return (
                f"isolation: ratio {ratio} against the required "
                f"{float(self.limit):.4g}: {verdict}"  # type: ignore[arg-type]
            )
        if self.value is None:
            return f"{self.constraint}: not evaluated (limit {_limit(self.limit, show)})"
        if self.constraint.startswith("load_range:"):
            lo, hi = self.limit  # type: ignore[misc]
            amount = self.value - hi if self.value > hi else lo - self.value
            where = "above" if self.value > hi else "below"
            verdict = "ok" if self.ok else f"{show(abs(amount))} {where} the range"
            return f"{self.constraint}: {show(self.value)} in [{show(lo)}, {show(hi)}]: {verdict}"
        limit = float(self.limit)  # type: ignore[arg-type]
        sense = "at least" if self.constraint.startswith("min_") else "at most"
        if self.ok:
            return f"{self.constraint}: {show(self.value)} ({sense} {show(limit)}): ok"
        over = abs(self.value - limit)
        share = f", {100 * over / limit:.0f} %" if limit else ""
        word = "short" if sense == "at least" else "over"
        return (
            f"{self.constraint}: {show(self.value)} against {sense} {show(limit)}: "
            f"{show(over)} {word}{share}"
        )


_UNITS = {
    "load_range": ("N", 1.0),
    "max_static_deflection": ("m", 1.0),
    "max_tilt": ("mrad", 1e-3),
    "max_transmissibility": ("", 1.0),
    "max_displacement": ("m", 1.0),
    "max_floor_motion": ("m", 1.0),
    "min_decoupling": ("", 1.0),
}


def _limit(limit, show) -> str:
    if isinstance(limit, tuple):
        return f"[{show(limit[0])}, {show(limit[1])}]"
    return show(limit)


def _upper(constraint: str, limit: float, value: float | None) -> DesignCheck:
    """A check of the form value ≤ limit."""
    if value is None or not np.isfinite(value):
        return DesignCheck(constraint, limit, None, None)
    return DesignCheck(constraint, limit, float(value), bool(value <= limit))


def design_checks(
    result: AnalysisResult,
    study: Study,
    model: Model,
    matrices: SystemMatrices,
    modal: DampedModes | None,
) -> tuple[DesignCheck, ...]:
    """Evaluate every limit of the problem on an analysed design.

    Parameters
    ----------
    result : AnalysisResult
        The analysis of the design (static state, isolation verdict, decoupling).
    study : Study
        Its kernel model and the problem's ``[design]`` table.
    model, matrices : Model, SystemMatrices
        The model linearised about the static operating point and its matrices.
    modal : DampedModes or None
        Complex modes for the modal sum (None: direct solves).

    Returns
    -------
    tuple of DesignCheck
        Isolation first (when the problem has a speed range), then the load ratings in mount
        order, then the ``[design]`` limits in the order of DESIGN §8.
    """
    checks: list[DesignCheck] = []
    iso = result.isolation
    if iso.ok is not None:
        checks.append(DesignCheck("isolation", iso.required, iso.ratio, bool(iso.ok)))
    for m in result.mounts:
        if m.load_range_n is not None:
            lo, hi = m.load_range_n
            ok = bool(lo <= m.static_load_n <= hi)
            checks.append(DesignCheck(f"load_range:{m.name}", (lo, hi), m.static_load_n, ok))
    design = study.design
    if design is None:
        return tuple(checks)
    if design.max_static_deflection is not None:
        deflection = max((m.static_deflection_m for m in result.mounts), default=None)
        checks.append(_upper("max_static_deflection", design.max_static_deflection, deflection))
    if design.max_tilt is not None:
        checks.append(_upper("max_tilt", design.max_tilt, result.levelling.tilt_rad))
    if design.max_transmissibility is not None:
        checks.append(
            _upper("max_transmissibility", design.max_transmissibility, result.transmissibility)
        )
    if design.max_displacement is not None:
        value = _running_displacement(study, model, matrices, modal)
        checks.append(_upper("max_displacement", design.max_displacement, value))
    if design.max_floor_motion is not None:
        value = _floor_motion(study, model, matrices)
        checks.append(_upper("max_floor_motion", design.max_floor_motion, value))
    if design.min_decoupling is not None:
        worst = None if result.decoupling is None else result.decoupling.worst_decoupling
        if worst is None or not np.isfinite(worst):
            checks.append(DesignCheck("min_decoupling", design.min_decoupling, None, None))
        else:
            ok = bool(worst >= design.min_decoupling)
            checks.append(DesignCheck("min_decoupling", design.min_decoupling, worst, ok))
    return tuple(checks)


def _point_jacobian(study: Study, model: Model) -> np.ndarray:
    design = study.design
    body = [b.name for b in model.bodies].index(design.point_body)
    return model.point_jacobian(body, np.asarray(design.point, dtype=float))


def _running_displacement(study, model, matrices, modal) -> float | None:
    """Largest |u(point)| over every running case and its speeds [m] (None without).

    The cases are :func:`mountopt.analysis.speed.running_cases`: every operation × order ×
    excitation of every kind (force, unbalance, torque, amplitude tables), each at
    ω = 2π·order·speed with its amplitude at that speed, as ``solve`` reads them.
    """
    from .analyze import _coordinates
    from .speed import case_displacement, running_cases

    cases = running_cases(study)
    if not cases:
        return None
    jac = _point_jacobian(study, model)
    worst = None
    for case in cases:
        load = case.excitation.unit_load(model)
        delta = _coordinates(model, matrices, modal, study.tables, load, case.omega)
        moved = case_displacement(case, delta @ jac.T)
        if np.isfinite(moved).any():
            worst = max(worst or 0.0, float(np.nanmax(moved)))
    return worst


def _floor_motion(study, model, matrices) -> float | None:
    """Largest |u(point)| under the floor excitations, each on its judging grid [m]."""
    if not study.floor_excitations:
        return None
    worst = 0.0
    for case in study.floor_excitations:
        _, u = point_floor_motion(study, model, matrices, case)
        worst = max(worst, float(u.max(initial=0.0)))
    return worst


def point_floor_motion(study, model, matrices, case) -> tuple[np.ndarray, np.ndarray]:
    """One floor excitation's judging grid [Hz] and |u(design point)| on it [m].

    The grid is the one ``max_floor_motion`` and the floor-motion objective judge on
    (:meth:`FloorCase.judging_grid`, ``[design] objective_band`` if set); u is the point's
    displacement per unit floor motion times the floor displacement (0 where undefined).
    """
    from .analyze import floor_coordinates

    band = (float(study.frequency_hz[0]), float(study.frequency_hz[-1]))
    freq = case.judging_grid(band, SPEED_POINTS, _objective_band(study))
    delta = floor_coordinates(study, model, matrices, case, 2 * np.pi * freq)
    jac = _point_jacobian(study, model)
    return freq, np.linalg.norm(delta @ jac.T, axis=1) * np.nan_to_num(case.displacement(freq))


def _objective_band(study) -> tuple[float, float] | None:
    """``[design] objective_band`` of the study's problem, if it sets one [Hz]."""
    design = getattr(study, "design", None)
    return None if design is None else design.objective_band
