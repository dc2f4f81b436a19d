"""The analysis of the design as written: modes, static state, responses, isolation verdict."""

from __future__ import annotations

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
    free_motions,
    isolation_verdict,
    kinetic_energy_shares,
    match_to_damped,
    mount_damping_ratio,
    mount_phase_lags,
    overdamped_partners,
    response_direct,
    response_modal,
    undamped_modes,
)
from ..dynamics.decoupling import (
    elastic_centre,
    ked_by_coordinate,
    machine_ked,
    suspension_count,
    torque_roll_axis,
    worst_decoupling,
)
from ..dynamics.frequency_dependent import (
    PropertyTable,
    dynamic_stiffness_stack,
    modes_at_own_frequency,
)
from ..dynamics.modes import DampedModes, UndampedModes
from .build import Excitation, Study, build_study
from .results import (
    AnalysisResult,
    DampedModeResult,
    DecouplingResult,
    FloorResponseResult,
    IsolationResult,
    LevellingResult,
    LocationMotion,
    ModeResult,
    MountResponse,
    MountStatic,
    ResponseResult,
)
from .statics import static_summary

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["MountForces", "analyze", "analyze_study", "mount_forces"]

_AXES = ("x", "y", "z")
SPEED_GRID_POINTS = 101  # DESIGN §5: the solve objective is evaluated on 101 running speeds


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
    excitation: Excitation,
    omega: np.ndarray,
    tables: dict[int, PropertyTable] | None = None,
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
    excitation : Excitation
        The harmonic force.
    omega : numpy.ndarray
        Angular frequencies, shape (nf,) [rad/s].
    tables : dict, optional
        Element index → frequency table of a mount whose properties depend on frequency; then
        every frequency is a direct solve of Z(Ω) (the modal sum does not apply).
    """
    mount_index = [s for s, e in enumerate(model.elements) if e.is_mount]
    mounts = [model.elements[s] for s in mount_index]
    # e_s = G_s δ along the mount's local axes (the floor end does not move)
    output = model.element_jacobians[mount_index, :3].reshape(-1, model.n_dofs)
    load = model.point_load(excitation.body, excitation.point, excitation.force)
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
    rhs = np.broadcast_to(np.asarray(load, dtype=complex), z.shape[:-1])
    return np.linalg.solve(z, rhs[..., None])[..., 0]


def _coordinates(model, matrices, modal, tables, load, omega) -> np.ndarray:
    """Coordinates under a force: tables → direct per frequency, else modal (or direct)."""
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


def floor_responses(study: Study, model: Model, matrices: SystemMatrices) -> list:
    """Passive isolation: motion of the locations under each floor excitation (direct solve)."""
    omega = 2 * np.pi * study.frequency_hz
    out = []
    for case in study.floor_excitations:
        delays = mount_phase_lags(model, case.wave_direction, case.wave_speed)
        if study.tables:
            k, b = _mount_values(model, study.tables, omega)
            load = floor_load(model, case.direction, omega, delays, k, b)
            delta = _solve_stack(dynamic_stiffness_stack(model, study.tables, omega), load)
        else:
            delta = floor_response(model, matrices, case.direction, omega, delays)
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
    study: Study, model: Model, mass: np.ndarray, modes: UndampedModes, energy: list
) -> DecouplingResult:
    centre = elastic_centre(model)
    roll = None
    if study.torque_axis is not None:
        roll = tuple(float(v) for v in torque_roll_axis(model, study.torque_axis)[0])
    n_susp = min(suspension_count(model), len(energy))
    worst_bodies = min((max(e[3].values()) for e in energy[:n_susp]), default=float("nan"))
    return DecouplingResult(
        tuple(float(v) for v in centre.point),
        centre.residual_coupling,
        tuple(tuple(float(v) for v in row) for row in centre.axes),
        tuple(float(v) for v in centre.stiffness),
        roll,
        float(worst_decoupling(model, mass, modes.shapes)) if n_susp else float("nan"),
        float(worst_bodies),
    )


def analyze_study(study: Study) -> AnalysisResult:
    """Analyse a study (see :func:`analyze`)."""
    statics = static_summary(study)
    model = statics.model  # linearised about the static operating point
    matrices = assemble(model)
    tables = study.tables
    if tables:
        undamped, _ = modes_at_own_frequency(model, tables)
    else:
        undamped = undamped_modes(matrices.mass, matrices.stiffness)
    complex_modes = damped_modes(
        matrices.mass, matrices.damping, matrices.stiffness, matrices.hysteretic
    )
    warnings: list[str] = list(statics.warnings)
    if tables:
        warnings.append(
            "frequency-dependent mounts: undamped modes use each mount's table at the mode's "
            "own frequency (iterated); damped modes use the catalogue stiffness; responses are "
            "direct solves per frequency (the modal sum of eq. 28 is not exact here)"
        )
        names = [model.elements[s].name for s in tables]
        for name, table in zip(names, tables.values(), strict=True):
            if table.outside(study.frequency_hz).any():
                lo, hi = table.frequency_hz[0], table.frequency_hz[-1]
                warnings.append(
                    f"mount {name}: its frequency table covers {lo:g}–{hi:g} Hz; "
                    "outside it the end values are used"
                )
    modal = complex_modes
    if complex_modes.is_defective(matrices.mass, matrices.damping):
        modal = None
        warnings.append("state matrix (nearly) defective: responses by direct solve, not eq. 28")

    damped, roots = _damped_results(complex_modes, matrices.mass)
    matched, correlation = match_to_damped(
        matrices.mass, undamped.shapes, complex_modes.displacement_vectors[:, roots]
    )
    modes = []
    energy = _dominant(matrices.mass, undamped, model)
    free = set(int(r) for r in free_motions(undamped))
    labels = model.coordinate_labels
    shares = kinetic_energy_shares(matrices.mass, undamped.shapes)
    for r in sorted(free):
        label = labels[int(np.argmax(shares[:, r]))]
        body, coordinate = label.rsplit(".", 1)
        motion = (
            f"translation along {coordinate}"
            if coordinate in _AXES
            else f"rotation about {coordinate[1]}"
        )
        warnings.append(
            f"under-supported: the mounts do not restrain {motion} of body {body!r} "
            f"(a free motion, reported as 0 Hz); add or move mounts"
        )
    for r, (dominant, share, ked, per_body, fit) in enumerate(energy):
        modes.append(
            ModeResult(
                0.0 if r in free else float(undamped.frequency_hz[r]),
                float("inf") if r in free else float(undamped.eigenvalue_paper[r]),
                tuple(undamped.shapes[:, r]),
                damped[matched[r]].damping_ratio,
                dominant,
                share,
                ked,
                r in free,
                int(matched[r]),
                float(correlation[r]),
                per_body,
                fit,
            )
        )

    # Isolation verdict.
    if study.speed_range_hz is not None:
        verdict = isolation_verdict(
            undamped.frequency_hz, study.speed_range_hz, study.isolation_ratio
        )
        isolation = IsolationResult(
            verdict.ratio,
            verdict.required,
            verdict.ok,
            verdict.window_hz,
            tuple(float(undamped.frequency_hz[i]) for i in verdict.offending),
        )
        if not verdict.ok:
            lo, hi = verdict.window_hz
            listed = ", ".join(f"{f:.2f}" for f in isolation.offending_hz)
            warnings.append(
                f"not isolated: natural frequencies {listed} Hz lie in [{lo:.2f}, {hi:.2f}] Hz "
                f"(running speeds {study.speed_range_hz[0]:g}–{study.speed_range_hz[1]:g} Hz, "
                f"required ratio {study.isolation_ratio:.4g})"
            )
    else:
        isolation = IsolationResult(None, study.isolation_ratio, None, None, ())

    # Responses on the analysis grid.
    omega = 2 * np.pi * study.frequency_hz
    responses = []
    vertical = model.vertical
    for excitation in study.excitations:
        mf = mount_forces(model, matrices, modal, excitation, omega, tables)
        amplitude = excitation.amplitude
        per_mount = []
        for s, info in enumerate(study.mounts):
            disp = mf.displacement[:, s]
            per_mount.append(
                MountResponse(
                    info.name,
                    {a: tuple(np.abs(disp[:, k])) for k, a in enumerate(_AXES)},
                    {a: tuple(np.angle(disp[:, k], deg=True)) for k, a in enumerate(_AXES)},
                    {a: tuple(np.abs(mf.force[:, s, k]) / amplitude) for k, a in enumerate(_AXES)},
                )
            )
        total = np.linalg.norm(mf.force.sum(axis=1), axis=1) / amplitude
        location_motion = ()
        if study.locations:
            load = model.point_load(excitation.body, excitation.point, excitation.force)
            delta = _coordinates(model, matrices, modal, tables, load, omega)
            motion, relative = _location_motion(model, study, delta)
            location_motion = tuple(
                LocationMotion(name, _components(u))
                for name, u in zip(
                    [loc.name for loc in study.locations] + [r[0] for r in study.relative_motions],
                    motion + relative,
                    strict=True,
                )
            )
        responses.append(
            ResponseResult(
                excitation.name,
                tuple(study.frequency_hz),
                tuple(per_mount),
                tuple(total),
                mf.method,
                location_motion,
            )
        )

    # Running-band figures: per-mount peak K_py (eq. 31) and the floor-force objective T.
    mount_index = [i for i, e in enumerate(model.elements) if e.is_mount]
    peak_kpy = np.full(len(mount_index), np.nan)
    transmissibility = None
    if study.speed_range_hz is not None and study.excitations:
        speeds = 2 * np.pi * np.linspace(*study.speed_range_hz, SPEED_GRID_POINTS)
        t_max = 0.0
        for excitation in study.excitations:
            mf = mount_forces(model, matrices, modal, excitation, speeds, tables)
            kpy = np.abs(mf.force[:, :, vertical]).max(axis=0) / excitation.amplitude
            peak_kpy = np.fmax(peak_kpy, kpy)
            total = np.linalg.norm(mf.force.sum(axis=1), axis=1) / excitation.amplitude
            t_max = max(t_max, float(total.max()))
        transmissibility = t_max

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
                mount_damping_ratio(
                    float(e.damping[1]),
                    float(e.stiffness[1]),
                    load / model.gravity,
                    float(e.loss_factor[1]),
                ),
                None if np.isnan(peak_kpy[s]) else float(peak_kpy[s]),
                tuple(float(v) for v in statics.operating_stiffness[s]),
                float(statics.height_adjustment[s]),
            )
        )

    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    return AnalysisResult(
        name=study.name,
        vertical=_AXES[vertical],
        dofs=tuple(c for c in COORDINATES if c in model.dofs),
        coordinates=model.coordinate_labels,
        mass_kg=float(masses.sum()),
        cog_m=tuple(float(v) for v in cog),
        modes=tuple(modes),
        damped_modes=tuple(damped),
        mounts=tuple(mounts),
        isolation=isolation,
        levelling=LevellingResult(statics.tilt_rad, statics.cog_inside_footprint),
        transmissibility=transmissibility,
        responses=tuple(responses),
        warnings=tuple(warnings),
        floor_responses=tuple(floor_responses(study, model, matrices)),
        decoupling=_decoupling(study, model, matrices.mass, undamped, energy),
    )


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
    return analyze_study(build_study(problem))
