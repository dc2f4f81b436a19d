"""Exact search over catalogue types at fixed positions.

Depth-first branch and bound over the mount groups, in batches. The bound is cheap and sound:
stiffer mounts raise every natural frequency (Loewner order: C ⪯ C' ⇒ λ_i(C) ≤ λ_i(C') for
every i, M fixed), so for a partial assignment every completion has its i-th frequency between
that of the softest and that of the stiffest completion. A node is cut when some frequency's
whole interval lies inside an isolation window (one per forcing range). Nonlinear mounts
enter with the range of their operating stiffness over their load rating, which every
feasible design respects. For the transmissibility and the floor force, a node is also cut
when a proven lower bound of T (or of the floor force) over its completions above the
suspension modes (:mod:`.nodebound`, and :mod:`.centrebound`, the expansion about the node's
centre completion, tight near the modes) exceeds the incumbent; the children of a node are
searched best first for response objectives. On large spaces the incumbent's threshold starts
from feasible designs found before the search (:mod:`.incumbent`, whose docstring proves it
sound).
Leaves are screened in batches (isolation by Sylvester's inertia where the engine proves it,
else by the frequencies; static loads), then the objective is computed for the feasible ones;
with mirror symmetry only one design per orbit is evaluated. Every leaf that is not cut is
evaluated, so the best one found is the optimum over the whole space.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np

from . import incumbent
from .centrebound import centre_bound
from .closest import (
    diagnose_leaves,
    infeasibility,
    record_violations,
    screen_row,
    track_closest,
)
from .evaluate import Evaluation, LayoutEvaluator
from .leafbound import BOUND_SPEEDS, TIE, LeafBound, speed_subset_bound, subset_values
from .nodebound import ForceBound
from .objective import objective_values as _objective
from .robust import RobustCheck, robust_screen
from .symmetry import group_symmetries, is_canonical

__all__ = [
    "BOUND_SPEEDS",
    "DiscreteResult",
    "SearchOptions",
    "TypeSearch",
    "search_types",
    "speed_subset_bound",
]


@dataclass
class DiscreteResult:
    """Outcome of the exact type search.

    Attributes
    ----------
    best : numpy.ndarray or None
        Per-group choice of the best feasible design.
    objective : float
        Its objective value.
    ranked : list of tuple
        (objective, per-group choice) of the best few feasible designs, ascending.
    evaluated : int
        Designs screened (leaves evaluated).
    feasible : int
        Feasible designs found (one per symmetry orbit).
    pruned : int
        Designs excluded by bounds without evaluation.
    orbits_skipped : int
        Designs skipped as mirror images of an evaluated one.
    seconds : float
        Wall time.
    violations : dict
        Per constraint, the number of screened designs violating it.
    closest : tuple or None
        (per-group choice, Evaluation row) of the design closest to feasibility.
    closest_isolated : tuple or None
        (choice, row, load shortfall [N]) of the isolated design nearest its load ratings.
    closest_rated : tuple or None
        (choice, row, window depth [-]) of the design within its ratings nearest isolation.
    counts : dict
        Designs meeting ``isolation``, ``load range`` and ``both``.
    candidates : list
        Of a subtree's search (:mod:`mountopt.optimize.parallel`): its best designs with those
        tying the keep-th, before :func:`settle`.
    unjudged : int
        Designs screened whose static point was not found to the residual bound
        (:mod:`mountopt.batch.verify`): neither feasible nor proven infeasible, so with any of
        them the search proves neither optimality nor infeasibility.
    """

    best: np.ndarray | None
    objective: float
    ranked: list = field(default_factory=list)
    evaluated: int = 0
    feasible: int = 0
    pruned: int = 0
    orbits_skipped: int = 0
    seconds: float = 0.0
    violations: dict = field(default_factory=dict)
    closest: tuple | None = None
    closest_isolated: tuple | None = None
    closest_rated: tuple | None = None
    counts: dict = field(default_factory=lambda: {"isolation": 0, "load range": 0, "both": 0})
    robust_check: RobustCheck | None = None
    timed_out: bool = False
    blocking: dict = field(default_factory=dict)
    response_cut: int = 0
    symmetries: list = field(default_factory=list)
    candidates: list = field(default_factory=list)
    unjudged: int = 0


def _stiffness_ranges(evaluator: LayoutEvaluator) -> tuple[np.ndarray, np.ndarray]:
    """Per mount and candidate, the dynamic stiffness range over feasible loads, (m, T, 6)."""
    return evaluator.stiffness_bounds()


def search_types(
    evaluator: LayoutEvaluator,
    objective: str = "transmissibility",
    batch: int = 4096,
    keep: int = 5,
    use_bounds: bool = True,
    use_symmetry: bool = True,
    progress=None,
    robust: float | None = None,
    time_limit: float | None = None,
    diagnose: bool = False,
    report=None,
    workers: int = 1,
    scheduler=None,
) -> DiscreteResult:
    """Find the best type assignment at the evaluator's positions, exactly.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        Positions and design space.
    objective : {"transmissibility", "cost"}
        What to minimise.
    batch : int
        Nodes expanded per batched step.
    keep : int
        Number of best designs to return in ``ranked``.
    use_bounds, use_symmetry : bool
        Switch off pruning or orbit reduction (for checks against plain enumeration).
    progress : callable, optional
        Called with (designs done, designs in all).
    report : callable, optional
        Called after each batch of leaves with a dict: ``done``, ``total``, ``evaluated``,
        ``cut`` (by bounds), ``incumbent`` (best objective so far or None), ``seconds``.
    time_limit : float, optional
        Stop after this many seconds [s]; the result then has ``timed_out`` set and holds the
        best designs found so far (not proven optimal).
    robust : float, optional
        Stiffness tolerance (e.g. 0.15): a design counts as feasible only when the
        constraints hold for every mount stiffness within ±robust (see
        :func:`mountopt.optimize.robust.robust_screen`). The bounds stay sound: a robustly feasible
        design is feasible at nominal stiffness.
    diagnose : bool
        Record in ``blocking``, for every constraint, the best value reached by the designs
        that meet every other constraint (:func:`_diagnose`). Exact over the space: the
        frequency bounds cut only designs that fail isolation, so every design meeting
        isolation and the rest is screened; the isolation entry is exact only with
        ``use_bounds=False``.
    workers : int
        Processes searching subtrees in parallel and sharing the incumbent
        (:mod:`mountopt.optimize.parallel`); 1 searches in this process. ``ranked`` is the
        same for every count: the ``keep`` smallest (objective, choice) pairs.
    scheduler : str or distributed.Client, optional
        Search the subtrees as tasks of a Dask cluster instead (``tcp://host:port``, or
        ``local`` for a LocalCluster of ``workers`` processes; :mod:`mountopt.optimize.cluster`);
        ``ranked`` is again the same.

    Returns
    -------
    DiscreteResult
        The optimum (None if no design is feasible) and search statistics.
    """
    options = SearchOptions(objective, batch, keep, use_bounds, use_symmetry, robust, diagnose)
    if scheduler is not None and not diagnose:
        from .cluster import search_on_dask

        return search_on_dask(evaluator, options, scheduler, workers, time_limit, progress, report)
    if workers > 1 and not diagnose:
        from .parallel import search_in_parallel

        return search_in_parallel(evaluator, options, workers, time_limit, progress, report)
    start = time.perf_counter()  # the seeds (TypeSearch's set-up) count in the search's time
    search = TypeSearch(evaluator, options)
    return search.run(search.roots(), start, time_limit, progress, report)


@dataclass(frozen=True)
class SearchOptions:
    """The settings of one type search (see :func:`search_types`)."""

    objective: str = "transmissibility"
    batch: int = 4096
    keep: int = 5
    use_bounds: bool = True
    use_symmetry: bool = True
    robust: float | None = None
    diagnose: bool = False


class TypeSearch:
    """Depth-first branch and bound over the mount groups, in batches (module docstring).

    Parameters
    ----------
    evaluator : LayoutEvaluator
        Positions and design space.
    options : SearchOptions
        What to minimise and which bounds to use.
    shared : callable, optional
        ``shared(values)`` publishes this search's best ``keep`` objective values and returns
        the ``keep``-th smallest value found by every search sharing the incumbent (inf when
        fewer are known); used by :mod:`mountopt.optimize.parallel`.
    """

    def __init__(self, evaluator: LayoutEvaluator, options: SearchOptions, shared=None):
        self.evaluator, self.options, self.shared = evaluator, options, shared
        space = evaluator.space
        self.sizes = np.array(space.group_sizes)
        self.n_groups = len(self.sizes)
        self.perms = group_symmetries(space, evaluator) if options.use_symmetry else []
        self._frequency_bound_data()
        self._cost_bound_data()
        self.leaf = LeafBound(evaluator, options.objective)
        self.force = ForceBound(evaluator)
        self.b = evaluator.candidates.b
        self.seeds = self._seeds()
        self._fresh()

    def copy(self, shared=None) -> TypeSearch:
        """A new search with this one's bound data (symmetries, stiffness ranges, prices,
        seeds)."""
        other = copy.copy(self)
        other.shared = shared
        other.leaf = LeafBound(self.evaluator, self.options.objective)
        other._fresh()
        return other

    def _seeds(self) -> list[tuple[float, np.ndarray]]:
        """Feasible designs found before the search (:mod:`mountopt.optimize.incumbent`),
        (objective, choice) ascending; none for small spaces, without bounds, for the
        diagnosis and for the robust search (whose feasibility the nominal screen does not
        decide)."""
        options = self.options
        if (
            not options.use_bounds
            or options.diagnose
            or options.robust
            or self.evaluator.space.size <= incumbent.SEED_ABOVE
        ):
            return []
        evaluator = self.evaluator

        def canonical(designs: np.ndarray) -> np.ndarray:
            if not self.perms:
                return np.ones(len(designs), dtype=bool)
            return is_canonical(designs, self.perms)

        return incumbent.seeds(
            self._values,
            lambda d: evaluator.screen(d).feasible,
            canonical,
            self.sizes,
            options.keep,
        )

    def _values(self, designs: np.ndarray) -> np.ndarray:
        """The objective of each design, inf where it is not feasible or breaks a response
        bound (the screen and :func:`_objective` of the ranking), (D,)."""
        screen = self.evaluator.screen(designs)
        out = np.full(len(designs), np.inf)
        ok = np.flatnonzero(screen.feasible)
        if len(ok):
            values, within = _objective(
                self.evaluator, designs[ok], self.options.objective, screen.take(ok)
            )
            out[ok] = np.where(within & np.isfinite(values), values, np.inf)
        return out

    def _fresh(self) -> None:
        """No design seen yet."""
        self.result = DiscreteResult(best=None, objective=np.inf, symmetries=self.perms)
        self.result.violations = dict.fromkeys(
            ("isolation", "load range", "static deflection", "tilt", "response bound"), 0
        )
        self.ranked: list[tuple[float, np.ndarray]] = []
        self.best_score = np.inf  # distance to feasibility of the closest infeasible design
        self.done = 0
        self.outside = np.inf  # keep-th best value known to the other searches
        keep = self.options.keep
        # keep-th best of the seeds (distinct feasible canonical designs): a sound threshold
        self.seeded = self.seeds[keep - 1][0] if len(self.seeds) >= keep else np.inf
        self._node_cache = None  # the last frequency cut's matrices (_stiffest)

    # -- set-up ----------------------------------------------------------------------------------
    def roots(self, depth: int = 0) -> np.ndarray:
        """Every prefix of ``depth`` groups, (N, depth), in lexicographic order."""
        if depth == 0:
            return np.zeros((1, 0), dtype=np.int64)
        sizes = tuple(int(n) for n in self.sizes[:depth])
        index = np.arange(int(np.prod(sizes)))
        return np.stack(np.unravel_index(index, sizes), axis=1).astype(np.int64)

    def _frequency_bound_data(self) -> None:
        """Per mount and group, the softest and stiffest operating stiffness; the window."""
        evaluator = self.evaluator
        self.k_lo, self.k_hi = _stiffness_ranges(evaluator)
        self.members = [np.array(g) for g in evaluator.space.groups]
        self.group_lo = [
            self.k_lo[g][:, : self.sizes[i]].min(axis=1) for i, g in enumerate(self.members)
        ]
        self.group_hi = [
            self.k_hi[g][:, : self.sizes[i]].max(axis=1) for i, g in enumerate(self.members)
        ]
        self.windows = isolation_windows(evaluator)

    def _cost_bound_data(self) -> None:
        """Per group and candidate the price of all its mounts; cheapest completions."""
        self.prices = None
        if self.options.objective != "cost" or not self.options.use_bounds:
            return
        space = self.evaluator.space
        if any(c.price is None for m in space.mounts for c in m.candidates):
            return  # cost is undefined: the ranking refuses it by name (objective_values)
        self.prices = [
            np.array(
                [sum(space.mounts[m].candidates[t].price for m in g) for t in range(self.sizes[i])]
            )
            for i, g in enumerate(space.groups)
        ]
        cheapest = np.array([p.min() for p in self.prices])
        self.completion_cost = np.concatenate([np.cumsum(cheapest[::-1])[::-1], [0.0]])

    # -- the walk --------------------------------------------------------------------------------
    def run(self, roots, start, time_limit=None, progress=None, report=None) -> DiscreteResult:
        """Search every completion of ``roots`` (prefixes of equal depth); the result."""
        total = len(roots) * int(np.prod(self.sizes[roots.shape[1] :]))
        stack: list[np.ndarray] = [roots]
        while stack:
            if time_limit is not None and time.perf_counter() - start > time_limit:
                self.result.timed_out = True
                break
            nodes = self._next_batch(stack)
            if nodes.shape[1] < self.n_groups:
                children = self._expand(nodes)
                if len(children):
                    stack.append(children)
                continue
            self._evaluate(nodes)
            self.done += len(nodes)
            if progress is not None:
                progress(self.done, total)
            if report is not None:
                report(self._state(total, start))
        if self.result.timed_out:  # not proven: the seeds may be better than what was reached
            known = {tuple(int(x) for x in c) for _, c in self.ranked}
            extra = [(v, c) for v, c in self.seeds if tuple(int(x) for x in c) not in known]
            self.ranked = _within_tie(self.ranked + extra, self.options.keep)
        return self._finish(start)

    def _next_batch(self, stack: list[np.ndarray]) -> np.ndarray:
        """The first ``batch`` nodes of the newest array (arrays are ordered best first)."""
        nodes = stack.pop()
        if len(nodes) > self.options.batch:
            stack.append(nodes[self.options.batch :])
            nodes = nodes[: self.options.batch]
        return nodes

    def _expand(self, nodes: np.ndarray) -> np.ndarray:
        """The children of ``nodes`` that no bound cuts, the most promising first."""
        self._share()
        depth = nodes.shape[1]
        size = self.sizes[depth]
        children = np.repeat(nodes, size, axis=0)
        children = np.hstack([children, np.tile(np.arange(size), len(nodes))[:, None]])
        below = int(np.prod(self.sizes[depth + 1 :]))
        if self.prices is not None:
            children = self._cut(children, self._cost_cut(children), below)
        if self.options.use_bounds and len(self.windows) and depth + 1 < self.n_groups:
            children = self._cut(children, self._frequency_cut(children), below)
        if (
            self.options.use_bounds
            and not self.options.diagnose  # the diagnosis reads every design's T
            and self.force.active
            and depth + 1 < self.n_groups
        ):
            children = self._cut(children, self._force_cut(children), below)
        if self.prices is not None and len(children):
            # Cheapest first (the next batch is taken from the front): an early incumbent cuts
            # more.
            order = np.argsort(self._partial_cost(children), kind="stable")
            children = children[order]
        elif len(children) > 1 and depth + 1 <= self.n_groups - ORDER_ABOVE:
            children = self._best_first(children)
        return children

    def _best_first(self, children: np.ndarray) -> np.ndarray:
        """Children ordered by the response objective of a representative completion at the
        first stage's grid points (:meth:`LeafBound.first_points`): the rest of the groups
        as in the best design known, or their middle type before one is known. An order only:
        every child is still searched, so it needs no proof; a good incumbent found early lets
        the leaf cascade cut more."""
        objective = self.options.objective
        if not self.options.use_bounds or objective not in self.leaf.quantities:
            return children
        depth = children.shape[1]
        if self.ranked or self.seeds:
            rest = np.asarray((self.ranked or self.seeds)[0][1])[depth:]
        else:
            rest = self.sizes[depth:] // 2
        reps = np.hstack([children, np.broadcast_to(rest, (len(children), len(rest)))])
        points = self.leaf.first_points(self.ranked)
        value = subset_values(self.evaluator, reps, {objective}, points)[objective]
        order = np.argsort(np.where(np.isfinite(value), value, np.inf), kind="stable")
        return children[order]

    def _cut(self, children: np.ndarray, cut: np.ndarray, below: int) -> np.ndarray:
        """Drop the cut children, counting the designs under them."""
        if not cut.any():
            return children
        self.result.pruned += int(cut.sum()) * below
        self.done += int(cut.sum()) * below
        return children[~cut]

    def threshold(self) -> float:
        """The ``keep``-th best objective known (inf when fewer designs are known)."""
        keep = self.options.keep
        local = self.ranked[keep - 1][0] if len(self.ranked) >= keep else np.inf
        return min(local, self.outside, self.seeded)

    def _share(self) -> None:
        if self.shared is not None:
            self.outside = self.shared([v for v, _ in self.ranked[: self.options.keep]])

    # -- bounds ----------------------------------------------------------------------------------
    def _partial_cost(self, prefixes: np.ndarray) -> np.ndarray:
        total = np.zeros(len(prefixes))
        for g in range(prefixes.shape[1]):
            total += self.prices[g][prefixes[:, g]]
        return total

    def _cost_cut(self, children: np.ndarray) -> np.ndarray:
        """Cost is additive: chosen prices plus the cheapest completion bound every leaf."""
        threshold = self.threshold()
        if not np.isfinite(threshold):
            return np.zeros(len(children), dtype=bool)
        bound = self._partial_cost(children) + self.completion_cost[children.shape[1]]
        return bound > threshold * (1 + 2 * TIE)

    def _ranges(self, prefixes: np.ndarray, low: np.ndarray, high: np.ndarray) -> tuple:
        """Per prefix and mount, the least and the largest of a per-candidate value (m, T, 6)
        over every completion: the chosen candidate's, or the extremes of its group."""
        depth = prefixes.shape[1]
        lo = np.zeros((len(prefixes), low.shape[0], 6))
        hi = np.zeros_like(lo)
        for g, members in enumerate(self.members):
            if g < depth:
                lo[:, members] = low[members[None, :], prefixes[:, g][:, None]]
                hi[:, members] = high[members[None, :], prefixes[:, g][:, None]]
            else:
                lo[:, members] = low[members][:, : self.sizes[g]].min(axis=1)
                hi[:, members] = high[members][:, : self.sizes[g]].max(axis=1)
        return lo, hi

    def _force_cut(self, prefixes: np.ndarray) -> np.ndarray:
        """Prefixes whose every completion has T above the keep-th best or above
        ``max_transmissibility``, or the floor force above the keep-th best
        (:mod:`mountopt.optimize.nodebound`, then :mod:`mountopt.optimize.centrebound` on the
        prefixes it leaves; strict, with margin)."""
        limit = np.inf
        if self.options.objective == "transmissibility":
            limit = self.threshold() * (1 + 2 * TIE)
        bound = self.evaluator.space.problem.design.max_transmissibility
        if bound is not None:
            limit = min(limit, bound * (1 + 2 * TIE))
        floor = np.inf
        if self.options.objective == "floor_force" and self.force.floor_active:
            floor = self.threshold() * (1 + 2 * TIE)
        cut = np.zeros(len(prefixes), dtype=bool)
        if not (np.isfinite(limit) or np.isfinite(floor)) or not len(prefixes):
            return cut
        lo, hi, lam_top = self._stiffest(prefixes)
        b_lo, b_hi = self._ranges(prefixes, self.b, self.b)
        for quantity, value in (("transmissibility", limit), ("floor_force", floor)):
            if not np.isfinite(value):
                continue
            cut |= self.force.lower_bound(lo, hi, b_lo, b_hi, lam_top, quantity) > value
            # then the expansion about each node's centre (tighter near the modes) on the rest
            rest = np.flatnonzero(~cut)
            boxes = (lo[rest], hi[rest], b_lo[rest], b_hi[rest])
            q, lam = self.force.q, lam_top[rest]
            cut[rest] = (
                centre_bound(self.evaluator, q, boxes, lam, limit=value, quantity=quantity) > value
            )
        return cut

    def _stiffest(self, prefixes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Stiffness ranges of ``prefixes`` (:meth:`_ranges`) and the largest eigenvalue of
        the stiffest completion's Ĉ [rad²/s²], taken from the frequency cut just made on
        these prefixes' parents' children where it left them (the same matrices)."""
        cached, self._node_cache = self._node_cache, None
        if cached is not None:
            children, cut, lo, hi, lam_hi = cached
            kept = ~cut
            if len(prefixes) == int(kept.sum()) and np.array_equal(prefixes, children[kept]):
                return lo[kept], hi[kept], lam_hi[kept, -1]
        lo, hi = self._ranges(prefixes, self.k_lo, self.k_hi)
        lam_top = np.linalg.eigvalsh(self.evaluator._stiffness(hi, whitened=True))[:, -1]
        return lo, hi, lam_top

    def _frequency_cut(self, prefixes: np.ndarray) -> np.ndarray:
        """Prefixes every completion of which has a natural frequency in the window (Loewner
        order between the softest and the stiffest completion)."""
        evaluator = self.evaluator
        lo, hi = self._ranges(prefixes, self.k_lo, self.k_hi)
        lam_lo = np.linalg.eigvalsh(evaluator._stiffness(lo, whitened=True))
        lam_hi = np.linalg.eigvalsh(evaluator._stiffness(hi, whitened=True))
        cut = inside_a_window(lam_lo, lam_hi, self.windows)
        self._node_cache = (prefixes, cut, lo, hi, lam_hi)  # for the force cut (_stiffest)
        return cut

    # -- leaves ----------------------------------------------------------------------------------
    def _evaluate(self, nodes: np.ndarray) -> None:
        """Screen a batch of complete assignments and rank the feasible ones."""
        self._share()
        leaves = self._canonical(nodes)
        if not len(leaves):
            return
        result = self.result
        screen = self._screen(leaves)  # nominal stiffness
        self._bookkeep(screen, leaves)
        ok = screen.feasible
        if ok.any() and self.options.use_bounds and not self.options.diagnose:
            ok = self._leaf_bound(leaves, ok, screen)
        if ok.any():
            self._rank(leaves[ok], screen.take(np.flatnonzero(ok)))
        result.evaluated += len(leaves)

    def _screen(self, leaves: np.ndarray) -> Evaluation:
        """The screen of a batch of leaves, with the isolation verdict by inertia where the
        engine proves it (:attr:`~mountopt.batch.BatchEvaluator.proves_isolation`) and the
        natural frequencies only of the designs whose closest-infeasible bookkeeping reads
        them (:meth:`_frequency_rows`; nan elsewhere). The flags, hence every cut and the
        ranking, are those of the full screen; the diagnosis reads every frequency."""
        evaluator = self.evaluator
        if self.options.diagnose or not evaluator.proves_isolation:
            return evaluator.screen(leaves)
        screen = evaluator.screen(leaves, frequencies=False)
        return evaluator.with_frequencies(screen, self._frequency_rows(screen))

    def _frequency_rows(self, screen: Evaluation) -> np.ndarray:
        """The designs whose frequencies :mod:`mountopt.optimize.closest` needs, (indices).

        With one forcing range its window depth enters the distance to feasibility
        (``infeasibility``) and the nearest rated design (``track_closest``); a design that
        meets isolation has no frequency in the window, so depth 0 and a distance that is its
        count of broken static constraints, both exact without its frequencies (nan reads as
        outside the window). A design failing isolation needs them when it is rated and no
        rated design at depth 0 is known, or when its static count alone is below the
        closest distance known (a depth only adds to it, and only a strictly smaller distance
        replaces the closest). With several ranges neither reads frequencies."""
        if self.evaluator.study.speed_range_hz is None:
            return np.zeros(0, dtype=int)
        failing = ~screen.isolation_ok
        static = (~screen.load_ok).astype(int) + (~screen.deflection_ok) + (~screen.tilt_ok)
        need = failing & ~screen.feasible & (static < self.best_score)
        rated = self.result.closest_rated
        if rated is None or rated[2] > 0:
            need |= failing & screen.load_ok
        return np.flatnonzero(need)

    def _canonical(self, leaves: np.ndarray) -> np.ndarray:
        """One design per mirror orbit."""
        if not self.perms:
            return leaves
        canonical = is_canonical(leaves, self.perms)
        self.result.orbits_skipped += int((~canonical).sum())
        return leaves[canonical]

    def _bookkeep(self, screen: Evaluation, leaves: np.ndarray) -> None:
        """Constraint counts and the designs closest to feasibility."""
        evaluator, result = self.evaluator, self.result
        if screen.unjudged is not None:
            result.unjudged += int(screen.unjudged.sum())
        record_violations(result, screen, leaves)
        track_closest(result, screen, leaves, evaluator)
        if self.options.diagnose:
            diagnose_leaves(result, screen, leaves, evaluator)
        ok = screen.feasible
        if not ok.all():
            score = infeasibility(screen, evaluator)
            i = int(np.argmin(np.where(ok, np.inf, score)))
            if score[i] < self.best_score:
                self.best_score = score[i]
                result.closest = (leaves[i].copy(), screen_row(screen, i))
        self._complete_rows()

    def _complete_rows(self) -> None:
        """Give the recorded closest designs their frequencies where the screen left them
        out (:meth:`_screen`): one full screen of that design."""
        result = self.result
        for name in ("closest", "closest_isolated", "closest_rated"):
            item = getattr(result, name)
            if item is None or item[1]["frequency_hz"] is None:
                continue
            if np.isnan(item[1]["frequency_hz"]).any():
                full = self.evaluator.screen(item[0][None])
                item[1]["frequency_hz"] = full.frequency_hz[0]
                item[1]["isolation_ratio"] = full.isolation_ratio[0]

    def _leaf_bound(self, leaves: np.ndarray, ok: np.ndarray, screen: Evaluation) -> np.ndarray:
        """Sound leaf bound (:mod:`mountopt.optimize.leafbound`): the objective on subsets of
        its grid is at most its max over all of it; designs it puts above the keep-th best
        (or beyond a response bound) are not evaluated in full. Strictly above: ties stay, so
        ``ranked`` does not depend on the order of the search."""
        if not self.leaf.active:
            return ok
        rows = screen.take(np.flatnonzero(ok))  # its static state is reused
        cut = self.leaf.cut(leaves[ok], rows, self.threshold(), self.ranked)
        if not cut.any():
            return ok
        self.result.response_cut += int(cut.sum())
        ok = ok.copy()
        ok[np.flatnonzero(ok)[cut]] = False
        return ok

    def _rank(self, feasible: np.ndarray, screen: Evaluation) -> None:
        """Objectives of screened-feasible designs; keep the best (objective, choice)."""
        values, within = _objective(self.evaluator, feasible, self.options.objective, screen)
        self.result.violations["response bound"] += int((~within).sum())
        feasible, values = feasible[within], values[within]
        keep = self.options.keep
        if self.options.robust and len(values):
            robust = self.options.robust
            feasible, values = _robust_entrants(
                self.result, self.evaluator, feasible, values, self.ranked, keep, robust
            )
        self.ranked.extend((float(v), c.copy()) for v, c in zip(values, feasible, strict=True))
        self.ranked = _within_tie(self.ranked, keep)
        if self.options.use_bounds and len(values):
            self.leaf.learn(np.array([c for _, c in self.ranked[:keep]]))
        self.result.feasible += len(values)
        self._share()

    def _state(self, total: int, start: float) -> dict:
        result = self.result
        known = [v for v, _ in self.ranked[:1] + self.seeds[:1]]  # the seeds are feasible too
        return {
            "done": self.done,
            "total": total,
            "evaluated": result.evaluated,
            "cut": result.pruned + result.response_cut,
            "incumbent": min(known) if known else None,
            "seconds": time.perf_counter() - start,
        }

    def _finish(self, start: float) -> DiscreteResult:
        return settle(self.evaluator, self.options, self.result, self.ranked, start)


#: At most this many final candidates are re-evaluated each alone by :func:`settle`.
ALONE = 256
#: Children are ordered best-first (:meth:`TypeSearch._best_first`) down to this many groups
#: above the leaves: one representative per child, so ordering nearer the leaves would cost a
#: share of the leaves' own evaluation (1/size of it per level).
ORDER_ABOVE = 3
#: Designs kept beyond ``keep`` for ties at the keep-th value (more: plain truncation, and
#: which of the tied designs are listed may then depend on the search order).
TIE_CAP = 1000


def _within_tie(ranked: list, keep: int) -> list:
    """The best ``keep`` (objective, choice) pairs and those tying the keep-th within
    :data:`TIE`."""
    ranked.sort(key=lambda item: (item[0], tuple(item[1])))
    if len(ranked) <= keep:
        return ranked
    limit = ranked[keep - 1][0] * (1 + TIE)
    tied = keep
    while tied < min(len(ranked), keep + TIE_CAP) and ranked[tied][0] <= limit:
        tied += 1
    return ranked[:tied]


def settle(evaluator, options: SearchOptions, result: DiscreteResult, ranked, start):
    """The final ``ranked``: the candidates' objectives evaluated once more, those near the
    ``keep``-th each alone (so the floats depend neither on the batches of the search nor on
    which other candidates it kept), sorted by (objective, choice), the first ``keep``."""
    if ranked:
        choices = np.array(sorted({tuple(int(x) for x in c) for _, c in ranked}), dtype=np.int64)
        values, _ = _objective(evaluator, choices, options.objective)
        # The floats of a batch depend in the last bits on its other designs (BLAS blocking),
        # and the candidates differ between searches (workers, batches): the designs within
        # the tie band of the keep-th are evaluated once more, each alone.
        order = np.lexsort((np.arange(len(values)), values))
        limit = values[order[min(options.keep, len(values)) - 1]] * (1 + 1e3 * TIE)
        near = values <= limit
        final, final_values = choices[near], values[near]
        if len(final) <= ALONE:  # else (enumeration's keep, mass ties): one batch
            final_values = [
                float(_objective(evaluator, c[None], options.objective)[0][0]) for c in final
            ]
        ranked = sorted(
            zip(np.asarray(final_values).tolist(), final, strict=True),
            key=lambda i: (i[0], tuple(i[1])),
        )
        ranked = ranked[: options.keep]
        result.objective, result.best = ranked[0]
    result.ranked = ranked
    result.seconds = time.perf_counter() - start
    return result


def isolation_windows(evaluator: LayoutEvaluator) -> np.ndarray:
    """The forbidden windows of the natural frequencies in ω², one row per forcing range,
    (W, 2) [rad²/s²]: [(2π f_lo / r)², (2π f_hi · r)²] of each range's excitation frequencies
    (its speeds times its orders), the windows the screen's isolation test uses
    (:attr:`~mountopt.batch.BatchEvaluator.isolation_windows`); empty without forcing ranges."""
    windows = evaluator.isolation_windows
    if not windows:
        return np.zeros((0, 2))
    return (2 * np.pi * np.asarray(windows, dtype=float)) ** 2


def inside_a_window(lam_lo: np.ndarray, lam_hi: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """Whether some mode's whole interval [λ_lo, λ_hi] lies inside some window, (N,).

    Every completion of a node then has that mode inside that window (Loewner order: its
    λ_i lies in [λ_i(softest), λ_i(stiffest)]), so it fails isolation; ``lam_lo``, ``lam_hi``
    are (N, n) [rad²/s²], ``windows`` from :func:`isolation_windows`.
    """
    cut = np.zeros(len(lam_lo), dtype=bool)
    for w0, w1 in windows:
        cut |= np.any((lam_lo >= w0) & (lam_hi <= w1), axis=1)
    return cut


def _robust_entrants(result, evaluator, leaves, values, ranked, keep, robust, chunk=64):
    """The nominal-feasible designs that are robustly feasible and would enter the best
    ``keep``, checked best-first in chunks (a robustly feasible design is feasible at
    nominal stiffness, so no other design can enter)."""
    order = np.argsort(values, kind="stable")
    leaves, values = leaves[order], values[order]
    kept_leaves, kept_values = [], []
    for start in range(0, len(values), chunk):
        best_so_far = sorted([v for v, _ in ranked] + kept_values)
        if len(best_so_far) >= keep and values[start] > best_so_far[keep - 1]:
            break
        part = leaves[start : start + chunk]
        check, result.robust_check = robust_screen(evaluator, part, robust)
        if check.unjudged is not None:  # nominal-feasible, but a vertex left unverified
            result.unjudged += int(check.unjudged.sum())
        kept_leaves.extend(part[check.feasible])
        kept_values.extend(values[start : start + chunk][check.feasible].tolist())
    if not kept_values:
        return leaves[:0], values[:0]
    return np.array(kept_leaves), np.array(kept_values)
