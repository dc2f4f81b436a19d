"""Sound leaf bounds on the response objectives: maxima over subsets of their grids.

Every response objective and response bound of the search is a maximum over a grid of points,
each point's value computed on its own: the floor-force ratio T, the design-point displacement
and the ``floor_force`` over the 101 running speeds of every operating range; the floor
transmissibility and floor motion over each floor excitation's judging grid (101 points).
The maximum over any subset of a grid's points is at most the maximum over all of them, so it
is a lower bound of the objective. A design whose subset value lies strictly above the
``keep``-th best objective known, or above a response bound (``max_transmissibility``,
``max_displacement``, ``max_floor_motion``), can neither enter the best designs nor be
feasible, and is not evaluated in full.

The cascade (:class:`LeafBound`): first at the one or two grid points where the current best
designs attain their maxima (learnt from the incumbents, since designs near them tend to peak
at the same point; before any is known, point 0, the low end of the band: the resonant side of
an isolated machine), then at the 16 points of :data:`BOUND_SPEEDS`, and then in full by the
search's ranking. Each stage evaluates only the designs the previous stage left. Which points
are chosen matters for speed only, never for soundness: every stage's value is a maximum over
a subset of the same grid.

Cuts are strict with a relative margin of 2·:data:`TIE`: the subset's values are computed in
another batch shape than the full objective and can differ from it in the last bits, so a
design tying the ``keep``-th best (or exactly at a response bound) is never cut, and the
search's ``ranked`` does not depend on the order of evaluation.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from .evaluate import Evaluation, LayoutEvaluator

__all__ = ["BOUND_SPEEDS", "GRID_POINTS", "TIE", "LeafBound", "speed_subset_bound"]

#: Relative band of objective values treated as ties [-]: the same design's objective differs
#: by a few ulp (≈1e-16) between batches of other shapes, far below this.
TIE = 1e-12
#: Points of every grid (DESIGN §5: 101 running speeds; 101 floor-grid frequencies).
GRID_POINTS = 101
#: Indices into the 101 running speeds of the second stage: dense at the low end of the band,
#: where an isolated machine's floor force peaks (above its suspension modes), and the ends.
BOUND_SPEEDS = np.array([0, 1, 2, 3, 4, 6, 8, 11, 15, 20, 27, 36, 48, 64, 82, 100])
#: Quantities read over the running speeds, and over the floor excitations' grids.
RUNNING = ("transmissibility", "displacement", "floor_force")
FLOOR = ("floor_transmissibility", "floor_motion")
#: Incumbents whose worst grid points are remembered (a cache, bounded).
MEMORY = 4096


def speed_subset_bound(
    evaluator: LayoutEvaluator, leaves: np.ndarray, screen: Evaluation | None = None
) -> tuple:
    """(T, displacement) over :data:`BOUND_SPEEDS` only: lower bounds of the objective's max
    over all 101 speeds (a max over a subset of a set is at most the max over the set).
    ``screen``: a nominal screen of ``leaves`` whose static state is reused."""
    return evaluator.responses(leaves, screen=screen, speeds=BOUND_SPEEDS)


def subset_values(
    evaluator: LayoutEvaluator,
    leaves: np.ndarray,
    quantities: set[str],
    points: np.ndarray,
    screen: Evaluation | None = None,
) -> dict[str, np.ndarray]:
    """Each quantity's maximum over the grid points ``points`` only, per design (D,).

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The evaluator.
    leaves : numpy.ndarray
        Per-group choices, (D, n_groups).
    quantities : set of str
        Names from :data:`RUNNING` and :data:`FLOOR`.
    points : numpy.ndarray
        Indices into the 101-point grids.
    screen : Evaluation, optional
        A nominal screen of ``leaves`` (its static state is reused).

    Returns
    -------
    dict
        Quantity → lower bound of its full value (nan where the problem does not define it).
    """
    out: dict[str, np.ndarray] = {}
    if "floor_force" in quantities:
        running = evaluator.running_responses(leaves, screen=screen, speeds=points)
        out.update(
            transmissibility=running.transmissibility,
            displacement=running.displacement,
            floor_force=running.floor_force,
        )
    elif quantities & set(RUNNING):
        out["transmissibility"], out["displacement"] = evaluator.responses(
            leaves, screen=screen, speeds=points
        )
    if quantities & set(FLOOR):
        out["floor_transmissibility"], out["floor_motion"] = evaluator.floor_responses(
            leaves, screen=screen, points=points
        )
    return {q: out[q] for q in quantities}


class LeafBound:
    """The cascade of speed-subset cuts of one search (module docstring).

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The evaluator.
    objective : str
        The search's objective.
    """

    def __init__(self, evaluator: LayoutEvaluator, objective: str) -> None:
        self.evaluator = evaluator
        self.objective = objective
        design = evaluator.space.problem.design
        #: Response bounds, quantity → limit.
        self.bounds = {
            q: v
            for q, v in (
                ("transmissibility", design.max_transmissibility),
                ("displacement", design.max_displacement),
                ("floor_motion", design.max_floor_motion),
            )
            if v is not None
        }
        self.quantities = set(self.bounds)
        if objective in RUNNING or objective in FLOOR:
            self.quantities.add(objective)
        # The quantity whose worst point is learnt from the incumbents.
        self.lead = objective if objective in self.quantities else next(iter(self.bounds), None)
        self.worst: dict[tuple, int] = {}

    @property
    def active(self) -> bool:
        """Whether the problem has a response quantity to cut on."""
        return bool(self.quantities)

    def limits(self, threshold: float) -> dict[str, float]:
        """Per quantity, the value above which a design is cut: the ``keep``-th best for the
        objective, the bound for a bounded response, the smaller of the two when both apply
        (each with the margin of the module docstring); inf where nothing applies."""
        out = {q: np.inf for q in self.quantities}
        for q, value in self.bounds.items():
            out[q] = value * (1 + 2 * TIE)
        if self.objective in out and np.isfinite(threshold):
            out[self.objective] = min(out[self.objective], threshold * (1 + 2 * TIE))
        return out

    def stages(self, ranked: list) -> list[np.ndarray]:
        """The grid points of each stage: the incumbents' worst points, then BOUND_SPEEDS."""
        first = self.first_points(ranked)
        second = np.setdiff1d(BOUND_SPEEDS, first)
        return [first, second]

    def first_points(self, ranked: list) -> np.ndarray:
        """The one or two points where most of the incumbents attain their maxima (point 0
        before any incumbent is known)."""
        counts = Counter(
            self.worst[key]
            for key in (tuple(int(x) for x in c) for _, c in ranked)
            if key in self.worst
        )
        if not counts:
            return np.array([0])
        return np.array(sorted(p for p, _ in counts.most_common(2)))

    def cut(
        self, leaves: np.ndarray, screen: Evaluation, threshold: float, ranked: list
    ) -> np.ndarray:
        """Designs some stage proves unable to enter the best few or to be feasible, (D,).

        Parameters
        ----------
        leaves : numpy.ndarray
            Screened-feasible designs, (D, n_groups).
        screen : Evaluation
            Their nominal screen (static state reused).
        threshold : float
            The ``keep``-th best objective known (inf before).
        ranked : list
            The search's best (objective, choice) pairs so far.
        """
        cut = np.zeros(len(leaves), dtype=bool)
        limits = self.limits(threshold)
        wanted = {q for q, v in limits.items() if np.isfinite(v)}
        if not wanted or not len(leaves):
            return cut
        alive = np.arange(len(leaves))
        points = np.zeros(0, dtype=int)
        for stage in self.stages(ranked):
            points = np.union1d(points, stage)  # each stage's max covers the earlier points
            values = subset_values(
                self.evaluator, leaves[alive], wanted, points, screen.take(alive)
            )
            out = np.zeros(len(alive), dtype=bool)
            for q in wanted:
                out |= values[q] > limits[q]  # nan (undefined) compares False: never cut
            cut[alive[out]] = True
            alive = alive[~out]
            if not len(alive):
                break
        return cut

    def learn(self, choices: np.ndarray) -> None:
        """Remember the grid point at which each of ``choices`` attains its maximum of the
        lead quantity (those not known yet)."""
        if self.lead is None:
            return
        keys = [tuple(int(x) for x in c) for c in choices]
        new = [i for i, key in enumerate(keys) if key not in self.worst]
        if not new:
            return
        if len(self.worst) > MEMORY:
            self.worst.clear()
        profile = self._profile(np.asarray(choices)[new])
        if profile.shape[1] == 0:
            return
        top = np.argmax(np.where(np.isfinite(profile), profile, -np.inf), axis=1)
        for i, point in zip(new, top.tolist(), strict=True):
            self.worst[keys[i]] = int(point)

    def _profile(self, choices: np.ndarray) -> np.ndarray:
        """The lead quantity at every grid point, (D, 101)."""
        evaluator, lead = self.evaluator, self.lead
        if lead in ("transmissibility", "displacement") and evaluator.constant_forces:
            force, disp = evaluator.responses(choices, profile=True)
            return force if lead == "transmissibility" else disp
        columns = [
            subset_values(evaluator, choices, {lead}, np.array([p]))[lead]
            for p in range(GRID_POINTS)
        ]
        return np.stack(columns, axis=1)
