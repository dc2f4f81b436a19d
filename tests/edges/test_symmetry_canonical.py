"""`is_canonical` and the orbit reduction of the search against orbits enumerated by hand.

The search evaluates one design per mirror orbit: the lexicographically smallest. The orbits
are built here from the permutations with Python sets (image of a design: group perm[g]
takes the choice of group g), with no mountopt code, and compared design by design.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import group_symmetries, is_canonical

from ..optimize.small_problems import load, symmetric_data


def _image(design: tuple[int, ...], perm) -> tuple[int, ...]:
    out = [0] * len(design)
    for g, choice in enumerate(design):
        out[perm[g]] = choice
    return tuple(out)


def _orbit(design: tuple[int, ...], perms) -> set[tuple[int, ...]]:
    """Closure of {design} under the permutations (so a partial list of generators works)."""
    orbit, frontier = {design}, [design]
    while frontier:
        d = frontier.pop()
        for p in perms:
            e = _image(d, p)
            if e not in orbit:
                orbit.add(e)
                frontier.append(e)
    return orbit


GROUPS = {
    "one mirror of two groups": [[1, 0]],
    "rectangle: two mirrors and the half turn": [[2, 3, 0, 1], [1, 0, 3, 2], [3, 2, 1, 0]],
    "three pairs, one mirror, a fixed group": [[1, 0, 3, 2, 5, 4, 6]],
    "a mirror that fixes two of four groups": [[0, 3, 2, 1]],
}


@pytest.mark.parametrize("name", list(GROUPS))
def test_exactly_the_smallest_design_of_each_orbit_is_canonical(name):
    # Every design of the space (3 choices per mirrored group, 4 per group every mirror
    # fixes, so that orbits of unequal sizes mix): canonical exactly when it is the
    # lexicographic minimum of its orbit, so one design per orbit; designs equal to their
    # own image are canonical.
    perms = [np.array(p) for p in GROUPS[name]]
    n = len(perms[0])
    sizes = [4 if all(p[g] == g for p in perms) else 3 for g in range(n)]
    designs = list(itertools.product(*[range(s) for s in sizes]))
    keep = is_canonical(np.array(designs), perms)
    expected = [d == min(_orbit(d, perms)) for d in designs]
    np.testing.assert_array_equal(keep, expected)
    orbits = {frozenset(_orbit(d, perms)) for d in designs}
    assert int(keep.sum()) == len(orbits)


def test_the_search_evaluates_one_design_per_orbit_of_the_symmetric_machine():
    # The machine mirror-symmetric about x = 0 and z = 0 (81 designs): without bounds the
    # search screens exactly one design per orbit of the two mirrors (and their composite,
    # the half turn), counted here from the mirrors alone, and skips the rest.
    problem = load(symmetric_data())
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    perms = group_symmetries(space, evaluator)
    assert len(perms) == 3  # both mirrors and the half turn
    designs = list(itertools.product(range(3), repeat=4))
    orbits = {frozenset(_orbit(d, perms)) for d in designs}
    result = search_types(evaluator, use_bounds=False)
    assert result.evaluated == len(orbits)
    assert result.evaluated + result.orbits_skipped == len(designs)
    # the two generating mirrors alone give the same orbits
    mirrors = [p for p in perms if _image(_image((0, 1, 2, 0), p), p) == (0, 1, 2, 0)]
    assert {frozenset(_orbit(d, mirrors[:2])) for d in designs} == orbits
