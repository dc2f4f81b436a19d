"""The position step's program is the one continuous program's constant-force case.

``optimise_positions`` builds :class:`mountopt.symbolic.running.RunningProgram` with the
excitations' ``"norm"`` columns on its speed grid and no tilt group. Its own tests
(``tests/optimize/test_positions.py``) cover the objective, the frequency, load, deflection and
region constraints; here ``max_transmissibility`` (``max_ratio``, rows on the objective's own
columns), which no other test reaches: a limit above the optimum leaves the answer unchanged,
one below it makes IPOPT itself prove the program infeasible.
"""

from __future__ import annotations

import numpy as np
import pytest

from ..optimize.test_positions import _run, asymmetric_box

F_MAX_HZ = 6.0  # the frequency limit of test_positions' asymmetric box [Hz]


@pytest.fixture(scope="module")
def free():
    model, loads, regions = asymmetric_box()
    result = _run(model, loads, regions, F_MAX_HZ)
    assert result.status == "optimal", result.solver_message
    return model, loads, regions, result


def test_a_ratio_limit_above_the_optimum_leaves_the_answer_unchanged(free):
    model, loads, regions, result = free
    limited = _run(model, loads, regions, F_MAX_HZ, max_ratio=1.02 * result.objective)
    assert limited.status == "optimal", limited.solver_message
    # Both are IPOPT optima (tol 1e-9) of the same program whose extra rows are inactive:
    # measured 2e-12 m apart and equal objectives to 2e-16.
    assert limited.objective == pytest.approx(result.objective, rel=1e-9)
    np.testing.assert_allclose(limited.positions, result.positions, rtol=0, atol=1e-7)


def test_a_ratio_limit_below_the_optimum_is_proven_infeasible_by_ipopt(free):
    model, loads, regions, result = free
    limited = _run(model, loads, regions, F_MAX_HZ, max_ratio=0.97 * result.objective)
    # "infeasible": IPOPT detected infeasibility and the kernel confirms a violation (a
    # limit row scaled wrongly would let IPOPT converge; the kernel check would then say
    # "failed").
    assert limited.status == "infeasible", limited.solver_message
    assert "Infeasible_Problem_Detected" in limited.solver_message
    assert "transmissibility violated" in limited.solver_message
    assert limited.max_violation == pytest.approx(1 / 0.97 - 1, rel=1e-3)
