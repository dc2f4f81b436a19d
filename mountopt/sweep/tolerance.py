"""``mountopt.tolerance_study``: how the best designs of a sweep stand up to rubber scatter.

A thin front door to :func:`mountopt.sweep.robust.robustness`, which does the work: designs
may be named by sweep rows, design ids or ``{mount: type}`` assignments.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..optimize.space import design_space
from .robust import robustness

if TYPE_CHECKING:
    import pandas as pd

    from ..model import Problem

__all__ = ["design_ids", "tolerance_study"]


def design_ids(problem: Problem, designs: Any) -> list[int]:
    """Sweep design ids of designs given as rows, ids or type assignments.

    Parameters
    ----------
    problem : Problem
        The problem swept.
    designs : pandas.DataFrame, iterable of int, or iterable of mapping
        Sweep rows (their ``design`` column), design ids, or ``{mount: type name}`` for the
        mounts with a free type (mirror-paired mounts: either of the pair, or both alike).

    Returns
    -------
    list of int
        Flat design ids (as in the sweep's ``design`` column).

    Raises
    ------
    ValueError
        For an id outside the design space, an unknown mount or a type that is not one of
        the mount's candidates, or mirror-paired mounts given different types.
    """
    import pandas as pd

    space = design_space(problem)
    if isinstance(designs, pd.DataFrame):
        if "design" not in designs:
            raise ValueError("the table has no 'design' column (pass rows of a sweep)")
        designs = designs["design"].tolist()
    elif isinstance(designs, Mapping):
        designs = [designs]
    ids = []
    for d in designs:
        if isinstance(d, Mapping):
            ids.append(_assignment_id(space, d))
            continue
        if isinstance(d, bool) or not isinstance(d, int | np.integer):
            raise ValueError(f"a design is a sweep row id or a {{mount: type}} mapping, not {d!r}")
        if not 0 <= int(d) < space.size:
            last = space.size - 1
            raise ValueError(f"design id {int(d)} is outside the design space (0 to {last})")
        ids.append(int(d))
    return ids


def _assignment_id(space: Any, assignment: Mapping[str, str]) -> int:
    """Flat id of one {mount: type} assignment; unnamed groups take their first candidate."""
    index = {m.name: i for i, m in enumerate(space.mounts)}
    choice = [0] * len(space.groups)
    chosen: dict[int, str] = {}
    for name, type_name in assignment.items():
        if name not in index:
            raise ValueError(f"unknown mount {name!r}; mounts: {', '.join(index)}")
        mount = space.mounts[index[name]]
        names = [c.name for c in mount.candidates]
        if type_name not in names:
            raise ValueError(
                f"{type_name!r} is not a candidate of mount {name!r} ({', '.join(names)})"
            )
        group = next(g for g, members in enumerate(space.groups) if index[name] in members)
        if chosen.get(group, type_name) != type_name:
            raise ValueError(f"mirror-paired mounts take one type; {name!r} differs")
        chosen[group] = type_name
        choice[group] = names.index(type_name)
    return int(np.ravel_multi_index(choice, space.group_sizes))


def tolerance_study(
    problem: Problem,
    designs: pd.DataFrame | Iterable[int] | Iterable[Mapping[str, str]],
    tolerance: float = 0.15,
    samples: int = 200,
    seed: int = 0,
    *,
    method: str = "auto",
) -> pd.DataFrame:
    """Worst case and feasible share of designs when every mount's stiffness scatters.

    Each mount of each design gets its own stiffness factor, drawn uniformly from
    [1 − tolerance, 1 + tolerance] (the rubber's hardness tolerance), `samples` times; each
    sample is re-evaluated from scratch (static load split, natural frequencies, every
    constraint, the objective). This is a **sampled** estimate, not a bound: for a proven
    worst case over the whole box use ``mountopt.solve(problem, robust=tolerance)``.

    Parameters
    ----------
    problem : Problem
        The problem swept.
    designs : pandas.DataFrame, iterable of int, or iterable of mapping
        Sweep rows (e.g. ``front.head(3)``), design ids, or ``{mount: type}`` assignments.
    tolerance : float
        Relative stiffness tolerance, 0 < tolerance < 1 (0.15 for ±15 %) [-].
    samples : int
        Random stiffness sets per design, ≥ 1.
    seed : int
        Seed of ``numpy.random.default_rng``: the same seed gives the same table.
    method : {"auto", "modal", "direct"}
        How the responses are computed.

    Returns
    -------
    pandas.DataFrame
        One row per design, in the order given: ``design``, the free mounts' types,
        ``objective`` (nominal), ``nominal_feasible``, ``worst_objective`` (largest over the
        samples; smallest for a maximised objective), ``mean_objective``,
        ``feasible_share`` (fraction of samples meeting every constraint) [-], ``unjudged``
        (samples whose static point with the force–deflection curves was not verified;
        counted as not feasible, so with any ``feasible_share`` is a lower bound),
        ``worst_isolation_ratio`` [-], ``worst_load_margin_n`` [N].

    Raises
    ------
    ValueError
        For a tolerance outside (0, 1), fewer than one sample, or a design that is not in
        the problem's design space.
    """
    return robustness(problem, design_ids(problem, designs), tolerance, samples, seed, method)
