"""The outer search over continuous mount angles (``solve_over_angles``) against its contract.

The inner solve is replaced by a known function of the angles (a stub standing for
``solve`` at fixed angles), so what is tested is the outer search alone, against closed forms:

- a continuous range [min, max] is scanned at ``linspace(min, max, count)`` with
  count = max(2, ⌈(max − min)/1°⌉ + 1), and at its one angle when min = max;
- the best scan point is refined by Brent's method between its scan neighbours, so the
  answer lands on the minimiser of a smooth objective between two scan points (to Brent's
  tolerance), wherever the best scan point lies in the range, and group by group.

The objective is ``cost``, which the joint program (IPOPT over angles and positions) does not
serve: the answer is the scan's refined by Brent's method alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize.angles import SCAN_STEP_RAD, solve_over_angles

from .small_problems import load

#: Brent's absolute tolerance in ``_refine`` is 0.01°; on a parabola its parabolic steps land on
#: the vertex, so 0.02° (twice the tolerance) bounds the error with room to spare, and is 25×
#: smaller than the half scan step (0.5°) a scan without refinement can be off by.
ANGLE_TOL = math.radians(0.02)


@dataclass(frozen=True)
class _Mount:
    name: str
    tilt_rad: float | None = None


@dataclass(frozen=True)
class _Answer:
    """The fields of a SolveResult that the outer search reads and writes."""

    status: str
    objective: float | None
    mounts: tuple
    search: dict = field(default_factory=dict)
    message: str = "stub"


def _problem(spans_deg: dict[str, tuple[float, float]], pairs=()):
    """The 600 kg box on M1–M4, the named mounts free to tilt over [min, max] degrees about z."""
    data = box_machine(
        "box",
        600.0,
        [0.1, 0.45, 0.03],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=("soft", "medium"),
        force={"at": [0.3, 0.7, 0.1], "direction": [0.2, 1.0, 0.1]},
        speed_range=(25.0, 60.0),
        design={"objective": "cost", "pairs": [list(p) for p in pairs]},
    )
    for mount in data["mounts"]:
        if mount["name"] in spans_deg:
            lo, hi = spans_deg[mount["name"]]
            mount["tilt"] = {"axis": [0.0, 0.0, 1.0], "min": f"{lo} deg", "max": f"{hi} deg"}
    return load(data)


class _Stub:
    """``solve`` at fixed angles: cost = Σ (angle − target)² + 1 over the named mounts, every
    call recorded as the tuple of the named mounts' angles [rad]."""

    def __init__(self, targets_rad: dict[str, float]):
        self.targets = targets_rad
        self.calls: list[tuple[float, ...]] = []

    def __call__(self, problem, **options) -> _Answer:
        angles = {m.name: m.tilt.angle for m in problem.mounts if m.name in self.targets}
        self.calls.append(tuple(angles[n] for n in self.targets))
        cost = 1.0 + sum((angles[n] - t) ** 2 for n, t in self.targets.items())
        return _Answer("optimal", cost, tuple(_Mount(m.name) for m in problem.mounts))


def _solve(spans_deg, targets_deg, pairs=()):
    stub = _Stub({n: math.radians(t) for n, t in targets_deg.items()})
    said: list[str] = []
    result = solve_over_angles(_problem(spans_deg, pairs), stub, said.append)
    return result, stub, said


@pytest.mark.parametrize(
    ("lo", "hi"),
    [(0.0, 10.0), (-3.0, 4.5), (2.0, 2.4), (5.0, 5.0)],
    ids=["ten-steps", "uneven", "below-one-step", "one-angle"],
)
def test_a_continuous_range_is_scanned_at_evenly_spaced_angles_at_most_one_degree_apart(lo, hi):
    span = math.radians(hi) - math.radians(lo)
    count = 1 if span == 0.0 else max(2, math.ceil(span / SCAN_STEP_RAD) + 1)
    expected = np.linspace(math.radians(lo), math.radians(hi), count)
    result, stub, said = _solve({"M1": (lo, hi)}, {"M1": hi + 7.0})  # the best at max
    np.testing.assert_allclose([c[0] for c in stub.calls[:count]], expected, rtol=0, atol=1e-15)
    assert said[0] == f"mount angles: {count} combinations solved"
    if count > 1:
        assert np.max(np.diff(expected)) <= SCAN_STEP_RAD * (1 + 1e-12)
    # the objective falls towards max: the answer is max, and M1 carries it
    assert result.search["angles"]["chosen_rad"][0] == pytest.approx(math.radians(hi), abs=1e-9)
    assert {m.name: m.tilt_rad for m in result.mounts}["M1"] == pytest.approx(
        math.radians(hi), abs=1e-9
    )


@pytest.mark.parametrize("target", [0.3, 4.45, 9.7], ids=["first-step", "middle", "last-step"])
def test_the_best_scan_point_is_refined_to_the_minimiser_between_its_neighbours(target):
    """The minimiser lies between two scan points (1° apart); the scan alone misses it by up
    to 0.5°, Brent's search between the best point's neighbours finds it."""
    result, stub, _ = _solve({"M1": (0.0, 10.0)}, {"M1": target})
    chosen = result.search["angles"]["chosen_rad"][0]
    assert chosen == pytest.approx(math.radians(target), abs=ANGLE_TOL)
    assert result.objective == pytest.approx(1.0, abs=ANGLE_TOL**2)
    assert result.status == "feasible"  # a scan refined locally: never "optimal"
    assert (
        "angles: a scan refined locally, not every angle of the range" in result.search["assumed"]
    )
    # docs/cli.md: `proven` is false where a status rests on a local search
    assert result.search["proven"] is False
    assert len(stub.calls) > 11  # Brent's evaluations on top of the 11 scan points


def test_two_angle_groups_are_each_refined_and_pairs_share_their_angle():
    """M1/M2 tied by a pair share one angle, M3 has its own range: both minimisers found."""
    spans = {"M1": (0.0, 6.0), "M2": (0.0, 6.0), "M3": (-4.0, 2.0)}
    result, _, said = _solve(spans, {"M1": 2.6, "M2": 2.6, "M3": -1.3}, pairs=[("M1", "M2")])
    assert said[0] == "mount angles: 49 combinations solved"  # 7 × 7 scan points
    assert result.search["angles"]["groups"] == [["M1", "M2"], ["M3"]]
    np.testing.assert_allclose(
        result.search["angles"]["chosen_rad"], np.radians([2.6, -1.3]), rtol=0, atol=ANGLE_TOL
    )
    tilts = {m.name: m.tilt_rad for m in result.mounts}
    assert tilts["M1"] == tilts["M2"]
    assert tilts["M4"] is None
