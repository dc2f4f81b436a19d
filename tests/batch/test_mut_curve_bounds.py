"""Stiffness bounds of force-curve candidates, with and without a load rating (issue 19).

``CandidateTables.stiffness_bounds`` bounds a curve type's dynamic stiffness by its tangent
over every compression whose load lies in the type's rating; without a rating the load runs
up to max(machine weight, the curve's last force point). No test built the bounds of a curve
type (``batch/test_tables.py`` covers linear types and frequency tables), so the span without
a rating (mutmut_17: ``max(total_weight, )``) was never reached.

References, sharing nothing with the closed-form extremes of ``tangent_range``:

- the tangent sampled densely (20,001 compressions) over the span, through the curve's own
  ``tangent``: the bounds must contain every sample and lie within 1e-6 relative of the
  sampled extremes (the tangent is a quadratic per interval: 20,001 samples resolve its
  extremes to ~1e-8 relative, the margin of ``TANGENT_MARGIN`` is 1e-9);
- every one of the 81 designs whose curve mounts carry a load within their span: each natural
  frequency lies between the eigenvalues of the bounds' stiffness matrices (Loewner order),
  to 1e-10 relative (eigenvalues of the same matrices by two paths).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem

G = 9.80665
WEIGHT = 600.0 * G  # the box [N]


def _progressive(k: float, top: float, points: int = 5) -> list[list[float]]:
    """A stiffening curve through (0, 0) to force ``top``: F = k d (1 + 30 d) [m, N]."""
    d_top = (-1.0 + np.sqrt(1.0 + 120.0 * top / k)) / 60.0
    d = np.linspace(0.0, d_top, points)
    return [[float(x), float(k * x * (1.0 + 30.0 * x))] for x in d]


#: name → (stiffness [N/m], curve's last force [N], rating [N] or None, dynamic ratio)
TYPES = {
    "rated": ([1.0e5, 2.0e5, 1.2e5], 3000.0, [300.0, 2500.0], 1.0),
    "short": ([2.0e5, 4.0e5, 2.4e5], 1500.0, None, 1.3),  # last point below the weight
    "long": ([4.0e5, 8.0e5, 4.8e5], 9000.0, None, 1.1),  # last point above the weight
}


def _problem():
    entries = [
        {
            "name": name,
            "stiffness": k,
            "damping": [300.0, 800.0, 300.0],
            "force_deflection": _progressive(k[1], top),
            "dynamic_ratio": ratio,
            "source": "test",
        }
        | ({"load_range": rating} if rating is not None else {})
        for name, (k, top, rating, ratio) in TYPES.items()
    ]
    catalog = Catalog.from_data([("test.toml", {"family": "T", "types": entries})])
    data = box_problem().model_dump()
    for mount in data["mounts"]:
        mount["types"] = list(TYPES)
        mount.pop("type", None)
    return load_problem_dict(data, catalog=catalog)


@pytest.fixture(scope="module")
def evaluator():
    ev = BatchEvaluator(design_space(_problem()))
    assert len(ev.candidates.curves) == 4 * len(TYPES)  # every candidate is a curve type
    return ev


def _loads(curve, rating) -> tuple[float, float]:
    """The loads the bound must cover (the docstring's rule, written out) [N]."""
    lo, hi = (0.0, max(WEIGHT, curve.force_points[-1])) if rating is None else rating
    return max(lo, 0.0), hi


def _span(curve, rating) -> tuple[float, float]:
    """Compressions of those loads [m]."""
    return tuple(curve.compression_at(load) for load in _loads(curve, rating))


def test_weight_and_curves_are_what_the_cases_claim(evaluator):
    weight = -evaluator.layout.gravity.sum()
    assert weight == pytest.approx(WEIGHT, rel=1e-12)
    tops = {
        name: evaluator.candidates.curves[(0, t)].force_points[-1] for t, name in enumerate(TYPES)
    }
    assert tops["short"] < weight < tops["long"]  # both sides of max(weight, last point)


@pytest.mark.parametrize("name", list(TYPES))
def test_curve_bounds_are_the_sampled_tangent_extremes_over_the_span(evaluator, name):
    k, _, rating, ratio = TYPES[name]
    t = list(TYPES).index(name)
    lo, hi = evaluator.stiffness_bounds()
    for s in range(4):
        curve = evaluator.candidates.curves[(s, t)]
        d = np.linspace(*_span(curve, rating), 20001)
        tangent = curve.tangent(d)
        for a in range(3):
            factor = k[a] / k[1] * ratio  # the other axes scale with the load axis
            least, most = factor * tangent.min(), factor * tangent.max()
            assert lo[s, t, a] <= least and hi[s, t, a] >= most, (name, s, a)
            assert lo[s, t, a] == pytest.approx(least, rel=1e-6), (name, s, a)
            assert hi[s, t, a] == pytest.approx(most, rel=1e-6), (name, s, a)


def test_every_design_within_the_spans_has_its_frequencies_inside_the_bounds(evaluator):
    lo, hi = evaluator.stiffness_bounds()
    designs = np.array(list(itertools.product(range(len(TYPES)), repeat=4)))
    screen = evaluator.screen(designs)
    rows = np.arange(4)
    curves = evaluator.candidates.curves
    spans = np.array(
        [[_loads(curves[(s, t)], TYPES[n][2]) for t, n in enumerate(TYPES)] for s in range(4)]
    )  # (mount, candidate, 2) [N]
    load = screen.load
    inside = np.all(
        (load >= spans[rows, designs, 0] - 1e-9) & (load <= spans[rows, designs, 1] + 1e-9), axis=1
    )
    assert inside.sum() > 10 and not inside.all()  # the rated type's span excludes some
    k_lo = lo[rows, designs][inside]
    k_hi = hi[rows, designs][inside]
    lam_lo = np.linalg.eigvalsh(evaluator.layout.stiffness(k_lo))
    lam_hi = np.linalg.eigvalsh(evaluator.layout.stiffness(k_hi))
    omega2 = (2 * np.pi * screen.frequency_hz[inside]) ** 2
    assert np.all(lam_lo <= omega2 * (1 + 1e-10))
    assert np.all(omega2 <= lam_hi * (1 + 1e-10))
