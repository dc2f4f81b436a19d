"""The design freedom a problem declares: candidate types per mount, regions, mirror pairs.

A catalogue choice is a declared variable kind (one index per *group* of mounts that must take
the same type), not a float hidden in a vector; every assignment maps back to mount names.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import prod
from typing import TYPE_CHECKING

import numpy as np

from ..model import InputError
from ..model.edit import label_of, scaled_type

if TYPE_CHECKING:
    from ..model import Problem, ResolvedMountType

__all__ = ["DesignSpace", "MountChoice", "design_space"]


@dataclass(frozen=True)
class MountChoice:
    """The freedom of one mount.

    Attributes
    ----------
    name : str
        Mount name.
    candidates : tuple of ResolvedMountType
        Types it may take (one for a mount with a fixed type or explicit stiffness).
    region : tuple of numpy.ndarray or None
        (min, max) corners of the box its position may move in [m]; None: fixed at ``at``.
    at : numpy.ndarray
        Position as written [m].
    """

    name: str
    candidates: tuple[ResolvedMountType, ...]
    region: tuple[np.ndarray, np.ndarray] | None
    at: np.ndarray


@dataclass(frozen=True)
class DesignSpace:
    """All mounts' freedom, with mirror pairs tied into groups.

    Attributes
    ----------
    problem : Problem
        The problem.
    mounts : tuple of MountChoice
        One per mount, in file order.
    groups : tuple of tuple of int
        Mount indices that take one common type (a mount alone is a group of one). The
        discrete variables are one candidate index per group.
    """

    problem: Problem
    mounts: tuple[MountChoice, ...]
    groups: tuple[tuple[int, ...], ...]

    @property
    def group_sizes(self) -> tuple[int, ...]:
        """Number of candidates of each group."""
        return tuple(len(self.mounts[g[0]].candidates) for g in self.groups)

    @property
    def size(self) -> int:
        """Number of type assignments."""
        return prod(self.group_sizes)

    @property
    def has_regions(self) -> bool:
        """True when some mount position is free."""
        return any(m.region is not None for m in self.mounts)

    def mount_indices(self, group_choice: np.ndarray) -> np.ndarray:
        """Per-mount candidate index from per-group indices, shape (..., n_mounts).

        Raises
        ------
        ValueError
            When the last axis does not give one index per group.
        """
        group_choice = np.asarray(group_choice)
        if group_choice.shape[-1:] != (len(self.groups),):
            raise ValueError(
                f"a design gives one candidate index per mount group ({len(self.groups)}); "
                f"got an array of shape {group_choice.shape}"
            )
        out = np.empty((*group_choice.shape[:-1], len(self.mounts)), dtype=np.int64)
        for g, members in enumerate(self.groups):
            for m in members:
                out[..., m] = group_choice[..., g]
        return out

    def types_of(self, group_choice: np.ndarray) -> dict[str, ResolvedMountType]:
        """Mount name → type of one assignment."""
        per_mount = self.mount_indices(np.asarray(group_choice))
        return {m.name: m.candidates[int(i)] for m, i in zip(self.mounts, per_mount, strict=True)}


def design_space(problem: Problem) -> DesignSpace:
    """Read the design freedom of a problem (DESIGN §3: ``types``, ``region``, ``pairs``).

    Raises
    ------
    InputError
        When mirror-paired mounts do not offer the same candidate types.
    """
    label = label_of(problem)
    _check_excitations(problem)
    mounts = []
    for mount in problem.mounts:
        if mount.types:
            candidates = tuple(
                scaled_type(problem.catalog.lookup(name), mount.stiffness_scale)
                for name in mount.types
            )
        else:
            candidates = (problem.mount_properties(mount),)
        region = None
        if mount.region is not None:
            region = (np.asarray(mount.region.min, float), np.asarray(mount.region.max, float))
        mounts.append(MountChoice(mount.name, candidates, region, np.asarray(mount.at, float)))
    index = {m.name: i for i, m in enumerate(mounts)}
    parent = list(range(len(mounts)))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for p, (a, b) in enumerate(problem.design.pairs):
        ia, ib = index[a], index[b]
        names_a = [t.name for t in mounts[ia].candidates]
        names_b = [t.name for t in mounts[ib].candidates]
        if names_a != names_b:
            raise InputError(
                label,
                f"design.pairs[{p}]",
                f"mounts {a!r} and {b!r} must offer the same types to be paired "
                f"({names_a} vs {names_b})",
            )
        parent[root(ib)] = root(ia)
    groups: dict[int, list[int]] = {}
    for i in range(len(mounts)):
        groups.setdefault(root(i), []).append(i)
    ordered = tuple(tuple(g) for g in sorted(groups.values(), key=lambda g: g[0]))
    return DesignSpace(problem, tuple(mounts), ordered)


def _check_excitations(problem: Problem) -> None:
    """Refuse what the batched search cannot read yet, with the reason.

    Every excitation kind, order and operating range is evaluated by the batched engine as
    ``analyze`` evaluates it (:meth:`mountopt.batch.BatchEvaluator.running_responses`), and
    free positions (``region``) under them are searched by the joint program
    (:mod:`mountopt.optimize.joint`). Free tilt angles are not read here: ``solve`` chooses
    them by an outer search (:mod:`mountopt.optimize.angles`) before it builds a design space,
    and ``sweep`` does not choose them.
    """
    reasons = [
        f"a free tilt on mount {m.name!r}: sweep evaluates fixed angles (give tilt.angle "
        "without min/max/angles, one sweep per angle), solve chooses free angles"
        for m in problem.mounts
        if m.tilt is not None and (m.tilt.min is not None or m.tilt.angles is not None)
    ]
    if reasons:
        raise NotImplementedError("; ".join(reasons))
