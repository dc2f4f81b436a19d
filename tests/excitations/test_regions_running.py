"""Free positions (``region``) under an unbalance and a torque over two operating ranges.

The position step is the joint program (:mod:`mountopt.optimize.joint`) over every running
case. What ``solve`` returns is checked by ``analyze`` at the returned positions (objective
and every design check), and is not worse than the design at any of 40 seeded random
positions in the regions judged by ``analyze`` (IPOPT starts from the best of 18 sampled
position sets and only descends from there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt import analyze
from mountopt.model.parts import Region
from mountopt.optimize import solve

from ..optimize.test_angles_joint import machine

HALF = np.array([0.15, 0.0, 0.1])  # region half widths [m] (the mounts stay on the floor)


def with_regions(seed: int, objective: str):
    """The random inclined-mount machine at a fixed 30° angle, each mount in a box."""
    problem = machine(seed, objective)
    mounts = []
    for m in problem.mounts:
        at = np.asarray(m.at)
        tilt = m.tilt.model_copy(update={"angle": math.radians(30.0), "min": None, "max": None})
        region = Region(min=tuple(at - HALF), max=tuple(at + HALF))
        mounts.append(m.model_copy(update={"tilt": tilt, "region": region}))
    design = problem.design.model_copy(update={"pairs": ()})
    return problem.model_copy(update={"mounts": tuple(mounts), "design": design})


def at_positions(problem, positions: dict):
    mounts = tuple(
        m.model_copy(update={"at": tuple(positions[m.name]), "region": None})
        for m in problem.mounts
    )
    return problem.model_copy(update={"mounts": mounts})


def figure(result, objective: str) -> float:
    if not all(c.ok for c in result.design_checks):
        return math.inf
    return result.floor_force_n if objective == "floor_force" else result.transmissibility


@pytest.mark.parametrize(("seed", "objective"), [(14, "floor_force"), (12, "transmissibility")])
def test_positions_under_running_cases_are_checked_by_analyze(seed, objective):
    problem = with_regions(seed, objective)
    result = solve(problem)
    assert result.status in ("optimal", "feasible"), result.message
    assert "locally optimal" in result.message  # IPOPT positions: a local statement
    chosen = {m.name: np.asarray(m.at) for m in result.mounts}
    for m in problem.mounts:  # inside the regions
        assert np.all(chosen[m.name] >= np.asarray(m.region.min) - 1e-12)
        assert np.all(chosen[m.name] <= np.asarray(m.region.max) + 1e-12)
    again = analyze(at_positions(problem, chosen))
    # the same design judged by analyze: the solve's figure and every limit met
    assert figure(again, objective) == pytest.approx(result.objective, rel=1e-9)
    rng = np.random.default_rng(seed)
    for _ in range(40):
        sample = {m.name: rng.uniform(m.region.min, m.region.max) for m in problem.mounts}
        assert result.objective <= figure(analyze(at_positions(problem, sample)), objective) * (
            1 + 1e-9
        )
