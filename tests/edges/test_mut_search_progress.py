"""The search's progress callback (``search_types(progress=…)``): (designs evaluated, designs
in the space), as the CLI's progress bar reads it. Written for issue 19 (a mutant passing
None as the total survived)."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from ..optimize.small_problems import box_problem


@pytest.mark.parametrize("bounds", [False, True])
def test_progress_reports_the_designs_evaluated_out_of_all_81(bounds):
    calls: list[tuple[int, int]] = []
    evaluator = LayoutEvaluator(design_space(box_problem()))
    search_types(
        evaluator,
        batch=5,
        use_bounds=bounds,
        use_symmetry=False,
        progress=lambda done, total: calls.append((done, total)),
    )
    done = np.array([c[0] for c in calls])
    assert calls and all(total == 81 for _, total in calls)  # 3 types on 4 mounts
    assert np.all(np.diff(done) > 0) and done[-1] <= 81
    if not bounds:  # nothing is cut: every design is evaluated, in batches of at most 5
        assert done[-1] == 81
        assert np.all(np.diff(np.concatenate([[0], done])) <= 5)
