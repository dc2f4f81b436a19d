"""The continuous step under the running cases: positions and tilt angles by one IPOPT program.

For the types of a design (fixed), :func:`optimise_jointly` moves the mounts with a region and
turns the tilt groups with a continuous range, together, to minimise the ``transmissibility``
(largest |Σ_s f_s| / A over forces and unbalances) or the ``floor_force`` (largest peak total
floor force [N]) over **every** running case (:func:`mountopt.analysis.speed.running_cases`:
each operation × order × excitation on its 101 speeds, unbalances as complex loads, amplitudes
at speed). The program is :class:`mountopt.symbolic.running.RunningProgram`; its constraints:

- every suspension mode ≤ ω_max = 2π · (lowest forcing frequency of every range and order) /
  isolation ratio, so every mode lies below every isolation window. This is *sufficient* for
  the isolation rule, not necessary: a mode between two windows is allowed by the rule but not
  by this program (said in the answer's message);
- each mount's static load on its tilted load axis inside its type's range, the static
  deflection and tilt limits, and ``max_transmissibility`` on every force and unbalance case.

``max_displacement``, ``max_floor_motion`` and ``min_decoupling`` are not in the program; the
caller re-checks every answer with the numpy kernel (a failing answer is never returned). The
answer is a **local** optimum (the problem is not convex): its callers start it from the best
points of a scan and say so.

Not served (returns None, the caller keeps its own answer): other objectives, force–deflection
curves or frequency tables (stiffness depending on the load or the frequency), models whose
frequency limit cannot be condensed (:meth:`SymbolicMounts.frequency_slack` refuses).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..analysis.speed import running_cases
from ..dynamics import assemble, tilt_rows

__all__ = [
    "JOINT_OBJECTIVES",
    "JointAnswer",
    "optimise_jointly",
    "region_runner",
    "running_columns",
    "solve_method",
]

#: Objectives the joint program models, and the kind of their floor-force columns.
JOINT_OBJECTIVES = {"transmissibility": "norm", "floor_force": "peak"}
#: IPOPT limits per run (a converging run takes 10–40 iterations on the test problems).
IPOPT_OPTIONS = {"max_iter": 200, "max_cpu_time": 20.0}
#: IPOPT meets constraints to ~1e-8 relative: the limits are aimed this far inside.
INSIDE = 1e-6


@dataclass(frozen=True)
class JointAnswer:
    """What the joint program returned (not yet re-checked by the kernel).

    Attributes
    ----------
    angles : dict
        Mount name → absolute tilt angle [rad], for the members of the optimised groups.
    positions : dict
        Mount name → position (3,) [m], for the mounts with a region.
    value : float
        The objective on the program's 101-speed columns (CasADi model).
    status : str
        IPOPT's return status.
    success : bool
        IPOPT converged.
    iterations : int
        IPOPT iterations.
    """

    angles: dict[str, float]
    positions: dict[str, np.ndarray]
    value: float
    status: str
    success: bool
    iterations: int


def running_columns(mounts, study, kind: str):
    """The floor-force columns of every running case for the ``norm`` or ``peak`` objective.

    ``norm``: forces and unbalances (torques have no force ratio), per unit amplitude, at the
    speeds with a defined, positive amplitude (as :func:`mountopt.analysis.speed.case_figures`
    reads T). ``peak``: every case, the unit load times the amplitude at the speed (the
    absolute floor force), at the speeds with a finite amplitude.

    Returns
    -------
    ForceColumns or None
        None when no case contributes.
    """
    from ..symbolic.running import ForceColumns

    blocks = []
    for case in running_cases(study):
        if kind == "norm" and case.excitation.is_moment:
            continue
        amplitude = case.amplitude
        defined = np.isfinite(amplitude) & ((amplitude > 0) if kind == "norm" else True)
        if not defined.any():
            continue
        scale = np.ones(int(defined.sum())) if kind == "norm" else amplitude[defined]
        load = case.excitation.unit_load(mounts.model)
        blocks.append(mounts.floor_force_data(load, 1.0, case.omega[defined], scale))
    if not blocks:
        return None
    return ForceColumns(np.hstack(blocks), kind)


def optimise_jointly(
    problem,
    study,
    objective: str,
    groups: Sequence[tuple[Sequence[str], tuple[float, float]]],
    options: dict | None = None,
) -> JointAnswer | None:
    """Positions and tilt angles together for the study's (fixed) types (module notes).

    Parameters
    ----------
    problem : Problem
        The problem at the reference angles: each group member's ``tilt.angle`` is the start,
        and its ``region`` (if any) the box it may move in.
    study : Study
        The design at those angles, its types and starting positions.
    objective : str
        ``transmissibility`` or ``floor_force``.
    groups : sequence of (names, (min, max))
        Tilt groups whose angle is free: member mount names and the absolute range [rad].
    options : dict, optional
        Extra IPOPT options.

    Returns
    -------
    JointAnswer or None
        None when the program does not serve this study (module notes).
    """
    from ..symbolic import SymbolicMounts
    from ..symbolic.running import RunningProgram

    kind = JOINT_OBJECTIVES.get(objective)
    if kind is None or study.curves or study.tables or not study.forcing_ranges:
        return None
    free = _FreeSet.of(problem, study, groups)
    if free is None:
        return None
    model = study.model
    try:
        mounts = SymbolicMounts(model, free.elements, free.axes if free.members else None)
        columns = running_columns(mounts, study, kind)
        if columns is None:
            return None
        program = RunningProgram(
            mounts,
            free.centre,
            free.half,
            free.members,
            free.bounds,
            mounts.stiffness0,
            mounts.damping0,
            columns,
            None,
            _omega_max(study),
            ratio_limit=_ratio_limit(mounts, study, columns),
            load_ranges=_load_ranges(study, free.indices),
            max_static_deflection=_limit(study, "max_static_deflection"),
            tilt_limit=_tilt_limit(model, study, free.elements),
            method=solve_method(model),
            options={**IPOPT_OPTIONS, **(options or {})},
        )
    except ValueError:  # a frequency limit that cannot be condensed, a singular model
        return None
    start = np.zeros(len(free.members))
    try:
        outcome = program.solve(program.initial_point(mounts.positions0, start))
    except RuntimeError:  # CasADi's evaluation error (a non-finite value at some trial point)
        return None
    return free.answer(outcome)


def _omega_max(study) -> float:
    """2π · the lowest forcing frequency of every range and order / ratio, aimed inside."""
    lowest = min(r.frequency_range_hz[0] for r in study.forcing_ranges)
    return 2 * math.pi * lowest / study.isolation_ratio * (1 - INSIDE)


def _limit(study, name: str) -> float | None:
    design = study.design
    value = None if design is None else getattr(design, name)
    return None if value is None else value * (1 - INSIDE)


def _ratio_limit(mounts, study, columns):
    """(norm columns, max_transmissibility aimed inside) when the problem limits T."""
    limit = _limit(study, "max_transmissibility")
    if limit is None:
        return None
    norm = columns if columns.kind == "norm" else running_columns(mounts, study, "norm")
    return None if norm is None else (norm, limit)


def solve_method(model) -> str:
    """LDLᵀ without pivoting when the damping is definite (backward stable), else dense QR."""
    matrices = assemble(model)
    eigen = np.linalg.eigvalsh(matrices.damping + matrices.hysteretic)
    definite = eigen[0] > 1e-9 * max(eigen[-1], 0.0) and eigen[-1] > 0.0
    return "ldl" if definite else "qr"


def _load_ranges(study, indices: Sequence[int]) -> np.ndarray:
    """Per free mount its type's load range aimed a hair inside, ±inf without one, (m, 2)."""
    out = np.tile([-np.inf, np.inf], (len(indices), 1))
    for row, i in enumerate(indices):
        rng = study.mounts[i].load_range
        if rng is not None:
            width = rng[1] - rng[0]
            out[row] = (rng[0] + INSIDE * width, rng[1] - INSIDE * width)
    return out


def _tilt_limit(model, study, elements: Sequence[int]):
    """(max_tilt aimed inside, per carrying body its horizontal-rotation rows) or None."""
    limit = _limit(study, "max_tilt")
    if limit is None:
        return None
    return limit, tilt_rows(model, elements)


@dataclass(frozen=True)
class _FreeSet:
    """The mounts the program turns or moves, and how its variables map onto them."""

    names: tuple[str, ...]
    indices: tuple[int, ...]  # into study.mounts
    elements: tuple[int, ...]  # into model.elements
    axes: tuple[np.ndarray | None, ...]
    members: tuple[tuple[int, ...], ...]  # per group, indices into the free mounts
    reference: np.ndarray  # per group, its angle in the model [rad]
    bounds: np.ndarray  # per group (lo, hi) relative to the reference [rad]
    centre: np.ndarray
    half: np.ndarray
    regions: tuple[tuple[np.ndarray, np.ndarray] | None, ...]

    @classmethod
    def of(cls, problem, study, groups) -> _FreeSet | None:
        in_group = {name: g for g, (names, _) in enumerate(groups) for name in names}
        specs = [m for m in problem.mounts if m.name in in_group or m.region is not None]
        if not specs:
            return None
        mount_rows = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        order = [m.name for m in problem.mounts]
        indices = tuple(order.index(m.name) for m in specs)
        elements = tuple(mount_rows[i] for i in indices)
        positions = np.array([study.model.elements[s].position for s in elements])
        boxes = [
            None
            if m.region is None
            else (np.asarray(m.region.min, dtype=float), np.asarray(m.region.max, dtype=float))
            for m in specs
        ]
        centre = np.array(
            [p if b is None else 0.5 * (b[0] + b[1]) for p, b in zip(positions, boxes, strict=True)]
        )
        half = np.array([np.zeros(3) if b is None else 0.5 * (b[1] - b[0]) for b in boxes])
        members = tuple(
            tuple(j for j, m in enumerate(specs) if in_group.get(m.name) == g)
            for g in range(len(groups))
        )
        reference = np.array([specs[group[0]].tilt.design_angle for group in members])
        bounds = np.array(
            [(lo - a, hi - a) for (_, (lo, hi)), a in zip(groups, reference, strict=True)]
        )
        axes = tuple(
            np.asarray(m.tilt.axis, dtype=float) if m.name in in_group else None for m in specs
        )
        return cls(
            tuple(m.name for m in specs),
            indices,
            elements,
            axes,
            members,
            reference,
            bounds.reshape(-1, 2),
            centre,
            half,
            tuple(boxes),
        )

    def answer(self, outcome) -> JointAnswer:
        """Absolute angles per member and positions (clipped into the regions) per mover."""
        angles = {
            self.names[j]: float(self.reference[g] + outcome.angles[g])
            for g, group in enumerate(self.members)
            for j in group
        }
        positions = {
            name: np.clip(outcome.positions[j], box[0], box[1])
            for j, (name, box) in enumerate(zip(self.names, self.regions, strict=True))
            if box is not None
        }
        return JointAnswer(
            angles, positions, outcome.value, outcome.status, outcome.success, outcome.iterations
        )


def region_runner(space, evaluator, objective: str):
    """The position step of :func:`mountopt.optimize.regions.search_regions` under the
    running cases: a function (choice, start positions) → (positions, status) or None.

    For one type assignment, the mounts with a region move by :func:`optimise_jointly` (no
    tilt group: the angles are those of the problem). ``cost`` does not depend on positions:
    the program then minimises the floor force, a feasibility search whose every verified
    answer has the assignment's cost. Status ``optimal`` means IPOPT converged (a local
    optimum); the caller re-checks every answer with the kernel.

    Returns
    -------
    callable or None
        None when the program does not serve the problem (module notes).
    """
    study = evaluator.study
    target = "floor_force" if objective == "cost" else objective
    if target not in JOINT_OBJECTIVES or not study.forcing_ranges:
        return None
    problem = space.problem

    def run(choice: np.ndarray, start: dict) -> tuple[dict, str] | None:
        from ..analysis import build_study

        types = space.types_of(choice)
        positions = {m.name: np.asarray(start.get(m.name, m.at), dtype=float) for m in space.mounts}
        placed = build_study(problem, types=types, positions=positions)
        answer = optimise_jointly(problem, placed, target, ())
        if answer is None:
            return None
        moved = {m.name: answer.positions.get(m.name, positions[m.name]) for m in space.mounts}
        return moved, "optimal" if answer.success else "feasible"

    return run
