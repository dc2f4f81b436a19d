"""The position step under the running cases moves the mounts for the assignment it is given
(issue 19, survivors of ``optimize/joint.py``'s ``region_runner``, which no test of the
mutation selection called).

The machine: ``box_problem`` (600 kg, CoG off by (0.12, 0.03) m, speed range [25, 60] Hz,
ratio √2) with the ``floor_force`` objective, every mount free to move ±0.1 m in x. The
assignment: ``hard`` at M1 and M3, ``soft`` at M2 and M4 (the file's first candidate, the
design as written, is ``soft`` everywhere). Reference, by the kernel (``analyze_study``) and
sharing no code with the program: the 2⁴ = 16 corners of the regions under that assignment,
each judged by the program's constraints written out here (every mode ≤ 25/√2 Hz, every
load inside its type's range) and valued by the largest running floor force.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from mountopt.analysis import analyze_study, build_study
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.joint import region_runner

from .small_problems import box_problem, catalog

CHOICE = np.array([2, 0, 2, 0])  # hard, soft, hard, soft on M1..M4
F_MAX = 25.0 / math.sqrt(2.0)  # Hz: every mode below the window


def _problem():
    data = box_problem(objective="floor_force").model_dump()
    for m in data["mounts"]:
        x, _, z = m["at"]
        m["region"] = {"min": [x - 0.1, 0.0, z], "max": [x + 0.1, 0.0, z]}
    return load_problem_dict(data, catalog=catalog())


def _judged(problem, types, positions) -> tuple[bool, float]:
    """(meets the program's constraints, largest running floor force [N]) by the kernel."""
    result = analyze_study(build_study(problem, types=types, positions=positions))
    modes_ok = max(m.frequency_hz for m in result.modes) <= F_MAX
    loads_ok = all(
        types[m.name].load_range[0] <= m.static_load_n <= types[m.name].load_range[1]
        for m in result.mounts
    )
    return modes_ok and loads_ok, result.floor_force_n


def test_region_runner_moves_the_mounts_for_the_given_assignment():
    problem = _problem()
    space = design_space(problem)
    run = region_runner(space, LayoutEvaluator(space), "floor_force")
    types = space.types_of(CHOICE)
    assert [t.name for t in types.values()] == ["hard", "soft", "hard", "soft"]
    positions, status = run(CHOICE, {})
    assert status == "optimal"
    for m in space.mounts:
        assert np.all(positions[m.name] >= m.region[0]) and np.all(positions[m.name] <= m.region[1])
    ok, value = _judged(problem, types, positions)
    assert ok  # feasible for *these* types (the all-soft optimum is not: its modes are higher)
    corners = []
    for xs in itertools.product(*[(m.region[0][0], m.region[1][0]) for m in space.mounts]):
        at = {m.name: np.array([x, 0.0, m.at[2]]) for m, x in zip(space.mounts, xs, strict=True)}
        feasible, force = _judged(problem, types, at)
        if feasible:
            corners.append(force)
    assert corners  # at least one corner meets the constraints
    # A local optimum no worse than every feasible corner; the program aims its limits 1e-6
    # inside (joint.INSIDE), which can cost at most that fraction of the objective.
    assert value <= min(corners) * (1 + 1e-6)
