"""The backward-error check of ``dynamics/response.solve_verified`` is per frequency.

A wrong answer at a frequency with a small load must be caught even when another frequency
of the same stack has a load 10¹² times larger: the bound n ε (‖Z‖‖δ‖ + ‖F‖) takes the
norms at each frequency, not over the stack. Written for issue 19 (a mutant taking ‖F‖ over
the whole stack survived). The wrong solver is a stand-in for LAPACK, as in
``dynamics/test_repeated_poles.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import response
from mountopt.dynamics.response import UnverifiedSolveError, solve_verified


def test_a_wrong_answer_at_a_lightly_loaded_frequency_is_caught_beside_a_heavy_one(monkeypatch):
    z = np.stack([np.eye(2, dtype=complex), np.eye(2, dtype=complex)])
    load = np.array([[1.0, 0.0], [1e12, 0.0]], dtype=complex)
    exact = np.linalg.solve

    def wrong(a, b):  # relative error 1e-6 at the first frequency only
        x = exact(a, b)
        x[0] *= 1 + 1e-6
        return x

    monkeypatch.setattr(np.linalg, "solve", wrong)
    # at frequency 1: residual 1e-6 against a bound of ~1e-13 (its own norms, O(1))
    with pytest.raises(UnverifiedSolveError, match="frequency 1 of 2"):
        solve_verified(z, load)
    monkeypatch.setattr(np.linalg, "solve", exact)
    np.testing.assert_array_equal(solve_verified(z, load), load)
    assert response.BACKWARD_ERROR_LIMIT * 2 * np.finfo(float).eps * 1e12 > 1e-6  # the
    # stack-wide norm would have let the 1e-6 residual through: the test can tell
