"""From a validated problem file to the kernel's model: the one place the two meet.

Everything here is bookkeeping: names become indices, catalogue types become stiffness and
damping along the mount's local axes, excitations become force vectors. No physics.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import ElasticElement, Model, RigidBody, box_body
from ..dynamics.excitation import HarmonicExcitation, rotating_force_vector
from ..dynamics.frequency_dependent import PropertyTable
from ..dynamics.inclination import tilted_axes
from ..dynamics.isolation import ForcingRange
from ..dynamics.nonlinear import ForceDeflectionCurve
from ..model.excitation import operation_orders
from ..model.plausibility import plausibility_warnings

if TYPE_CHECKING:
    from ..model import Problem, ResolvedMountType
    from ..model.design import Design

__all__ = [
    "Excitation",
    "FloorCase",
    "Location",
    "MountInfo",
    "Study",
    "build_study",
    "force_curve",
    "property_table",
]

_AXIS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Excitation:
    """A harmonic force of constant amplitude on a body.

    Attributes
    ----------
    name : str
        Name of the excitation.
    body : int
        Index of the body it acts on.
    point : numpy.ndarray
        Point of application [m].
    force : numpy.ndarray
        Force amplitude vector (unit direction × amplitude) [N].
    """

    name: str
    body: int
    point: np.ndarray
    force: np.ndarray

    @property
    def amplitude(self) -> float:
        """Magnitude of the force [N]."""
        return float(np.linalg.norm(self.force))


@dataclass(frozen=True)
class FloorCase:
    """A floor motion (passive isolation) as the kernel needs it.

    Attributes
    ----------
    name : str
        Name of the floor excitation.
    direction : numpy.ndarray
        Unit direction [-].
    quantity : str
        ``displacement``, ``velocity`` or ``acceleration``.
    constant : float or None
        Constant amplitude of that quantity [m, m/s, m/s²], or None for a spectrum.
    spectrum : tuple of numpy.ndarray or None
        (frequency [Hz], amplitude) table.
    wave_speed : float or None
        Travelling-wave speed [m/s].
    wave_direction : numpy.ndarray or None
        Travelling-wave direction [-].
    """

    name: str
    direction: np.ndarray
    quantity: str
    constant: float | None
    spectrum: tuple[np.ndarray, np.ndarray] | None
    wave_speed: float | None
    wave_direction: np.ndarray | None

    def displacement(self, frequency_hz: np.ndarray) -> np.ndarray:
        """Floor displacement amplitude at each frequency [m] (nan where undefined).

        A spectrum is interpolated monotonically (PCHIP) inside its table and undefined
        outside it; velocity and acceleration are divided by Ω and Ω² (undefined at 0 Hz).
        """
        from scipy.interpolate import PchipInterpolator

        f = np.asarray(frequency_hz, dtype=float)
        if self.spectrum is not None:
            freq, amp = self.spectrum
            values = np.full(f.shape, np.nan)
            inside = (f >= freq[0]) & (f <= freq[-1])
            values[inside] = np.clip(PchipInterpolator(freq, amp)(f[inside]), 0.0, None)
        else:
            values = np.full(f.shape, float(self.constant))
        omega = 2 * np.pi * f
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.quantity == "velocity":
                values = np.where(omega > 0, values / omega, np.nan)
            elif self.quantity == "acceleration":
                values = np.where(omega > 0, values / omega**2, np.nan)
        return values

    def judging_grid(
        self,
        band_hz: tuple[float, float],
        points: int = 101,
        objective_band: tuple[float, float] | None = None,
    ) -> np.ndarray:
        """Frequencies [Hz] over which this floor excitation is judged (``max_floor_motion``
        and the floor-motion objectives).

        The spectrum's table range, or the analysis band without one, restricted to
        ``[design] objective_band`` where given (a constant amplitude is then judged on that
        band); ``points`` evenly spaced, without 0 Hz for a velocity or acceleration
        amplitude (undefined there).

        Raises
        ------
        ValueError
            When ``objective_band`` and a spectrum's table do not overlap.
        """
        if self.spectrum is not None:
            lo, hi = self.spectrum[0][0], self.spectrum[0][-1]
        else:
            lo, hi = band_hz
        if objective_band is not None:
            if self.spectrum is None:
                lo, hi = objective_band
            else:
                lo, hi = max(lo, objective_band[0]), min(hi, objective_band[1])
                if lo >= hi:
                    raise ValueError(
                        f"design.objective_band [{objective_band[0]:g}, {objective_band[1]:g}] "
                        f"Hz does not overlap the spectrum of floor excitation {self.name!r} "
                        f"({self.spectrum[0][0]:g}–{self.spectrum[0][-1]:g} Hz)"
                    )
        grid = np.linspace(lo, hi, points)
        return grid[grid > 0] if self.quantity != "displacement" else grid


@dataclass(frozen=True)
class Location:
    """A named point of a body (index) [m]."""

    name: str
    body: int
    point: np.ndarray


@dataclass(frozen=True)
class MountInfo:
    """What the problem file says about a mount beyond its stiffness.

    Attributes
    ----------
    name : str
        Mount name.
    type : str or None
        Catalogue type of the design as written (None for explicit stiffness).
    load_range : tuple of float or None
        Allowed static load on the load axis [N].
    region : tuple of two (float, float, float) or None
        The mount's ``region`` (lower and upper corner [m]): where it may be moved.
    """

    name: str
    type: str | None
    load_range: tuple[float, float] | None
    region: tuple[tuple[float, ...], tuple[float, ...]] | None = None


@dataclass(frozen=True)
class Study:
    """A problem turned into kernel objects.

    Attributes
    ----------
    name : str
        Problem name.
    model : Model
        Bodies, joints and mounts (mounts last, in file order).
    mounts : tuple of MountInfo
        Per mount of ``model.mounts``, in the same order.
    excitations : tuple of Excitation
        The constant-amplitude forces at order 1 (what every consumer of a single force
        vector understands); ``harmonics`` holds every excitation.
    frequency_hz : numpy.ndarray
        Response grid ``linspace(band[0], band[1], points)`` [Hz].
    speed_range_hz : tuple of float or None
        Running frequencies of the machine [Hz].
    isolation_ratio : float
        Required Ω_min/ω [-].
    curves : dict
        Element index → force–deflection curve of the mount's type on its load axis.
    harmonics : tuple of HarmonicExcitation
        Every excitation of the problem (forces, unbalances, torques), in file order.
    forcing_ranges : tuple of ForcingRange
        Per operation and order present in it: the forcing-frequency range.
    speeds_hz : tuple of float or None
        ``analysis.speeds``: running speeds of the responses of speed-dependent
        excitations [Hz]; None for the default (the operations' speeds).
    dynamic_ratios : dict
        Element index → dynamic-to-static stiffness ratio of that type [-].
    design : Design or None
        The problem's ``[design]`` table (its limits are checked on every analysis).
    notes : tuple of str
        Plausibility warnings about the problem (points far outside their body, ...).
    """

    name: str
    model: Model
    mounts: tuple[MountInfo, ...]
    excitations: tuple[Excitation, ...]
    frequency_hz: np.ndarray
    speed_range_hz: tuple[float, float] | None
    isolation_ratio: float
    curves: dict[int, ForceDeflectionCurve]
    dynamic_ratios: dict[int, float]
    floor_excitations: tuple[FloorCase, ...] = ()
    tables: dict[int, PropertyTable] = field(default_factory=dict)
    torque_axis: np.ndarray | None = None
    locations: tuple[Location, ...] = ()
    relative_motions: tuple[tuple[str, int, int], ...] = ()
    design: Design | None = None
    harmonics: tuple[HarmonicExcitation, ...] = ()
    forcing_ranges: tuple[ForcingRange, ...] = ()
    speeds_hz: tuple[float, float] | None = None

    @property
    def beyond_constant_forces(self) -> list[str]:
        """What of this study goes beyond one speed range of constant forces at order 1.

        Consumers that read only ``excitations`` and ``speed_range_hz`` (the optimiser and
        the batch sweep) must refuse a study for which this list is not empty.
        """
        out = [
            f"excitation {h.name!r} ({h.kind}"
            + (", amplitude over speed" if h.table is not None else "")
            + (f", order {h.order:g}" if h.order != 1.0 else "")
            + ")"
            for h in self.harmonics
            if h.kind != "force" or h.speed_dependent
        ]
        if len(self.forcing_ranges) > 1:
            listed = ", ".join(f"{r.operation} × {r.order:g}" for r in self.forcing_ranges)
            out.append(f"several forcing ranges ({listed})")
        return out

    notes: tuple[str, ...] = ()


def _body(spec) -> RigidBody:
    if spec.box is not None:
        return box_body(spec.name, spec.box.size, spec.box.center, spec.density)
    return RigidBody(spec.name, spec.mass, np.asarray(spec.cog), np.asarray(spec.inertia))


def _axes(spec, angle: float | None = None) -> np.ndarray:
    """Local axes of a joint or mount; a mount's tilt (or `angle` instead of its own) applied."""
    axes = np.eye(3) if spec.axes is None else np.asarray(spec.axes, dtype=float)
    tilt = getattr(spec, "tilt", None)
    if tilt is None:
        return axes
    return tilted_axes(axes, np.asarray(tilt.axis), tilt.design_angle if angle is None else angle)


def _zeros_if_none(value) -> np.ndarray:
    return np.zeros(3) if value is None else np.asarray(value, dtype=float)


def build_study(
    problem: Problem,
    types: Mapping[str, ResolvedMountType] | None = None,
    positions: Mapping[str, np.ndarray] | None = None,
    angles: Mapping[str, float] | None = None,
) -> Study:
    """Translate a validated problem into the kernel's model and load cases.

    Parameters
    ----------
    problem : Problem
        A problem as returned by :func:`mountopt.load_problem`.
    types : mapping, optional
        Mount name → catalogue type replacing the design as written (a design to evaluate).
    positions : mapping, optional
        Mount name → position [m] replacing the file's ``at``.
    angles : mapping, optional
        Mount name → tilt angle [rad] replacing the design angle of the mount's ``tilt``.

    Returns
    -------
    Study
        The model of the design (as written, or as given), its excitations and settings.
    """
    types, positions, angles = types or {}, positions or {}, angles or {}
    _check_angles(problem, angles)
    bodies = tuple(_body(b) for b in problem.bodies)
    index = {b.name: i for i, b in enumerate(bodies)}
    elements = _joint_elements(problem, index)
    mounts = _mount_elements(problem, index, types, positions, angles, first=len(elements))
    analysis = problem.analysis
    model = Model(
        bodies,
        (*elements, *mounts.elements),
        dofs=tuple(analysis.dofs),
        vertical=_AXIS[problem.vertical],
    )
    harmonics = tuple(_harmonic(e, index[e.body], problem) for e in problem.excitations)
    operations = problem.operations
    locations = _locations(problem, index)
    return Study(
        name=problem.name,
        model=model,
        mounts=tuple(mounts.infos),
        excitations=_fixed_forces(harmonics),
        frequency_hz=np.linspace(analysis.band[0], analysis.band[1], analysis.points),
        speed_range_hz=tuple(operations[0].speed_range) if len(operations) == 1 else None,
        isolation_ratio=float(problem.design.isolation_ratio),
        curves=mounts.curves,
        dynamic_ratios=mounts.ratios,
        floor_excitations=tuple(_floor_case(problem, f) for f in problem.floor_excitations),
        locations=locations,
        relative_motions=_relative_motions(problem, locations),
        tables=mounts.tables,
        torque_axis=None if analysis.torque_axis is None else np.asarray(analysis.torque_axis),
        design=problem.design,
        harmonics=harmonics,
        forcing_ranges=_forcing_ranges(problem),
        speeds_hz=None if analysis.speeds is None else tuple(analysis.speeds),
        notes=tuple(plausibility_warnings(problem)),
    )


def _check_angles(problem: Problem, angles: Mapping[str, float]) -> None:
    for name in angles:
        if problem.mount(name).tilt is None:
            raise ValueError(f"mount {name!r} has no tilt: an angle for it means nothing")


def _joint_elements(problem: Problem, index: dict[str, int]) -> list[ElasticElement]:
    """The joints as elements between their two bodies."""
    elements = []
    for joint in problem.joints:
        first, second = (index[name] for name in joint.bodies)
        elements.append(
            ElasticElement(
                joint.name,
                first,
                second,
                np.asarray(joint.at),
                _axes(joint),
                _zeros_if_none(joint.stiffness),
                _zeros_if_none(joint.damping),
                _zeros_if_none(joint.rotational_stiffness),
                _zeros_if_none(joint.rotational_damping),
            )
        )
    return elements


@dataclass
class _Mounts:
    """The mounts as elements, with what the study keeps of their types (by element index)."""

    elements: list[ElasticElement] = field(default_factory=list)
    infos: list[MountInfo] = field(default_factory=list)
    curves: dict[int, ForceDeflectionCurve] = field(default_factory=dict)
    ratios: dict[int, float] = field(default_factory=dict)
    tables: dict[int, PropertyTable] = field(default_factory=dict)


def _mount_elements(problem, index, types, positions, angles, first: int) -> _Mounts:
    """Every mount as an element to the floor; element indices start at ``first``."""
    out = _Mounts()
    for mount in problem.mounts:
        s = first + len(out.elements)
        mount_type = types.get(mount.name) or problem.mount_type(mount)
        if mount_type is not None and mount_type.frequency_table is not None:
            out.tables[s] = property_table(mount_type)
        if mount_type is not None and mount_type.force_deflection is not None:
            out.curves[s] = force_curve(mount_type)
            out.ratios[s] = float(mount_type.dynamic_ratio or 1.0)
        values, load_range = _mount_values(problem, mount, mount_type)
        out.elements.append(
            ElasticElement(
                mount.name,
                index[mount.body],
                None,
                np.asarray(positions.get(mount.name, mount.at), dtype=float),
                _axes(mount, angles.get(mount.name)),
                *(_zeros_if_none(v) for v in values),
            )
        )
        out.infos.append(
            MountInfo(
                mount.name,
                None if mount_type is None else mount_type.name,
                load_range,
                _region(mount),
            )
        )
    return out


def force_curve(mount_type: ResolvedMountType) -> ForceDeflectionCurve:
    """The force–deflection curve of a type with one (``force_deflection``, [m] and [N])."""
    points = np.asarray(mount_type.force_deflection, dtype=float)
    return ForceDeflectionCurve(points[:, 0], points[:, 1])


def _region(mount) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """A mount's region as its two corners [m], or None."""
    if mount.region is None:
        return None
    return tuple(map(float, mount.region.min)), tuple(map(float, mount.region.max))


def property_table(mount_type: ResolvedMountType) -> PropertyTable:
    """The frequency table of a type with one (``frequency_table``), as the kernel reads it.

    Its constant loss factors and damping fill the columns the table leaves out.
    """
    t = mount_type.frequency_table
    return PropertyTable.from_rows(
        t.frequency_hz,
        t.stiffness,
        t.loss_factor,
        t.damping,
        constant_loss_factor=mount_type.loss_factor,
        constant_damping=mount_type.damping,
    )


def _mount_values(problem: Problem, mount, mount_type) -> tuple[tuple, tuple | None]:
    """(stiffness, damping, rotational stiffness and damping, loss factors) and load range:
    the catalogue type's, or the explicit values times the mount's stiffness_scale."""
    if mount_type is not None:
        values = (
            mount_type.stiffness,
            mount_type.damping,
            mount_type.rotational_stiffness,
            mount_type.rotational_damping,
            mount_type.loss_factor,
            mount_type.loss_factor6[3:],
        )
        return values, mount_type.load_range
    explicit = problem.mount_properties(mount)
    values = (
        explicit.stiffness,
        explicit.damping,
        explicit.rotational_stiffness,
        explicit.rotational_damping,
        None,
        None,
    )
    return values, None


def _fixed_forces(harmonics) -> tuple[Excitation, ...]:
    """The force excitations of constant amplitude (the optimiser's load cases)."""
    return tuple(
        Excitation(h.name, h.body, h.point, h.vector.real * h.amplitude)
        for h in harmonics
        if h.kind == "force" and not h.speed_dependent
    )


def _forcing_ranges(problem: Problem) -> tuple[ForcingRange, ...]:
    return tuple(
        ForcingRange(op.name or "operation", k, tuple(op.speed_range))
        for op in problem.operations
        for k in operation_orders(op, problem.excitations)
    )


def _floor_case(problem: Problem, f) -> FloorCase:
    """One floor excitation: a constant quantity, or its spectrum table."""
    table = problem.floor_spectrum(f)
    if table is None:
        quantity = next(
            q for q in ("displacement", "velocity", "acceleration") if getattr(f, q) is not None
        )
        constant, spectrum = float(getattr(f, quantity)), None
    else:
        constant = None
        spectrum = (np.asarray(table[0], dtype=float), np.asarray(table[1], dtype=float))
        quantity = table[2]
    return FloorCase(
        f.name,
        np.asarray(f.direction, dtype=float),
        quantity,
        constant,
        spectrum,
        f.wave_speed,
        None if f.wave_direction is None else np.asarray(f.wave_direction),
    )


def _locations(problem: Problem, index: dict[str, int]) -> tuple[Location, ...]:
    return tuple(
        Location(loc.name, index[loc.body], np.asarray(loc.at, dtype=float))
        for loc in problem.locations
    )


def _relative_motions(problem: Problem, locations) -> tuple[tuple[str, int, int], ...]:
    names = [loc.name for loc in locations]
    return tuple(
        (r.name, names.index(r.between[0]), names.index(r.between[1]))
        for r in problem.relative_motions
    )


def _harmonic(spec, body: int, problem: Problem) -> HarmonicExcitation:
    """One ``[[excitations]]`` entry as the kernel's excitation."""
    point = np.asarray(spec.at, dtype=float)
    table = None
    if spec.amplitude_table is not None:
        t = spec.amplitude_table
        table = (np.asarray(t.speed_hz, dtype=float), np.asarray(t.amplitude, dtype=float))
    common = dict(order=float(spec.order), speed_dependent=spec.speed_dependent)
    if spec.kind == "unbalance":
        top = max((op.speed_range[1] for op in problem.operations), default=None)
        return HarmonicExcitation(
            spec.name,
            "unbalance",
            body,
            point,
            rotating_force_vector(np.asarray(spec.axis)),
            mass_radius=spec.unbalance(top),
            **common,
        )
    direction = spec.direction if spec.kind == "force" else spec.axis
    return HarmonicExcitation(
        spec.name,
        spec.kind,
        body,
        point,
        np.asarray(direction, dtype=complex),
        amplitude=spec.amplitude,
        table=table,
        **common,
    )
