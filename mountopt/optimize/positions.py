"""Continuous step over mount positions at fixed mount types (IPOPT, exact Hessian).

With the catalogue types chosen (stiffness and damping fixed), the free mounts' positions move
inside their placement regions to minimise the largest floor-force ratio over the running
speeds (the ``"transmissibility"`` objective of DESIGN §5), subject to "every suspension
frequency ≤ ω_max", the mounts' static load ranges and a static-deflection limit.

The NLP is the constant-force case of the one continuous program,
:class:`mountopt.symbolic.running.RunningProgram` (no tilt group, ``"norm"`` columns of the
excitations on a speed grid): the epigraph form min t s.t. ratio²(Ω_j) ≤ t² on a coarse
speed grid, with the frequency limit written as
A(p) = L Lᵀ, A the whitened slack matrix of :meth:`SymbolicMounts.frequency_slack` and L an
auxiliary lower-triangular matrix with a non-negative diagonal (OPTIMISATION-NOTES: the
formulation that stays reliable at repeated eigenvalues, where λ_max formulations fail). The
grid is then refined where the 101-point objective peaks, and the answer is re-checked with
the numpy kernel before it is reported.

The position program (:func:`optimise_positions`).
Minimises t subject to ratio²_e(Ω) ≤ t² for every excitation e on a grid of
``grid_points`` speeds ``linspace(lo, hi, grid_points)``; every suspension natural
frequency ≤ ω_max (as A(p) = L Lᵀ); each free mount's static load inside its range;
every mount's static compression ≤ ``max_static_deflection``; positions within their
regions. With ``refine``, the objective is evaluated on the 101 speeds of DESIGN §5 with
the numpy kernel, the speeds where it exceeds the grid maximum are added to the grid and
the NLP is re-solved warm-started, until the 101-point maximum exceeds the grid maximum by
less than 1e-6 (relative), at most 5 rounds. The answer is a **local** optimum (IPOPT on a
non-convex problem); ``starts > 1`` adds random starts inside the regions.

The frequency limit is :meth:`SymbolicMounts.frequency_slack`: for free mounts on one
body of a multi-body model, that body's modes (as many as its kept coordinates) must be
≤ ω_max and every other mode above it; for free mounts on several bodies, every mode of
the model must be ≤ ω_max. The free mounts keep their axes, rotational stiffness and loss
factors from the model; only their translational stiffness and damping are replaced.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.linalg

from ..dynamics import Model, assemble, element_force, response_direct, static_state

__all__ = [
    "OBJECTIVE_POINTS",
    "PositionResult",
    "design_model",
    "floor_force_curves",
    "optimise_positions",
]

#: Number of running speeds of the DESIGN §5 objective, ``linspace(lo, hi, 101)``.
OBJECTIVE_POINTS = 101
#: Relative tolerance of the kernel re-check and of the grid refinement [-].
CHECK_TOLERANCE = 1e-6
MAX_REFINE_ROUNDS = 5
#: IPOPT's tolerance of the position program, kept from before the one program
#: (:class:`~mountopt.symbolic.running.RunningProgram`'s default, the joint program's, is 1e-10).
IPOPT_TOL = 1e-9

Status = Literal["optimal", "feasible", "infeasible", "failed"]


@dataclass(frozen=True)
class PositionResult:
    """Outcome of :func:`optimise_positions`.

    Attributes
    ----------
    positions : numpy.ndarray
        Positions of the free mounts, shape (m, 3) [m].
    objective : float
        T = max over excitations and ``linspace(lo, hi, 101)`` of |Σ_s f_s| / amplitude,
        computed with the numpy kernel at ``positions`` [-].
    status : str
        ``"optimal"``: IPOPT converged, the refined grid reproduces the 101-point maximum and
        the kernel confirms every constraint — a **local** optimum (the problem is not
        convex). ``"feasible"``: the kernel confirms every constraint but IPOPT or the
        refinement did not converge. ``"infeasible"``: IPOPT found no feasible point (a
        local statement) and the kernel confirms a violation. ``"failed"``: anything else.
    solver_message : str
        IPOPT's return status, with notes on refinement and the kernel check.
    iterations : int
        IPOPT iterations, summed over refinement rounds and starts.
    max_violation : float
        Largest relative constraint violation found by the kernel check [-]: frequency
        (ω/ω_max − 1), load (distance outside the range / max(|lo|, |hi|)), deflection
        (compression/max − 1), region (distance outside / half width).
    grid_hz : numpy.ndarray
        Speeds of the final constraint grid [Hz].
    time_s : float
        Wall time [s].
    solver_time_s : float
        Of which inside IPOPT [s] (the rest builds the NLPs and checks with the kernel).
    frequency_hz : numpy.ndarray
        Natural frequencies of the result by the kernel, ascending [Hz].
    load : numpy.ndarray
        Static load of each free mount on its load axis, compression positive, (m,) [N].
    active_bounds : numpy.ndarray
        Per free mount and coordinate, −1 at the region's min, +1 at its max, 0 inside or
        fixed (within 1e-6 of the half width), shape (m, 3) [-].
    """

    positions: np.ndarray
    objective: float
    status: Status
    solver_message: str
    iterations: int
    max_violation: float
    grid_hz: np.ndarray
    time_s: float
    solver_time_s: float
    frequency_hz: np.ndarray
    load: np.ndarray
    active_bounds: np.ndarray


# -------------------------------------------------------------------------- numpy side
def design_model(
    model: Model,
    free: Sequence[int],
    positions: np.ndarray,
    stiffness: np.ndarray | None = None,
    damping: np.ndarray | None = None,
) -> Model:
    """The kernel model with the free mounts moved (and re-typed).

    Parameters
    ----------
    model : Model
        The model.
    free : sequence of int
        Element indices of the free mounts.
    positions : numpy.ndarray
        Their positions, shape (m, 3) [m].
    stiffness, damping : numpy.ndarray, optional
        Their local stiffness [N/m] and damping [N s/m], shape (m, 3); default: unchanged.

    Returns
    -------
    Model
        A new model; rotational stiffness, axes and loss factors are unchanged.
    """
    elements = list(model.elements)
    positions = np.asarray(positions, dtype=float).reshape(len(free), 3)
    for j, s in enumerate(free):
        changes: dict[str, Any] = {"position": positions[j]}
        if stiffness is not None:
            changes["stiffness"] = np.asarray(stiffness, dtype=float).reshape(-1, 3)[j]
        if damping is not None:
            changes["damping"] = np.asarray(damping, dtype=float).reshape(-1, 3)[j]
        elements[s] = dataclasses.replace(elements[s], **changes)
    return Model(model.bodies, tuple(elements), model.dofs, model.vertical, model.gravity)


def floor_force_curves(
    model: Model, loads: Sequence[tuple[np.ndarray, float]], speeds_hz: np.ndarray
) -> np.ndarray:
    """|Σ_s f_s(Ω)| / amplitude over all mounts, by the kernel's direct solve.

    Parameters
    ----------
    model : Model
        The model.
    loads : sequence of (numpy.ndarray, float)
        Generalised loads Q (n,) [N, N m] and their amplitudes [N].
    speeds_hz : numpy.ndarray
        Running speeds [Hz].

    Returns
    -------
    numpy.ndarray
        Shape (n_excitations, n_speeds) [-].
    """
    matrices = assemble(model)
    omega = 2.0 * np.pi * np.asarray(speeds_hz, dtype=float)
    curves = []
    for q, amplitude in loads:
        coordinates = response_direct(matrices, q, omega)
        total = sum(element_force(model, e, coordinates, omega) for e in model.mounts)
        curves.append(np.linalg.norm(total, axis=1) / amplitude)
    return np.array(curves)


def _as_loads(model: Model, excitations: Sequence) -> list[tuple[np.ndarray, float]]:
    loads = []
    for excitation in excitations:
        if hasattr(excitation, "body"):
            q = model.point_load(excitation.body, excitation.point, excitation.force)
            loads.append((q, float(excitation.amplitude)))
        else:
            q, amplitude = excitation
            loads.append((np.asarray(q, dtype=float).reshape(model.n_dofs), float(amplitude)))
    if not loads:
        raise ValueError("at least one excitation is needed")
    return loads


@dataclass(frozen=True)
class _Check:
    violation: float
    detail: str
    frequency_hz: np.ndarray
    load: np.ndarray


def _kernel_check(
    model: Model,
    free: Sequence[int],
    suspension_modes: int | None,
    omega_max: float,
    load_ranges: np.ndarray,
    max_deflection: float | None,
    positions: np.ndarray,
    centre: np.ndarray,
    half_width: np.ndarray,
    limits: tuple = (None, (), None, 0.0),
) -> _Check:
    """Re-verify a design with the kernel: frequencies by eigh, loads by static_state; tilt
    and the floor-force bound where ``limits`` = (max_tilt, tilt_rows, max_ratio, T) sets them."""
    matrices = assemble(model)
    eigenvalues = scipy.linalg.eigh(matrices.stiffness, matrices.mass, eigvals_only=True)
    omega = np.sqrt(np.maximum(eigenvalues, 0.0))
    violations: dict[str, float] = {}
    count = len(omega) if suspension_modes is None else suspension_modes
    violations["frequency"] = max(0.0, omega[count - 1] / omega_max - 1.0)
    if count < len(omega):  # condensed: the internal modes must stay above ω_max
        violations["internal mode"] = max(0.0, 1.0 - omega[count] / omega_max)
    state = static_state(model, matrices)
    mount_rows = [i for i, e in enumerate(model.elements) if e.is_mount]
    compression = state.compression
    load = np.array([model.elements[s].stiffness[1] for s in free]) * compression[list(free)]
    lo, hi = load_ranges[:, 0], load_ranges[:, 1]
    scale = _load_scale(load_ranges)
    outside = np.maximum(lo - load, load - hi)  # ±inf bounds give −inf: no violation
    violations["load"] = float(max(0.0, np.max(outside / scale)))
    if max_deflection is not None:
        violations["deflection"] = max(
            0.0, float(np.max(compression[mount_rows])) / max_deflection - 1.0
        )
    max_tilt, tilt_rows, max_ratio, ratio = limits
    if max_tilt is not None:
        tilt = max(
            (float(np.linalg.norm(state.coordinates[list(r)])) for r in tilt_rows if len(r)),
            default=0.0,
        )
        violations["tilt"] = max(0.0, tilt / max_tilt - 1.0)
    if max_ratio is not None:
        violations["transmissibility"] = max(0.0, ratio / max_ratio - 1.0)
    excess = np.abs(positions - centre) - half_width
    width = np.where(half_width > 0.0, half_width, 1.0)
    violations["region"] = float(max(0.0, np.max(excess / width)))
    worst = max(violations, key=violations.get)
    detail = f"{worst} violated by {violations[worst]:.3g} (relative)"
    return _Check(violations[worst], detail, omega / (2.0 * np.pi), load)


def _load_scale(ranges: np.ndarray) -> np.ndarray:
    finite = np.where(np.isfinite(ranges), np.abs(ranges), 0.0)
    return np.maximum(finite.max(axis=1), 1.0)


def _regions(regions: Sequence, positions0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = len(positions0)
    if len(regions) != m:
        raise ValueError(f"regions must have one entry per free mount ({m}), got {len(regions)}")
    centre, half = positions0.copy(), np.zeros((m, 3))
    for j, region in enumerate(regions):
        if region is None:
            continue
        low, high = (np.asarray(v, dtype=float).reshape(3) for v in region)
        if np.any(high < low) or not np.all(np.isfinite([low, high])):
            raise ValueError(f"region of free mount {j}: need finite min <= max")
        centre[j], half[j] = 0.5 * (low + high), 0.5 * (high - low)
    return centre, half


def _default_start(positions0: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    inside = np.all(np.abs(positions0 - centre) <= half * (1.0 + 1e-12) + 1e-15, axis=1)
    return np.where(inside[:, None], positions0, centre)


# ------------------------------------------------------------------------------- driver
def optimise_positions(
    model: Model,
    free: Sequence[int],
    regions: Sequence[tuple[Sequence[float], Sequence[float]] | None],
    stiffness: np.ndarray,
    damping: np.ndarray,
    excitations: Sequence,
    speeds_hz: tuple[float, float],
    omega_max: float,
    load_ranges: Sequence[tuple[float, float] | None] | None = None,
    max_static_deflection: float | None = None,
    start: np.ndarray | None = None,
    grid_points: int = 20,
    refine: bool = True,
    starts: int = 1,
    seed: int = 0,
    max_tilt: float | None = None,
    tilt_rows: Sequence[Sequence[int]] = (),
    max_ratio: float | None = None,
    ipopt_options: dict | None = None,
) -> PositionResult:
    """Move the free mounts inside their regions to minimise the floor-force objective.

    The program, its refinement and its frequency limit are described in the module
    docstring ("The position program"). The answer is a **local** optimum.

    Parameters
    ----------
    model : Model
        The kernel model (the other elements are constants).
    free : sequence of int
        Element indices of the free mounts (m of them).
    regions : sequence
        Per free mount a box ``(min, max)`` of 3-vectors [m], or None to keep the model's
        position. A coordinate with min = max stays fixed.
    stiffness, damping : numpy.ndarray
        Local stiffness [N/m] and damping [N s/m] of the free mounts (their chosen types),
        shape (m, 3).
    excitations : sequence
        Either ``(Q, amplitude)`` pairs, Q the generalised load (n,) [N, N m] and amplitude
        [N], or objects with ``body``, ``point``, ``force`` and ``amplitude`` (the Study's
        :class:`~mountopt.analysis.build.Excitation`).
    speeds_hz : tuple of float
        Running range (lo, hi) [Hz].
    omega_max : float
        Highest allowed suspension frequency [rad/s], e.g. 2π·lo / isolation_ratio.
    load_ranges : sequence, optional
        Per free mount an allowed static load (lo, hi) on its load axis [N], or None.
    max_static_deflection : float, optional
        Largest allowed static compression of any mount [m].
    start : numpy.ndarray, optional
        Starting positions, shape (m, 3) [m]; default: the model's positions where they lie
        in their regions, else the region centres.
    grid_points : int
        Speeds of the initial constraint grid.
    refine : bool
        Refine the grid against the 101-point objective.
    starts : int
        Number of starts (the first is ``start``; the others are uniform in the regions).
    seed : int
        Seed of the random starts.
    max_tilt : float, optional
        Largest static tilt [rad] of each body listed in ``tilt_rows``.
    tilt_rows : sequence of sequence of int
        Per body on mounts, the kept-coordinate indices of its horizontal rotations.
    max_ratio : float, optional
        Largest floor-force ratio T (``max_transmissibility``) [-]; on the grid in the NLP,
        on the 101 speeds in the kernel check.
    ipopt_options : dict, optional
        Extra IPOPT options (e.g. ``max_iter``, ``max_cpu_time``).

    Returns
    -------
    PositionResult
        The best result over the starts (kernel-feasible first, then lowest objective).

    Raises
    ------
    ValueError
        For malformed input, or when a mode of the model with the mounted body clamped lies
        at or below ω_max (the frequency limit cannot be condensed onto that body).
    """
    from ..symbolic import SymbolicMounts

    clock = time.perf_counter()
    free = tuple(int(s) for s in free)
    symbolic = SymbolicMounts(model, free)
    stiffness, damping = _checked_values(stiffness, damping, len(free))
    centre, half = _regions(regions, symbolic.positions0)
    ranges = _load_ranges(load_ranges, len(free))
    lo_hz, hi_hz = _checked_speeds(speeds_hz, omega_max)
    setup = _Setup(
        model=model,
        free=free,
        symbolic=symbolic,
        stiffness=stiffness,
        damping=damping,
        loads=_as_loads(model, excitations),
        centre=centre,
        half=half,
        ranges=ranges,
        speeds_hz=(lo_hz, hi_hz),
        omega_max=omega_max,
        max_static_deflection=max_static_deflection,
        limits=(max_tilt, tuple(tilt_rows), max_ratio),
        starts=max(starts, 1),
        ipopt_options=ipopt_options,
    )
    candidates = _start_points(setup, start, seed)
    setup.scale_objective(candidates[0])
    coarse_grid = np.linspace(lo_hz, hi_hz, grid_points)
    coarse = setup.program(coarse_grid)  # shared by every start
    runs = [_run_start(setup, candidate, coarse_grid, coarse, refine) for candidate in candidates]
    return _best_result(runs, setup, time.perf_counter() - clock)


def _checked_values(stiffness, damping, m: int) -> tuple[np.ndarray, np.ndarray]:
    """The free mounts' local stiffness and damping, (m, 3) each, finite and ≥ 0."""
    values = tuple(np.asarray(v, dtype=float) for v in (stiffness, damping))
    for name, value in zip(("stiffness", "damping"), values, strict=True):
        if value.shape != (m, 3) or not np.all(np.isfinite(value)) or np.any(value < 0.0):
            raise ValueError(f"{name} must be finite, non-negative, shape ({m}, 3)")
    return values


def _checked_speeds(speeds_hz, omega_max: float) -> tuple[float, float]:
    lo_hz, hi_hz = (float(v) for v in speeds_hz)
    if not 0.0 < lo_hz < hi_hz:
        raise ValueError(f"speeds_hz must satisfy 0 < lo < hi, got {speeds_hz}")
    if not omega_max > 0.0:
        raise ValueError("omega_max must be positive")
    return lo_hz, hi_hz


def _load_ranges(load_ranges, m: int) -> np.ndarray:
    """Per free mount (lo, hi) [N], ±inf where none is given, (m, 2)."""
    ranges = np.full((m, 2), np.nan)
    if load_ranges is not None:
        if len(load_ranges) != m:
            raise ValueError("load_ranges must have one entry per free mount")
        for j, entry in enumerate(load_ranges):
            if entry is not None:
                ranges[j] = entry
    return np.where(np.isnan(ranges), [-np.inf, np.inf], ranges)


@dataclass
class _Setup:
    """Everything the starts of one :func:`optimise_positions` call share."""

    model: Model
    free: tuple[int, ...]
    symbolic: Any
    stiffness: np.ndarray
    damping: np.ndarray
    loads: list
    centre: np.ndarray
    half: np.ndarray
    ranges: np.ndarray
    speeds_hz: tuple[float, float]
    omega_max: float
    max_static_deflection: float | None
    limits: tuple  # (max_tilt, tilt_rows, max_ratio)
    starts: int
    ipopt_options: dict | None
    objective_scale: float = 1.0
    method: str = "ldl"
    order: tuple[int, ...] | None = None
    solver_time: float = 0.0
    iterations: int = 0

    @property
    def objective_speeds(self) -> np.ndarray:
        return np.linspace(*self.speeds_hz, OBJECTIVE_POINTS)

    @property
    def suspension(self) -> int | None:
        """Modes the frequency limit holds for when condensed onto one body, else None."""
        symbolic = self.symbolic
        if symbolic.condensed and len(symbolic.design_bodies) == 1:
            return len(symbolic.design_coordinates)
        return None

    def trial(self, positions: np.ndarray) -> Model:
        return design_model(self.model, self.free, positions, self.stiffness, self.damping)

    def evaluate(self, positions: np.ndarray) -> tuple[Model, float]:
        """The design at ``positions`` and its T on the 101 speeds (numpy kernel)."""
        trial = self.trial(positions)
        return trial, float(floor_force_curves(trial, self.loads, self.objective_speeds).max())

    def scale_objective(self, first: np.ndarray) -> None:
        """τ's scale from the first start, the symbolic solve the damping allows, and its
        pivot order (the model's design at the running range's low end, first excitation)."""
        _, value = self.evaluate(first)
        self.objective_scale = max(value, 1e-12)
        from .joint import solve_method

        self.method = solve_method(self.trial(first))
        if self.method == "ldl":
            q, amplitude = self.loads[0]
            low = self.symbolic.floor_force_data(q, amplitude, [2.0 * np.pi * self.speeds_hz[0]])
            self.order = self.symbolic.pivot_order(low[:, 0])

    def program(self, grid_hz: np.ndarray):
        """The epigraph NLP on a speed grid: :class:`mountopt.symbolic.running.RunningProgram`
        with the excitations' ``"norm"`` columns at the grid's speeds and no tilt group."""
        from ..symbolic.running import ForceColumns, RunningProgram

        omega = 2.0 * np.pi * np.atleast_1d(np.asarray(grid_hz, dtype=float))
        data = np.hstack([self.symbolic.floor_force_data(q, a, omega) for q, a in self.loads])
        columns = ForceColumns(data, "norm")
        max_tilt, tilt_rows, max_ratio = self.limits
        return RunningProgram(
            self.symbolic,
            self.centre,
            self.half,
            (),
            np.zeros((0, 2)),
            self.stiffness,
            self.damping,
            columns,
            self.objective_scale,
            self.omega_max,
            ratio_limit=None
            if max_ratio is None
            else (columns, max_ratio * (1.0 - CHECK_TOLERANCE)),
            load_ranges=self.ranges,
            max_static_deflection=self.max_static_deflection,
            tilt_limit=None if max_tilt is None else (max_tilt, tilt_rows),
            method=self.method,
            order=self.order,
            options={"tol": IPOPT_TOL, **(self.ipopt_options or {})},
            # An expanded (SX) NLP costs ~0.25 s more to build and solves ~5× faster
            # (measured on the 6-DOF test problems): worth it when several starts reuse it.
            casadi_options={"expand": True} if self.starts > 1 else None,
        )

    def solve(self, nlp, x0):
        outcome = nlp.solve(x0)
        self.iterations += outcome.iterations
        self.solver_time += outcome.time_s
        return outcome


def _start_points(setup: _Setup, start: np.ndarray | None, seed: int) -> list[np.ndarray]:
    """The first start (given, clipped into the regions, or the default) and random ones."""
    centre, half, m = setup.centre, setup.half, len(setup.free)
    first = (
        _default_start(setup.symbolic.positions0, centre, half)
        if start is None
        else np.clip(np.asarray(start, dtype=float).reshape(m, 3), centre - half, centre + half)
    )
    rng = np.random.default_rng(seed)
    return [first] + [
        centre + half * rng.uniform(-1.0, 1.0, size=(m, 3)) for _ in range(setup.starts - 1)
    ]


def _refine(setup: _Setup, outcome, grid: np.ndarray, refine: bool):
    """Add the 101-point peaks above the grid maximum and re-solve warm, until they agree.

    Returns (outcome, grid, refined, rounds, notes).
    """
    if not refine:
        return outcome, grid, True, 0, []
    speeds = setup.objective_speeds
    for rounds in range(MAX_REFINE_ROUNDS + 1):
        trial = setup.trial(outcome.positions)
        on_101 = floor_force_curves(trial, setup.loads, speeds)
        on_grid = floor_force_curves(trial, setup.loads, grid).max()
        excess = on_101.max() / on_grid - 1.0
        if excess < CHECK_TOLERANCE:
            return outcome, grid, True, rounds, []
        if rounds == MAX_REFINE_ROUNDS:
            break
        grid = _add_peaks(grid, speeds, on_101, on_grid)
        nlp = setup.program(grid)
        x0 = outcome.x.copy()  # (z, τ, L): no angle
        x0[nlp.n_z] = nlp.value(x0[: nlp.n_z], np.zeros(0)) / setup.objective_scale
        outcome = setup.solve(nlp, x0)  # warm: the previous solution, τ feasible on the grid
    note = (
        f"refinement stopped after {MAX_REFINE_ROUNDS} rounds: the 101-point maximum exceeds "
        f"the grid maximum by {excess:.3g} (relative)"
    )
    return outcome, grid, False, MAX_REFINE_ROUNDS, [note]


def _run_start(setup: _Setup, candidate: np.ndarray, grid: np.ndarray, nlp, refine: bool):
    """One start: solve, refine the grid, re-check with the kernel, classify."""
    outcome = setup.solve(nlp, nlp.initial_point(candidate))
    outcome, grid, refined, rounds, notes = _refine(setup, outcome, grid, refine)
    trial, objective = setup.evaluate(outcome.positions)
    max_tilt, tilt_rows, max_ratio = setup.limits
    check = _kernel_check(
        trial,
        setup.free,
        setup.suspension,
        setup.omega_max,
        setup.ranges,
        setup.max_static_deflection,
        outcome.positions,
        setup.centre,
        setup.half,
        limits=(max_tilt, tilt_rows, max_ratio, objective),
    )
    passed = check.violation <= CHECK_TOLERANCE
    status = _status(outcome.status, passed, refined)
    message = f"IPOPT: {outcome.status}"
    if rounds:
        message += f"; {rounds} refinement round(s)"
    if notes:
        message += "; " + "; ".join(notes)
    message += "; kernel check: " + ("passed" if passed else check.detail)
    return outcome, objective, status, message, check, grid


def _status(ipopt_status: str, passed: bool, refined: bool) -> Status:
    """optimal: converged, refined and kernel-checked; feasible: kernel-checked only."""
    if ipopt_status == "Solve_Succeeded" and passed and refined:
        return "optimal"
    if passed:
        return "feasible"
    return "infeasible" if ipopt_status == "Infeasible_Problem_Detected" else "failed"


def _best_result(runs: list, setup: _Setup, elapsed: float) -> PositionResult:
    """The best start: kernel-feasible first by objective, else the smallest violation."""
    rank = {"optimal": 0, "feasible": 0, "infeasible": 1, "failed": 1}
    outcome, objective, status, message, check, grid = min(
        runs, key=lambda r: (rank[r[2]], r[1] if rank[r[2]] == 0 else r[4].violation)
    )
    return PositionResult(
        positions=outcome.positions,
        objective=objective,
        status=status,
        solver_message=message,
        iterations=setup.iterations,
        max_violation=check.violation,
        grid_hz=np.sort(grid),
        time_s=elapsed,
        solver_time_s=setup.solver_time,
        frequency_hz=check.frequency_hz,
        load=check.load,
        active_bounds=_active_bounds(outcome.positions, setup.centre, setup.half),
    )


def _active_bounds(positions: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    offset = positions - centre
    moving = half > 0.0
    tolerance = CHECK_TOLERANCE * half
    active = np.zeros(positions.shape, dtype=int)
    active[moving & (offset <= -half + tolerance)] = -1
    active[moving & (offset >= half - tolerance)] = 1
    return active


def _add_peaks(
    grid: np.ndarray, speeds: np.ndarray, curves: np.ndarray, grid_max: float
) -> np.ndarray:
    """Add the speeds of the local maxima of each curve that exceed the grid maximum."""
    added = []
    threshold = grid_max * (1.0 + CHECK_TOLERANCE)
    for curve in curves:
        padded = np.concatenate([[-np.inf], curve, [-np.inf]])
        peaks = np.flatnonzero((curve >= padded[:-2]) & (curve >= padded[2:]) & (curve > threshold))
        added.extend(speeds[peaks])
    new = [s for s in added if not np.any(np.isclose(grid, s, rtol=0.0, atol=1e-9))]
    return np.concatenate([grid, np.unique(new)]) if new else grid
