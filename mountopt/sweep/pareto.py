"""Pareto fronts of sweep tables: the feasible designs no other feasible design beats.

Every objective is minimised. Two values a, b of one objective are **tied** when
|a − b| ≤ RTOL·max(|a|, |b|) (RTOL = 1e-9: two designs that differ by round-off, such as the
mirror images of a symmetric machine, are equal). Design b **dominates** design a when b is
no worse in every objective (b ≤ a, or tied) and better in at least one (b < a and not tied).
The front holds every design that no other design dominates — the brute-force definition,
row against row; designs with tied values are all kept. Rows with a missing (nan) value in a
chosen objective are left out.

Dominance with ties is not transitive (a chain of ties can drift by more than RTOL), so the
front cannot be found by comparing a row with the front found so far alone. The streaming
filter keeps an *archive*: every row except those **covered** by another, where b covers a
when b ≤ a exactly in every objective and b dominates a. Whatever a row dominates, a row
covering it dominates too (:func:`covers` documents the proof), and covering is transitive,
so the front of the archive is the front of all rows; the archive is the exact
(tie-free) Pareto set plus rows tied with it, about the size of the front.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "RTOL",
    "ParetoFront",
    "covers",
    "dominates",
    "nondominated",
    "pareto_front",
    "resolve_objectives",
]

RTOL = 1e-9
"""Relative tolerance within which two objective values are tied [-]."""
ALIASES = {"displacement": "displacement_m"}
_BLOCK = 256
_OTHERS = 4096


def resolve_objectives(names: str | Sequence[str], columns: Sequence[str]) -> list[str]:
    """Column names of the objectives named on the command line.

    Parameters
    ----------
    names : str or sequence of str
        For example ``"transmissibility,displacement,cost"``; ``displacement`` means the
        ``displacement_m`` column; any other numeric column of the table may be named.
    columns : sequence of str
        The table's columns.

    Returns
    -------
    list of str
        The columns, in the order named.

    Raises
    ------
    ValueError
        For an empty list, a repeated name, or a name that is not a column.
    """
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    names = [n for n in names if n]
    if not names:
        raise ValueError("name at least one objective, e.g. transmissibility,cost")
    out = []
    for name in names:
        column = ALIASES.get(name, name)
        if column not in columns:
            hint = {
                "displacement_m": " (the problem has no design.point)",
                "cost": " (no candidate type has a price)",
            }.get(column, "")
            raise ValueError(f"{name!r} is not a column of this sweep{hint}")
        if column in out:
            raise ValueError(f"{name!r} is named twice")
        out.append(column)
    return out


def _compare(points: np.ndarray, others: np.ndarray, rtol: float):
    """(not_worse, better, exact_le) of every row of ``others`` against every point.

    Arrays are (p, q, k): ``others[j]`` against ``points[i]`` in objective k.
    """
    p = points[:, None, :]
    o = others[None, :, :]
    tol = rtol * np.maximum(np.abs(p), np.abs(o))
    diff = p - o  # > 0 where the other row is lower (better)
    return diff >= -tol, diff > tol, diff >= 0.0


def _beaten(points: np.ndarray, others: np.ndarray, rtol: float, exact: bool) -> np.ndarray:
    """For each of ``points``: is some row of ``others`` no worse in every objective (tied
    or lower; exactly ≤ when ``exact``) and better (lower, not tied) in one; the others are
    compared in blocks of _OTHERS rows."""
    out = np.zeros(len(points), dtype=bool)
    if len(others) == 0 or len(points) == 0:
        return out
    for start in range(0, len(others), _OTHERS):
        not_worse, better, exact_le = _compare(points, others[start : start + _OTHERS], rtol)
        no_worse = exact_le if exact else not_worse
        out |= np.any(np.all(no_worse, axis=2) & np.any(better, axis=2), axis=1)
    return out


def dominates(points: np.ndarray, others: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """For each of ``points`` (p, k): does some row of ``others`` (q, k) dominate it.

    Parameters
    ----------
    points, others : numpy.ndarray
        Finite objective values, one row per design, every column minimised.
    rtol : float
        Ties: values within rtol·max(|a|, |b|) are equal [-].

    Returns
    -------
    numpy.ndarray of bool
        Shape (p,).
    """
    return _beaten(points, others, rtol, exact=False)


def covers(points: np.ndarray, others: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """For each of ``points``: is it covered by some row of ``others`` (exactly ≤ and dominating).

    If b covers a (b ≤ a in every objective, and b < a by more than the tolerance in one)
    and a dominates c, then b dominates c: where a ≤ c, b ≤ a ≤ c; where a is above c but
    tied with it, b lies between c and a, no farther from c than a is, and
    max(|b|, |c|) ≥ max(|a|, |c|) whenever b and a are on the same side of 0 (of opposite
    signs two values are never tied); where a is better than c, b ≤ a is farther below c and
    max(|b|, |c|) grows by at most what the gap grows. So dropping a covered row never loses
    a domination, and covering is transitive.

    Parameters
    ----------
    points, others : numpy.ndarray
        Finite objective values (p, k) and (q, k).
    rtol : float
        Tie tolerance [-].

    Returns
    -------
    numpy.ndarray of bool
        Shape (p,).
    """
    return _beaten(points, others, rtol, exact=True)


def _archive(values: np.ndarray, rtol: float) -> np.ndarray:
    """Mask of the rows no other row covers.

    Rows are visited in lexicographic order, in which a covering row (≤ everywhere, < in
    one) always comes before the rows it covers; each block is checked against the archive
    found so far and against itself: N × (archive + block) comparisons, not N².
    """
    n = len(values)
    order = np.lexsort(values.T[::-1])
    ordered = values[order]
    keep = np.zeros(n, dtype=bool)
    archive = np.empty((0, values.shape[1]))
    for start in range(0, n, _BLOCK):
        block = ordered[start : start + _BLOCK]
        covered = covers(block, archive, rtol) | covers(block, block, rtol)
        keep[start : start + _BLOCK] = ~covered
        archive = np.vstack([archive, block[~covered]])
    mask = np.zeros(n, dtype=bool)
    mask[order] = keep
    return mask


def _checked(values: np.ndarray) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 2:
        raise ValueError("values must be (N, k)")
    if not np.all(np.isfinite(v)):
        raise ValueError("objective values must be finite (leave out rows with nan or inf)")
    return v


def nondominated(values: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """Mask of the non-dominated rows of a (N, k) array (every column minimised, ties kept).

    Equal to the brute-force filter: row i is kept when no row j dominates it (see the
    module docstring for dominance with ties).

    Parameters
    ----------
    values : numpy.ndarray
        Finite objective values, one row per design.
    rtol : float
        Ties: values within rtol·max(|a|, |b|) are equal [-].

    Returns
    -------
    numpy.ndarray of bool
        Shape (N,).

    Raises
    ------
    ValueError
        For an array that is not 2-D or holds a non-finite value.
    """
    v = _checked(values)
    mask = np.zeros(len(v), dtype=bool)
    if len(v) == 0:
        return mask
    archive = np.flatnonzero(_archive(v, rtol))
    candidates = v[archive]
    mask[archive] = ~dominates(candidates, candidates, rtol)
    return mask


class ParetoFront:
    """The front of a table that arrives in pieces (memory: the archive, not the table).

    Parameters
    ----------
    objectives : sequence of str
        Columns to minimise.
    rtol : float
        Tie tolerance [-].
    """

    def __init__(self, objectives: Sequence[str], rtol: float = RTOL) -> None:
        self.objectives = list(objectives)
        self.rtol = rtol
        self._archive: pd.DataFrame | None = None

    def add(self, rows: pd.DataFrame) -> None:
        """Merge more rows (only feasible rows with every objective finite count)."""
        import pandas as pd

        rows = rows[rows["feasible"].astype(bool)]
        values = rows[self.objectives].to_numpy(dtype=float)
        rows = rows[np.all(np.isfinite(values), axis=1)]
        if self._archive is not None:
            rows = pd.concat([self._archive, rows], ignore_index=True)
        if len(rows) == 0:
            self._archive = rows
            return
        mask = _archive(_checked(rows[self.objectives].to_numpy(dtype=float)), self.rtol)
        self._archive = rows[mask].reset_index(drop=True)

    @property
    def front(self) -> pd.DataFrame:
        """The non-dominated rows, sorted by the objectives then by design id."""
        if self._archive is None:
            raise ValueError("no rows were added")
        rows = self._archive
        if len(rows):
            values = rows[self.objectives].to_numpy(dtype=float)
            rows = rows[~dominates(values, values, self.rtol)]
        return rows.sort_values([*self.objectives, "design"]).reset_index(drop=True)


def pareto_front(
    table: pd.DataFrame | Iterable[pd.DataFrame],
    objectives: str | Sequence[str],
    *,
    rtol: float = RTOL,
) -> pd.DataFrame:
    """The Pareto front of a sweep table: feasible rows no other feasible row dominates.

    Every objective is minimised; values within `rtol` relative are tied (see the module
    docstring). The result equals the brute-force filter, row against row.

    Parameters
    ----------
    table : pandas.DataFrame or iterable of DataFrame
        The sweep's rows (or pieces of them), with ``feasible`` and ``design`` columns (as
        :func:`mountopt.sweep` returns them).
    objectives : str or sequence of str
        Objective columns, e.g. ``["transmissibility", "cost"]`` or
        ``"transmissibility,displacement,cost"`` (``displacement`` is ``displacement_m``).
    rtol : float
        Tie tolerance [-], default 1e-9.

    Returns
    -------
    pandas.DataFrame
        The non-dominated feasible rows with all their columns, sorted by the objectives
        then by design id.

    Raises
    ------
    ValueError
        For an objective that is not a column of the table.

    Examples
    --------
    >>> table = mountopt.sweep(problem)  # doctest: +SKIP
    >>> mountopt.pareto_front(table, ["transmissibility", "cost"])  # doctest: +SKIP
    """
    import pandas as pd

    pieces = [table] if isinstance(table, pd.DataFrame) else list(table)
    columns = list(pieces[0].columns) if pieces else []
    acc = ParetoFront(resolve_objectives(objectives, columns), rtol)
    for piece in pieces:
        acc.add(piece)
    return acc.front
