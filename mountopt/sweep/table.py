"""Rows of a sweep: one per design, computed a chunk at a time (no Python loop per design).

A design is one assignment of a candidate type to every mount group of the design space;
its id is its flat index in C order over the group sizes (``numpy.unravel_index``), so the
ids 0 … N−1 name every design exactly once and any chunk [a, b) can be evaluated anywhere.

Columns, in order (DESIGN §5 first):

- ``design`` (int64): the flat index;
- one column per mount with a free type (more than one candidate), named by the mount,
  holding the type name (mirror-paired mounts each get their column);
- ``feasible`` (bool): every constraint of ``solve`` met — isolation window, load ratings,
  ``max_static_deflection``, ``max_tilt`` and, where the responses were computed, the
  response bounds ``max_transmissibility`` / ``max_displacement``;
- ``objective`` (float): the value of ``[design].objective`` as ``solve`` reports it
  (transmissibility [-], displacement [m], cost, floor transmissibility [-], floor motion
  [m]: minimised; decoupling [-]: maximised);
- ``isolation_ratio`` [-]: speed_range[0] / highest natural frequency below it;
- ``transmissibility`` [-]: the DESIGN §5 floor-force ratio over the running speeds;
- ``displacement_m`` [m] (only with ``design.point``), ``cost`` (only where prices exist),
  ``floor_transmissibility`` [-] and ``floor_motion_m`` [m] (only with floor excitations and
  ``design.point``), ``decoupling`` [-] (only with ``min_decoupling`` or that objective);
- ``f1_hz`` … ``fK_hz`` [Hz]: the K lowest undamped natural frequencies (all n of the model
  unless ``modes`` is given; for one rigid body the six suspension modes);
- ``load_<mount>_n`` [N]: static load on each mount's load axis, compression positive;
- ``load_margin_<mount>_n`` [N]: distance to the nearer end of the type's load rating,
  positive inside (nan without a rating);
- ``deflection_max_m`` [m]: the largest static compression; ``tilt_rad`` [rad];
- ``isolation_ok``, ``load_ok``, ``deflection_ok``, ``tilt_ok``, ``response_ok`` (bool; True
  where the responses were not computed), ``decoupling_ok`` (with ``min_decoupling``).
"""

from __future__ import annotations

import hashlib
import json
import threading
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..batch import BatchEvaluator, per_mount
from ..model import InputError
from ..model.edit import label_of
from ..optimize.space import DesignSpace, design_space

if TYPE_CHECKING:
    import pyarrow as pa

    from ..model import Problem

__all__ = [
    "RESPONSE_MODES",
    "SweepPlan",
    "default_chunk",
    "evaluate_chunk",
    "file_digests",
    "free_mounts",
    "make_plan",
    "plan_columns",
]

RESPONSE_MODES = ("all", "feasible", "none")
FORMAT_VERSION = 1
OBJECTIVE_COLUMNS = {
    "transmissibility": "transmissibility",
    "floor_force": "floor_force_n",
    "displacement": "displacement_m",
    "cost": "cost",
    "floor_transmissibility": "floor_transmissibility",
    "floor_motion": "floor_motion_m",
    "decoupling": "decoupling",
}
MAXIMISED = frozenset({"decoupling"})
_RESERVED = {
    "floor_transmissibility",
    "floor_motion_m",
    "decoupling",
    "design",
    "feasible",
    "objective",
    "isolation_ratio",
    "transmissibility",
    "floor_force_n",
    "displacement_m",
    "cost",
    "deflection_max_m",
    "tilt_rad",
    "isolation_ok",
    "load_ok",
    "deflection_ok",
    "tilt_ok",
    "response_ok",
    "decoupling_ok",
    "static_verified",
}


@dataclass(frozen=True)
class SweepPlan:
    """Everything a worker needs to evaluate any chunk of a sweep (picklable).

    Attributes
    ----------
    problem : Problem
        The problem.
    designs : int
        Designs swept: ids 0 … designs−1 (the whole space, or the first ``limit``).
    space_size : int
        Designs in the whole space.
    chunk : int
        Designs per chunk.
    responses : {"all", "feasible", "none"}
        Which designs get the frequency responses (transmissibility, displacement).
    method : {"auto", "modal", "direct"}
        How the responses are computed.
    modes : int
        Natural frequencies written per row.
    token : str
        Hash of the problem content and of every option that changes the rows.
    """

    problem: Problem
    designs: int
    space_size: int
    chunk: int
    responses: str
    method: str
    modes: int
    token: str

    @property
    def maximise(self) -> bool:
        """True when the objective is maximised (decoupling), else minimised."""
        return self.problem.design.objective in MAXIMISED

    @property
    def chunks(self) -> int:
        """Number of chunks."""
        return -(-self.designs // self.chunk)

    def bounds(self, index: int) -> tuple[int, int]:
        """Design ids [start, stop) of a chunk."""
        start = index * self.chunk
        return start, min(start + self.chunk, self.designs)


def free_mounts(space: DesignSpace) -> list[int]:
    """Indices of the mounts with more than one candidate type."""
    return [i for i, m in enumerate(space.mounts) if len(m.candidates) > 1]


def default_chunk(n_dofs: int) -> int:
    """Designs per chunk: about 10 000 at 6 coordinates, fewer for larger models [-]."""
    return int(max(200, min(10_000, round(10_000 * (6 / max(n_dofs, 1)) ** 2, -2))))


def problem_digest(problem: Problem, space: DesignSpace) -> str:
    """SHA-256 of what determines the rows: the problem's content and the candidate types.

    File names, comments and the catalogue entries' ``source`` texts do not count, so the
    same problem read from another working directory has the same digest.
    """
    data = problem.model_dump(mode="json")
    data.pop("catalogs", None)
    candidates = []
    for m in space.mounts:
        entries = []
        for c in m.candidates:
            entry = asdict(c)
            for key in ("source", "catalog_file"):
                entry.pop(key, None)
            entries.append(entry)
        candidates.append({"mount": m.name, "candidates": entries})
    # Data read from other files: the contents, not the path (issue 15, item 4: an edited
    # floor-spectrum CSV must not be resumed as the same sweep).
    spectra = {
        f.name: problem.floor_spectrum(f) for f in problem.floor_excitations if f.spectrum_file
    }
    text = json.dumps(
        {"problem": data, "candidates": candidates, "spectra": spectra},
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def file_digests(problem: Problem) -> dict[str, str | None]:
    """SHA-256 of the bytes of every file the problem reads, by the field that names it.

    The problem file itself is ``"problem"``; then ``catalogs[i]`` and
    ``floor_excitations[i].spectrum_file``. A file that cannot be read now gives None.
    """
    import os

    out: dict[str, str | None] = {}
    if problem.path is None:
        return out
    base = problem.path.parent
    named = {"problem": problem.path}
    for i, rel in enumerate(problem.catalogs):
        named[f"catalogs[{i}]"] = base / rel
    for i, floor in enumerate(problem.floor_excitations):
        if floor.spectrum_file is not None:
            named[f"floor_excitations[{i}].spectrum_file"] = base / floor.spectrum_file
    for field, path in named.items():
        try:
            out[field] = hashlib.sha256(_bounded_read(os.path.normpath(path))).hexdigest()
        except OSError:
            out[field] = None
    return out


def _bounded_read(path: str) -> bytes:
    from ..model.loading import MAX_FILE_BYTES

    with open(path, "rb") as fh:
        return fh.read(MAX_FILE_BYTES + 1)


def make_plan(
    problem: Problem,
    *,
    chunk: int | None = None,
    limit: int | None = None,
    responses: str = "all",
    method: str = "auto",
    modes: int | None = None,
) -> SweepPlan:
    """Check the options against the problem and fix the plan of a sweep.

    Raises
    ------
    InputError
        For an option that does not fit the problem (the field is the option's name).
    """
    label = label_of(problem)
    space = design_space(problem)
    n = problem_dofs(problem)
    if responses not in RESPONSE_MODES:
        raise InputError(label, "--responses", f"must be one of {', '.join(RESPONSE_MODES)}")
    if method not in ("auto", "modal", "direct"):
        raise InputError(label, "--method", "must be auto, modal or direct")
    if chunk is not None and chunk < 1:
        raise InputError(label, "--chunk", f"must be at least 1 (got {chunk})")
    if limit is not None and limit < 1:
        raise InputError(label, "--limit", f"must be at least 1 (got {limit})")
    if modes is not None and not 1 <= modes <= n:
        raise InputError(label, "--modes", f"must be between 1 and {n} (got {modes})")
    for i, m in enumerate(problem.mounts):
        if m.name in _RESERVED and len(space.mounts[i].candidates) > 1:
            raise InputError(
                label, f"mounts[{i}].name", f"{m.name!r} clashes with a column of the sweep table"
            )
    objective = problem.design.objective
    if objective == "cost":
        missing = sorted({c.name for m in space.mounts for c in m.candidates if c.price is None})
        if missing:
            raise InputError(
                label,
                "design.objective",
                f"objective 'cost' needs a price on every candidate type; missing for "
                f"{', '.join(missing)}",
            )
    if objective not in ("cost", "decoupling") and responses == "none":
        raise InputError(
            label,
            "--responses",
            f"'none' leaves the objective {objective!r} uncomputed; use all or feasible",
        )
    if objective in ("floor_transmissibility", "floor_motion") and not _has_floor(problem):
        raise InputError(
            label, "design.objective", f"objective {objective!r} needs floor_excitations and point"
        )
    designs = space.size if limit is None else min(limit, space.size)
    if designs > MAX_DESIGN_ID:
        raise InputError(
            label,
            "--limit",
            f"the sweep has {space.size:.3g} designs; a table holds at most 2^63 − 1 design ids: "
            f"sweep a part with --limit N (N ≤ {MAX_DESIGN_ID})",
        )
    chunk = default_chunk(n) if chunk is None else chunk
    chunk = max(1, min(chunk, designs))
    modes = n if modes is None else modes
    settings = {
        "format": FORMAT_VERSION,
        "designs": designs,
        "chunk": chunk,
        "responses": responses,
        "method": method,
        "modes": modes,
    }
    token = hashlib.sha256(
        (problem_digest(problem, space) + json.dumps(settings, sort_keys=True)).encode()
    ).hexdigest()
    plan = SweepPlan(problem, designs, space.size, chunk, responses, method, modes, token)
    _check_column_names(plan, space)
    return plan


def _check_column_names(plan: SweepPlan, space: DesignSpace) -> None:
    """Refuse mount names that make two columns of the table the same (issue 15, item 6).

    A mount named ``f1_hz`` or ``load_C_n`` (beside a mount ``C``), or ``margin_A`` beside
    ``A`` (``load_margin_A_n`` twice), would silently lose a column.

    Raises
    ------
    InputError
        At ``mounts[i].name`` of the later mount involved, naming the column.
    """
    columns = _columns(plan, space)
    seen: set[str] = set()
    for column in columns:
        if column not in seen:
            seen.add(column)
            continue
        owners = [
            i
            for i, m in enumerate(plan.problem.mounts)
            if column in (m.name, f"load_{m.name}_n", f"load_margin_{m.name}_n")
        ]
        i = max(owners) if owners else 0
        raise InputError(
            label_of(plan.problem),
            f"mounts[{i}].name",
            f"{plan.problem.mounts[i].name!r} gives the sweep table two columns named "
            f"{column!r}; rename the mount",
        )


def problem_dofs(problem: Problem) -> int:
    """Number of kept coordinates of the problem's model."""
    return len(problem.bodies) * len(problem.analysis.dofs)


# -- worker side -------------------------------------------------------------------------------
_local = threading.local()


@dataclass
class _Context:
    space: DesignSpace
    evaluator: BatchEvaluator
    free: list[int]
    names: list[Any]  # per free mount: pyarrow array of candidate names


def _context(plan: SweepPlan) -> _Context:
    """The evaluator of a plan, built once per thread (the evaluator keeps per-call state)."""
    cache = getattr(_local, "cache", None)
    if cache is not None and cache[0] == plan.token:
        return cache[1]
    import pyarrow as pa

    space = design_space(plan.problem)
    evaluator = BatchEvaluator(space)
    free = free_mounts(space)
    names = [pa.array([c.name for c in space.mounts[i].candidates], pa.string()) for i in free]
    context = _Context(space, evaluator, free, names)
    _local.cache = (plan.token, context)
    return context


def plan_columns(plan: SweepPlan) -> list[str]:
    """Column names of the sweep table, in order."""
    space = design_space(plan.problem)
    return _columns(plan, space)


def _columns(plan: SweepPlan, space: DesignSpace) -> list[str]:
    design = plan.problem.design
    cols = ["design", *[space.mounts[i].name for i in free_mounts(space)]]
    cols += ["feasible", "objective", "isolation_ratio", "transmissibility"]
    if design.objective == "floor_force":
        cols.append("floor_force_n")
    if design.point is not None:
        cols.append("displacement_m")
    if _has_prices(space):
        cols.append("cost")
    if _has_floor(plan.problem):
        cols += ["floor_transmissibility", "floor_motion_m"]
    if _has_decoupling(plan.problem):
        cols.append("decoupling")
    cols += [f"f{i + 1}_hz" for i in range(plan.modes)]
    cols += [f"load_{m.name}_n" for m in space.mounts]
    cols += [f"load_margin_{m.name}_n" for m in space.mounts]
    cols += ["deflection_max_m", "tilt_rad", "isolation_ok", "load_ok", "deflection_ok"]
    cols += ["tilt_ok", "response_ok"]
    if plan.problem.design.min_decoupling is not None:
        cols.append("decoupling_ok")
    if _has_curves(space):
        cols.append("static_verified")
    return cols


def _has_floor(problem: Problem) -> bool:
    return bool(problem.floor_excitations) and problem.design.point is not None


def _has_decoupling(problem: Problem) -> bool:
    design = problem.design
    return design.min_decoupling is not None or design.objective == "decoupling"


def _has_curves(space: DesignSpace) -> bool:
    """Some candidate has a force-deflection curve: its static point is iterated, and a design
    whose point is not verified is neither feasible nor infeasible (column ``static_verified``)."""
    return any(c.force_deflection is not None for m in space.mounts for c in m.candidates)


def _has_prices(space: DesignSpace) -> bool:
    return any(c.price is not None for m in space.mounts for c in m.candidates)


def evaluate_chunk(plan: SweepPlan, index: int) -> pa.Table:
    """Rows of one chunk of a sweep, as an Arrow table (see the module docstring).

    Parameters
    ----------
    plan : SweepPlan
        The sweep.
    index : int
        Chunk number, 0 … plan.chunks − 1.

    Returns
    -------
    pyarrow.Table
        One row per design of the chunk, ordered by design id.
    """
    from threadpoolctl import threadpool_limits

    # Parallelism comes from processes: BLAS threads only contend on these small matrices
    # (measured: the nonlinear static iteration of the compressor skid runs 3× faster).
    with threadpool_limits(limits=1, user_api="blas"):
        return _evaluate_chunk(plan, index)


MAX_DESIGN_ID = 2**63 - 1
"""Largest design id a table holds (int64); a larger space is swept in parts with --limit."""


def design_groups(ids: np.ndarray, sizes: tuple[int, ...]) -> np.ndarray:
    """Per design id, the candidate index of each group: C-order unravel, any space size.

    ``numpy.unravel_index`` refuses spaces beyond 2⁶³ designs (its dims product overflows);
    here the strides are Python integers and a stride beyond the largest id gives index 0,
    so the first ids of a 10²⁴-design space unravel exactly.

    Parameters
    ----------
    ids : numpy.ndarray
        Design ids, int64, each below the product of ``sizes``.
    sizes : tuple of int
        Candidates per group.

    Returns
    -------
    numpy.ndarray
        Shape (len(ids), len(sizes)), int64.
    """
    ids = np.asarray(ids, dtype=np.int64)
    out = np.zeros((len(ids), len(sizes)), dtype=np.int64)
    top = int(ids.max()) if len(ids) else 0
    stride = 1
    for k in range(len(sizes) - 1, -1, -1):
        if stride <= top:
            out[:, k] = (ids // stride) % sizes[k]
        stride *= int(sizes[k])
    return out


def _evaluate_chunk(plan: SweepPlan, index: int) -> pa.Table:
    import pyarrow as pa

    ctx = _context(plan)
    space, evaluator = ctx.space, ctx.evaluator
    start, stop = plan.bounds(index)
    ids = np.arange(start, stop, dtype=np.int64)
    groups = design_groups(ids, space.group_sizes)
    screen = evaluator.screen(groups)
    choice = screen.choice
    design = plan.problem.design
    count = len(ids)
    force = np.full(count, np.nan)
    disp = np.full(count, np.nan)
    if plan.responses != "none":
        need = np.ones(count, bool) if plan.responses == "all" else screen.feasible
        if need.any():
            force[need], disp[need] = evaluator.responses(
                screen=screen.take(need), method=plan.method
            )
    floor_force = np.full(count, np.nan)
    if design.objective == "floor_force" and plan.responses != "none":
        need = np.ones(count, bool) if plan.responses == "all" else screen.feasible
        if need.any():
            floor_force[need] = evaluator.floor_force(screen=screen.take(need))
    floor_ratio = np.full(count, np.nan)
    floor_motion = np.full(count, np.nan)
    has_floor = _has_floor(plan.problem)
    if has_floor and plan.responses != "none":
        need = np.ones(count, bool) if plan.responses == "all" else screen.feasible
        if need.any():
            floor_ratio[need], floor_motion[need] = evaluator.floor_responses(
                screen=screen.take(need)
            )
    response_ok = np.ones(count, dtype=bool)
    if plan.responses != "none":
        if design.max_transmissibility is not None:
            response_ok &= ~(force > design.max_transmissibility)
        if design.max_displacement is not None:
            response_ok &= ~(disp > design.max_displacement)
        if design.max_floor_motion is not None and has_floor:
            response_ok &= ~(floor_motion > design.max_floor_motion)
    feasible = screen.feasible & response_ok
    prices = per_mount(evaluator.candidates.price, choice)
    cost = prices.sum(axis=1)
    decoupling = screen.decoupling if screen.decoupling is not None else np.full(count, np.nan)
    objective = {
        "transmissibility": force,
        "floor_force": floor_force,
        "displacement": disp,
        "cost": cost,
        "floor_transmissibility": floor_ratio,
        "floor_motion": floor_motion,
        "decoupling": decoupling,
    }[design.objective]
    columns: dict[str, Any] = {"design": ids}
    for i, names in zip(ctx.free, ctx.names, strict=True):
        codes = pa.array(choice[:, i].astype(np.int32))
        columns[space.mounts[i].name] = pa.DictionaryArray.from_arrays(codes, names)
    columns["feasible"] = feasible
    columns["objective"] = objective
    columns["isolation_ratio"] = screen.isolation_ratio
    columns["transmissibility"] = force
    if design.objective == "floor_force":
        columns["floor_force_n"] = floor_force
    if design.point is not None:
        columns["displacement_m"] = disp
    if _has_prices(space):
        columns["cost"] = cost
    if has_floor:
        columns["floor_transmissibility"] = floor_ratio
        columns["floor_motion_m"] = floor_motion
    if _has_decoupling(plan.problem):
        columns["decoupling"] = decoupling
    for i in range(plan.modes):
        columns[f"f{i + 1}_hz"] = screen.frequency_hz[:, i]
    limits = per_mount(evaluator.candidates.load_range, choice)
    margin = np.minimum(screen.load - limits[..., 0], limits[..., 1] - screen.load)
    margin = np.where(np.isfinite(margin), margin, np.nan)
    for s, m in enumerate(space.mounts):
        columns[f"load_{m.name}_n"] = screen.load[:, s]
    for s, m in enumerate(space.mounts):
        columns[f"load_margin_{m.name}_n"] = margin[:, s]
    columns["deflection_max_m"] = screen.compression.max(axis=1)
    columns["tilt_rad"] = screen.tilt_rad
    columns["isolation_ok"] = screen.isolation_ok
    columns["load_ok"] = screen.load_ok
    columns["deflection_ok"] = screen.deflection_ok
    columns["tilt_ok"] = screen.tilt_ok
    columns["response_ok"] = response_ok
    if design.min_decoupling is not None:
        columns["decoupling_ok"] = screen.decoupling_ok
    if _has_curves(ctx.space):
        unjudged = np.zeros(count, bool) if screen.unjudged is None else screen.unjudged
        columns["static_verified"] = ~unjudged  # False: feasible is False, not a verdict
    return pa.table(
        {
            k: (v if isinstance(v, pa.Array) else pa.array(np.ascontiguousarray(v)))
            for k, v in columns.items()
        }
    )
