"""The numbers in `optimize/diagnose.py`'s infeasibility messages, against brute force
(issue 19).

Two survivors: the decoupling limit described by the generic fallback ("decoupling = … raise
decoupling to …", the wrong field and the wrong direction: the limit is a minimum), and the
internal mode's frequency printed 2/3 of its value (ω/3π for ω/2π). Reference: every
assignment analysed by the numpy kernel (``reference.enumerate_designs``); the messages
round to 3 significant digits (decoupling) and to 0.01 Hz (frequencies), so the
comparisons are of the formatted numbers, or within half a unit of the last digit.
"""

from __future__ import annotations

import numpy as np

from mountopt.optimize import solve

from .reference import enumerate_designs
from .small_problems import soft_joint_problem
from .test_diagnose import _best_with_others, _problem
from .test_mut_diagnose_messages import INTERNAL


def test_a_decoupling_limit_is_explained_as_a_minimum_with_the_best_reachable_value():
    # The box of test_diagnose without limits: the best worst-decoupling among designs
    # meeting every other constraint is 0.876; a limit half-way to 1 blocks alone.
    best = _best_with_others(_problem(), "decoupling", lambda v: v["decoupling"], larger=True)
    limit = best + 0.5 * (1.0 - best)
    result = solve(_problem(min_decoupling=limit))
    assert result.status == "infeasible"
    reason = result.infeasibility
    assert reason.constraint == "decoupling"
    assert reason.message.startswith(f"min_decoupling = {limit:.3g} cannot be met: ")
    assert reason.message.endswith(f" reaches {best:.3g}")
    assert reason.relax == (f"lower min_decoupling to {best:.3g}",)
    # the search's decoupling against the kernel's (two eigen-solvers): 1e-9 absolute
    assert abs(reason.shortfall - (limit - best)) <= 1e-9


def test_the_internal_mode_frequencies_are_those_of_the_softest_and_stiffest_assignments():
    # Soft joints (2e6 N/m) under the 200 kg head, as in test_mut_diagnose_messages: an
    # internal mode near 30 Hz in the window whatever the mounts. The message gives its
    # frequency with the softest mounts and the range over every assignment: the min and
    # max over the 81 assignments of that mode's kernel frequency (types in Loewner order,
    # so the extremes are the all-soft and all-hard ones).
    problem = soft_joint_problem()
    result = solve(problem)
    assert result.status == "infeasible"
    found = list(INTERNAL.finditer(result.infeasibility.message))
    assert found, result.infeasibility.message
    freq = np.array([v["frequency_hz"] for _, v in enumerate_designs(problem)])
    assert freq.shape == (81, 12)
    for m in found:
        i = int(m["mode"]) - 1
        lo, hi = freq[:, i].min(), freq[:, i].max()
        assert float(m["f"]) == float(f"{lo:.2f}")
        assert float(m["lo"]) == float(f"{lo:.2f}")
        assert float(m["hi"]) == float(f"{hi:.2f}")
