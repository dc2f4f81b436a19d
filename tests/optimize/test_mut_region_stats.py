"""The statistics of a region solve account for every type assignment (issue 19).

Written for a mutant that dropped ``pruned`` (the assignments the bound valid over the regions
excludes) from ``solve``'s statistics: every region test passed without it. Reference: the
count of assignments, 3² = 9 for two mirror pairs of three types, each either excluded by
the bound or searched (`optimize/test_regions.py` checks that the bound never excludes a
feasible assignment).
"""

from __future__ import annotations

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve

from .small_problems import box_problem, catalog
from .test_regions import _with_regions


def test_every_assignment_of_a_region_solve_is_either_excluded_or_searched():
    problem = box_problem(x0=0.5, pairs=(("M1", "M2"), ("M3", "M4")))
    free = load_problem_dict(_with_regions(problem), catalog=catalog())
    result = solve(free, time_limit=30.0)
    stats = result.search
    assert stats["designs"] == 9 == design_space(free).size
    assert stats["evaluated"] + stats["pruned"] == 9
    assert stats["evaluated"] >= 1  # a design was returned, so one assignment was searched
    assert result.status in ("optimal", "feasible"), result.message
