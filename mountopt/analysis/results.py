"""Typed, immutable results of an analysis, and their JSON form (DESIGN §5, contract)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields, is_dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .build import Study
    from .checks import DesignCheck

__all__ = [
    "AnalysisResult",
    "DampedModeResult",
    "DecouplingResult",
    "FloorResponseResult",
    "IsolationResult",
    "LevellingResult",
    "LocationMotion",
    "ModeResult",
    "MountResponse",
    "MountStatic",
    "OperationFigures",
    "RangeIsolation",
    "ResponseResult",
    "to_jsonable",
]


@dataclass(frozen=True)
class ModeResult:
    """One undamped mode.

    Attributes
    ----------
    frequency_hz : float
        Natural frequency [Hz].
    eigenvalue_s2 : float
        The paper's eigenvalue λ = 1/ω² [s²] (eq. 32–33).
    shape : tuple of float
        Mass-normalised shape on the kept coordinates [m/√kg, rad/√(kg m²)].
    damping_ratio : float
        Damping ratio of the matching complex mode [-].
    dominant : str
        Machine coordinate (x, y, z, rx, ry, rz at the machine's CoG) holding the largest
        share of the machine-level kinetic energy.
    dominant_share : float
        That share [-].
    kinetic_energy : dict
        Machine-level KED: the mode projected in the mass metric onto the best-fitting rigid
        motion of the whole machine about its CoG, and that motion's kinetic energy shared per
        machine coordinate [-] (:func:`mountopt.dynamics.decoupling.machine_ked`).
    free : bool
        True for a free motion (the mounts do not restrain it): ``frequency_hz`` is then 0.
    damped_mode : int or None
        Index into ``damped_modes`` of the damped mode this mode is matched to: the one-to-one
        assignment of undamped to damped modes that maximises the summed mass-metric MAC of
        their shapes; ``damping_ratio`` is that entry's.
    shape_correlation : float or None
        The MAC of the matched pair, |φᵀMu|² / ((φᵀMφ)(uᴴMu)) [-]: near 1 when damping hardly
        changes the shape.
    kinetic_energy_bodies : dict or None
        Per-body KED: each body's shares about its own centre of mass, summed per coordinate
        name over the bodies [-] (equal to ``kinetic_energy`` for a single body).
    rigid_fit : float or None
        Kinetic energy of the fitted rigid motion over the mode's [-]: 1 when the machine
        moves as one rigid body, small for an internal (joint) mode, whose machine-level KED
        then says little.
    """

    frequency_hz: float
    eigenvalue_s2: float
    shape: tuple[float, ...]
    damping_ratio: float
    dominant: str
    dominant_share: float
    kinetic_energy: dict[str, float] | None = None
    free: bool = False
    damped_mode: int | None = None
    shape_correlation: float | None = None
    kinetic_energy_bodies: dict[str, float] | None = None
    rigid_fit: float | None = None


@dataclass(frozen=True)
class DampedModeResult:
    """One complex-conjugate pair of damped modes (Im λ ≥ 0), or one overdamped root.

    Attributes
    ----------
    natural_frequency_hz : float
        |λ|/2π [Hz].
    damped_frequency_hz : float
        Im λ/2π [Hz].
    damping_ratio : float
        −Re λ/|λ| [-].
    overdamped : bool
        True for a real eigenvalue (no oscillation); ``damping_ratio`` is then 1 and
        ``damped_frequency_hz`` 0, one entry per real root (DESIGN §5).
    partner : int or None
        For a real root: index into ``damped_modes`` of the other real root of the same
        overdamped mode, where that is proven (the two displacement shapes agree to
        MAC ≥ 0.99 in the mass metric, and uniquely); else None.
    pair_natural_frequency_hz : float or None
        With a partner: √(λ₁λ₂)/2π, the overdamped mode's undamped natural frequency [Hz].
    pair_damping_ratio : float or None
        With a partner: −(λ₁ + λ₂)/(2√(λ₁λ₂)) > 1 [-].
    """

    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    overdamped: bool = False
    partner: int | None = None
    pair_natural_frequency_hz: float | None = None
    pair_damping_ratio: float | None = None


@dataclass(frozen=True)
class MountStatic:
    """Static state and summary figures of one mount.

    Attributes
    ----------
    name : str
        Mount name.
    type : str or None
        Catalogue type (None for explicit stiffness).
    static_force_n : tuple of float
        Force the mount passes to the floor under gravity, global axes [N].
    static_deflection_m : float
        Compression along the local load axis, positive when compressed [m].
    static_load_n : float
        Force along the load axis, positive in compression [N].
    load_range_n : tuple of float or None
        The type's allowed static load [N].
    load_utilisation : float or None
        static load / upper end of the load range [-].
    damping_ratio : float
        ζ = b_y / (2√(c_y m)) with m = static load / g (eq. 34) [-].
    peak_force_ratio : float or None
        Largest vertical force ratio K_py over the running speeds and excitations (eq. 31) [-].
    operating_stiffness_n_per_m : tuple of float
        Stiffness along the local axes at the static operating point [N/m] (the catalogue's
        for a linear type; slope × dynamic ratio of its force–deflection curve otherwise).
    height_adjustment_m : float
        How much to raise the mount to level the machine under gravity (≥ 0) [m].
    """

    name: str
    type: str | None
    static_force_n: tuple[float, float, float]
    static_deflection_m: float
    static_load_n: float
    load_range_n: tuple[float, float] | None
    load_utilisation: float | None
    damping_ratio: float
    peak_force_ratio: float | None
    operating_stiffness_n_per_m: tuple[float, float, float]
    height_adjustment_m: float


@dataclass(frozen=True)
class RangeIsolation:
    """The isolation rule for one order in one operating range.

    Attributes
    ----------
    operation : str
        Operating range.
    order : float
        Harmonic of the running speed [-].
    speed_range_hz : tuple of float
        Running speeds [Hz].
    forcing_hz : tuple of float
        Forcing frequencies order × speed [Hz].
    window_hz : tuple of float
        [forcing_lo / required, forcing_hi · required] [Hz].
    ratio : float or None
        forcing_lo / highest natural frequency below it [-].
    ok : bool
        No natural frequency in the window.
    offending_hz : tuple of float
        Natural frequencies in the window [Hz].
    """

    operation: str
    order: float
    speed_range_hz: tuple[float, float]
    forcing_hz: tuple[float, float]
    window_hz: tuple[float, float]
    ratio: float | None
    ok: bool
    offending_hz: tuple[float, ...]


@dataclass(frozen=True)
class OperationFigures:
    """Floor forces of one excitation in one operating range at its order.

    Attributes
    ----------
    operation : str
        Operating range.
    excitation : str
        Excitation.
    order : float
        Its order [-].
    speed_range_hz : tuple of float
        Running speeds [Hz].
    transmissibility : float or None
        Largest |Σ_s f_s| / A over the range's 101 speeds [-]; None for a torque.
    floor_force_n : float
        Largest total floor force over a cycle, over the range's 101 speeds [N].
    at_speed_hz : float
        The running speed of that largest floor force [Hz].
    """

    operation: str
    excitation: str
    order: float
    speed_range_hz: tuple[float, float]
    transmissibility: float | None
    floor_force_n: float
    at_speed_hz: float


@dataclass(frozen=True)
class IsolationResult:
    """The isolation verdict (DESIGN §5).

    Attributes
    ----------
    ratio : float or None
        speed_range[0] / highest natural frequency below it [-].
    required : float
        Required ratio [-].
    ok : bool or None
        No natural frequency in the forbidden window; None without a speed range.
    window_hz : tuple of float or None
        [speed_range[0]/required, speed_range[1]·required] [Hz].
    offending_hz : tuple of float
        Natural frequencies inside the window [Hz] (of every range's window).
    ranges : tuple of RangeIsolation
        The rule per operating range and order; with one range at order 1 the fields above
        are its own.
    breaking : tuple of RangeIsolation
        The ranges whose window holds a natural frequency.
    """

    ratio: float | None
    required: float
    ok: bool | None
    window_hz: tuple[float, float] | None
    offending_hz: tuple[float, ...]
    ranges: tuple[RangeIsolation, ...] = ()
    breaking: tuple[RangeIsolation, ...] = ()


@dataclass(frozen=True)
class LevellingResult:
    """Levelling under gravity.

    Attributes
    ----------
    tilt_rad : float or None
        Largest static rotation about a horizontal axis of a body standing on mounts [rad].
    cog_inside_footprint : bool or None
        Whether the centre of gravity lies over the convex hull of the mount points.
    """

    tilt_rad: float | None
    cog_inside_footprint: bool | None


@dataclass(frozen=True)
class MountResponse:
    """Frequency response at one mount point for one excitation.

    Dictionaries are keyed by global axis ``x``, ``y``, ``z``; each value has one entry per
    point of the grid. ``displacement_m`` [m] and ``force_n`` [N] are amplitudes for the
    excitation's amplitude A at that point; ``force_ratio`` is |f_s component| / A [-], per N m
    for a torque [1/m].
    """

    name: str
    displacement_m: dict[str, tuple[float, ...]]
    phase_deg: dict[str, tuple[float, ...]]
    force_ratio: dict[str, tuple[float, ...]]
    force_n: dict[str, tuple[float, ...]] | None = None


@dataclass(frozen=True)
class ResponseResult:
    """Responses to one excitation on the analysis grid.

    Attributes
    ----------
    excitation : str
        Excitation name.
    frequency_hz : tuple of float
        The grid [Hz].
    mounts : tuple of MountResponse
        One per mount.
    total_force_ratio : tuple of float
        |Σ_s f_s| / A, the Euclidean norm of the total complex force to the floor over the
        excitation's amplitude [-] (per N m for a torque [1/m]); for a rotating unbalance it
        tends to √2 on a rigid path (a circular force's complex vector has norm √2 A).
    method : str
        ``"modal"`` (eq. 28) or ``"direct"``.
    locations : tuple of LocationMotion
        Motion of the named locations.
    kind : {"force", "unbalance", "torque"}
        What acts.
    order : float
        Harmonic of the running speed [-].
    speed_hz : tuple of float or None
        Running speed of each grid point [Hz] for a speed-dependent excitation (then
        ``frequency_hz`` = order × ``speed_hz``); None for a constant amplitude on the
        analysis band.
    amplitude : tuple of float
        The excitation's amplitude at each grid point [N, N m for a torque].
    floor_force_n : tuple of float
        Largest magnitude over a cycle of the total force on the floor, max_t |Re(Σ_s f_s
        e^{iωt})| [N].
    """

    excitation: str
    frequency_hz: tuple[float, ...]
    mounts: tuple[MountResponse, ...]
    total_force_ratio: tuple[float, ...]
    method: str
    locations: tuple[LocationMotion, ...] = ()
    kind: str = "force"
    order: float = 1.0
    speed_hz: tuple[float, ...] | None = None
    amplitude: tuple[float, ...] = ()
    floor_force_n: tuple[float, ...] = ()


@dataclass(frozen=True)
class DecouplingResult:
    """Elastic centre, elastic axes and torque-roll axis of the mount system.

    Attributes
    ----------
    elastic_centre_m : tuple of float
        Point where a force gives pure translation of the machine on its mounts [m].
    residual_coupling : float
        0 when a true elastic centre exists; the relative size of what no point decouples [-].
    elastic_axes : tuple of tuple of float
        Principal directions of the mounts' translational stiffness (rows) [-].
    elastic_stiffness_n_per_m : tuple of float
        Translational stiffness along them [N/m].
    torque_roll_axis : tuple of float or None
        Direction about which a torque about ``analysis.torque_axis`` turns the machine [-].
    worst_decoupling : float
        Smallest dominant machine-level kinetic-energy share among the suspension modes [-]
        (what ``min_decoupling`` and the ``decoupling`` objective read).
    worst_decoupling_bodies : float or None
        The same from the per-body KED [-] (extension).
    """

    elastic_centre_m: tuple[float, float, float]
    residual_coupling: float
    elastic_axes: tuple[tuple[float, float, float], ...]
    elastic_stiffness_n_per_m: tuple[float, float, float]
    torque_roll_axis: tuple[float, float, float] | None
    worst_decoupling: float
    worst_decoupling_bodies: float | None = None


@dataclass(frozen=True)
class LocationMotion:
    """Motion of a named location (or a relative motion) on the analysis grid.

    Attributes
    ----------
    name : str
        Location (or relative motion) name.
    displacement_m : dict
        Amplitude per global axis ``x``, ``y``, ``z`` and ``total`` (Euclidean norm of the
        complex vector) [m]; for a floor excitation, the floor's displacement amplitude times
        the transmissibility (null where the floor amplitude is undefined).
    transmissibility : dict or None
        For a floor excitation: the same per unit floor displacement [m/m], i.e. the motion
        transmissibility; None for a force excitation.
    """

    name: str
    displacement_m: dict[str, tuple[float, ...]]
    transmissibility: dict[str, tuple[float, ...]] | None = None


@dataclass(frozen=True)
class FloorResponseResult:
    """Passive isolation: the machine's motion under one floor excitation.

    Attributes
    ----------
    excitation : str
        Floor excitation name.
    frequency_hz : tuple of float
        The analysis grid [Hz].
    floor_displacement_m : tuple of float
        Floor displacement amplitude on the grid [m] (null outside a spectrum's table).
    locations : tuple of LocationMotion
        Motion of each named location.
    relative_motions : tuple of LocationMotion
        Relative motion u(first) − u(second) of each named pair.
    """

    excitation: str
    frequency_hz: tuple[float, ...]
    floor_displacement_m: tuple[float, ...]
    locations: tuple[LocationMotion, ...]
    relative_motions: tuple[LocationMotion, ...]


@dataclass(frozen=True)
class AnalysisResult:
    """Everything ``mountopt analyze`` computes for the design as written."""

    name: str
    vertical: str
    dofs: tuple[str, ...]
    coordinates: tuple[str, ...]
    mass_kg: float
    cog_m: tuple[float, float, float]
    modes: tuple[ModeResult, ...]
    damped_modes: tuple[DampedModeResult, ...]
    mounts: tuple[MountStatic, ...]
    isolation: IsolationResult
    levelling: LevellingResult
    transmissibility: float | None
    responses: tuple[ResponseResult, ...]
    warnings: tuple[str, ...]
    floor_responses: tuple[FloorResponseResult, ...] = ()
    decoupling: DecouplingResult | None = None
    design_checks: tuple[DesignCheck, ...] = ()
    #: The kernel model analysed (geometry for the figures); not part of the JSON.
    study: Study | None = field(default=None, repr=False, compare=False, metadata={"json": False})
    floor_force_n: float | None = None
    operations: tuple[OperationFigures, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of DESIGN §5 as plain Python objects (NaN → None)."""
        return to_jsonable(self)

    def to_json(self, indent: int | None = None) -> str:
        """The JSON document of DESIGN §5."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def plot(self, kind: str = "bode", **options: Any) -> Figure:
        """Draw one figure of this analysis (the report's figure of that kind).

        Parameters
        ----------
        kind : str
            ``bode`` (displacement amplitude and phase at the mounts), ``spectra``
            (displacement spectra), ``force_ratio`` (force ratio per mount and in total),
            ``modes`` (a mode shape; option ``mode``, 0-based, default the first suspension
            mode), ``frequencies`` (natural frequencies against the running range),
            ``floor_response`` (passive isolation; option ``floor``), ``ked`` (kinetic
            energy distribution).
        **options
            ``units`` (display length unit, e.g. ``"mm"``), ``excitation`` (index),
            ``mode``, ``floor``: see :func:`mountopt.report.plots.figure`.

        Returns
        -------
        matplotlib.figure.Figure
            A new figure (not shown; ``fig.savefig(...)`` writes it).

        Raises
        ------
        ValueError
            For an unknown kind (the message lists the kinds).
        """
        from mountopt.report.plots import figure

        return figure(self, kind, **options)

    def _repr_html_(self) -> str:
        """Summary tables for notebooks: verdict, modes, mounts, broken checks."""
        from mountopt.report.notebook import analysis_html

        return analysis_html(self)


def to_jsonable(value: Any) -> Any:
    """Convert results (dataclasses, tuples, numpy scalars) to JSON-ready objects."""
    if is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: to_jsonable(getattr(value, f.name))
            for f in fields(value)
            if f.metadata.get("json", True)
        }
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [to_jsonable(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        value = float(value)
        return value if math.isfinite(value) else None
    return value
