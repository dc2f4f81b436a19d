"""The type search with the isolation verdict by inertia against the search reading every
leaf's frequencies (``BatchEvaluator.proves_isolation`` switched off).

On 24 random boxes (``test_parallel.random_box``: 4 mounts, 4-6 types with duplicates, random
band, ratio and objective; many are infeasible, so the closest-infeasible bookkeeping is
exercised) and with small batches (the closest distance then improves batch by batch):

- the ranked designs, the counts (evaluated, cut, feasible, violations, isolation and
  rating counts) are equal exactly: the verdict is proven equal to the eigenvalues';
- the closest designs (``closest``, ``closest_isolated``, ``closest_rated``) are the same
  designs with the same distances, and their recorded frequencies equal the full screen's
  to 1e-12 relative (the same eigvalsh of one design against one of a batch: the matrix
  products may differ in the last bits with the batch's shape);
- the same on 12 random boxes with a ``max_static_deflection`` that some designs break;
- the search reads fewer frequencies than it screens designs where isolation rarely fails.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .small_problems import catalog
from .test_parallel import _random_types, _ranked, random_box

FREQ_RTOL = 1e-12


def _deflection_box(seed: int):
    """A random box as ``random_box`` with a ``max_static_deflection`` that some designs break:
    a rated design failing isolation may then count more broken static constraints than the
    closest distance known, and still be the nearest rated one (its frequencies needed)."""
    rng = np.random.default_rng(1000 + seed)
    types = _random_types(rng, int(rng.integers(4, 7)))
    data = box_machine(
        "box",
        600.0,
        [float(rng.uniform(-0.2, 0.2)), 0.45, float(rng.uniform(-0.1, 0.1))],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=tuple(types),
        force={"at": [0.3, 0.7, 0.1], "direction": [0.2, 1.0, 0.1]},
        speed_range=(float(rng.uniform(15, 35)), float(rng.uniform(40, 80))),
        design={
            "isolation_ratio": float(rng.uniform(1.2, 1.6)),
            "objective": "transmissibility",
            "max_static_deflection": float(rng.uniform(0.002, 0.01)),
        },
    )
    return load_problem_dict(data, catalog=catalog(types)), "transmissibility", rng


def _both(seed, monkeypatch, batch, build=random_box):
    problem, objective, _ = build(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    assert evaluator.proves_isolation
    fast = search_types(evaluator, objective, batch=batch)
    with monkeypatch.context() as patch:
        patch.setattr(BatchEvaluator, "proves_isolation", property(lambda self: False))
        full = search_types(evaluator, objective, batch=batch)
    return fast, full


def _same_closest(a, b, distance: bool) -> None:
    if b is None:
        assert a is None
        return
    assert a is not None
    assert tuple(a[0]) == tuple(b[0])
    if distance:
        assert a[2] == b[2]
    np.testing.assert_allclose(a[1]["frequency_hz"], b[1]["frequency_hz"], rtol=FREQ_RTOL)
    np.testing.assert_allclose(a[1]["load"], b[1]["load"], rtol=0, atol=0)


@pytest.mark.parametrize("seed", range(24))
def test_the_verdict_search_equals_the_frequency_search_in_answer_counts_and_closest(
    seed, monkeypatch
):
    fast, full = _both(seed, monkeypatch, batch=(7, 64)[seed % 2])
    assert _ranked(fast) == _ranked(full)
    for name in ("evaluated", "pruned", "feasible", "orbits_skipped", "response_cut"):
        assert getattr(fast, name) == getattr(full, name), name
    assert fast.violations == full.violations
    assert fast.counts == full.counts
    _same_closest(fast.closest, full.closest, distance=False)
    _same_closest(fast.closest_isolated, full.closest_isolated, distance=True)
    _same_closest(fast.closest_rated, full.closest_rated, distance=True)


@pytest.mark.parametrize("seed", range(12))
def test_with_a_deflection_limit_the_closest_rated_design_is_the_same(seed, monkeypatch):
    fast, full = _both(seed, monkeypatch, batch=(5, 64)[seed % 2], build=_deflection_box)
    assert _ranked(fast) == _ranked(full)
    assert fast.violations == full.violations and fast.counts == full.counts
    _same_closest(fast.closest, full.closest, distance=False)
    _same_closest(fast.closest_isolated, full.closest_isolated, distance=True)
    _same_closest(fast.closest_rated, full.closest_rated, distance=True)


def test_the_search_reads_fewer_frequencies_than_it_screens(monkeypatch):
    problem, objective, _ = random_box(1)
    evaluator = LayoutEvaluator(design_space(problem))
    read = []
    original = BatchEvaluator.with_frequencies

    def spy(self, screen, rows):
        read.append((len(screen.load), len(rows)))
        return original(self, screen, rows)

    monkeypatch.setattr(BatchEvaluator, "with_frequencies", spy)
    result = search_types(evaluator, objective)
    screened = sum(n for n, _ in read)
    assert screened == result.evaluated
    assert sum(k for _, k in read) < screened
