"""One static tilt for the kernel (``analyze``), the batch screen and the joint program.

:func:`mountopt.dynamics.tilt_rows` and :func:`largest_tilt` are the one implementation; the
analysis summary, the batch layout's rows (the screen's ``tilt_rad`` and ``max_tilt`` flag)
and the joint position program's tilt limit call them. Proved on 12 random machines with two
bodies that both stand on mounts (half of them also joined to each other; 6, 5 and 3 kept
coordinates, so one horizontal rotation is held in a third of them), 8 random designs each:

- the kernel's tilt equals an independent reading of the definition (the norm of each
  carrying body's rotations about the two horizontal axes, held ones zero, largest body),
  written here on the full 6-per-body vector;
- the batch screen's tilt equals the kernel's;
- the joint program's rows (all mounts free) are the layout's rows, and with only one
  body's mounts free they are that body's rows alone.

Tolerances: every caller's rows applied to the same coordinates give the same floats
(asserted equal), and the kernel against the definition agrees to 1e-14 relative (the same
norm over the same values, held zeros added). The batch screen solves C δ = F_g by its own
factorisation: with the 1e9 N/m joints beside 1e5 N/m mounts (condition ~1e4–1e5) its tilt
is measured within 8.7e-13 of the kernel's, asserted at 1e-11. A tilt computed over one body
only, with the vertical rotation counted, or with a translation row, differs at order 1.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.batch import BatchEvaluator
from mountopt.dynamics import largest_tilt, tilt_rows
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, four_joints
from mountopt.optimize import design_space
from mountopt.optimize.joint import _tilt_limit

from ..batch.cases import catalog

RTOL = 1e-14
SOLVE_RTOL = 1e-11
DOFS = (
    ["x", "y", "z", "rx", "ry", "rz"],
    ["x", "y", "z", "rx", "ry"],  # rz held: one horizontal rotation
    ["y", "rx", "rz"],
)


def _problem(seed: int):
    """Two bodies on mounts of their own (frame 4, engine 3), joined when the seed is odd."""
    rng = np.random.default_rng(seed)
    frame_at = {
        f"F{i}": [x, 0.0, z]
        for i, (x, z) in enumerate([(-1, -0.5), (-1, 0.5), (1, -0.5), (1, 0.5)])
    }
    data = box_machine(
        f"two bodies {seed}",
        float(rng.uniform(600.0, 1500.0)),
        [rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.6), rng.uniform(-0.2, 0.2)],
        frame_at,
        inertia=[[60.0, 0, 0], [0, 150.0, 0], [0, 0, 120.0]],
        body="frame",
        types=["soft", "medium", "hard"],
        design={"objective": "transmissibility", "max_tilt": 1.0},
    )
    data["bodies"].append(
        {
            "name": "engine",
            "mass": float(rng.uniform(500.0, 2000.0)),
            "cog": [rng.uniform(1.4, 1.8), rng.uniform(0.3, 0.7), rng.uniform(-0.2, 0.2)],
            "inertia": [[110.0, 0, 0], [0, 260.0, 0], [0, 0, 220.0]],
        }
    )
    for i, (x, z) in enumerate([(1.3, -0.4), (1.3, 0.4), (2.0, 0.1)]):
        data["mounts"].append(
            {
                "name": f"E{i}",
                "body": "engine",
                "at": [x, 0.0, z],
                "types": ["soft", "medium", "hard"],
            }
        )
    if seed % 2:
        data["joints"] = four_joints(("engine", "frame"), (1.1, 1.2), (-0.3, 0.3), 0.35)
    data["analysis"]["dofs"] = DOFS[seed % 3]
    return load_problem_dict(data, catalog=catalog("linear"))


def _definition(model, coordinates) -> float:
    """The largest horizontal rotation of a body standing on a mount, read off the full
    6-per-body coordinate vector (held coordinates zero)."""
    full = np.zeros(6 * len(model.bodies))
    full[list(model.kept)] = coordinates
    horizontal = [3 + a for a in range(3) if a != model.vertical]
    carrying = {e.first_body for e in model.elements if e.is_mount}
    return max(float(np.linalg.norm(full[6 * b + np.array(horizontal)])) for b in carrying)


@pytest.mark.parametrize("seed", range(12))
def test_kernel_batch_and_joint_program_compute_one_tilt(seed):
    problem = _problem(seed)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    rng = np.random.default_rng(1000 + seed)
    groups = np.stack([rng.integers(0, n, 8) for n in space.group_sizes], axis=1)
    batch = evaluator.screen(groups).tilt_rad
    for d, group in enumerate(groups):
        study = build_study(problem, types=space.types_of(group))
        summary = static_summary(study)
        model = study.model
        want = _definition(model, summary.state.coordinates)
        assert want > 0.0
        assert abs(summary.tilt_rad - want) <= RTOL * want
        assert abs(batch[d] - want) <= SOLVE_RTOL * want, (batch[d], want)
        mounts = [s for s, e in enumerate(model.elements) if e.is_mount]
        _, rows = _tilt_limit(model, study, mounts)
        assert rows == evaluator.layout.tilt_rows == tilt_rows(model)
        assert len(rows) == 2
        engine_only = [s for s in mounts if model.elements[s].first_body == 1]
        assert _tilt_limit(model, study, engine_only)[1] == [rows[1]]
        assert largest_tilt(summary.state.coordinates, rows) == summary.tilt_rad
