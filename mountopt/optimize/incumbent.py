"""A quick incumbent before the type search: a local descent from sampled designs.

Where the bounds of the search prune only against the incumbent (the isolation window never
binds, so every cut is a response or cost bound against the ``keep``-th best known), how
early a good incumbent is known decides how much of the tree is searched: on the 10⁶-design
``free`` benchmark the search with the final ``keep``-th best known from the start screens
130 leaves instead of 409,600. This module finds such designs cheaply before the search:

1. ``SAMPLES`` designs drawn at random (a fixed seed, so every run is the same) and the middle
   design are screened; the objective is computed for up to ``VALUED`` of the feasible ones.
2. From the best ``STARTS`` of them, a steepest descent over the one-group changes: every
   design that differs from the current one in one group is evaluated (all starts in one
   batch), and each start moves to its best neighbour while that improves it, for at most
   ``STEPS`` steps.
3. The one-group neighbourhoods of the best ``keep`` designs found are valued too, until the
   best ``keep`` are all expanded (at most ``POLISH`` rounds): the threshold is the
   ``keep``-th best, and the runners-up of a local optimum are often its neighbours.

Why seeding the search's threshold with these designs is sound: the search cuts a node or a
leaf only when a proven lower bound of its completions' objective lies strictly above the
threshold (with the margin of :data:`~mountopt.optimize.leafbound.TIE`). Each seed is a
distinct design, screened feasible and within the response bounds by the same evaluator and
objective as the search's ranking, and one per mirror orbit (:func:`seeds`), so the
``keep``-th smallest seed value is at least the final ``keep``-th best over the space (the
``keep``-th smallest over a superset of the same orbits). It is the argument of the shared
incumbent of :mod:`mountopt.optimize.parallel`: no design that enters the final ranking is
cut, whatever the seeds. The seeds themselves are searched again by the tree, so the ranking
and the counts are the search's own; only a search stopped by its time limit adds them to its
best designs (:meth:`~mountopt.optimize.discrete.TypeSearch.run`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = [
    "BUDGET",
    "POLISH",
    "SAMPLES",
    "SEED_ABOVE",
    "STARTS",
    "STEPS",
    "VALUED",
    "descend",
    "seeds",
]

#: Design spaces of at most this many designs are searched without seeds (quick already).
SEED_ABOVE = 20_000
#: Random designs screened for starting points.
SAMPLES = 2048
#: At most this many feasible sampled designs get their objective computed.
VALUED = 256
#: Starting designs of the descent (the best valued samples).
STARTS = 12
#: Descent steps per start, at most.
STEPS = 12
#: Rounds of valuing the neighbourhoods of the best designs found, at most.
POLISH = 4
#: The descent takes no further step once this many designs are valued (large catalogues).
BUDGET = 20_000


def descend(
    values: Callable[[np.ndarray], np.ndarray],
    sizes: np.ndarray,
    starts: np.ndarray,
    steps: int = STEPS,
    memo: dict | None = None,
    budget: int | None = None,
) -> dict[tuple[int, ...], float]:
    """Steepest descent over one-group changes from each start; every design valued.

    Parameters
    ----------
    values : callable
        ``values(designs)`` → objective per design, (D,), inf where infeasible.
    sizes : numpy.ndarray
        Choices per group, (n_groups,).
    starts : numpy.ndarray
        Starting designs, (S, n_groups).
    steps : int
        Moves per start, at most.
    memo : dict, optional
        Design tuple → value already known (extended in place).
    budget : int, optional
        No further step once ``memo`` holds this many designs (default :data:`BUDGET`).

    Returns
    -------
    dict
        Every design valued (the starts, their neighbourhoods), tuple → value.
    """
    memo = {} if memo is None else memo
    budget = BUDGET if budget is None else budget
    current = [np.asarray(s, dtype=np.int64) for s in starts]
    for _ in range(steps):
        if not current or len(memo) >= budget:
            break
        hoods = [_neighbours(x, sizes) for x in current]
        _value_new(values, np.concatenate(hoods), memo)
        moved = []
        for x, hood in zip(current, hoods, strict=True):
            value = np.array([memo[tuple(int(v) for v in d)] for d in hood])
            best = int(np.argmin(value))
            if value[best] < memo[tuple(int(v) for v in x)]:
                moved.append(hood[best])
        current = moved
    return memo


def _neighbours(x: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """``x`` and every design that differs from it in one group, (1 + Σ(sizes − 1), n)."""
    rows = [x[None]]
    for g, size in enumerate(sizes):
        other = np.repeat(x[None], size, axis=0)
        other[:, g] = np.arange(size)
        rows.append(other[np.arange(size) != x[g]])
    return np.concatenate(rows)


def _value_new(values, designs: np.ndarray, memo: dict) -> None:
    """Value the designs not in ``memo`` (each once) and record them."""
    keys = [tuple(int(v) for v in d) for d in designs]
    new = list(dict.fromkeys(k for k in keys if k not in memo))
    if new:
        found = values(np.array(new, dtype=np.int64))
        memo.update(zip(new, np.asarray(found, dtype=float).tolist(), strict=True))


def seeds(
    values: Callable[[np.ndarray], np.ndarray],
    feasible: Callable[[np.ndarray], np.ndarray],
    canonical: Callable[[np.ndarray], np.ndarray],
    sizes: np.ndarray,
    keep: int,
    seed: int = 0,
) -> list[tuple[float, np.ndarray]]:
    """Feasible canonical designs and their objectives, ascending (module docstring).

    Parameters
    ----------
    values : callable
        ``values(designs)`` → objective per design, (D,), inf where infeasible or beyond a
        response bound.
    feasible : callable
        ``feasible(designs)`` → the screen's verdict, (D,) bool (cheap: no responses).
    canonical : callable
        ``canonical(designs)`` → whether each design is its mirror orbit's representative.
    sizes : numpy.ndarray
        Choices per group, (n_groups,).
    keep : int
        The search's ``keep``: how many best designs are polished.
    seed : int
        Seed of the random sample.

    Returns
    -------
    list of (float, numpy.ndarray)
        (objective, per-group choice) of every finite-valued canonical design found, sorted
        by (objective, choice).
    """
    sizes = np.asarray(sizes, dtype=np.int64)
    rng = np.random.default_rng(seed)
    sample = rng.integers(0, sizes, size=(SAMPLES, len(sizes)))
    sample = np.unique(np.vstack([sizes // 2, sample]), axis=0)
    sample = sample[feasible(sample)][:VALUED]
    if not len(sample):
        return []
    memo: dict[tuple[int, ...], float] = {}
    _value_new(values, sample, memo)
    order = sorted(memo, key=lambda k: (memo[k], k))
    starts = np.array([k for k in order[:STARTS] if np.isfinite(memo[k])], dtype=np.int64)
    if len(starts):
        descend(values, sizes, starts, memo=memo)
        _polish(values, sizes, keep, memo)
    keys = [k for k, v in memo.items() if np.isfinite(v)]
    if not keys:
        return []
    designs = np.array(keys, dtype=np.int64)
    designs = designs[canonical(designs)]
    found = [(memo[tuple(int(v) for v in d)], d) for d in designs]
    return sorted(found, key=lambda item: (item[0], tuple(item[1])))


def _polish(values, sizes: np.ndarray, keep: int, memo: dict) -> None:
    """Value the one-group neighbourhoods of the best ``keep`` designs in ``memo`` until all of
    them are expanded, for at most :data:`POLISH` rounds."""
    expanded: set[tuple[int, ...]] = set()
    for _ in range(POLISH):
        finite = [k for k, v in memo.items() if np.isfinite(v)]
        best = sorted(finite, key=lambda k: (memo[k], k))[:keep]
        todo = [k for k in best if k not in expanded]
        if not todo:
            return
        hoods = [_neighbours(np.array(k, dtype=np.int64), sizes) for k in todo]
        _value_new(values, np.concatenate(hoods), memo)
        expanded.update(todo)
