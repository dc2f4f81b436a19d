"""The analysis of the design as written: modes, static state, responses, isolation verdict."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import (
    COORDINATES,
    Model,
    SystemMatrices,
    assemble,
    damped_modes,
    floor_load,
    floor_response,
    kinetic_energy_shares,
    match_to_damped,
    mount_damping_ratio,
    mount_phase_lags,
    overdamped_partners,
    response_direct,
    response_modal,
)
from ..dynamics.condensation import undamped_modes_condensed
from ..dynamics.decoupling import (
    elastic_centre,
    ked_by_coordinate,
    machine_ked,
    suspension_count,
    torque_roll_axis,
    worst_decoupling,
)
from ..dynamics.excitation import HarmonicExcitation, peak_force
from ..dynamics.frequency_dependent import (
    PropertyTable,
    dynamic_stiffness_stack,
    modes_at_own_frequency,
    mount_values_at_own_frequency,
)
from ..dynamics.modes import DampedModes, UndampedModes
from ..dynamics.response import solve_verified
from ..dynamics.support import FreeMotions, free_motions_of
from .build import Excitation, Study, build_study
from .checks import design_checks
from .results import (
    AnalysisResult,
    DampedModeResult,
    DecouplingResult,
    FloorResponseResult,
    LevellingResult,
    LocationMotion,
    ModeResult,
    MountStatic,
    ResponseResult,
)
from .speed import (
    excitation_grid,
    isolation_result,
    mount_response,
    ratio_scale,
    running_figures,
)
from .statics import StaticSummary, static_summary
from .support import floor_band_warnings, free_motion_warnings, held_reaction_warnings

if TYPE_CHECKING:
    from ..model import Problem

__all__ = [
    "MountForces",
    "analyze",
    "analyze_study",
    "check_response_size",
    "mount_forces",
    "response_values",
]

_AXES = ("x", "y", "z")


class MountForces:
    """Displacements of the mount points and the forces the mounts pass to the floor.

    Attributes
    ----------
    displacement : numpy.ndarray
        u(P_s), shape (nf, n_mounts, 3) [m], complex, global axes.
    force : numpy.ndarray
        f_s, shape (nf, n_mounts, 3) [N], complex, global axes.
    method : str
        ``"modal"`` or ``"direct"``.
    """

    def __init__(self, displacement: np.ndarray, force: np.ndarray, method: str) -> None:
        self.displacement = displacement
        self.force = force
        self.method = method


def mount_forces(
    model: Model,
    matrices: SystemMatrices,
    modes: DampedModes | None,
    excitation: Excitation | HarmonicExcitation | np.ndarray,
    omega: np.ndarray,
    tables: dict[int, PropertyTable] | None = None,
    free_motions: bool = False,
) -> MountForces:
    """Mount-point motion and floor forces for one excitation (eq. 28, 30, 31).

    Since the floor does not move, each mount's deformation is e_s = R_s u(P_s) and the force
    it passes to the floor is f_s = R_sᵀ (k_s(1 + iη_s) + iΩ b_s) R_s u(P_s).

    Parameters
    ----------
    model : Model
        The model.
    matrices : SystemMatrices
        Its matrices.
    modes : DampedModes or None
        Complex modes for the modal sum; None (or a defective set) uses the direct solve.
    excitation : Excitation or HarmonicExcitation or numpy.ndarray
        The harmonic force; a :class:`HarmonicExcitation` per unit amplitude (its unit load
        q); or a generalised load (n,), real or complex [N, N m].
    omega : numpy.ndarray
        Angular frequencies, shape (nf,) [rad/s].
    tables : dict, optional
        Element index → frequency table of a mount whose properties depend on frequency; then
        every frequency is a direct solve of Z(Ω) (the modal sum does not apply).
    free_motions : bool
        True when the model has free motions: the response at Ω = 0 is then undefined
        (Z(0) = C is singular) and is returned as nan.
    """
    defined = _defined(omega, free_motions)
    if not defined.all():
        part = mount_forces(model, matrices, modes, excitation, omega[defined], tables)
        return MountForces(
            _scatter(part.displacement, defined), _scatter(part.force, defined), part.method
        )
    mount_index = [s for s, e in enumerate(model.elements) if e.is_mount]
    mounts = [model.elements[s] for s in mount_index]
    # e_s = G_s δ along the mount's local axes (the floor end does not move)
    output = model.element_jacobians[mount_index, :3].reshape(-1, model.n_dofs)
    load = _load_of(model, excitation)
    if tables:
        local = _solve_stack(dynamic_stiffness_stack(model, tables, omega), load) @ output.T
        method = "direct (frequency-dependent mounts)"
    elif modes is not None:
        local = response_modal(modes, load, omega, output)
        method = "modal"
    else:
        local = response_direct(matrices, load, omega) @ output.T
        method = "direct"
    local = local.reshape(len(omega), len(mounts), 3)
    axes = np.array([e.axes for e in mounts]).reshape(-1, 3, 3)
    stiffness = np.array([e.stiffness * (1.0 + 1j * e.loss_factor) for e in mounts])
    damping = np.array([e.damping for e in mounts])
    dynamic = stiffness[None] + 1j * omega[:, None, None] * damping[None]
    for j, s in enumerate(mount_index):
        if tables and s in tables:
            k, eta, b = tables[s].at(omega / (2 * np.pi))
            dynamic[:, j] = k * (1 + 1j * eta) + 1j * omega[:, None] * b
    # u(P_s) = R_sᵀ e_s and f_s = R_sᵀ (k_s(1 + iη_s) + iΩ b_s) e_s, as row vectors · R_s
    displacement = np.stack([local[:, s] @ axes[s] for s in range(len(mounts))], axis=1)
    force = np.stack([(dynamic[:, s] * local[:, s]) @ axes[s] for s in range(len(mounts))], axis=1)
    return MountForces(displacement, force, method)


def _defined(omega: np.ndarray, free_motions: bool) -> np.ndarray:
    """Frequencies at which a response exists: all, or Ω ≠ 0 when a motion is free."""
    omega = np.asarray(omega)
    return omega != 0.0 if free_motions else np.ones(omega.shape, dtype=bool)


def _scatter(values: np.ndarray, defined: np.ndarray) -> np.ndarray:
    """Values on the defined frequencies spread onto the whole grid, nan elsewhere."""
    out = np.full((len(defined), *values.shape[1:]), np.nan, dtype=values.dtype)
    out[defined] = values
    return out


def _load_of(model: Model, excitation) -> np.ndarray:
    """Generalised load (n,) of an excitation (per unit amplitude for a HarmonicExcitation)."""
    if isinstance(excitation, HarmonicExcitation):
        return excitation.unit_load(model)
    if isinstance(excitation, np.ndarray):
        return excitation
    return model.point_load(excitation.body, excitation.point, excitation.force)


def _dominant(mass: np.ndarray, modes: UndampedModes, model: Model) -> list[tuple]:
    """Per mode: dominant machine coordinate, its share, the machine-level KED, the per-body
    KED summed by coordinate name and the rigid fit (:func:`machine_ked`)."""
    machine = machine_ked(model, mass, modes.shapes)
    by_name = machine.by_name()
    bodies = ked_by_coordinate(model, kinetic_energy_shares(mass, modes.shapes))
    result = []
    for r in range(modes.shapes.shape[1]):
        ked = {c: float(by_name[c][r]) for c in COORDINATES if c in by_name}
        per_body = {c: float(bodies[c][r]) for c in COORDINATES if c in bodies}
        best = max(ked, key=ked.__getitem__)
        result.append((best, ked[best], ked, per_body, float(machine.rigid_fit[r])))
    return result


def _damped_results(modes: DampedModes, mass: np.ndarray) -> tuple[list[DampedModeResult], list]:
    """One entry per complex pair and one per real root (DESIGN §5), ascending by |λ|.

    Returns the entries and, per entry, the eigenvalue index it stands for.
    """
    lam = modes.eigenvalues
    real = {int(i) for i in modes.overdamped()}
    roots = sorted([*(int(i) for i in modes.oscillating()), *real], key=lambda i: abs(lam[i]))
    position = {i: p for p, i in enumerate(roots)}
    partners = overdamped_partners(modes, mass)
    entries = []
    for i in roots:
        natural = abs(lam[i]) / (2 * np.pi)
        if i in partners:
            j = partners[i]
            pair = float(np.sqrt(lam[i].real * lam[j].real))
            entries.append(
                DampedModeResult(
                    natural,
                    0.0,
                    1.0,
                    overdamped=True,
                    partner=position[j],
                    pair_natural_frequency_hz=pair / (2 * np.pi),
                    pair_damping_ratio=float(-(lam[i].real + lam[j].real) / (2 * pair)),
                )
            )
        elif i in real:
            entries.append(DampedModeResult(natural, 0.0, 1.0, overdamped=True))
        else:
            entries.append(
                DampedModeResult(natural, lam[i].imag / (2 * np.pi), float(modes.damping_ratio[i]))
            )
    return entries, roots


def _components(u: np.ndarray) -> dict[str, tuple[float, ...]]:
    """Amplitudes per axis and of the whole vector, from complex (nf, 3) motion."""
    out = {a: tuple(np.abs(u[:, k])) for k, a in enumerate(_AXES)}
    out["total"] = tuple(np.linalg.norm(u, axis=1))
    return out


def _location_motion(model: Model, study: Study, delta: np.ndarray) -> tuple[list, list]:
    """Complex motion (nf, 3) of each location and of each relative pair."""
    motion = [delta @ model.point_jacobian(loc.body, loc.point).T for loc in study.locations]
    relative = [motion[i] - motion[j] for _, i, j in study.relative_motions]
    return motion, relative


def _solve_stack(z: np.ndarray, load: np.ndarray) -> np.ndarray:
    """δ(Ω) = Z(Ω)⁻¹ F(Ω) for stacks (nf, n, n) and (nf, n) or (n,)."""
    return solve_verified(z, load)


def _coordinates(model, matrices, modal, tables, load, omega, free_motions=False) -> np.ndarray:
    """Coordinates under a force: tables → direct per frequency, else modal (or direct)."""
    defined = _defined(omega, free_motions)
    if not defined.all():
        part = _coordinates(model, matrices, modal, tables, load, omega[defined])
        return _scatter(part, defined)
    if tables:
        return _solve_stack(dynamic_stiffness_stack(model, tables, omega), load)
    if modal is not None:
        return response_modal(modal, load, omega)
    return response_direct(matrices, load, omega)


def _mount_values(model: Model, tables: dict, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frequency and mount: complex stiffness k(1 + iη) and damping, (nf, m, 3)."""
    mount_index = [s for s, e in enumerate(model.elements) if e.is_mount]
    k = np.empty((len(omega), len(mount_index), 3), dtype=complex)
    b = np.empty((len(omega), len(mount_index), 3))
    for j, s in enumerate(mount_index):
        e = model.elements[s]
        if s in tables:
            kk, eta, bb = tables[s].at(omega / (2 * np.pi))
            k[:, j], b[:, j] = kk * (1 + 1j * eta), bb
        else:
            k[:, j], b[:, j] = e.stiffness * (1 + 1j * e.loss_factor), e.damping
    return k, b


def floor_coordinates(
    study: Study,
    model: Model,
    matrices: SystemMatrices,
    case,
    omega: np.ndarray,
    free_motions: bool = False,
) -> np.ndarray:
    """Coordinates per unit floor displacement under one floor excitation, (nf, n) complex.

    With free motions the response at 0 Hz is undefined and reported as nan.
    """
    defined = _defined(omega / (2 * np.pi), free_motions)
    delays = mount_phase_lags(model, case.wave_direction, case.wave_speed)
    om = omega[defined]
    if study.tables:
        k, b = _mount_values(model, study.tables, om)
        load = floor_load(model, case.direction, om, delays, k, b)
        delta = _solve_stack(dynamic_stiffness_stack(model, study.tables, om), load)
    else:
        delta = floor_response(model, matrices, case.direction, om, delays)
    return _scatter(delta, defined)


def forced_coordinates(
    study: Study,
    model: Model,
    matrices: SystemMatrices,
    modal: DampedModes | None,
    excitation: Excitation | HarmonicExcitation,
    omega: np.ndarray,
    free_motions: bool = False,
) -> np.ndarray:
    """Coordinates under one harmonic force, (nf, n) complex (eq. 28, or a direct solve)."""
    load = _load_of(model, excitation)
    return _coordinates(model, matrices, modal, study.tables, load, omega, free_motions)


def floor_responses(
    study: Study, model: Model, matrices: SystemMatrices, free_motions: bool = False
) -> list:
    """Passive isolation: motion of the locations under each floor excitation (direct solve).

    With free motions the response at 0 Hz is undefined and reported as nan.
    """
    omega = 2 * np.pi * study.frequency_hz
    out = []
    for case in study.floor_excitations:
        delta = floor_coordinates(study, model, matrices, case, omega, free_motions)
        floor = case.displacement(study.frequency_hz)
        motion, relative = _location_motion(model, study, delta)
        locations = tuple(
            LocationMotion(loc.name, _components(u * floor[:, None]), _components(u))
            for loc, u in zip(study.locations, motion, strict=True)
        )
        pairs = tuple(
            LocationMotion(name, _components(u * floor[:, None]), _components(u))
            for (name, _, _), u in zip(study.relative_motions, relative, strict=True)
        )
        out.append(
            FloorResponseResult(
                case.name, tuple(study.frequency_hz), tuple(floor), locations, pairs
            )
        )
    return out


def _decoupling(
    study: Study, model: Model, mass: np.ndarray, modes: UndampedModes, results: list
) -> DecouplingResult:
    centre = elastic_centre(model)
    roll = None
    if study.torque_axis is not None:
        roll = tuple(float(v) for v in torque_roll_axis(model, study.torque_axis)[0])
    n_susp = min(suspension_count(model), len(results))
    worst_bodies = min(
        (max(m.kinetic_energy_bodies.values()) for m in results[:n_susp]), default=float("nan")
    )
    return DecouplingResult(
        tuple(float(v) for v in centre.point),
        centre.residual_coupling,
        tuple(tuple(float(v) for v in row) for row in centre.axes),
        tuple(float(v) for v in centre.stiffness),
        roll,
        float(worst_decoupling(model, mass, modes.shapes)) if n_susp else float("nan"),
        float(worst_bodies),
    )


def _excitation_response(
    study, model, matrices, modal, excitation, forces_at, free_motions: bool = False
) -> ResponseResult:
    """Responses of one excitation on its grid (band, or running speed), for its amplitude."""
    speed, frequency = excitation_grid(study, excitation)
    omega = 2 * np.pi * frequency
    amplitude = excitation.amplitude_at(frequency if speed is None else speed)
    mf = forces_at(excitation, omega)
    scale = ratio_scale(amplitude)
    force = mf.force * amplitude[:, None, None]
    displacement = mf.displacement * amplitude[:, None, None]
    per_mount = tuple(
        mount_response(info.name, displacement[:, s], force[:, s], scale)
        for s, info in enumerate(study.mounts)
    )
    total = force.sum(axis=1)
    location_motion = ()
    if study.locations:
        delta = _coordinates(
            model, matrices, modal, study.tables, excitation.unit_load(model), omega, free_motions
        )
        motion, relative = _location_motion(model, study, delta * amplitude[:, None])
        location_motion = tuple(
            LocationMotion(name, _components(u))
            for name, u in zip(
                [loc.name for loc in study.locations] + [r[0] for r in study.relative_motions],
                motion + relative,
                strict=True,
            )
        )
    return ResponseResult(
        excitation.name,
        tuple(frequency),
        per_mount,
        tuple(np.linalg.norm(total, axis=1) * scale),
        mf.method,
        location_motion,
        excitation.kind,
        float(excitation.order),
        None if speed is None else tuple(speed),
        tuple(amplitude),
        tuple(peak_force(total)),
    )


def analyze_study(study: Study) -> AnalysisResult:
    """Analyse a study (see :func:`analyze`)."""
    statics = static_summary(study)
    model = statics.model  # linearised about the static operating point
    matrices = assemble(model)
    support = free_motions_of(model)
    undamped = _undamped_modes(model, matrices, study.tables, support)
    complex_modes = damped_modes(
        matrices.mass, matrices.damping, matrices.stiffness, matrices.hysteretic
    )
    modal, method_warnings = _trusted_modal(complex_modes, matrices)
    modes, damped = _mode_results(model, matrices, undamped, complex_modes, support.count)
    isolation, broken = isolation_result(undamped.frequency_hz, study)
    free = support.count > 0

    def forces_at(excitation: HarmonicExcitation, omega: np.ndarray) -> MountForces:
        return mount_forces(model, matrices, modal, excitation, omega, study.tables, free)

    responses = [
        _excitation_response(study, model, matrices, modal, h, forces_at, free)
        for h in study.harmonics
    ]
    running = running_figures(study, len(study.mounts), model.vertical, forces_at)
    warnings = [
        *study.notes,
        *statics.warnings,
        *_table_warnings(study, model),
        *method_warnings,
        *free_motion_warnings(support),
        *held_reaction_warnings(study, statics),
        *floor_band_warnings(study, model, matrices),
        *broken,
    ]
    masses = np.array([b.mass for b in model.bodies])
    result = AnalysisResult(
        name=study.name,
        vertical=_AXES[model.vertical],
        dofs=tuple(c for c in COORDINATES if c in model.dofs),
        coordinates=model.coordinate_labels,
        mass_kg=float(masses.sum()),
        cog_m=tuple(float(v) for v in (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()),
        modes=tuple(modes),
        damped_modes=tuple(damped),
        mounts=tuple(_mount_results(study, model, statics, running.peak_kpy)),
        isolation=isolation,
        levelling=LevellingResult(statics.tilt_rad, statics.cog_inside_footprint),
        transmissibility=running.transmissibility,
        responses=tuple(responses),
        warnings=tuple(warnings),
        floor_responses=tuple(floor_responses(study, model, matrices, free)),
        decoupling=_decoupling(study, model, matrices.mass, undamped, modes),
        study=study,
        floor_force_n=running.floor_force_n,
        operations=running.per_range,
    )
    return replace(result, design_checks=design_checks(result, study, model, matrices, modal))


def _undamped_modes(
    model: Model, matrices: SystemMatrices, tables: dict, support: FreeMotions
) -> UndampedModes:
    """Undamped modes: each tabled mount at the mode's own frequency, else with the free
    motions at exactly 0 Hz and the low modes of stiff joints condensed (exact iteration)."""
    if tables:
        return modes_at_own_frequency(model, tables)[0]
    return undamped_modes_condensed(model, matrices, support.vectors)[0]


def _trusted_modal(
    modes: DampedModes, matrices: SystemMatrices
) -> tuple[DampedModes | None, list[str]]:
    """The complex modes for eq. (28), or None (direct solves) when the sum cannot be trusted."""
    if modes.is_defective(matrices.mass, matrices.damping):
        return None, [
            "state matrix (nearly) defective or with repeated poles: responses by direct "
            "solve (residual verified), not eq. 28"
        ]
    return modes, []


def _table_warnings(study: Study, model: Model) -> list[str]:
    """What frequency tables change in the method, and tables the band leaves."""
    if not study.tables:
        return []
    warnings = [
        "frequency-dependent mounts: undamped modes use each mount's table at the mode's "
        "own frequency (iterated); damped modes use the catalogue stiffness; responses are "
        "direct solves per frequency (the modal sum of eq. 28 is not exact here)"
    ]
    for s, table in study.tables.items():
        if table.outside(study.frequency_hz).any():
            lo, hi = table.frequency_hz[0], table.frequency_hz[-1]
            warnings.append(
                f"mount {model.elements[s].name}: its frequency table covers {lo:g}–{hi:g} Hz; "
                "outside it the end values are used"
            )
    return warnings


def _mode_results(
    model: Model,
    matrices: SystemMatrices,
    undamped: UndampedModes,
    complex_modes: DampedModes,
    free_count: int,
) -> tuple[list[ModeResult], list[DampedModeResult]]:
    """Undamped modes with their energy and matched damped mode; the damped roots."""
    damped, roots = _damped_results(complex_modes, matrices.mass)
    matched, correlation = match_to_damped(
        matrices.mass, undamped.shapes, complex_modes.displacement_vectors[:, roots]
    )
    modes = []
    energy = _dominant(matrices.mass, undamped, model)
    for r, (dominant, share, ked, per_body, fit) in enumerate(energy):
        free = r < free_count  # the k lowest modes span the free motions
        modes.append(
            ModeResult(
                0.0 if free else float(undamped.frequency_hz[r]),
                float("inf") if free else float(undamped.eigenvalue_paper[r]),
                tuple(undamped.shapes[:, r]),
                damped[matched[r]].damping_ratio,
                dominant,
                share,
                ked,
                free,
                int(matched[r]),
                float(correlation[r]),
                per_body,
                fit,
            )
        )
    return modes, damped


def _mount_results(
    study: Study, model: Model, statics: StaticSummary, peak_kpy: np.ndarray
) -> list[MountStatic]:
    """Static load, rating use, damping ratio (eq. 34) and peak K_py of every mount."""
    mount_index = [i for i, e in enumerate(model.elements) if e.is_mount]
    mounts = []
    for s, (info, e) in enumerate(zip(study.mounts, model.mounts, strict=True)):
        load = float(statics.load[s])
        utilisation = None if info.load_range is None else load / info.load_range[1]
        static_force = (
            np.full(3, np.nan) if statics.state is None else statics.state.force[mount_index[s]]
        )
        mounts.append(
            MountStatic(
                info.name,
                info.type,
                tuple(float(v) for v in static_force),
                float(statics.compression[s]),
                load,
                info.load_range,
                utilisation,
                _mount_damping(e, study.tables.get(mount_index[s]), load / model.gravity),
                None if np.isnan(peak_kpy[s]) else float(peak_kpy[s]),
                tuple(float(v) for v in statics.operating_stiffness[s]),
                float(statics.height_adjustment[s]),
            )
        )
    return mounts


def _mount_damping(element, table: PropertyTable | None, mass_share: float) -> float:
    """ζ of eq. (34) on the load axis; a tabled mount's values at its own frequency."""
    if table is None or not mass_share > 0.0:
        k, eta, b = element.stiffness[1], element.loss_factor[1], element.damping[1]
    else:
        k, eta, b = mount_values_at_own_frequency(table, mass_share)
    return mount_damping_ratio(float(b), float(k), mass_share, float(eta))


def analyze(problem: Problem) -> AnalysisResult:
    """Modes, static state, responses and isolation verdict of the design as written.

    Parameters
    ----------
    problem : Problem
        A validated problem (:func:`mountopt.load_problem`).

    Returns
    -------
    AnalysisResult
        Typed result; ``result.to_json()`` gives the document of DESIGN §5.
    """
    check_response_size(problem)
    return analyze_study(build_study(problem))


MAX_RESPONSE_VALUES = 20_000_000
"""Most response values an analysis holds (≈ 50 bytes each in the result and its JSON: 1 GB).

The responses grow as points × excitations × mounts (nine values per mount and point:
displacement, phase and force ratio per axis) plus the locations; each factor is bounded on
its own, their product was not (a 36 KB problem took 8 GB)."""
BYTES_PER_VALUE = 50


def response_values(problem: Problem) -> int:
    """Number of response values an analysis of the problem holds [-]."""
    points = problem.analysis.points
    locations = len(problem.locations) + len(problem.relative_motions)
    per_excitation = 9 * len(problem.mounts) + 4 + 4 * locations
    per_floor = 8 * locations + 2
    return points * (
        len(problem.excitations) * per_excitation + len(problem.floor_excitations) * per_floor
    )


def check_response_size(problem: Problem) -> None:
    """Refuse an analysis whose responses would exceed :data:`MAX_RESPONSE_VALUES`.

    Raises
    ------
    InputError
        At ``analysis.points``, with the estimate and how to lower it.
    """
    from ..model import InputError
    from ..model.edit import label_of

    values = response_values(problem)
    if values <= MAX_RESPONSE_VALUES:
        return
    gigabytes = values * BYTES_PER_VALUE / 1e9
    points = problem.analysis.points
    fits = max(1, points * MAX_RESPONSE_VALUES // values)
    raise InputError(
        label_of(problem),
        "analysis.points",
        f"the responses would hold {values:,} values (about {gigabytes:.1f} GB: {points:,} "
        f"points × {len(problem.excitations)} excitations × {len(problem.mounts)} mounts × 9, "
        f"plus locations); at most {MAX_RESPONSE_VALUES:,} are computed: lower "
        f"analysis.points to {fits:,} or fewer, or split the excitations over several files",
    )
