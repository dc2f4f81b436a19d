"""Mount angles as a design choice of ``solve``: an outer search over the tilt angles.

Mounts with ``tilt.angles`` (discrete) or ``tilt.min``/``tilt.max`` (continuous) are grouped
(``design.pairs`` share one angle: a mirror pair tilts in mirror image through its mirrored
axes). For every combination of the groups' angles the problem is solved with those angles
fixed (the type search, the positions, the kernel's re-check: :func:`solve` itself), and the
best feasible answer is kept.

- Discrete angles are enumerated exhaustively: the answer is ``optimal`` when every inner solve
  is, and ``infeasible`` is a proof (no angle of the lists admits a design).
- A continuous range is scanned in steps of at most :data:`SCAN_STEP_RAD` and the best scan
  point refined by a bounded scalar search (scipy's Brent) between its neighbours, group by
  group: the answer is ``feasible`` (a scan, not a proof). With no feasible scan point the
  result says so and is not called ``infeasible``: angles between the scan points were not
  tried (status ``feasible`` is never claimed then either; the answer is the inner infeasible
  result with that caveat in its message).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np

from .solve import assume

__all__ = ["MAX_COMBINATIONS", "SCAN_STEP_RAD", "angle_groups", "solve_over_angles", "with_angles"]

SCAN_STEP_RAD = math.radians(1.0)
"""Largest step of the scan over a continuous tilt range [rad]."""
MAX_COMBINATIONS = 400
"""Most angle combinations solved; beyond it the problem is refused with what to tie or drop."""


def angle_groups(
    problem,
) -> list[tuple[list[str], tuple[float, ...] | None, tuple[float, float] | None]]:
    """Mounts whose angle is free, grouped by ``design.pairs``.

    Returns
    -------
    list of (names, discrete angles or None, (min, max) or None)
        One entry per group; every member of a group declares the same freedom.

    Raises
    ------
    ValueError
        When paired mounts declare different angle freedoms.
    """
    free = {
        m.name: m.tilt
        for m in problem.mounts
        if m.tilt is not None and (m.tilt.min is not None or m.tilt.angles is not None)
    }
    parent = {name: name for name in free}

    def root(name: str) -> str:
        while parent[name] != name:
            name = parent[name]
        return name

    for a, b in problem.design.pairs:
        if a in free and b in free:
            parent[root(b)] = root(a)
        elif (a in free) != (b in free):
            raise ValueError(f"mounts {a!r} and {b!r} are paired but only one has a free tilt")
    groups: dict[str, list[str]] = {}
    for name in free:
        groups.setdefault(root(name), []).append(name)
    out = []
    for names in groups.values():
        first = free[names[0]]
        for other in names[1:]:
            t = free[other]
            if (t.angles, t.min, t.max) != (first.angles, first.min, first.max):
                raise ValueError(
                    f"paired mounts {names[0]!r} and {other!r} must declare the same tilt "
                    "angles, min and max"
                )
        span = None if first.min is None else (float(first.min), float(first.max))
        out.append((names, first.angles, span))
    return out


def with_angles(problem, angles: dict[str, float]):
    """The problem with each named mount's tilt fixed at an angle [rad] (no freedom left)."""
    mounts = tuple(
        m.model_copy(
            update={
                "tilt": m.tilt.model_copy(
                    update={"angle": angles[m.name], "min": None, "max": None, "angles": None}
                )
            }
        )
        if m.name in angles
        else m
        for m in problem.mounts
    )
    return problem.model_copy(update={"mounts": mounts})


def _score(result, objective: str) -> float:
    """Smaller is better; infeasible answers last."""
    if result.status not in ("optimal", "feasible") or result.objective is None:
        return math.inf
    return -result.objective if objective == "decoupling" else result.objective


def solve_over_angles(problem, solve_fixed: Callable, say: Callable[[str], None], **options):
    """Solve for every combination of the free angles and keep the best (module notes).

    Parameters
    ----------
    problem : Problem
        A problem with at least one free tilt.
    solve_fixed : callable
        ``solve_fixed(problem, **options) -> SolveResult`` for fixed angles.
    say : callable
        Progress messages.

    Returns
    -------
    SolveResult
        The best answer, its mounts carrying ``tilt_rad``; the search statistics hold the
        angles tried.
    """
    groups = angle_groups(problem)
    objective = problem.design.objective
    grids = []
    for _, discrete, span in groups:
        if discrete is not None:
            grids.append(tuple(float(a) for a in discrete))
        else:
            lo, hi = span
            count = max(2, math.ceil((hi - lo) / SCAN_STEP_RAD) + 1) if hi > lo else 1
            grids.append(tuple(np.linspace(lo, hi, count)))
    combinations = math.prod(len(g) for g in grids)
    if combinations > MAX_COMBINATIONS:
        raise ValueError(
            f"{combinations} combinations of mount angles ({' × '.join(str(len(g)) for g in grids)}"
            f"); at most {MAX_COMBINATIONS}: tie mirror mounts with design.pairs, or offer fewer "
            "angles"
        )
    cache: dict[tuple[float, ...], object] = {}

    def run(values: tuple[float, ...]):
        key = tuple(round(v, 12) for v in values)
        if key not in cache:
            angles = {
                name: v for (names, _, _), v in zip(groups, values, strict=True) for name in names
            }
            cache[key] = solve_fixed(with_angles(problem, angles), **options)
        return cache[key]

    best_values, best = None, None
    for values in product(*grids):
        result = run(values)
        if best is None or _score(result, objective) < _score(best, objective):
            best_values, best = values, result
    say(f"mount angles: {combinations} combinations solved")
    continuous = [i for i, (_, discrete, _) in enumerate(groups) if discrete is None]
    joint = None
    if math.isfinite(_score(best, objective)) and continuous:
        scanned = [(values, run(values)) for values in product(*grids)]
        joint = _joint_step(problem, groups, continuous, scanned, solve_fixed, objective, options)
        say(f"mount angles: joint program (IPOPT) from {joint.starts} scan point(s)")
        scan_values, scan_best = best_values, best
        for i in continuous:  # Brent's safety net from the scan's best point
            scan_values, scan_best = _refine(i, grids[i], scan_values, scan_best, run, objective)
        joint.brent = scan_best
        if joint.result is not None and _score(joint.result, objective) <= _score(
            scan_best, objective
        ):
            best_values, best = joint.values, joint.result
        else:
            best_values, best = scan_values, scan_best
    return _finish(best, best_values, groups, continuous, cache, objective, joint)


def _refine(i, grid, values, best, run, objective):
    """Brent's bounded search of group i's angle between the scan neighbours of the best."""
    from scipy.optimize import minimize_scalar

    if len(grid) < 3:
        return values, best
    k = int(np.argmin([abs(g - values[i]) for g in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]

    def f(angle: float) -> float:
        trial = (*values[:i], float(angle), *values[i + 1 :])
        score = _score(run(trial), objective)
        return score if math.isfinite(score) else 1e300

    found = minimize_scalar(
        f, bounds=(lo, hi), method="bounded", options={"xatol": math.radians(0.01)}
    )
    trial = (*values[:i], float(found.x), *values[i + 1 :])
    result = run(trial)
    if _score(result, objective) < _score(best, objective):
        return trial, result
    return values, best


def _finish(best, values, groups, continuous, cache, objective, joint=None):
    angles = {name: v for (names, _, _), v in zip(groups, values, strict=True) for name in names}
    mounts = tuple(replace(m, tilt_rad=angles.get(m.name)) for m in best.mounts)
    search = dict(best.search)
    search["assumed"] = list(search.get("assumed", []))  # not best's own list
    won = joint is not None and best is joint.result
    search["angles"] = {
        "groups": [names for names, _, _ in groups],
        "chosen_rad": [float(v) for v in values],
        "solved": len(cache),
        "method": "exhaustive over the listed angles"
        if not continuous
        else f"scan in steps ≤ {math.degrees(SCAN_STEP_RAD):g}° as multistart of the joint "
        "program (IPOPT over angles and positions, exact derivatives), and Brent's method "
        "from the scan's best point",
    }
    if joint is not None:
        search["angles"]["joint"] = joint.summary(won)
    listed = ", ".join(
        f"{'/'.join(names)} {math.degrees(v):.3f}°"
        for (names, _, _), v in zip(groups, values, strict=True)
    )
    status, message = best.status, best.message
    if continuous and status == "optimal":
        status = "feasible"
        if won and joint.converged:
            message += (
                "; angles (and positions) locally optimal: IPOPT converged on the joint "
                "program from the best scan points and the kernel re-checked the design; not "
                "proven global"
            )
        else:
            message += "; angles from a scan refined locally, not proven optimal"
    if continuous:
        assume(search, "angles: a scan refined locally, not every angle of the range")
        search["proven"] = False  # a scan refined locally: a local search (docs/cli.md)
    unproven = sum(r.search.get("proven") is False for r in cache.values())
    if unproven:  # another angle's answer may hide a better design, or a feasible one
        assume(
            search,
            f"angles: {unproven} of the {len(cache)} angle combinations solved without proof "
            "(designs not judged, a time limit, or positions searched locally there)",
        )
        search["proven"] = False
        status = "feasible" if status == "optimal" else status
    if not math.isfinite(_score(best, objective)):
        if continuous:
            message = (
                "no feasible design at the scanned angles (angles between the scan "
                "points were not tried); " + message
            )
        else:
            message = "no feasible design at any listed angle; " + message
    else:
        message += f"; angles: {listed}"
    # the inner solve's "design as written" is the written types at the chosen angles
    message = message.replace("(design as written:", "(the written types at these angles:")
    return replace(best, status=status, mounts=mounts, search=search, message=message)


#: Scan points the joint program starts from (the best ones, at least 3 scan steps apart).
JOINT_STARTS = 3


@dataclass
class JointStep:
    """What the joint program (:mod:`mountopt.optimize.joint`) found from the scan points.

    Attributes
    ----------
    starts : int
        Scan points it started from (0 when it does not serve the problem).
    result : SolveResult or None
        The best kernel-verified answer at its angles and positions (None: none).
    values : tuple of float
        Its group angles [rad].
    converged : bool
        IPOPT converged on the run that gave ``result``.
    runs : list of dict
        Per start: the start and end angles [rad], IPOPT's status, iterations and whether the
        kernel accepted the answer.
    brent : SolveResult or None
        The scan's best refined by Brent's method (the safety net it is compared with).
    """

    starts: int = 0
    result: object = None
    values: tuple[float, ...] = ()
    converged: bool = False
    runs: list = field(default_factory=list)
    brent: object = None

    def summary(self, won: bool) -> dict:
        """The ``search.angles.joint`` entry of the JSON."""
        return {
            "starts": self.starts,
            "runs": self.runs,
            "chosen": "joint program" if won else "scan refined by Brent's method",
        }


def _joint_step(problem, groups, continuous, scanned, solve_fixed, objective, options):
    """Run the joint program from the best scan points; verify each answer by ``solve_fixed``.

    Each answer's angles and positions are fixed in the problem and solved again (the type
    search and the kernel's re-check at those angles): only a verified design is kept.
    """
    from .joint import JOINT_OBJECTIVES, optimise_jointly

    step = JointStep()
    if objective not in JOINT_OBJECTIVES:
        return step
    free = [(groups[i][0], groups[i][2]) for i in continuous]
    for values, result in _start_points(scanned, continuous, objective):
        fixed = _at_design(problem, groups, values, result)
        if fixed is None:
            continue
        from ..analysis import build_study

        answer = optimise_jointly(fixed, build_study(fixed), objective, free)
        if answer is None:
            return step
        step.starts += 1
        trial = list(values)
        for i in continuous:
            trial[i] = answer.angles[groups[i][0][0]]
        angles = {name: v for (names, _, _), v in zip(groups, trial, strict=True) for name in names}
        verified = solve_fixed(_placed(with_angles(problem, angles), answer.positions), **options)
        ok = _score(verified, objective) < math.inf
        step.runs.append(
            {
                "start_rad": [float(v) for v in values],
                "end_rad": [float(v) for v in trial],
                "ipopt": answer.status,
                "iterations": answer.iterations,
                "verified": ok,
            }
        )
        if ok and (
            step.result is None or _score(verified, objective) < _score(step.result, objective)
        ):
            step.result, step.values, step.converged = verified, tuple(trial), answer.success
    return step


def _start_points(scanned, continuous, objective):
    """The best feasible scan points, at least 3 scan steps apart in every free angle."""
    ranked = sorted(
        (item for item in scanned if math.isfinite(_score(item[1], objective))),
        key=lambda item: _score(item[1], objective),
    )
    chosen = []
    for values, result in ranked:
        far = all(
            max(abs(values[i] - other[i]) for i in continuous) > 2.5 * SCAN_STEP_RAD
            for other, _ in chosen
        )
        if far:
            chosen.append((values, result))
        if len(chosen) == JOINT_STARTS:
            break
    return chosen


def _at_design(problem, groups, values, result):
    """The problem at a scan point's angles with that point's types and positions written
    (regions kept: the joint program may move those mounts); None if a type is not found."""
    angles = {name: v for (names, _, _), v in zip(groups, values, strict=True) for name in names}
    chosen = {m.name: m for m in result.mounts}
    mounts = []
    for m in with_angles(problem, angles).mounts:
        design = chosen.get(m.name)
        if design is None:
            return None
        update = {"at": tuple(float(v) for v in design.at)}
        if m.types:
            if design.type not in m.types:
                return None
            update["types"] = (design.type,)
        mounts.append(m.model_copy(update=update))
    return problem.model_copy(update={"mounts": tuple(mounts)})


def _placed(problem, positions: dict):
    """The problem with the named mounts fixed at positions [m] (their regions dropped)."""
    mounts = tuple(
        m.model_copy(update={"at": tuple(float(v) for v in positions[m.name]), "region": None})
        if m.name in positions
        else m
        for m in problem.mounts
    )
    return problem.model_copy(update={"mounts": mounts})
