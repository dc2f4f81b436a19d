"""The static enclosure over a tolerance sub-box (``batch.enclosure``) is sound.

Property: on 24 seeded box machines (centre of gravity off by random amounts, mounts stiff on
three axes, so loads are not monotone in the factors) and random sub-boxes of the ±15 % box,
every mount's load and compression at 40 points of the sub-box (its vertices and uniform
draws), computed by the engine's batched static solve, lies inside the enclosure. And the
proof over the whole box agrees with the vertex check where that decides: a design whose
load leaves its rating at a vertex is never proven.
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.batch.candidates import per_mount
from mountopt.batch.enclosure import enclosure, mount_matrices, static_box_proof
from mountopt.optimize import design_space
from tests.optimize.small_problems import box_problem

# The engine's static solve and the enclosure's centre solve round differently: a few ulps of
# κ(C) ~ 1e3 here, far below 1e-10 of the load; the enclosure's own pad covers its floats.
ROUNDING = 1e-10


def _random_design(rng) -> tuple[BatchEvaluator, np.ndarray]:
    """A box machine with its centre of gravity off by random amounts, and a random design
    (per-group candidate indices)."""
    problem = box_problem(x0=rng.uniform(-0.25, 0.25), z0=rng.uniform(-0.15, 0.15))
    evaluator = BatchEvaluator(design_space(problem))
    groups = np.array([rng.integers(0, n) for n in evaluator.space.group_sizes])
    return evaluator, groups


def _matrices(evaluator: BatchEvaluator, groups: np.ndarray):
    """The design's mount stiffnesses k (m, 6), C₀ and K_t, and the load-axis rows g."""
    k = per_mount(evaluator.candidates.k, evaluator.space.mount_indices(groups[None]))[0]
    c0, mounts = mount_matrices(evaluator, k)
    return k, c0, mounts, evaluator.layout.jacobians[:, 1]


def test_every_load_and_compression_in_a_sub_box_lies_in_its_enclosure():
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(24):
        evaluator, groups = _random_design(rng)
        k, c0, mounts, g = _matrices(evaluator, groups)
        m = len(k)
        for _ in range(6):
            half = rng.uniform(0.005, 0.15, m)
            centre = rng.uniform(0.85 + half, 1.15 - half)
            box = enclosure(c0, mounts, g, k, evaluator.layout.gravity, centre, half)
            if box is None or box["load_lo"] is None:
                continue
            corners = np.array(list(itertools.product((-1.0, 1.0), repeat=m)))
            points = centre + half * np.vstack(
                [corners, rng.uniform(-1, 1, (40 - len(corners), m))]
            )
            state = evaluator.operating_point(np.repeat(groups[None], len(points), 0), points)
            pad = ROUNDING * np.abs(state.load).max()
            assert np.all(state.load >= box["load_lo"] - pad)
            assert np.all(state.load <= box["load_hi"] + pad)
            pad = ROUNDING * np.abs(state.compression).max()
            assert np.all(state.compression >= box["compression_lo"] - pad)
            assert np.all(state.compression <= box["compression_hi"] + pad)
            checked += len(points)
    assert checked >= 2000


def test_a_design_broken_at_a_vertex_is_never_proven_over_the_box():
    rng = np.random.default_rng(9)
    for _ in range(12):
        evaluator, groups = _random_design(rng)
        vertices = 0.85 + 0.3 * np.array(list(itertools.product((0, 1), repeat=4)))
        state = evaluator.operating_point(np.repeat(groups[None], len(vertices), 0), vertices)
        choice = evaluator.space.mount_indices(groups[None])
        limits = per_mount(evaluator.candidates.load_range, choice)
        ok = np.all((state.load >= limits[..., 0]) & (state.load <= limits[..., 1]))
        proof = static_box_proof(evaluator, groups, 0.15)
        if not ok:
            assert proof is None
        # the proof, where given, is of the limits the vertex check also tests
        assert proof is None or ok


def test_the_load_enclosure_is_the_product_of_the_factor_and_compression_intervals():
    # The load of mount s is a_s k_sy (−u_s): its enclosure must hold a·k·d for every factor a
    # in [c_s − h_s, c_s + h_s] and compression d in [compression_lo, compression_hi] (module
    # docstring). The engine's loads above cannot show a dropped factor interval, since the
    # compression enclosure's slack covers it; the product of the intervals can: its corners
    # (a at an end, d at an end) reach the enclosure's ends exactly, so 1e-12 relative.
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(12):
        evaluator, groups = _random_design(rng)
        k, c0, mounts, g = _matrices(evaluator, groups)
        half = rng.uniform(0.005, 0.1, len(k))
        centre = rng.uniform(0.85 + half, 1.15 - half)
        box = enclosure(c0, mounts, g, k, evaluator.layout.gravity, centre, half)
        if box is None or box["load_lo"] is None:
            continue
        ends = [
            (centre + s * half) * k[:, 1] * box[f"compression_{end}"]
            for s in (-1.0, 1.0)
            for end in ("lo", "hi")
        ]
        draws = [
            (centre + rng.uniform(-1, 1, len(k)) * half)
            * k[:, 1]
            * rng.uniform(box["compression_lo"], box["compression_hi"])
            for _ in range(200)
        ]
        loads = np.array(ends + draws)
        pad = 1e-12 * np.abs(loads).max()
        assert np.all(loads >= box["load_lo"] - pad)
        assert np.all(loads <= box["load_hi"] + pad)
        assert np.allclose(loads[:4].min(0), box["load_lo"], rtol=1e-12)  # the ends reached
        checked += 1
    assert checked >= 8
