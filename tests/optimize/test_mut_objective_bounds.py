"""Which designs meet the response bounds, as the ranking reads them, by brute force (issue 19).

Survivor ``optimize/objective.objective_values`` mutmut_34: ``ok |= displacement <=
max_displacement`` for ``&=``. With it a ``max_displacement`` alone bounds nothing (the mask
starts all true) and, beside a ``max_transmissibility``, a design meeting either bound passes.
No selected test ranked designs under a displacement bound: the leaf cascade cuts most of
those designs first, and the kernel re-check of the answer skips the rest.

Reference: the box of ``small_problems`` with a response point, every one of its 81
assignments analysed by the numpy kernel (``reference.enumerate_designs``: ``analyze_study``
for T, ``response_direct`` per design on the same 101-point grid). The bounds are set to the
midpoints between the medians of the reference's values and the next larger ones, so each
mask is mixed and the two disagree on some designs. The search's batched responses agree
with the reference to ~1e-12 relative, and the nearest design lies far
(more than 5e-7 relative) from a bound (asserted), so the masks must agree exactly.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.objective import objective_values

from .reference import evaluate
from .small_problems import box_problem, catalog


def _problem(**limits):
    data = box_problem().model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box", **limits)
    return load_problem_dict(data, catalog=catalog())


@pytest.fixture(scope="module")
def reference():
    """Every assignment's choice and the kernel's (transmissibility, displacement) of it."""
    problem = _problem()
    space = design_space(problem)
    choices = np.array(list(itertools.product(*(range(n) for n in space.group_sizes))))
    values = [evaluate(problem, space.types_of(c)) for c in choices]
    trans = np.array([v["transmissibility"] for v in values])
    disp = np.array([v["displacement"] for v in values])
    return choices, trans, disp


def _median_bound(values: np.ndarray) -> float:
    """Midway between the median and the next larger distinct value (mirror images tie to an
    ulp, so distinct means more than 1e-9 apart): no design lies near the bound."""
    ordered = np.sort(values)
    median = ordered[len(ordered) // 2]
    above = ordered[ordered > median * (1 + 1e-9)]
    assert len(above) and above[0] - median > 1e-6 * median  # a clear gap to bisect
    return float(0.5 * (median + above[0]))


def _within(limits: dict, choices: np.ndarray, kind: str) -> np.ndarray:
    evaluator = LayoutEvaluator(design_space(_problem(**limits)))
    return objective_values(evaluator, choices, kind)[1]


@pytest.mark.parametrize("kind", ["transmissibility", "displacement", "cost"])
def test_a_displacement_bound_alone_passes_exactly_the_designs_within_it(reference, kind):
    choices, _, disp = reference  # every candidate of the box has a price (cost defined)
    bound = _median_bound(disp)
    expected = disp <= bound  # reference: the kernel's per-design displacement
    assert 0 < expected.sum() < len(expected)  # a mixed mask: the bound bites
    within = _within({"max_displacement": bound}, choices, kind)
    np.testing.assert_array_equal(within, expected)


def test_with_both_bounds_a_design_must_meet_each(reference):
    choices, trans, disp = reference
    t_bound, u_bound = _median_bound(trans), _median_bound(disp)
    meets_t, meets_u = trans <= t_bound, disp <= u_bound
    # Designs meeting one bound only exist, so "either" and "both" differ here.
    assert (meets_t ^ meets_u).any()
    limits = {"max_transmissibility": t_bound, "max_displacement": u_bound}
    within = _within(limits, choices, "transmissibility")
    np.testing.assert_array_equal(within, meets_t & meets_u)
