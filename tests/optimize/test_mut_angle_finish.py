"""What the outer search over mount angles says of its answer, and how it groups the angles.

``solve_over_angles`` (:mod:`mountopt.optimize.angles`) keeps the inner solve's message (its
objective value and the written design, renamed "the written types at these angles") and adds
what the angles rest on: with a continuous range the answer is ``feasible``, never ``optimal``;
when the joint program (IPOPT over angles and positions) wins and converged, "locally optimal
… not proven global"; when it wins without converging, or the scan refined by Brent's method
wins, "a scan refined locally, not proven optimal"; then the chosen angle of every group.

The inner solve is a stub, a known function of the angle (cost = 1 + (angle − target)²), and
the joint program is replaced by a stub answering the target angle, so the answer and its
message are known exactly; what is tested is the outer search's bookkeeping.

``angle_groups`` refuses paired mounts with different angle freedoms with a message naming
both mounts of the disagreeing pair.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize import joint
from mountopt.optimize.angles import angle_groups, solve_over_angles
from mountopt.optimize.joint import JointAnswer

from .small_problems import load

#: The inner solve's message: the objective, then the design as written (solve's wording).
INNER = "floor_force = {cost:.6g} (design as written: 9.5)"
LOCAL = (
    "; angles (and positions) locally optimal: IPOPT converged on the joint program from the "
    "best scan points and the kernel re-checked the design; not proven global"
)
SCANNED = "; angles from a scan refined locally, not proven optimal"


@dataclass(frozen=True)
class _Mount:
    name: str
    at: tuple = (0.0, 0.0, 0.0)
    type: str = "soft"
    tilt_rad: float | None = None


@dataclass(frozen=True)
class _Answer:
    """The fields of a SolveResult the outer search reads and writes."""

    status: str
    objective: float | None
    mounts: tuple
    search: dict = field(default_factory=dict)
    message: str = ""


def _problem(tilts: dict[str, dict], pairs=(), objective: str = "floor_force"):
    """The 600 kg box on M1–M4 with the given ``tilt`` tables (axis z) on the named mounts."""
    data = box_machine(
        "box",
        600.0,
        [0.1, 0.45, 0.03],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=("soft", "medium"),
        speed_range=(25.0, 60.0),
        design={"objective": objective, "pairs": [list(p) for p in pairs]},
    )
    for mount in data["mounts"]:
        if mount["name"] in tilts:
            mount["tilt"] = {"axis": [0.0, 0.0, 1.0], **tilts[mount["name"]]}
    return load(data)


def _inner(target_rad: float):
    """``solve`` at fixed angles: cost 1 + (M1's angle − target)², the solve's message."""

    def solve_fixed(problem, **options):
        angle = next(m.tilt.angle for m in problem.mounts if m.name == "M1")
        cost = 1.0 + (angle - target_rad) ** 2
        mounts = tuple(_Mount(m.name, tuple(m.at)) for m in problem.mounts)
        return _Answer("optimal", cost, mounts, message=INNER.format(cost=cost))

    return solve_fixed


def _joint_stub(angle_rad: float, success: bool, calls: list):
    """``optimise_jointly`` answering one angle for every group member, IPOPT ``success``."""

    def optimise_jointly(problem, study, objective, groups, options=None):
        calls.append((objective, [(list(names), span) for names, span in groups]))
        angles = {name: angle_rad for names, _ in groups for name in names}
        status = "Solve_Succeeded" if success else "Maximum_Iterations_Exceeded"
        return JointAnswer(angles, {}, 1.0, status, success, 17)

    return optimise_jointly


def _solve(monkeypatch, joint_angle_deg: float, success: bool, target_deg: float = 4.3):
    calls: list = []
    monkeypatch.setattr(
        joint, "optimise_jointly", _joint_stub(math.radians(joint_angle_deg), success, calls)
    )
    span = {"min": "0 deg", "max": "10 deg"}
    problem = _problem({"M1": span, "M2": span}, pairs=[("M1", "M2")])
    said: list[str] = []
    result = solve_over_angles(problem, _inner(math.radians(target_deg)), said.append)
    return result, calls, said


def test_a_converged_joint_answer_keeps_the_inner_message_and_says_locally_optimal(monkeypatch):
    """The joint stub answers the cost's minimiser (4.3°, between two scan points): it wins
    over Brent's refinement (cost ≥ 1), so the answer is its verified design, cost exactly 1."""
    result, calls, said = _solve(monkeypatch, 4.3, success=True)
    # three starts (scan points more than 2.5 steps apart), each with the one pair's range
    span = (0.0, math.radians(10.0))
    assert calls == [("floor_force", [(["M1", "M2"], span)])] * 3
    assert said[-1] == "mount angles: joint program (IPOPT) from 3 scan point(s)"
    assert result.search["angles"]["joint"]["chosen"] == "joint program"
    assert result.objective == 1.0
    assert result.status == "feasible"  # a local search, not a proof
    assert result.search["proven"] is False
    # docs/cli.md, "What a status assumes": the free angles' entry, and only it
    assert result.search["assumed"] == [
        "angles: a scan refined locally, not every angle of the range"
    ]
    assert result.message == (
        "floor_force = 1 (the written types at these angles: 9.5)"
        + LOCAL
        + "; angles: M1/M2 4.300°"
    )
    tilts = {m.name: m.tilt_rad for m in result.mounts}
    assert tilts["M1"] == tilts["M2"] == math.radians(4.3)
    assert tilts["M3"] is None and tilts["M4"] is None


def test_an_unconverged_joint_answer_is_called_a_scan_refined_locally(monkeypatch):
    result, _, _ = _solve(monkeypatch, 4.3, success=False)
    assert result.search["angles"]["joint"]["chosen"] == "joint program"
    assert result.status == "feasible"
    assert result.message == (
        "floor_force = 1 (the written types at these angles: 9.5)"
        + SCANNED
        + "; angles: M1/M2 4.300°"
    )


def test_a_worse_joint_answer_loses_to_the_scan_refined_by_brent(monkeypatch):
    """The joint stub answers 9° (cost 1 + (4.7°)²): Brent's answer near 4.3° wins, and the
    message is the inner message at Brent's angle with the scan's caveat."""
    result, _, _ = _solve(monkeypatch, 9.0, success=True)
    assert result.search["angles"]["joint"]["chosen"] == "scan refined by Brent's method"
    (chosen,) = result.search["angles"]["chosen_rad"]
    # Brent's absolute tolerance is 0.01°: 0.02° bounds its error on a parabola
    assert chosen == pytest.approx(math.radians(4.3), abs=math.radians(0.02))
    cost = 1.0 + (chosen - math.radians(4.3)) ** 2
    assert result.objective == cost
    assert result.message == (
        INNER.format(cost=cost).replace(
            "(design as written:", "(the written types at these angles:"
        )
        + SCANNED
        + f"; angles: M1/M2 {math.degrees(chosen):.3f}°"
    )


@pytest.mark.parametrize(
    "tilts",
    [
        {"M1": {"min": "0 deg", "max": "10 deg"}, "M2": {"min": "0 deg", "max": "12 deg"}},
        {"M1": {"min": "0 deg", "max": "10 deg"}, "M2": {"angles": ["0 deg", "10 deg"]}},
    ],
    ids=["other-max", "discrete-and-range"],
)
def test_paired_mounts_with_different_angle_freedoms_are_refused_naming_both(tilts):
    problem = _problem(tilts, pairs=[("M1", "M2")], objective="cost")
    with pytest.raises(ValueError) as refused:
        angle_groups(problem)
    assert str(refused.value) == (
        "paired mounts 'M1' and 'M2' must declare the same tilt angles, min and max"
    )


def test_a_third_member_that_differs_is_named_with_the_group_s_first_mount():
    """M1–M2 and M2–M3 tie three mounts into one group; M3 alone differs: the message names
    the group's first mount, M1, and M3 (not the agreeing M2)."""
    span = {"min": "0 deg", "max": "10 deg"}
    tilts = {"M1": span, "M2": span, "M3": {"min": "0 deg", "max": "20 deg"}}
    problem = _problem(tilts, pairs=[("M1", "M2"), ("M2", "M3")], objective="cost")
    with pytest.raises(ValueError, match=r"^paired mounts 'M1' and 'M3' must declare the same"):
        angle_groups(problem)
