"""The steps of the region search (:mod:`mountopt.optimize.regions`) against the kernel (issue 19).

Written for mutants no region test killed: the batched screen at one position set skipping
every batch, the IPOPT position step accepting mounts it cannot model (force–deflection
curves), and ``solve`` handing the region search a budget of 0 s whatever its time limit.

References: the numpy kernel (``analyze_study`` through ``reference.evaluate``) design by
design at the same positions; the module's own statement of what IPOPT serves (linear mounts
without curves or frequency tables, ``search_regions``' note); the count of assignments.
"""

from __future__ import annotations

import numpy as np

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.regions import _all_choices, _ipopt_runner, _position_sets, _screen_at

from .reference import enumerate_designs
from .small_problems import TYPES, box_problem, catalog
from .test_regions import _with_regions

PAIRS = (("M1", "M2"), ("M3", "M4"))


def test_screen_at_one_position_set_agrees_with_the_kernel_design_by_design():
    # 3² = 9 assignments at the centres and at a random position set of the regions; the
    # kernel analyses each design separately. Some are feasible and some not (the hard type
    # is under-loaded), so a screen that skips designs or marks all infeasible fails.
    free = load_problem_dict(_with_regions(box_problem(pairs=PAIRS)), catalog=catalog())
    space = design_space(free)
    choices = _all_choices(space)
    for positions in _position_sets(space, seed=3)[1:3]:
        ok, values = _screen_at(space, positions, choices, "transmissibility")
        reference = [v for _, v in enumerate_designs(free, positions)]
        feasible = np.array([v["feasible"] for v in reference])
        assert 0 < feasible.sum() < len(choices)  # the case discriminates
        np.testing.assert_array_equal(ok, feasible)
        expected = np.array([v["transmissibility"] for v in reference])
        # The same response grid by two assembly paths (batched whitened vs per design):
        # they agree to rounding, 1e-9 relative leaves 10⁶ of headroom over 1e-15.
        np.testing.assert_allclose(values[ok], expected[feasible], rtol=1e-9)
        assert np.all(np.isinf(values[~ok]))


def _curve_catalog() -> Catalog:
    """The small-problem types, each with a (linear) force–deflection curve of its vertical
    stiffness: the evaluator then treats the mounts as curves."""
    entries = []
    for name, (k, b, r, p) in TYPES.items():
        curve = [[0.0, 0.0], [0.01, 0.01 * k[1]], [0.05, 0.05 * k[1]]]
        entries.append(
            {
                "name": name,
                "stiffness": k,
                "damping": b,
                "load_range": r,
                "price": p,
                "source": "test",
                "force_deflection": curve,
            }
        )
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def test_ipopt_position_step_is_declined_for_mounts_with_force_deflection_curves():
    data = _with_regions(box_problem(pairs=PAIRS))
    linear = load_problem_dict(data, catalog=catalog())
    curved = load_problem_dict(data, catalog=_curve_catalog())
    for problem, served in ((linear, True), (curved, False)):
        space = design_space(problem)
        evaluator = LayoutEvaluator(space)
        assert bool(evaluator._curves) is not served  # the case is what it claims
        runner = _ipopt_runner(space, evaluator, "transmissibility")
        assert (runner is not None) is served


def test_a_generous_time_limit_gives_every_remaining_assignment_its_ipopt_search():
    # One type for both pairs: one assignment, one IPOPT run (≈ 1 s); 300 s leaves the
    # position budget far from exhausted, so the search must be complete.
    problem = box_problem(pairs=PAIRS, candidates=("medium",))
    free = load_problem_dict(_with_regions(problem), catalog=catalog())
    result = solve(free, time_limit=300.0)
    stats = result.search
    assert stats["evaluated"] == 1 == design_space(free).size
    assert stats["position_searches"] == 1
    assert stats["positions"].startswith("IPOPT (local) for every assignment")
