"""Model updating: mount stiffness and damping scale factors fitted to a measurement.

Bounded nonlinear least squares (``scipy.optimize.least_squares``, trust-region reflective)
on one stiffness factor and one damping factor per *group* of mounts: by default one group per
catalogue type (every mount of that type shares the factors; a mount with explicit stiffness
is a group of its own), or one group per mount (``per="mount"``, which needs more data than
peaks give: fit the curves). A stiffness factor multiplies the translational and rotational
stiffness of the group's mounts (and their force–deflection curve); a damping factor their
viscous damping and loss factor.

Residuals: with ``fit="peaks"`` (default) the relative errors of the computed peak frequency
and amplitude per measured channel, (computed − measured) / measured; with ``fit="curves"``
the log-magnitude errors ln|u_computed(f)| − ln|u_measured(f)| at every measured frequency
(f > 0, inside the band) of every channel. The confidence of the fitted factors comes from the
Jacobian J of the residuals at the solution (central differences): covariance
s² (JᵀJ)⁻¹ with s² = Σ r² / (m − n), m residuals and n factors, and a 95 % interval from
Student's t with m − n degrees of freedom.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import t as student_t

from ..analysis import Study, build_study
from ..analysis.results import to_jsonable
from .compare import ComparisonTable, build_table, match_channels
from .data import MeasuredData, MeasuredPeak
from .model import ModelFRF, scaled_study, select_excitation

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["Calibration", "FittedParameter", "calibrate"]

_DIFF_STEP = 1e-5
_MAX_EVALUATIONS_PER_FACTOR = 40
_CONDITION_WARNING = 1e6


@dataclass(frozen=True)
class FittedParameter:
    """One fitted scale factor.

    Attributes
    ----------
    kind : str
        ``stiffness`` or ``damping``.
    group : str
        The mount type (``per="type"``) or mount name (``per="mount"``).
    mounts : tuple of str
        The mounts the factor applies to.
    value : float
        Fitted factor [-].
    std_error : float or None
        Its standard error [-]; None when it cannot be estimated (no redundancy, or not
        identifiable from the data).
    ci95 : tuple of float or None
        95 % confidence interval [-].
    bounds : tuple of float
        Bounds of the fit [-].
    at_bound : bool
        True when the factor ended on a bound (the interval is then not meaningful).
    nominal : float
        Load-axis value of the first mount of the group before the fit: k_y [N/m] or
        b_y [N s/m].
    calibrated : float
        ``nominal × value`` [N/m or N s/m].
    """

    kind: str
    group: str
    mounts: tuple[str, ...]
    value: float
    std_error: float | None
    ci95: tuple[float, float] | None
    bounds: tuple[float, float]
    at_bound: bool
    nominal: float
    calibrated: float


@dataclass(frozen=True)
class Calibration:
    """Result of :func:`calibrate`.

    Attributes
    ----------
    problem : str
        Problem name.
    measured_file : str
        The measurement.
    excitation : str
        The excitation it is compared with.
    per : str
        ``type`` or ``mount``: how mounts share factors.
    fit : str
        ``peaks`` or ``curves``.
    parameters : tuple of FittedParameter
        The fitted factors.
    residuals : tuple of float
        Residuals at the solution (see the module docstring for their definition).
    residual_rms : float
        √(Σ r² / m) at the solution.
    initial_rms : float
        The same for factors of 1 (the model as written).
    variance : float or None
        s² = Σ r² / (m − n); None for m ≤ n.
    degrees_of_freedom : int
        m − n.
    covariance : tuple of tuple of float or None
        s² (JᵀJ)⁻¹ of the factors, in the order of ``parameters``.
    correlation : tuple of tuple of float or None
        The matching correlation matrix.
    before, after : ComparisonTable
        Measured against computed peaks (refined exactly on the model) with factors 1 and
        with the fitted factors.
    success : bool
        Whether the optimiser reports convergence.
    message : str
        The optimiser's message.
    evaluations : int
        Residual evaluations of the optimiser.
    condition_number : float
        σ_max/σ_min of the Jacobian at the solution (inf when rank-deficient); large values
        mean correlated, poorly determined factors.
    warnings : tuple of str
        What limits the result (unidentifiable factors, no redundancy, factors at bounds).
    """

    problem: str
    measured_file: str
    excitation: str
    per: str
    fit: str
    parameters: tuple[FittedParameter, ...]
    residuals: tuple[float, ...]
    residual_rms: float
    initial_rms: float
    variance: float | None
    degrees_of_freedom: int
    covariance: tuple[tuple[float, ...], ...] | None
    correlation: tuple[tuple[float, ...], ...] | None
    before: ComparisonTable
    after: ComparisonTable
    success: bool
    message: str
    evaluations: int
    condition_number: float
    warnings: tuple[str, ...]

    def scale(self, kind: str, mount: str) -> float:
        """Fitted factor of one kind for one mount (1 where not fitted)."""
        for p in self.parameters:
            if p.kind == kind and mount in p.mounts:
                return p.value
        return 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (SI units)."""
        document = to_jsonable(self)
        document["before"] = self.before.to_dict()
        document["after"] = self.after.to_dict()
        return document

    def to_json(self, indent: int | None = None) -> str:
        """One JSON document."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


def _groups(study: Study, per: str) -> dict[str, list[str]]:
    groups: dict[str, list[str]] = {}
    for info in study.mounts:
        key = info.name if per == "mount" or info.type is None else info.type
        groups.setdefault(key, []).append(info.name)
    return groups


class _Problem:
    """The residual function of a calibration and what it needs."""

    def __init__(
        self,
        study: Study,
        measured: MeasuredData,
        excitation: str | None,
        groups: dict[str, list[str]],
        kinds: Sequence[str],
        fit: str,
        band_hz: tuple[float, float] | None,
    ) -> None:
        self.study = study
        self.measured = measured
        self.excitation = select_excitation(study, excitation)
        self.force_n = self.excitation.amplitude
        self.mounts = [m.name for m in study.mounts]
        self.vertical = "xyz"[study.model.vertical]
        self.channels = match_channels(measured, self.mounts, self.vertical)
        self.peaks = measured.displacement_peaks(self.force_n, band_hz)
        self.layout = [(kind, group) for group in groups for kind in kinds]
        self.groups = groups
        self.fit = fit
        self.band_hz = band_hz
        self.curves = []
        if fit == "curves":
            for frf, (mount, axis) in zip(measured.frfs, self.channels, strict=True):
                freq, disp = frf.displacement(self.force_n)
                keep = (freq > 0.0) & (disp > 0.0)
                if band_hz is not None:
                    keep &= (freq >= band_hz[0]) & (freq <= band_hz[1])
                self.curves.append((mount, axis, freq[keep], np.log(disp[keep])))

    def model(self, x: np.ndarray) -> ModelFRF:
        stiffness: dict[str, float] = {}
        damping: dict[str, float] = {}
        for value, (kind, group) in zip(x, self.layout, strict=True):
            target = stiffness if kind == "stiffness" else damping
            for mount in self.groups[group]:
                target[mount] = float(value)
        return ModelFRF(scaled_study(self.study, stiffness, damping), self.excitation.name)

    def _search(self, index: int) -> tuple[tuple[float, float] | None, np.ndarray | None]:
        """Band and grid of the computed peak search for channel ``index``."""
        if not self.measured.frfs:
            return self.band_hz, None
        freq = self.measured.frfs[index].frequency_hz
        band = self.band_hz or (float(freq[0]), float(freq[-1]))
        return band, freq

    def computed_peaks(self, frf: ModelFRF):
        peaks = []
        for k, (mount, axis) in enumerate(self.channels):
            band, grid = self._search(k)
            peaks.append(frf.peak(mount, axis, band, grid))
        return peaks

    def residuals(self, x: np.ndarray) -> np.ndarray:
        frf = self.model(x)
        if self.fit == "curves":
            parts = [
                np.log(np.abs(frf.channel(mount, axis, freq))) - log_measured
                for mount, axis, freq, log_measured in self.curves
            ]
            return np.concatenate(parts)
        r = []
        for measured, computed in zip(self.peaks, self.computed_peaks(frf), strict=True):
            if measured.frequency_hz is not None:
                r.append((computed.frequency_hz - measured.frequency_hz) / measured.frequency_hz)
            if measured.amplitude is not None:
                r.append((computed.amplitude - measured.amplitude) / measured.amplitude)
        return np.array(r)

    def table(self, x: np.ndarray) -> ComparisonTable:
        frf = self.model(x)
        pairs: list[tuple[MeasuredPeak, Any]] = list(
            zip(self.peaks, self.computed_peaks(frf), strict=True)
        )
        return build_table(
            self.study.name,
            self.measured,
            self.excitation.name,
            self.force_n,
            self.vertical,
            self.mounts,
            pairs,
        )


def _jacobian(fun, x: np.ndarray, lower: float, upper: float) -> np.ndarray:
    """Central-difference Jacobian (one-sided at a bound)."""
    columns = []
    for j in range(len(x)):
        h = _DIFF_STEP * max(1.0, abs(x[j]))
        up, down = x.copy(), x.copy()
        up[j] = min(x[j] + h, upper)
        down[j] = max(x[j] - h, lower)
        columns.append((fun(up) - fun(down)) / (up[j] - down[j]))
    return np.column_stack(columns)


def calibrate(
    problem: Problem,
    measured: MeasuredData,
    *,
    excitation: str | None = None,
    per: Literal["type", "mount"] = "type",
    fit: Literal["peaks", "curves"] = "peaks",
    parameters: Sequence[str] = ("stiffness", "damping"),
    bounds: tuple[float, float] = (0.1, 10.0),
    band_hz: tuple[float, float] | None = None,
    study: Study | None = None,
) -> Calibration:
    """Fit mount stiffness and damping scale factors to a measurement.

    Parameters
    ----------
    problem : Problem
        The problem (:func:`mountopt.load_problem`); its design as written is the start.
    measured : MeasuredData
        FRFs or peaks at the mounts (:func:`~mountopt.measured.read_measured`).
    excitation : str, optional
        The excitation the measurement was made with; the first by default.
    per : {"type", "mount"}
        One pair of factors per mount type (default) or per mount.
    fit : {"peaks", "curves"}
        Fit peak frequencies and amplitudes (default), or the whole FRF magnitudes (needs
        FRFs).
    parameters : sequence of str
        Which factors to fit: ``stiffness``, ``damping`` or both (default).
    bounds : tuple of float
        Lower and upper bound of every factor [-].
    band_hz : tuple of float, optional
        Frequency band of the peaks searched or of the curve points fitted [Hz].
    study : Study, optional
        Calibrate this study of the problem instead of the design as written.

    Returns
    -------
    Calibration
        Fitted factors with standard errors and 95 % intervals, residuals, and the
        comparison tables before and after.

    Raises
    ------
    MeasuredDataError
        When a channel names no mount of the problem.
    ValueError
        For contradictory options (curves without FRFs, no factor, bad bounds) or a
        problem without excitations.
    """
    kinds = _checked_options(measured, per, fit, parameters)
    lower, upper = _checked_bounds(bounds)
    study = study or build_study(problem)
    groups = _groups(study, per)
    setup = _Problem(study, measured, excitation, groups, kinds, fit, band_hz)
    x0 = np.ones(len(setup.layout))
    r0 = setup.residuals(x0)
    if len(r0) == 0:
        raise ValueError("the measurement gives nothing to fit (no peak values)")
    solution = _least_squares(setup, x0, lower, upper)
    x = solution.x
    r = setup.residuals(x)
    stats = _statistics(setup, x, r, lower, upper)
    warnings = [*stats.warnings, *_fit_warnings(solution, stats, setup)]
    fitted, bound_warnings = _fitted(study, setup, groups, x, stats, lower, upper)
    return _calibration(
        setup,
        measured,
        (per, fit),
        fitted,
        (x0, r0, x, r),
        solution,
        stats,
        warnings + bound_warnings,
    )


def _calibration(setup, measured, options, fitted, points, solution, stats, warnings):
    """The result: factors, residuals before and after, statistics and the fit's record."""
    x0, r0, x, r = points
    m = len(r0)
    return Calibration(
        problem=setup.study.name,
        measured_file=measured.path,
        excitation=setup.excitation.name,
        per=options[0],
        fit=options[1],
        parameters=tuple(fitted),
        residuals=tuple(float(v) for v in r),
        residual_rms=float(np.sqrt(r @ r / m)),
        initial_rms=float(np.sqrt(r0 @ r0 / m)),
        variance=stats.variance,
        degrees_of_freedom=stats.dof,
        covariance=stats.covariance,
        correlation=stats.correlation,
        before=setup.table(x0),
        after=setup.table(x),
        success=bool(solution.success),
        message=str(solution.message),
        evaluations=int(solution.nfev),
        condition_number=stats.condition,
        warnings=tuple(warnings),
    )


def _checked_options(measured: MeasuredData, per: str, fit: str, parameters) -> list[str]:
    """The factor kinds to fit, after refusing contradictory options."""
    kinds = [k for k in ("stiffness", "damping") if k in parameters]
    if not kinds or len(kinds) != len(set(parameters)):
        raise ValueError("parameters must be 'stiffness', 'damping' or both")
    if per not in ("type", "mount"):
        raise ValueError(f"per must be 'type' or 'mount', not {per!r}")
    if fit not in ("peaks", "curves"):
        raise ValueError(f"fit must be 'peaks' or 'curves', not {fit!r}")
    if fit == "curves" and not measured.frfs:
        raise ValueError("fit='curves' needs measured FRFs; this file gives peaks only")
    return kinds


def _checked_bounds(bounds: tuple[float, float]) -> tuple[float, float]:
    lower, upper = (float(b) for b in bounds)
    if not 0.0 < lower < 1.0 < upper:
        raise ValueError(f"bounds must satisfy 0 < lower < 1 < upper, got {bounds}")
    return lower, upper


def _least_squares(setup: _Problem, x0: np.ndarray, lower: float, upper: float):
    """Bounded trust-region least squares on the factors, from the design as written."""
    n = len(x0)
    return least_squares(
        setup.residuals,
        x0,
        bounds=(np.full(n, lower), np.full(n, upper)),
        method="trf",
        diff_step=_DIFF_STEP,
        ftol=1e-12,
        xtol=1e-12,
        gtol=1e-12,
        x_scale="jac",
        max_nfev=_MAX_EVALUATIONS_PER_FACTOR * n,
    )


@dataclass(frozen=True)
class _Statistics:
    """Linearised statistics of a fit at its solution."""

    dof: int  # residuals minus factors
    variance: float | None  # residual variance rᵀr / dof
    std: list[float | None]  # standard error per factor
    covariance: tuple | None
    correlation: tuple | None
    condition: float  # condition number of the Jacobian (inf when rank-deficient)
    unidentified: np.ndarray  # per factor: its Jacobian column vanishes
    rank_deficient: bool
    warnings: list[str]  # the no-redundancy warning


def _statistics(setup: _Problem, x, r, lower: float, upper: float) -> _Statistics:
    """Covariance σ²(JᵀJ)⁻¹, standard errors, correlation and conditioning at x."""
    n, m = len(x), len(r)
    jac = _jacobian(setup.residuals, x, lower, upper)
    dof = m - n
    variance = float(r @ r / dof) if dof > 0 else None
    warnings = []
    if dof <= 0:
        warnings.append(
            f"{m} residuals for {n} factors: no redundancy, so no confidence intervals "
            "(fit curves, or fewer factors)"
        )
    norms = np.linalg.norm(jac, axis=0)
    unidentified = norms <= 1e-10 * max(norms.max(), 1e-300)
    singular = np.linalg.svd(jac, compute_uv=False)
    rank_deficient = bool(singular.size == 0 or singular[-1] <= 1e-10 * singular[0])
    condition = float(singular[0] / singular[-1]) if not rank_deficient else float("inf")
    covariance = correlation = None
    std: list[float | None] = [None] * n
    if variance is not None and not rank_deficient:
        cov = variance * np.linalg.inv(jac.T @ jac)
        covariance = tuple(tuple(float(v) for v in row) for row in cov)
        sigma = np.sqrt(np.diag(cov))
        corr = cov / np.outer(sigma, sigma) if np.all(sigma > 0) else None
        correlation = None if corr is None else tuple(tuple(float(v) for v in r_) for r_ in corr)
        std = [float(s) for s in sigma]
    return _Statistics(
        dof,
        variance,
        std,
        covariance,
        correlation,
        condition,
        unidentified,
        rank_deficient,
        warnings,
    )


def _fit_warnings(solution, stats: _Statistics, setup: _Problem) -> list[str]:
    """Convergence, conditioning and identifiability, said plainly."""
    warnings = []
    if not solution.success:
        warnings.append(f"the fit did not converge in {solution.nfev} evaluations")
    if _CONDITION_WARNING < stats.condition < float("inf"):
        warnings.append(
            f"the factors are poorly determined by these data (condition number of the "
            f"Jacobian {stats.condition:.2g}): see the correlation matrix"
        )
    for j in np.flatnonzero(stats.unidentified):
        kind, group = setup.layout[j]
        warnings.append(f"{kind} factor of {group} is not identifiable from these data")
    if stats.rank_deficient and not stats.unidentified.any():
        warnings.append("the factors are not separately identifiable from these data")
    return warnings


def _fitted(study: Study, setup: _Problem, groups, x, stats: _Statistics, lower, upper):
    """Each fitted factor with its interval and physical value, and the warnings of factors
    on a bound or poorly determined."""
    quantile = float(student_t.ppf(0.975, stats.dof)) if stats.dof > 0 else float("nan")
    mount_elements = {e.name: e for e in study.model.mounts}
    fitted, warnings = [], []
    for j, (kind, group) in enumerate(setup.layout):
        first = mount_elements[groups[group][0]]
        nominal = float(first.stiffness[1] if kind == "stiffness" else first.damping[1])
        at_bound = bool(np.isclose(x[j], lower) or np.isclose(x[j], upper))
        if at_bound:
            warnings.append(f"{kind} factor of {group} ended on a bound ({x[j]:.4g})")
        s = stats.std[j]
        if s is not None and s > 0.5 * abs(x[j]):
            warnings.append(
                f"{kind} factor of {group} is poorly determined by these data "
                f"(standard error {s:.2g} for a value of {x[j]:.3g})"
            )
        fitted.append(
            FittedParameter(
                kind,
                group,
                tuple(groups[group]),
                float(x[j]),
                s,
                None if s is None else (float(x[j] - quantile * s), float(x[j] + quantile * s)),
                (lower, upper),
                at_bound,
                nominal,
                nominal * float(x[j]),
            )
        )
    return fitted, warnings
