"""Responses over running speed: each excitation at its own order, each operating range.

An excitation of order k at running speed s acts at ω = 2π·k·s with amplitude a(s); the
model is linear, so its response is a(s) times the response to its unit load at ω. This module
assembles, for ``analyze``:

- the responses of one excitation on its grid (the analysis band for a constant amplitude,
  running speed for a speed-dependent one);
- the isolation rule over every operation's orders (:func:`isolation_over_ranges`);
- per operation and excitation acting in it: the floor-force ratio T, the largest total floor
  force and the mounts' peak K_py (eq. 31) over 101 speeds of the range.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..dynamics.excitation import HarmonicExcitation, peak_force
from ..dynamics.isolation import ForcingRange, isolation_over_ranges
from ..model.excitation import ORDER_TOL
from .build import Study
from .results import IsolationResult, MountResponse, OperationFigures, RangeIsolation

__all__ = [
    "RunningCase",
    "RunningFigures",
    "case_displacement",
    "case_figures",
    "excitation_grid",
    "isolation_result",
    "mount_response",
    "ratio_scale",
    "running_cases",
    "running_figures",
]

SPEED_GRID_POINTS = 101  # DESIGN §5: the solve objective is evaluated on 101 running speeds
_AXES = ("x", "y", "z")

ForcesAt = Callable[[HarmonicExcitation, np.ndarray], object]
"""(excitation, ω [rad/s]) → MountForces per unit amplitude."""


def acts_in(excitation: HarmonicExcitation, forcing: ForcingRange) -> bool:
    """Whether an excitation is one of the orders of a forcing range."""
    return abs(excitation.order - forcing.order) <= ORDER_TOL


def excitation_grid(
    study: Study, excitation: HarmonicExcitation
) -> tuple[np.ndarray | None, np.ndarray]:
    """Running speeds and frequencies at which an excitation's responses are reported.

    A constant-amplitude excitation at order 1 is reported on the analysis band (no speeds).
    A speed-dependent one on ``linspace(lo, hi, points)`` running speeds: ``analysis.speeds``
    if given, else the lowest to highest speed of the operations it acts in, else the band.

    Returns
    -------
    tuple
        (speed_hz or None, frequency_hz) [Hz].
    """
    if not excitation.speed_dependent:
        return None, study.frequency_hz
    points = len(study.frequency_hz)
    if study.speeds_hz is not None:
        lo, hi = study.speeds_hz
    else:
        ranges = [r.speed_range_hz for r in study.forcing_ranges if acts_in(excitation, r)]
        if ranges:
            lo, hi = min(r[0] for r in ranges), max(r[1] for r in ranges)
        else:
            lo, hi = study.frequency_hz[0], study.frequency_hz[-1]
    speed = np.linspace(lo, hi, points)
    return speed, excitation.frequency_hz(speed)


def ratio_scale(amplitude: np.ndarray) -> np.ndarray:
    """1 / A, the excitation's amplitude at each point; nan where it is 0 or undefined."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(amplitude > 0, 1.0 / amplitude, np.nan)


def mount_response(
    name: str, displacement: np.ndarray, force: np.ndarray, scale: np.ndarray
) -> MountResponse:
    """One mount's entry of a response: absolute motion and force, and the force ratio.

    Parameters
    ----------
    name : str
        Mount name.
    displacement, force : numpy.ndarray
        u(P_s) [m] and f_s [N] for the excitation's amplitude, (nf, 3), complex.
    scale : numpy.ndarray
        1 / A per grid point (:func:`ratio_scale`), (nf,).
    """
    return MountResponse(
        name,
        {a: tuple(np.abs(displacement[:, k])) for k, a in enumerate(_AXES)},
        {a: tuple(np.angle(displacement[:, k], deg=True)) for k, a in enumerate(_AXES)},
        {a: tuple(np.abs(force[:, k]) * scale) for k, a in enumerate(_AXES)},
        {a: tuple(np.abs(force[:, k])) for k, a in enumerate(_AXES)},
    )


def isolation_result(natural_hz: np.ndarray, study: Study) -> tuple[IsolationResult, list[str]]:
    """The isolation rule for every operation's orders, and a warning per broken range.

    With one range the top-level fields are that range's; with several, ``ok`` holds when
    every range is isolated, ``ratio`` is the smallest range ratio, ``window_hz`` the first
    broken range's window (else the first range's) and ``offending_hz`` every natural
    frequency inside any window.
    """
    required = study.isolation_ratio
    if not study.forcing_ranges:
        return IsolationResult(None, required, None, None, ()), []
    verdicts = isolation_over_ranges(natural_hz, study.forcing_ranges, required)
    ranges = tuple(
        RangeIsolation(
            r.operation,
            float(r.order),
            tuple(float(v) for v in r.speed_range_hz),
            tuple(float(v) for v in r.frequency_range_hz),
            tuple(float(v) for v in v_.window_hz),
            v_.ratio,
            v_.ok,
            tuple(float(natural_hz[i]) for i in v_.offending),
        )
        for r, v_ in zip(study.forcing_ranges, verdicts, strict=True)
    )
    breaking = tuple(r for r in ranges if not r.ok)
    ratios = [r.ratio for r in ranges if r.ratio is not None]
    offending = sorted({f for r in ranges for f in r.offending_hz})
    window = (breaking or ranges)[0].window_hz
    warnings = [
        f"not isolated in {r.operation!r} at order {r.order:g} (forcing "
        f"{r.forcing_hz[0]:g}–{r.forcing_hz[1]:g} Hz): natural frequencies "
        f"{', '.join(f'{f:.2f}' for f in r.offending_hz)} Hz lie in "
        f"[{r.window_hz[0]:.2f}, {r.window_hz[1]:.2f}] Hz (required ratio {required:.4g})"
        for r in breaking
    ]
    result = IsolationResult(
        min(ratios) if ratios else None,
        required,
        not breaking,
        window,
        tuple(offending),
        ranges,
        breaking,
    )
    return result, warnings


@dataclass(frozen=True)
class RunningFigures:
    """Floor-force figures over the operating ranges.

    Attributes
    ----------
    per_range : tuple of OperationFigures
        Per operation, order and excitation acting at it.
    transmissibility : float or None
        Largest T = |Σ_s f_s| / A over them, forces and unbalances only [-].
    floor_force_n : float or None
        Largest total floor force over a cycle [N].
    peak_kpy : numpy.ndarray
        Per mount, largest |f_s,vertical| / A over forces and unbalances (eq. 31) [-].
    """

    per_range: tuple[OperationFigures, ...]
    transmissibility: float | None
    floor_force_n: float | None
    peak_kpy: np.ndarray


@dataclass(frozen=True)
class RunningCase:
    """One excitation acting in one operating range at its order, on the range's speeds.

    Attributes
    ----------
    forcing : ForcingRange
        The operating range and order.
    excitation : HarmonicExcitation
        The excitation (its order is the range's).
    speed_hz : numpy.ndarray
        ``SPEED_GRID_POINTS`` running speeds over the range [Hz].
    omega : numpy.ndarray
        Its forcing frequencies 2π · order · speed [rad/s].
    amplitude : numpy.ndarray
        a(speed) [N or N m]; nan outside an amplitude table.
    """

    forcing: ForcingRange
    excitation: HarmonicExcitation
    speed_hz: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray


def running_cases(study: Study) -> tuple[RunningCase, ...]:
    """Every (operation, order, excitation acting in it) of a study, in range order.

    The one place the excitations at speed are laid out: ``analyze`` (:func:`running_figures`)
    and the batched engine (``solve``, ``sweep``) both read them.
    """
    cases = []
    for forcing in study.forcing_ranges:
        speed = np.linspace(*forcing.speed_range_hz, SPEED_GRID_POINTS)
        for h in study.harmonics:
            if acts_in(h, forcing):
                omega = 2 * np.pi * h.frequency_hz(speed)
                cases.append(RunningCase(forcing, h, speed, omega, h.amplitude_at(speed)))
    return tuple(cases)


def case_figures(case: RunningCase, total: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
    """Floor-force ratio and total floor force of one running case.

    Parameters
    ----------
    case : RunningCase
        The case.
    total : numpy.ndarray
        Σ_s f_s per unit amplitude at the case's speeds, complex, (..., F, 3) [N per N or N m].

    Returns
    -------
    tuple
        T = max over the speeds with a defined, non-zero amplitude of |Σ_s f_s| / A, (...,)
        [-], None for a torque or when no amplitude is defined; and the total floor force
        max over a cycle of |Re(Σ_s f_s e^{iωt})| at every speed, (..., F) [N] (nan where the
        amplitude is undefined).
    """
    floor = peak_force(total) * case.amplitude
    defined = np.isfinite(ratio_scale(case.amplitude))
    ratio = None
    if not case.excitation.is_moment and defined.any():
        # ratios per unit amplitude: the unit response itself
        ratio = np.linalg.norm(total[..., defined, :], axis=-1).max(axis=-1)
    return ratio, floor


def case_displacement(case: RunningCase, point_motion: np.ndarray) -> np.ndarray:
    """Displacement amplitude of a point under one running case at its speeds.

    Parameters
    ----------
    case : RunningCase
        The case.
    point_motion : numpy.ndarray
        The point's complex displacement per unit amplitude at the case's speeds,
        (..., F, 3) [m per N or N m].

    Returns
    -------
    numpy.ndarray
        |u| · a(speed), the Euclidean norm of the complex displacement times the amplitude,
        (..., F) [m]; nan where the amplitude is undefined.
    """
    return np.linalg.norm(point_motion, axis=-1) * case.amplitude


def running_figures(
    study: Study, n_mounts: int, vertical: int, forces_at: ForcesAt
) -> RunningFigures:
    """T, floor force and peak K_py over 101 speeds of every operation's ranges.

    Parameters
    ----------
    study : Study
        The study (its harmonics and forcing ranges).
    n_mounts : int
        Number of mounts.
    vertical : int
        Index of the vertical axis.
    forces_at : callable
        (excitation, ω) → MountForces per unit amplitude.
    """
    peak_kpy = np.full(n_mounts, np.nan)
    figures: list[OperationFigures] = []
    t_values: list[float] = []
    for case in running_cases(study):
        h, forcing = case.excitation, case.forcing
        mf = forces_at(h, case.omega)
        ratio, floor = case_figures(case, mf.force.sum(axis=1))
        if ratio is not None:
            ratio = float(ratio)
            t_values.append(ratio)
            defined = np.isfinite(ratio_scale(case.amplitude))
            kpy = np.abs(mf.force[defined][:, :, vertical])
            peak_kpy = np.fmax(peak_kpy, kpy.max(axis=0))
        best = int(np.argmax(np.where(np.isfinite(floor), floor, -np.inf)))
        figures.append(
            OperationFigures(
                forcing.operation,
                h.name,
                float(h.order),
                tuple(float(v) for v in forcing.speed_range_hz),
                ratio,
                float(floor[best]),
                float(case.speed_hz[best]),
            )
        )
    return RunningFigures(
        tuple(figures),
        max(t_values) if t_values else None,
        max((f.floor_force_n for f in figures), default=None),
        peak_kpy,
    )
