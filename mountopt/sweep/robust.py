"""Robustness of the best designs to the stiffness tolerance of the rubber.

Each mount of a design gets its own stiffness factor a, drawn uniformly from [1 − tol,
1 + tol] (a Shore A hardness tolerance of the rubber makes every mount of a batch somewhat
softer or stiffer than the catalogue). A factor scales all of the mount's catalogue stiffness
values and, for a type with a force–deflection curve, the curve's forces; damping is left as
catalogued. Every sample is re-screened from scratch by the evaluator — static load split,
natural frequencies, constraint flags — and its responses are recomputed, all samples of all
designs in one batch (:class:`mountopt.batch.BatchEvaluator`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..batch import BatchEvaluator, per_mount
from ..optimize.space import design_space
from .table import MAXIMISED, free_mounts

if TYPE_CHECKING:
    import pandas as pd

    from ..model import Problem

__all__ = ["robustness"]


def robustness(
    problem: Problem,
    designs: Sequence[int],
    tolerance: float,
    samples: int = 200,
    seed: int = 0,
    method: str = "auto",
) -> pd.DataFrame:
    """Worst case and share of feasible samples of designs under stiffness scatter.

    Parameters
    ----------
    problem : Problem
        The problem swept.
    designs : sequence of int
        Design ids (flat indices over the group sizes, as in the ``design`` column).
    tolerance : float
        Relative stiffness tolerance, 0 < tol < 1 (0.15 for ±15 %) [-].
    samples : int
        Random stiffness assignments per design.
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same samples.
    method : {"auto", "modal", "direct"}
        How the responses are computed.

    Returns
    -------
    pandas.DataFrame
        One row per design: ``design``, the free mounts' types, ``objective`` (nominal),
        ``worst_objective`` (the largest over the samples; the smallest for a maximised
        objective) and ``mean_objective``, ``feasible_share`` (fraction of samples meeting
        every constraint) [-], ``unjudged`` (samples whose static point with the
        force–deflection curves was not verified, :mod:`mountopt.batch.verify`: counted as
        not feasible, so with any ``feasible_share`` is a lower bound),
        ``worst_isolation_ratio`` [-] and ``worst_load_margin_n`` [N] (the smallest load
        margin of any mount in any sample). Floor-motion objectives are not re-evaluated
        (nan).
    """
    from threadpoolctl import threadpool_limits

    if not 0 < tolerance < 1:
        raise ValueError(f"the tolerance must lie between 0 and 1 (got {tolerance})")
    if samples < 1:
        raise ValueError(f"samples must be at least 1 (got {samples})")
    with threadpool_limits(limits=1, user_api="blas"):
        return _robustness(problem, designs, tolerance, samples, seed, method)


def _robustness(problem, designs, tolerance, samples, seed, method) -> pd.DataFrame:
    import pandas as pd

    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    ids = np.asarray(list(designs), dtype=np.int64)
    count, m = len(ids), len(space.mounts)
    groups = np.stack(np.unravel_index(ids, space.group_sizes), axis=1).reshape(count, -1)
    choice = space.mount_indices(groups)
    rng = np.random.default_rng(seed)
    scale = rng.uniform(1 - tolerance, 1 + tolerance, size=(count * samples, m))
    rep_groups = np.repeat(groups, samples, axis=0)
    rep = np.repeat(choice, samples, axis=0)
    design = problem.design

    def evaluate(g, c, factors):
        screen = evaluator.screen(g, factors)
        force, disp = evaluator.responses(screen=screen, method=method)
        ok = screen.feasible.copy()
        if design.max_transmissibility is not None:
            ok &= ~(force > design.max_transmissibility)
        if design.max_displacement is not None:
            ok &= ~(disp > design.max_displacement)
        cost = per_mount(evaluator.candidates.price, c).sum(axis=1)
        nan = np.full(len(c), np.nan)
        decoupling = nan if screen.decoupling is None else screen.decoupling
        if design.objective == "floor_force":
            value = evaluator.floor_force(screen=screen)
            return screen, ok, value
        value = {
            "transmissibility": force,
            "displacement": disp,
            "cost": cost,
            "decoupling": decoupling,
        }.get(design.objective, nan)
        return screen, ok, value

    _, ok0, value0 = evaluate(groups, choice, None)
    screen, ok, value = evaluate(rep_groups, rep, scale)
    value = value.reshape(count, samples)
    limits = per_mount(evaluator.candidates.load_range, rep)
    margin = np.minimum(screen.load - limits[..., 0], limits[..., 1] - screen.load)
    margin = np.where(np.isfinite(margin), margin, np.inf).reshape(count, -1)
    ratio = np.where(np.isnan(screen.isolation_ratio), np.inf, screen.isolation_ratio)
    ratio = ratio.reshape(count, samples).min(axis=1)
    columns: dict[str, object] = {"design": ids}
    for i in free_mounts(space):
        names = [c.name for c in space.mounts[i].candidates]
        columns[space.mounts[i].name] = [names[t] for t in choice[:, i]]
    columns["objective"] = value0
    columns["nominal_feasible"] = ok0
    worst = value.min(axis=1) if design.objective in MAXIMISED else value.max(axis=1)
    columns["worst_objective"] = worst
    columns["mean_objective"] = value.mean(axis=1)
    columns["feasible_share"] = ok.reshape(count, samples).mean(axis=1)
    # samples whose static point with the curves was not verified: counted as not feasible
    # above, so with any the share is a lower bound (mountopt.batch.verify)
    unjudged = np.zeros(len(rep), dtype=bool) if screen.unjudged is None else screen.unjudged
    columns["unjudged"] = unjudged.reshape(count, samples).sum(axis=1)
    columns["worst_isolation_ratio"] = np.where(np.isinf(ratio), np.nan, ratio)
    worst_margin = margin.min(axis=1)
    columns["worst_load_margin_n"] = np.where(np.isinf(worst_margin), np.nan, worst_margin)
    return pd.DataFrame(columns)
