"""The infeasibility messages of `optimize/diagnose.py`, read field by field (issue 19).

`optimize/test_diagnose.py` checks that the internal-mode message names the joints; a mutant
that joined the joint names with another separator ("J0XX, XXJ1") still passed. Here the
message is parsed: the list of joints, the bodies, and the two strain-energy shares, which
must add up to 100 % (each rounded to the percent).
"""

from __future__ import annotations

import re

from mountopt.optimize import solve

from .small_problems import soft_joint_problem

INTERNAL = re.compile(
    r"mode (?P<mode>\d+) at (?P<f>[\d.]+) Hz \(between (?P<lo>[\d.]+) and (?P<hi>[\d.]+) Hz "
    r"for every assignment\) is an internal mode of (?P<bodies>[^:]+): (?P<joints_pct>\d+) % "
    r"of its strain energy is in the joints (?P<joints>[^,;%]+(?:, [^,;%]+)*?), "
    r"(?P<mounts_pct>\d+) % in the mounts"
)


def test_the_internal_mode_message_lists_each_joint_and_shares_that_add_up():
    # Soft joints (2e6 N/m) under the 200 kg head (as in test_diagnose): an internal mode
    # near 30 Hz in the window [17.7, 84.9] Hz whatever the mounts.
    result = solve(soft_joint_problem())
    assert result.status == "infeasible"
    message = result.infeasibility.message
    found = list(INTERNAL.finditer(message))
    assert found, message
    for m in found:
        assert sorted(m["joints"].split(", ")) == ["J0", "J1"], m["joints"]
        assert "head" in m["bodies"].split(", ")
        # each share rounded to the percent: the two add up to 100 within the rounding
        assert abs(int(m["joints_pct"]) + int(m["mounts_pct"]) - 100) <= 1
        assert int(m["joints_pct"]) > 50  # an internal mode: mostly in the joints
        assert float(m["lo"]) <= float(m["hi"])


def test_two_blocking_constraints_are_announced_as_alternatives():
    # test_diagnose's box with a deflection limit at 97 % of the best deflection reachable
    # with every other constraint met, and isolation ratio 1.6: both block (each is listed
    # with its relaxation there). With two the message says that relaxing either alone is
    # enough.
    from .reference import enumerate_designs
    from .test_diagnose import _best_with_others, _problem

    free = _problem()
    deflection = _best_with_others(free, "static deflection", lambda v: v["compression"])
    preface = "relaxing any one of these constraints alone makes the problem feasible: "
    both = solve(_problem(max_static_deflection=0.97 * deflection, isolation_ratio=1.6))
    assert both.status == "infeasible"
    assert len(both.infeasibility.relax) == 2
    assert both.infeasibility.message.startswith(preface)
    assert len(both.infeasibility.message[len(preface) :].split("; ")) >= 2
    # each alone: without the deflection limit a design is feasible (enumeration by the kernel)
    assert any(v["feasible"] for _, v in enumerate_designs(_problem(isolation_ratio=1.6)))
