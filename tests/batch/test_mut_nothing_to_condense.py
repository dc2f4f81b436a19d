"""Joints that act only on held coordinates leave nothing to condense (``condensed_layout``).

``batch/condensed.condensed_layout`` returns None "without joints or when every body is
joint-free (nothing to condense)". The second case, joints whose stiffness the kept
coordinates never strain, was never built by a test: mutmut_23 (``built = ""`` for
``None`` there) passed, although every caller tests ``is not None`` and would then call
``"".refine``.

The machine: two bodies side by side at one height, the paper's three kept coordinates
(y, rx, rz), joined by two joints stiff along x only and about y only. In the kept
coordinates a point at the centres' height has no x motion (rz moves it along x only in
proportion to its height above the centre), and ry is held: the joints' stiffness matrix is
zero there, each body stands on its own mounts. Reference: ``analyze``'s kernel (dense
``scipy.linalg.eigh`` of the written model), design by design, for every one of the 81
designs of the base's mounts; the frequencies agree to 1e-9 relative (two eigen-solvers on
the same 6 × 6 matrices).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.analysis import analyze_study, build_study
from mountopt.batch.condensed import condensed_layout
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator

from ..optimize.small_problems import load, symmetric_data


def _side_by_side():
    data = symmetric_data(two_bodies=True)
    data["analysis"]["dofs"] = ["y", "rx", "rz"]
    data["bodies"][1]["cog"] = [0.0, 0.45, 0.0]  # the base's height
    for joint in data["joints"]:
        joint["at"][1] = 0.45
        joint["stiffness"] = [5.0e7, 0.0, 0.0]  # along x only
        joint["rotational_stiffness"] = [0.0, 2.0e4, 0.0]  # about y only (held)
        joint["damping"] = [800.0, 0.0, 0.0]
    for x in (0.5, -0.5):
        for z in (0.3, -0.3):
            name = f"H{'+' if x > 0 else '-'}{'+' if z > 0 else '-'}"
            data["mounts"].append(
                {"name": name, "body": "head", "at": [x, 0.8, z], "type": "medium"}
            )
    return load(data)


@pytest.fixture(scope="module")
def evaluator():
    return LayoutEvaluator(design_space(_side_by_side()))


def test_joints_unstrained_by_the_kept_coordinates_leave_nothing_to_condense(evaluator):
    assert any(not e.is_mount for e in evaluator.model.elements)  # the joints are there
    np.testing.assert_array_equal(evaluator.layout.c0, 0.0)  # but do nothing here
    assert condensed_layout(evaluator.layout) is None


def test_its_screened_frequencies_are_the_kernels_for_every_design(evaluator):
    problem = evaluator.space.problem
    designs = np.array(list(itertools.product(*(range(n) for n in evaluator.space.group_sizes))))
    screened = evaluator.screen(designs, frequencies=True).frequency_hz
    for design, row in zip(designs, screened, strict=True):
        study = build_study(problem, types=evaluator.space.types_of(design))
        kernel = np.array([m.frequency_hz for m in analyze_study(study).modes])
        np.testing.assert_allclose(row, kernel, rtol=1e-9)
