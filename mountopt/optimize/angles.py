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
from dataclasses import replace
from itertools import product

import numpy as np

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
    if math.isfinite(_score(best, objective)):
        for i in continuous:
            best_values, best = _refine(i, grids[i], best_values, best, run, objective)
    return _finish(best, best_values, groups, continuous, cache, objective)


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


def _finish(best, values, groups, continuous, cache, objective):
    angles = {name: v for (names, _, _), v in zip(groups, values, strict=True) for name in names}
    mounts = tuple(replace(m, tilt_rad=angles.get(m.name)) for m in best.mounts)
    search = dict(best.search)
    search["angles"] = {
        "groups": [names for names, _, _ in groups],
        "chosen_rad": [float(v) for v in values],
        "solved": len(cache),
        "method": "exhaustive over the listed angles"
        if not continuous
        else f"scan in steps ≤ {math.degrees(SCAN_STEP_RAD):g}° refined by Brent's method",
    }
    listed = ", ".join(
        f"{'/'.join(names)} {math.degrees(v):.3f}°"
        for (names, _, _), v in zip(groups, values, strict=True)
    )
    status, message = best.status, best.message
    if continuous and status == "optimal":
        status = "feasible"
        message += "; angles from a scan refined locally, not proven optimal"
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
