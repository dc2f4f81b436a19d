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
from .discrete import DiscreteResult, search_types
from .evaluate import LayoutEvaluator
from .space import DesignSpace, design_space

if TYPE_CHECKING:
    from ..model import Problem

__all__ = ["SolveResult", "solve"]

EXPLAIN_LIMIT = 200_000  # screen every design of an infeasible space up to this size


@dataclass(frozen=True)
class MountDesign:
    """The chosen design of one mount."""

    name: str
    type: str
    at: tuple[float, float, float]
    static_load_n: float
    load_range_n: tuple[float, float] | None


@dataclass(frozen=True)
class Infeasibility:
    """Why no design meets the constraints, and what to relax.

    Attributes
    ----------
    constraint : str
        The constraint that cannot be met (``isolation``, ``load range``, ...).
    message : str
        What is needed and what the best design reaches, e.g. "isolation needs ...".
    shortfall : float
        By how much, in the unit named in the message.
    relax : tuple of str
        Changes that would make the problem feasible or closer to it.
    """

    constraint: str
    message: str
    shortfall: float
    relax: tuple[str, ...]


@dataclass(frozen=True)
class SolveResult:
    """Result of ``mountopt solve`` (DESIGN §5; serialises to its JSON).

    Attributes
    ----------
    status : str
        ``optimal`` (exhaustive or certified discrete search; with regions, positions locally
        optimal), ``feasible`` (a checked design, optimality not proven) or ``infeasible``.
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
        feasible, seconds.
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
        """The JSON document as Python objects."""
        return to_jsonable(self)

    def to_json(self, indent: int | None = None) -> str:
        """The JSON document of ``solve --json``."""
        import json

        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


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


def _load_text(space: DesignSpace, choice: np.ndarray, row: dict) -> tuple[str, float]:
    """The mount furthest outside its load rating in one design."""
    per_mount = space.mount_indices(choice)
    worst, text = 0.0, ""
    for s, (m, t) in enumerate(zip(space.mounts, per_mount, strict=True)):
        rng = m.candidates[t].load_range
        if rng is None:
            continue
        load = row["load"][s]
        short = max(rng[0] - load, load - rng[1], 0.0)
        if short > worst:
            worst = short
            text = (
                f"mount {m.name} carries {load:.0f} N, outside the rating "
                f"[{rng[0]:.0f}, {rng[1]:.0f}] N of {m.candidates[t].name}"
            )
    return text, worst


def _window_text(evaluator: LayoutEvaluator, row: dict) -> str:
    study = evaluator.study
    lo = study.speed_range_hz[0] / study.isolation_ratio
    hi = study.speed_range_hz[1] * study.isolation_ratio
    inside = [f for f in row["frequency_hz"] if lo <= f <= hi]
    return ", ".join(f"{f:.2f}" for f in inside) + f" Hz inside [{lo:.2f}, {hi:.2f}] Hz"


def _explain(
    space: DesignSpace,
    evaluator: LayoutEvaluator,
    search: DiscreteResult,
    robust: float | None = None,
) -> Infeasibility:
    """Name the constraint that cannot be met, by how much, and what to relax."""
    if robust:
        nominal = search_types(evaluator)
        if nominal.best is not None:
            share = evaluator.feasible_share(nominal.best, robust, 1000)
            names = ", ".join(t.name for t in space.types_of(nominal.best).values())
            return Infeasibility(
                "robustness",
                f"{nominal.feasible} designs meet every constraint at nominal stiffness, but "
                f"none for every mount stiffness within ±{100 * robust:.0f} %; the nominal "
                f"optimum ({names}) stays feasible for {100 * share:.1f} % of sampled mount "
                "sets",
                float(1.0 - share),
                (
                    f"accept a smaller tolerance than ±{100 * robust:.0f} %",
                    "offer types between the chosen ones (finer stiffness steps)",
                    "lower isolation_ratio or widen the load ratings",
                ),
            )
    counts = search.counts
    if counts["isolation"] == 0:
        return _isolation_explanation(space, evaluator, search)
    if counts["load range"] == 0:
        choice, row, _ = search.closest_isolated
        text, worst = _load_text(space, choice, row)
        return Infeasibility(
            "load range",
            f"no type assignment keeps every mount inside its load rating; the isolated design "
            f"nearest its ratings: {text} (by {worst:.0f} N)",
            float(worst),
            (
                "offer types with a higher load rating (more elements in parallel) for the "
                "heavily loaded mounts",
                "move mounts towards the centre of gravity (regions)",
            ),
        )
    if counts["both"] == 0:
        choice_i, row_i, _ = search.closest_isolated
        choice_r, row_r, _ = search.closest_rated
        text, worst = _load_text(space, choice_i, row_i)
        names_i = ", ".join(t.name for t in space.types_of(choice_i).values())
        names_r = ", ".join(t.name for t in space.types_of(choice_r).values())
        return Infeasibility(
            "isolation and load range",
            f"isolation and the load ratings cannot be met together: the {counts['isolation']}"
            f" isolated designs overload a mount (nearest: {names_i}; {text}, by {worst:.0f} N);"
            f" the {counts['load range']} designs within their ratings have natural frequencies"
            f" in the window (nearest: {names_r}; {_window_text(evaluator, row_r)})",
            float(worst),
            (
                "offer softer types with higher load ratings",
                "lower isolation_ratio or raise the lowest running speed",
                "move the mounts (regions) to shift the rocking modes and the load split",
            ),
        )
    choice, row = search.closest
    if not row["deflection_ok"]:
        limit = space.problem.design.max_static_deflection
        worst = float(np.max(row["compression"]) - limit)
        return Infeasibility(
            "static deflection",
            f"max_static_deflection = {1e3 * limit:.2f} mm; the closest design compresses "
            f"{1e3 * np.max(row['compression']):.2f} mm",
            worst,
            ("raise max_static_deflection", "offer stiffer types"),
        )
    limit = space.problem.design.max_tilt
    if limit is None or row["tilt_ok"]:
        return Infeasibility(
            "combination",
            "no type assignment meets all constraints together (isolation, load ratings, "
            "static limits, decoupling and response bounds), though each can be met alone",
            float("nan"),
            ("relax the tightest limit in [design]", "offer more candidate types"),
        )
    return Infeasibility(
        "tilt",
        f"max_tilt = {limit:.3g} rad; the closest design tilts {row['tilt_rad']:.3g} rad",
        float(row["tilt_rad"] - (limit or 0.0)),
        ("raise max_tilt", "level with shims"),
    )


def _certified_softest(space: DesignSpace, evaluator: LayoutEvaluator) -> str:
    """An SDP lower bound on the highest suspension mode over every assignment, as text."""
    if evaluator._curves or evaluator.has_tables:
        return ""  # operating stiffness depends on the load split or the frequency
    try:
        from .convex import softest_reachable_frequency

        candidates = [np.array([c.stiffness for c in m.candidates]) for m in space.mounts]
        bound = softest_reachable_frequency(evaluator.model, evaluator.mount_elements, candidates)
    except (ImportError, ValueError):
        return ""
    return (
        f" (certified by a semidefinite bound: no assignment of these types, not even a "
        f"continuous blend, brings the highest suspension mode below {bound:.2f} Hz)"
    )


def _isolation_explanation(space, evaluator, search) -> Infeasibility:
    study = evaluator.study
    lo_speed, hi_speed = study.speed_range_hz
    required = study.isolation_ratio
    f_lo, f_hi = lo_speed / required, hi_speed * required
    # The softest assignment (each group its softest candidate, Loewner-minimal when the
    # candidates are ordered) bounds how low the suspension modes can go.
    from .discrete import _stiffness_ranges

    k_lo, _ = _stiffness_ranges(evaluator)
    m = len(space.mounts)
    softest = np.array([k_lo[s, : len(space.mounts[s].candidates)].min(axis=0) for s in range(m)])
    lam = np.linalg.eigvalsh(evaluator._stiffness(softest[None], whitened=True))[0]
    freq = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    inside = freq[(freq >= f_lo) & (freq <= f_hi)]
    certificate = _certified_softest(space, evaluator)
    if inside.size:
        ratio = lo_speed / inside.max()
        return Infeasibility(
            "isolation",
            f"isolation needs every suspension mode ≤ {f_lo:.2f} Hz (running speeds from "
            f"{lo_speed:g} Hz, ratio {required:.4g}); even the softest assignment has modes at "
            + ", ".join(f"{f:.2f}" for f in inside)
            + " Hz"
            + certificate,
            float(inside.max() - f_lo),
            (
                f"run the machine from {inside.max() * required:.2f} Hz upwards",
                f"accept isolation_ratio = {ratio:.3f}"
                if ratio > 1
                else "no ratio above 1 is reachable with these types",
                "offer softer types, or move the mounts (regions) to lower the rocking modes",
            ),
        )
    near = search.closest_rated or search.closest
    detail = "" if near is None else f"; the nearest design has {_window_text(evaluator, near[1])}"
    return Infeasibility(
        "isolation",
        f"no type assignment keeps every natural frequency outside [{f_lo:.2f}, {f_hi:.2f}] Hz"
        + detail,
        float("nan"),
        ("relax isolation_ratio", "offer softer or stiffer types", "move the mounts (regions)"),
    )


def _robust_margins(
    evaluator: LayoutEvaluator, choice: np.ndarray, tolerance: float, scenarios: int
) -> dict[str, Any]:
    """Guaranteed margins of a design over its stiffness tolerance box."""
    m = len(evaluator.space.mounts)
    soft = evaluator.screen(choice[None], np.full((1, m), 1.0 - tolerance))
    stiff = evaluator.screen(choice[None], np.full((1, m), 1.0 + tolerance))
    out: dict[str, Any] = {
        "tolerance": tolerance,
        "static_scenarios": scenarios,
        "isolation": "exact (Loewner corners)"
        if evaluator.exact_corners
        else "scenario set (nonlinear or frequency-dependent mounts)",
    }
    speed = evaluator.study.speed_range_hz
    if speed is not None:
        lo = speed[0] / evaluator.study.isolation_ratio
        hi = speed[1] * evaluator.study.isolation_ratio
        f_soft, f_stiff = soft.frequency_hz[0], stiff.frequency_hz[0]
        below = f_stiff[f_stiff < lo]
        above = f_soft[f_soft > hi]
        out["highest_mode_below_window_hz"] = float(below.max()) if below.size else None
        out["window_hz"] = [lo, hi]
        out["guaranteed_margin_hz"] = float(
            min(
                lo - below.max() if below.size else np.inf,
                above.min() - hi if above.size else np.inf,
            )
        )
    return out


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


def solve(
    problem: Problem,
    progress: Callable[[str], None] | None = None,
    robust: float | None = None,
    yield_samples: int = 0,
    seed: int = 0,
    time_limit: float | None = None,
) -> SolveResult:
    """Optimise the design freedom declared in a problem (DESIGN §3, §5).

    Parameters
    ----------
    problem : Problem
        A validated problem with ``types`` (and optionally ``region``) on its mounts.
    progress : callable, optional
        Receives one-line progress messages (the CLI prints them on stderr).
    robust : float, optional
        Enforce isolation, load and static limits for every mount stiffness within ±robust
        (each mount independently; rubber of ±5 Shore A varies by about ±15–20 %).
    yield_samples : int
        When > 0 (or with ``robust``: 1000 by default), estimate the share of manufactured
        mount sets within ±tolerance that keep the chosen design feasible.
    seed : int
        Seed of the sampling.
    time_limit : float, optional
        Stop the type search after this many seconds [s] and report the best design found so
        far with status ``feasible`` (or ``infeasible`` with "time limit" when none was found).

    Returns
    -------
    SolveResult
        The chosen design re-analysed with the numpy kernel, or an explained infeasibility.
    """
    say = progress or (lambda message: None)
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
    positions = {}
    for m in space.mounts:
        if m.region is not None:
            positions[m.name] = np.clip(m.at, m.region[0], m.region[1])
    evaluator = LayoutEvaluator(space, positions or None)
    search = search_types(evaluator, objective, robust=robust, time_limit=time_limit)
    if search.timed_out:
        say(
            f"time limit of {time_limit:g} s reached after {search.evaluated} designs "
            f"evaluated and {search.pruned} cut, of {space.size}"
        )
    say(
        f"type search: {search.evaluated} designs evaluated, {search.pruned} cut by bounds, "
        f"{search.orbits_skipped} mirror images skipped, {search.feasible} feasible "
        f"({search.seconds:.2f} s)"
    )
    as_written = analyze_study(build_study(problem))
    as_written_ok = _checked(as_written, problem)
    stats = {
        "designs": space.size,
        "evaluated": search.evaluated,
        "pruned": search.pruned,
        "mirror_images_skipped": search.orbits_skipped,
        "feasible": search.feasible,
        "seconds": None,
        "positions": "fixed" if not space.has_regions else "nominal (regions not optimised)",
    }
    chosen_positions = dict(positions)
    status = "feasible" if search.timed_out else "optimal"
    notes = (
        ["time limit reached: best design found so far, optimality not proven"]
        if search.timed_out
        else []
    )
    if space.has_regions and search.best is not None and objective != "transmissibility":
        status = "feasible"
        notes.append(
            f"positions kept at their written values: the position optimiser "
            f"handles the transmissibility objective only, not {objective!r}"
        )
    elif space.has_regions and search.best is not None:
        try:
            from .positions import optimise_positions  # noqa: F401  (needs casadi)
        except ImportError:
            status = "feasible"
            notes.append(
                "positions kept at their written values: the position optimiser is not available"
            )
        else:
            status, chosen_positions, search = _with_positions(space, evaluator, search, say)
            stats["positions"] = "locally optimised (IPOPT) for the best type assignments"
    if search.best is None and search.timed_out:
        stats["seconds"] = time.perf_counter() - started
        reason = Infeasibility(
            "time limit",
            f"no feasible design found within the time limit of {time_limit:g} s "
            f"({search.evaluated} designs evaluated, {search.pruned} cut, of {space.size}); "
            "the problem may still be feasible",
            float("nan"),
            ("raise the time limit", "tie mirror mounts with pairs", "offer fewer types"),
        )
        return SolveResult(
            "infeasible",
            None,
            objective,
            None,
            as_written_ok,
            (),
            (),
            as_written.isolation,
            {},
            stats,
            reason,
            reason.message,
        )
    if search.best is None:
        diagnosis = search
        if search.pruned and space.size <= EXPLAIN_LIMIT and not robust:
            # The bounds cut designs without looking at their loads: screen them all once so
            # that the explanation can say which constraints conflict.
            diagnosis = search_types(evaluator, objective, use_bounds=False, robust=robust)
        infeasibility = _explain(space, evaluator, diagnosis, robust)
        stats["seconds"] = time.perf_counter() - started
        return SolveResult(
            "infeasible",
            None,
            objective,
            _as_written_objective(space, objective),
            as_written_ok,
            (),
            (),
            as_written.isolation,
            {},
            stats,
            infeasibility,
            infeasibility.message,
        )
    types = space.types_of(search.best)
    study = build_study(problem, types=types, positions=chosen_positions)
    checked = analyze_study(study)
    final = LayoutEvaluator(space, chosen_positions or None)
    force, disp = final.responses(search.best[None])
    floor_ratio, floor_motion = final.floor_responses(search.best[None])
    design = problem.design
    limits = [
        (design.max_transmissibility, force[0]),
        (design.max_displacement, disp[0]),
        (design.max_floor_motion, floor_motion[0]),
    ]
    bounds_ok = all(limit is None or value <= limit for limit, value in limits)
    if design.min_decoupling is not None:
        bounds_ok &= checked.decoupling.worst_decoupling >= design.min_decoupling
    if not (_checked(checked, problem) and bounds_ok):
        status = "feasible" if status == "optimal" else status
        notes.append("the numpy kernel's re-analysis disagrees with the search on a constraint")
    value = {
        "transmissibility": checked.transmissibility,
        "displacement": float(disp[0]),
        "floor_transmissibility": float(floor_ratio[0]),
        "floor_motion": float(floor_motion[0]),
        "decoupling": float(checked.decoupling.worst_decoupling),
    }.get(objective, search.objective)
    mounts = tuple(
        MountDesign(
            m.name,
            types[m.name].name,
            tuple(float(v) for v in chosen_positions.get(m.name, m.at)),
            r.static_load_n,
            r.load_range_n,
        )
        for m, r in zip(space.mounts, checked.mounts, strict=True)
    )
    margins = _margins(checked, problem)
    if robust:
        margins["robust"] = _robust_margins(final, search.best, robust, search.scenarios)
    tolerance = robust or 0.15
    samples = yield_samples or (1000 if robust else 0)
    if samples:
        margins["yield"] = {
            "tolerance": tolerance,
            "samples": samples,
            "feasible_share": final.feasible_share(search.best, tolerance, samples, seed),
        }
    stats["seconds"] = time.perf_counter() - started
    written = _as_written_objective(space, objective)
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


def _with_positions(space, evaluator, search, say):
    """Optimise positions (IPOPT) for the best few type assignments; keep the best."""
    from .positions import optimise_positions

    problem = space.problem
    study = evaluator.study
    model = study.model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    regions = [m.region for m in space.mounts]
    speed = study.speed_range_hz
    omega_max = 2 * np.pi * speed[0] / study.isolation_ratio
    best = (np.inf, None, None)
    for value, choice in search.ranked:
        types = space.types_of(choice)
        stiffness = np.array([types[m.name].stiffness for m in space.mounts])
        damping = np.array([types[m.name].damping for m in space.mounts])
        # IPOPT meets constraints to its tolerance (≈1e-8 relative): aim a hair inside the
        # ratings so that the kernel's exact check accepts the answer.
        ranges = [
            None
            if (r := types[m.name].load_range) is None
            else (r[0] + 1e-6 * (r[1] - r[0]), r[1] - 1e-6 * (r[1] - r[0]))
            for m in space.mounts
        ]
        outcome = optimise_positions(
            model,
            free,
            regions,
            stiffness,
            damping,
            list(study.excitations),
            speed,
            omega_max,
            load_ranges=ranges,
            max_static_deflection=None
            if problem.design.max_static_deflection is None
            else problem.design.max_static_deflection * (1 - 1e-6),
        )
        say(
            f"positions for {[t.name for t in types.values()]}: {outcome.status}, "
            f"T = {outcome.objective:.4g} (fixed positions: {value:.4g})"
        )
        if outcome.status in ("optimal", "feasible") and outcome.objective < best[0]:
            best = (outcome.objective, choice, outcome)
    if best[1] is None:
        return "feasible", {m.name: m.at for m in space.mounts}, search
    _, choice, outcome = best
    positions = {m.name: outcome.positions[i] for i, m in enumerate(space.mounts)}
    search.best = choice
    search.objective = best[0]
    status = "optimal" if outcome.status == "optimal" else "feasible"
    return status, positions, search
