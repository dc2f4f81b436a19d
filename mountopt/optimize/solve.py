"""`mountopt solve`: choose each mount's catalogue type (and position, where a region is
given), subject to the isolation rule, load ratings and static limits; re-check with the
numpy kernel before reporting.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis import analyze_study, build_study
from ..analysis.results import AnalysisResult, IsolationResult, ModeResult, to_jsonable
from .diagnose import Infeasibility, explain
from .discrete import DiscreteResult, search_types
from .evaluate import LayoutEvaluator
from .robust import feasible_share, robust_assumptions, robust_margins, static_over_box
from .space import DesignSpace, design_space
from .symmetry import MIRROR_TOLERANCE, mirror_mismatch

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["STATUSES", "Infeasibility", "SolveResult", "assume", "solve"]

EXPLAIN_LIMIT = 200_000  # screen every design of an infeasible space up to this size
REGION_LIMIT = 200_000  # with regions, positions are searched for spaces up to this size

#: DESIGN §8: what each status proves.
STATUSES = {
    "optimal": "proven optimal: the search was exhaustive or cut only by sound bounds (with "
    "regions: every remaining assignment's positions searched, the chosen ones a local "
    "optimum, said so in the message)",
    "feasible": "a design verified by the numpy kernel; optimality not proven (time limit, "
    "sampled robustness, positions not searched for every assignment)",
    "infeasible": "proven that no design meets the constraints (with regions: by a bound valid "
    "at every position, unless search.proven is false); infeasibility names the constraint "
    "and the best value reachable",
    "time_limit": "the time limit was reached before any design was found; nothing proven",
}
#: What every status rests on beyond proof is listed in ``search["assumed"]`` (:func:`assume`).


def assume(stats: dict[str, Any], text: str) -> None:
    """Record in ``search["assumed"]`` what a status rests on beyond proof (DESIGN §8: a
    status holds for every case, or the output says what was assumed), once each."""
    assumed = stats.setdefault("assumed", [])
    if text not in assumed:
        assumed.append(text)


@dataclass(frozen=True)
class MountDesign:
    """The chosen design of one mount."""

    name: str
    type: str
    at: tuple[float, float, float]
    static_load_n: float
    load_range_n: tuple[float, float] | None
    tilt_rad: float | None = None


@dataclass(frozen=True)
class SolveResult:
    """Result of ``mountopt solve`` (DESIGN §5; serialises to its JSON).

    Attributes
    ----------
    status : str
        One of :data:`STATUSES` (DESIGN §8): ``optimal`` (proven; with regions the positions
        locally optimal, said so), ``feasible`` (a design verified by the numpy kernel,
        optimality not proven), ``infeasible`` (proven that no design meets the constraints)
        or ``time_limit`` (the limit was reached before any design was found; nothing
        proven). A design that fails the kernel's re-check is never returned.
    objective : float or None
        Objective of the chosen design.
    objective_name : str
        ``transmissibility`` or ``cost``.
    objective_as_written : float or None
        Objective of the design as written in the file (None when it is infeasible to
        evaluate).
    as_written_feasible : bool
        Whether the design as written meets the constraints.
    mounts : tuple of MountDesign
        Per mount: type, position, static load.
    modes : tuple of ModeResult
        Undamped modes of the chosen design (numpy kernel).
    isolation : IsolationResult
        Isolation verdict of the chosen design.
    margins : dict
        Constraint margins of the chosen design (positive = satisfied).
    search : dict
        Search statistics: designs in the space, evaluated, pruned, symmetric images skipped,
        feasible, seconds (wall time; not in the JSON).
    infeasibility : Infeasibility or None
        For an infeasible problem.
    message : str
        One-line summary.
    """

    status: str
    objective: float | None
    objective_name: str
    objective_as_written: float | None
    as_written_feasible: bool
    mounts: tuple[MountDesign, ...]
    modes: tuple[ModeResult, ...]
    isolation: IsolationResult
    margins: dict[str, Any]
    search: dict[str, Any]
    infeasibility: Infeasibility | None
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``solve --json`` as Python objects.

        The search's wall time (``search["seconds"]``, printed by the CLI) is left out, so
        the same problem gives the same document every time, from Python and from the CLI.
        """
        document = to_jsonable(self)
        document["search"].pop("seconds", None)
        return document

    def to_json(self, indent: int | None = None) -> str:
        """The JSON document of ``solve --json``."""
        import json

        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def _repr_html_(self) -> str:
        """Status, objective and the chosen mounts as HTML, for notebooks."""
        from ..report.notebook import solve_html

        return solve_html(self)


def _margins(result: AnalysisResult, problem: Problem) -> dict[str, Any]:
    iso = result.isolation
    margins: dict[str, Any] = {}
    if iso.window_hz is not None:
        lo, hi = iso.window_hz
        below = [m.frequency_hz for m in result.modes if m.frequency_hz < lo]
        above = [m.frequency_hz for m in result.modes if m.frequency_hz > hi]
        margins["isolation_hz"] = {
            "highest_below_window": max(below) if below else None,
            "window": [lo, hi],
            "lowest_above_window": min(above) if above else None,
        }
    loads = {}
    for m in result.mounts:
        if m.load_range_n is not None:
            lo, hi = m.load_range_n
            loads[m.name] = min(m.static_load_n - lo, hi - m.static_load_n)
    margins["load_n"] = loads
    if problem.design.max_static_deflection is not None:
        margins["static_deflection_m"] = problem.design.max_static_deflection - max(
            m.static_deflection_m for m in result.mounts
        )
    if problem.design.max_tilt is not None and result.levelling.tilt_rad is not None:
        margins["tilt_rad"] = problem.design.max_tilt - result.levelling.tilt_rad
    return margins


def _checked(result: AnalysisResult, problem: Problem) -> bool:
    """The kernel's verdict on a design: all constraints met."""
    if result.isolation.ok is False:
        return False
    for m in result.mounts:
        if m.load_range_n is not None and not (
            m.load_range_n[0] <= m.static_load_n <= m.load_range_n[1]
        ):
            return False
    design = problem.design
    if design.max_static_deflection is not None and any(
        m.static_deflection_m > design.max_static_deflection for m in result.mounts
    ):
        return False
    return not (
        design.max_tilt is not None
        and result.levelling.tilt_rad is not None
        and result.levelling.tilt_rad > design.max_tilt
    )


def _as_written_objective(space: DesignSpace, objective: str) -> float | None:
    """The objective of the design as written in the file (None where it cannot be priced)."""
    from dataclasses import replace

    problem = space.problem
    written = tuple(
        replace(m, candidates=(problem.mount_properties(m.name),), region=None)
        for m in space.mounts
    )
    if objective == "cost" and any(m.candidates[0].price is None for m in written):
        return None
    single = DesignSpace(problem, written, tuple((i,) for i in range(len(written))))
    from .discrete import _objective

    values, _ = _objective(LayoutEvaluator(single), np.zeros((1, len(written)), int), objective)
    return float(1.0 - values[0]) if objective == "decoupling" else float(values[0])


@dataclass
class _Verified:
    """A design re-analysed with the numpy kernel."""

    ok: bool
    value: float
    checked: AnalysisResult
    responses: dict[str, float]
    warnings: tuple[str, ...] = ()


def _verify(space: DesignSpace, choice: np.ndarray, positions: dict | None) -> _Verified:
    """Every constraint of one design by the kernel's analysis (and the response bounds)."""
    problem = space.problem
    types = space.types_of(choice)
    checked = analyze_study(build_study(problem, types=types, positions=positions or None))
    final = LayoutEvaluator(space, positions or None)
    _, disp = final.responses(choice[None])
    floor_ratio, floor_motion = final.floor_responses(choice[None])
    design = problem.design
    warnings = ()
    if design.objective == "floor_motion" or design.max_floor_motion is not None:
        warnings = tuple(final.floor_band_warnings(choice))
    limits = [
        (design.max_transmissibility, checked.transmissibility),
        (design.max_displacement, disp[0]),
        (design.max_floor_motion, floor_motion[0]),
    ]
    ok = _checked(checked, problem) and all(
        limit is None or (value is not None and value <= limit) for limit, value in limits
    )
    if design.min_decoupling is not None:
        ok &= checked.decoupling.worst_decoupling >= design.min_decoupling
    responses = {
        "transmissibility": checked.transmissibility,
        "floor_force": checked.floor_force_n,
        "displacement": float(disp[0]),
        "floor_transmissibility": float(floor_ratio[0]),
        "floor_motion": float(floor_motion[0]),
        "decoupling": float(checked.decoupling.worst_decoupling)
        if checked.decoupling is not None
        else float("nan"),
    }
    objective = design.objective
    if objective == "cost":
        value = float(sum(t.price for t in types.values()))
    else:
        value = responses[objective]
        value = 1.0 - value if objective == "decoupling" else value
    return _Verified(bool(ok), float(value), checked, responses, warnings)


def _mirror_guard(space, evaluator, search, say) -> DiscreteResult:
    """Re-run without symmetry if the chosen design and its mirror images disagree."""
    if search.best is None or not search.orbits_skipped:
        return search
    perms = search.symmetries
    worst = max((mirror_mismatch(evaluator, search.best[None], p) for p in perms), default=0.0)
    if worst <= MIRROR_TOLERANCE:
        return search
    say(f"mirror check failed ({worst:.3g} relative): searching again without symmetry")
    return search_types(evaluator, space.problem.design.objective, use_symmetry=False)


@dataclass
class _Run:
    """What the steps of one solve share."""

    space: DesignSpace
    as_written: AnalysisResult
    stats: dict[str, Any]
    started: float
    say: Callable[[str], None]
    time_limit: float | None
    yield_samples: int
    seed: int


def _no_design(run: _Run, status: str, reason: Infeasibility) -> SolveResult:
    """A result without a design: ``infeasible`` (with its explanation) or ``time_limit``."""
    space, as_written, stats = run.space, run.as_written, run.stats
    objective = space.problem.design.objective
    stats["seconds"] = time.perf_counter() - run.started
    return SolveResult(
        status,
        None,
        objective,
        _as_written_objective(space, objective) if status == "infeasible" else None,
        _checked(as_written, space.problem),
        (),
        (),
        as_written.isolation,
        {},
        stats,
        reason if status == "infeasible" else None,
        reason.message,
    )


def _diagnosis(space, evaluator, search, objective, robust) -> Infeasibility:
    """The exact explanation of an infeasible fixed-position problem."""
    exact = space.size <= EXPLAIN_LIMIT
    diagnosis = search_types(evaluator, objective, use_bounds=not exact, diagnose=True)
    if not exact:
        diagnosis.blocking.pop("isolation", None)  # pruned designs were not all screened
    if robust:
        nominal = diagnosis if diagnosis.best is not None else None
        share = None
        if nominal is not None:
            share = feasible_share(evaluator, nominal.best, robust, 1000)["feasible_share"]
        return explain(space, evaluator, diagnosis, robust, nominal, share)
    return explain(space, evaluator, diagnosis)


def _search_fixed(
    space, evaluator, objective, robust, time_limit, say, report=None, workers=1, scheduler=None
):
    """The exact type search at fixed positions, guarded by the mirror check."""
    search = search_types(
        evaluator,
        objective,
        robust=robust,
        time_limit=time_limit,
        report=report,
        workers=workers,
        scheduler=scheduler,
    )
    if search.timed_out:
        say(
            f"time limit of {time_limit:g} s reached after {search.evaluated} designs "
            f"evaluated and {search.pruned} cut, of {space.size}"
        )
    say(
        f"type search: {search.evaluated} designs evaluated, {search.pruned} cut by bounds, "
        f"{search.orbits_skipped} mirror images skipped, {search.response_cut} cut by the "
        f"speed-subset bound, {search.feasible} feasible "
        f"({search.seconds:.2f} s)"
    )
    return _mirror_guard(space, evaluator, search, say)


def _best_verified(space, search, positions, say):
    """The best of the ranked designs that passes the kernel's re-check (None if none)."""
    for value, choice in search.ranked:
        result = _verify(space, choice, positions)
        if result.ok:
            return choice, result
        names = ", ".join(t.name for t in space.types_of(choice).values())
        say(f"kernel re-check failed for ({names}), search value {value:.4g}: next design")
    return None, None


def _other_search(problem, say, progress, robust, yield_samples, seed, time_limit):
    """The result of the searches of other freedoms (None when the type search applies):
    roll decoupling and focalisation (angles and positions by IPOPT, types as written) and
    free mount angles (an outer search around :func:`solve`)."""
    if problem.design.objective in ("focalisation", "roll_decoupling"):
        from .roll import solve_roll

        return solve_roll(problem, say)
    if any(
        m.tilt is not None and (m.tilt.min, m.tilt.angles) != (None, None) for m in problem.mounts
    ):
        from .angles import solve_over_angles

        return solve_over_angles(
            problem,
            solve,
            say,
            progress=progress,
            robust=robust,
            yield_samples=yield_samples,
            seed=seed,
            time_limit=time_limit,
        )
    return None


def solve(
    problem: Problem,
    progress: Callable[[str], None] | None = None,
    robust: float | None = None,
    yield_samples: int = 0,
    seed: int = 0,
    time_limit: float | None = None,
    report: Callable[[dict], None] | None = None,
    workers: int = 1,
    scheduler: str | object | None = None,
) -> SolveResult:
    """Optimise the design freedom declared in a problem (DESIGN §3, §5, §8).

    Parameters
    ----------
    problem : Problem
        A validated problem with ``types`` (and optionally ``region``) on its mounts.
    progress : callable, optional
        Receives one-line progress messages (the CLI prints them on stderr).
    robust : float, optional
        Enforce isolation, load and static limits for every mount stiffness within ±robust
        (each mount independently; rubber of ±5 Shore A varies by about ±15–20 %); see
        :mod:`mountopt.optimize.robust` for what is proven.
    yield_samples : int
        When > 0 (or with ``robust``: 1000 by default), estimate the share of manufactured
        mount sets within ±tolerance (uniform draws and the box's corners) that keep the
        chosen design feasible.
    seed : int
        Seed of the sampling.
    time_limit : float, optional
        Stop the search after this many seconds [s] and report the best verified design
        found so far (status ``feasible``), or status ``time_limit`` when none was found.
    report : callable, optional
        Receives the type search's state after each batch (a dict: ``done``, ``total``,
        ``evaluated``, ``cut``, ``incumbent``, ``seconds``), e.g. a progress display.
    workers : int
        Processes of the type search at fixed positions (subtrees sharing the incumbent,
        :mod:`mountopt.optimize.parallel`); the optimum and status equal those of 1 worker.
    scheduler : str or distributed.Client, optional
        Run that search on a Dask cluster (``tcp://host:port``, or ``local`` for a
        LocalCluster of ``workers`` processes; :mod:`mountopt.optimize.cluster`); the optimum
        and status again equal those of 1 worker.

    Returns
    -------
    SolveResult
        The chosen design re-analysed with the numpy kernel, or an explained infeasibility.
    """
    say = progress or (lambda message: None)
    other = _other_search(problem, say, progress, robust, yield_samples, seed, time_limit)
    if other is not None:
        return other
    started = time.perf_counter()
    space = design_space(problem)
    objective = problem.design.objective
    if objective == "cost":
        missing = sorted({c.name for m in space.mounts for c in m.candidates if c.price is None})
        if missing:
            raise ValueError(
                f"objective 'cost' needs a price on every candidate type; "
                f"missing for {', '.join(missing)}"
            )
    say(
        f"design space: {space.size} type assignments over {len(space.groups)} groups "
        f"({len(space.mounts)} mounts)"
    )
    positions = {
        m.name: np.clip(m.at, m.region[0], m.region[1])
        for m in space.mounts
        if m.region is not None
    }
    evaluator = LayoutEvaluator(space, positions or None)
    as_written = analyze_study(build_study(problem))
    stats: dict[str, Any] = {
        "designs": space.size,
        "seconds": None,
        "proven": True,
        "assumed": [],
    }
    notes: list[str] = []
    run = _Run(space, as_written, stats, started, say, time_limit, yield_samples, seed)
    if space.has_regions and not robust and space.size <= REGION_LIMIT:
        return _solve_regions(run, evaluator)
    if space.has_regions:
        why = (
            "the robust search does not move mounts"
            if robust
            else f"more than {REGION_LIMIT} assignments to search positions for"
        )
        notes.append(f"positions kept at their written values (clipped into the regions): {why}")
        stats["positions"] = "fixed at the written positions (clipped into the regions)"
        assume(
            stats,
            "positions: only the written positions (clipped into the regions) were searched, "
            f"not the regions ({why})",
        )
    else:
        stats["positions"] = "fixed"
    search = _search_fixed(
        space, evaluator, objective, robust, time_limit, say, report, workers, scheduler
    )
    return _from_search(run, evaluator, search, positions, robust, notes)


def _from_search(run, evaluator, search, positions, robust, notes) -> SolveResult:
    """The solve result of a type search at fixed positions: the best design that passes
    the kernel's re-check, its status and margins, or the explained absence of one."""
    space, stats, say, time_limit = run.space, run.stats, run.say, run.time_limit
    objective = space.problem.design.objective
    stats.update(
        evaluated=search.evaluated,
        pruned=search.pruned,
        mirror_images_skipped=search.orbits_skipped,
        response_cut=search.response_cut,
        feasible=search.feasible,
    )
    choice, verified = _best_verified(space, search, positions, say)
    unjudged = _unjudged_note(search, stats)
    if choice is None and search.timed_out:
        reason = Infeasibility(
            "time limit",
            f"no feasible design found within the time limit of {time_limit:g} s "
            f"({search.evaluated} designs evaluated, {search.pruned} cut, of {space.size}); "
            "nothing is proven: the problem may still be feasible",
            float("nan"),
            ("raise the time limit", "tie mirror mounts with pairs", "offer fewer types"),
        )
        stats["proven"] = False
        return _no_design(run, "time_limit", reason)
    if choice is None:
        reason = _diagnosis(space, evaluator, search, objective, robust)
        if search.ranked:
            assume(
                stats,
                f"kernel re-check: the {len(search.ranked)} best designs the screen found "
                "feasible all failed it; designs cut by the bound those set were not searched",
            )
        if search.ranked or space.has_regions or unjudged:
            # designs found but none passed the kernel's re-check, positions not searched, or
            # designs left unjudged (their static point not found)
            stats["proven"] = False
            reason = Infeasibility(
                reason.constraint,
                reason.message + "; not proven, assumed: " + "; ".join(stats["assumed"]),
                reason.shortfall,
                reason.relax,
            )
        return _no_design(run, "infeasible", reason)
    status = "optimal"
    if search.timed_out:
        status = "feasible"
        notes.append("time limit reached: best design found so far, optimality not proven")
        stats["proven"] = False  # docs/cli.md: false where a status rests on a time limit
        assume(stats, "time limit reached: the search stopped before it was exhaustive")
    if robust and search.robust_check is not None and not search.robust_check.exhaustive:
        status = "feasible"
        notes.append(
            f"robustness sampled at {search.robust_check.vertices} vertices of the tolerance "
            f"box, not all 2^{len(space.mounts)}: not proven"
        )
    if space.has_regions:
        status = "feasible"
    if unjudged:
        status = "feasible"
        notes.append(unjudged)
    margins: dict[str, Any] = {}
    if robust and search.robust_check is not None:
        final = LayoutEvaluator(space, positions or None)
        margins["robust"] = robust_margins(final, choice, robust, search.robust_check)
        check = static_over_box(final, choice, robust, search.robust_check, margins["robust"])
        if "broken_at" in margins["robust"]:  # a counterexample inside the box
            status = "feasible"
            factors = ", ".join(f"{a:.4f}" for a in margins["robust"]["broken_at"])
            text = (
                f"robust: only at the vertices; inside the tolerance box, at stiffness factors "
                f"({factors}), a load rating or the static deflection is broken"
            )
            assume(stats, text)
            notes.append(f"assumed {text}")
        for text in robust_assumptions(check, len(space.mounts)):
            assume(stats, text)
            if check.exhaustive:  # the sampled case has its note above
                notes.append(f"assumed {text}")
    return _result(run, status, choice, positions, verified, notes, margins, robust)


def _unjudged_note(search, stats: dict[str, Any]) -> str:
    """The note for designs whose static point was not found (``DiscreteResult.unjudged``):
    they may be better than the answer, so nothing is proven ("" when there are none)."""
    count = getattr(search, "unjudged", 0)
    if not count:
        return ""
    stats["unjudged"] = count
    stats["proven"] = False
    assume(
        stats,
        f"{count} designs not judged: their static point with the force-deflection curves "
        "was not found (counted neither feasible nor infeasible)",
    )
    return (
        f"{count} designs not judged: their static point with the force-deflection curves "
        "was found neither by the batched iteration nor by the kernel's Newton or energy "
        "minimisation, so optimality is not proven"
    )


def _result(
    run: _Run,
    status: str,
    choice: np.ndarray,
    positions: dict | None,
    verified: _Verified,
    notes: list[str],
    margins: dict[str, Any],
    robust: float | None,
) -> SolveResult:
    """The SolveResult of a verified design."""
    space, as_written, stats = run.space, run.as_written, run.stats
    yield_samples, seed = run.yield_samples, run.seed
    problem = space.problem
    objective = problem.design.objective
    types = space.types_of(choice)
    checked = verified.checked
    notes = [*notes, *verified.warnings]
    mounts = tuple(
        MountDesign(
            m.name,
            types[m.name].name,
            tuple(float(v) for v in (positions or {}).get(m.name, m.at)),
            r.static_load_n,
            r.load_range_n,
        )
        for m, r in zip(space.mounts, checked.mounts, strict=True)
    )
    margins = {**_margins(checked, problem), **margins}
    tolerance = robust or 0.15
    samples = yield_samples or (1000 if robust else 0)
    if samples:
        margins["yield"] = feasible_share(
            LayoutEvaluator(space, positions or None), choice, tolerance, samples, seed
        )
    stats["seconds"] = time.perf_counter() - run.started
    value = verified.value if objective != "decoupling" else 1.0 - verified.value
    written = _as_written_objective(space, objective)
    as_written_ok = _checked(as_written, problem)
    message = f"{objective} = {value:.4g}"
    if written is not None:
        message += f" (design as written: {written:.4g}"
        message += ")" if as_written_ok else ", which breaks a constraint)"
    if notes:
        message += "; " + "; ".join(notes)
    return SolveResult(
        status,
        value,
        objective,
        written,
        as_written_ok,
        mounts,
        checked.modes,
        checked.isolation,
        margins,
        stats,
        None,
        message,
    )


def _solve_regions(run: _Run, evaluator: LayoutEvaluator) -> SolveResult:
    """Types and positions together (:mod:`mountopt.optimize.regions`)."""
    from .regions import POSITION_SAMPLES, search_regions

    space, stats, time_limit = run.space, run.stats, run.time_limit
    objective = space.problem.design.objective

    def verify(choice, positions):
        result = _verify(space, choice, positions)
        return result.ok, result.value

    elapsed = time.perf_counter() - run.started
    budget = None if time_limit is None else max(time_limit - elapsed, 0.0)
    found = search_regions(
        space, evaluator, objective, verify, run.say, budget=budget, seed=run.seed
    )
    stats.update(
        evaluated=found.candidates,
        pruned=found.excluded,
        mirror_images_skipped=0,
        feasible=found.sampled_feasible,
        position_searches=found.position_searches,
        rejected_by_kernel_check=found.rejected,
        positions="IPOPT (local) for every assignment not excluded by the bound valid over "
        "the regions"
        if found.complete
        else "sampled positions, and IPOPT (local) for the best assignments",
    )
    searched = (
        f"positions: {2 + POSITION_SAMPLES} sampled position sets for each of the "
        f"{found.candidates} assignments not excluded by the bound valid over the regions, "
        + (
            "and a local search (IPOPT) from them"
            if found.complete
            else "a local search (IPOPT) for the best of them only"
        )
        + f" ({found.position_searches} IPOPT runs)"
    )
    if found.best is None:
        proven = found.candidates == 0
        stats["proven"] = proven
        if proven:
            message = (
                f"every one of the {found.excluded} type assignments has a natural frequency "
                "in the isolation window at every position of the regions (eigenvalue bound "
                "valid over the regions)"
            )
        else:
            message = (
                f"no feasible design found: {found.excluded} assignments fail isolation at "
                f"every position (proven); for the other {found.candidates} neither "
                f"{2 + POSITION_SAMPLES} sampled position sets nor the local position search "
                f"({found.position_searches} IPOPT runs) found feasible positions — not "
                "proven infeasible"
            )
        reason = Infeasibility(
            "isolation" if proven else "positions",
            message,
            float("nan"),
            ("offer other types", "enlarge the regions", "relax the limits in [design]"),
        )
        if not proven:
            assume(stats, searched + "; none found feasible positions")
        if not proven and time_limit is not None:
            return _no_design(run, "time_limit", reason)
        return _no_design(run, "infeasible", reason)
    verified = _verify(space, found.best, found.positions)
    if not verified.ok:  # search_regions keeps only designs that passed this same check
        raise RuntimeError("the chosen design failed the kernel re-check it had passed")
    optimal = found.complete and (found.locally_optimal or objective == "cost")
    notes = list(found.notes)
    if optimal and objective != "cost":
        notes.append("positions locally optimal (IPOPT), types exhaustive over the rest")
    elif optimal:
        notes.append(
            "every cheaper assignment got a local position search (sampled positions and "
            "IPOPT) that found no feasible positions"
        )
    status = "optimal" if optimal else "feasible"
    if optimal and objective == "cost":
        assume(stats, searched + "; for the cheaper assignments it found no feasible positions")
    else:
        assume(stats, searched + ("; the chosen positions a local optimum" if optimal else ""))
    return _result(run, status, found.best, found.positions, verified, notes, {}, None)
