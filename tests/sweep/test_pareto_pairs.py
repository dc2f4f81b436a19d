"""``dominates`` and ``covers`` against their definitions, pair by pair, on near-tie instances.

b dominates a: in every objective b ≤ a or tied (|a − b| ≤ RTOL·max(|a|, |b|)), and in one
b < a and not tied. b covers a: b ≤ a exactly in every objective, and b dominates a. Written
here per pair in plain Python (no arrays); 400 random instances of 1–3 objectives, values
drawn from a few levels with perturbations of 0, ½, 1 and 2 RTOL (so ties, near-ties and
exact equalities all occur), with more than 4096 other rows in some so the blocked loop is
crossed.
"""

from __future__ import annotations

import numpy as np

from mountopt.sweep.pareto import RTOL, covers, dominates


def _tied(a: float, b: float) -> bool:
    return abs(a - b) <= RTOL * max(abs(a), abs(b))


def _dominates(b, a) -> bool:
    return all(y <= x or _tied(x, y) for x, y in zip(a, b, strict=True)) and any(
        y < x and not _tied(x, y) for x, y in zip(a, b, strict=True)
    )


def _covers(b, a) -> bool:
    return all(y <= x for x, y in zip(a, b, strict=True)) and _dominates(b, a)


def _values(rng, rows: int, k: int) -> np.ndarray:
    levels = rng.choice([-2.0, 0.5, 1.0, 3.0], size=(rows, k))
    wobble = rng.choice([0.0, 0.5, 1.0, 2.0, -0.5, -1.0], size=(rows, k)) * RTOL
    return levels * (1.0 + wobble)


def test_dominates_and_covers_equal_their_definitions_pair_by_pair():
    rng = np.random.default_rng(19)
    for instance in range(400):
        k = int(rng.integers(1, 4))
        points = _values(rng, int(rng.integers(1, 6)), k)
        others = _values(rng, int(rng.integers(0, 7)), k)
        got_d, got_c = dominates(points, others), covers(points, others)
        for i, a in enumerate(points):
            assert got_d[i] == any(_dominates(b, a) for b in others), (instance, i)
            assert got_c[i] == any(_covers(b, a) for b in others), (instance, i)
    # across the 4096-row blocks: one dominating (covering) row far into the others
    points = _values(rng, 3, 2)
    others = np.vstack([points.max(axis=0) + 1.0] * 5000)
    others[4500] = points.min(axis=0) - 1.0
    assert dominates(points, others).all() and covers(points, others).all()
    others[4500] = points.max(axis=0) + 1.0
    assert not dominates(points, others).any() and not covers(points, others).any()
