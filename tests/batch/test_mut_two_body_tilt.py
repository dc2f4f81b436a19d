"""The batched tilt of a two-body machine against the kernel (issue 19, mutation testing).

`batch/layout.WhitenedLayout.tilt_rows` picks, per body standing on mounts, its rotation
coordinates about the horizontal axes. A mutant taking four rotations instead of three read
coordinate 6b + 6, the *next* body's x translation, into the tilt; every selected study had a
single body, or none with a sideways static motion of the second, so it survived. Here a head
sits off-centre on the base through two joints: under gravity the base rotates and the head
moves sideways, and the screen's tilt of each of the 81 designs must equal the kernel's
(`optimize/reference.py`: `analyze_study` per design, its levelling reads the base's
rotations; no code of the batched engine).
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.batch import BatchEvaluator
from mountopt.model.machines import box_inertia
from mountopt.optimize import design_space

from ..optimize import reference
from ..optimize.small_problems import load, symmetric_data

HEAD = [0.3, 1.0, 0.15]  # m: off both mirror planes, so the base tilts about x and z


def _problem(max_tilt: float | None = None):
    data = symmetric_data(two_bodies=True)
    data["bodies"][1].update(cog=HEAD, inertia=box_inertia(200.0, (1.0, 0.4, 0.6)))
    if max_tilt is not None:
        data["design"]["max_tilt"] = max_tilt
    return load(data)


def test_the_tilt_of_a_base_carrying_a_head_is_the_kernels_for_every_design():
    problem = _problem()
    evaluator = BatchEvaluator(design_space(problem))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    screen = evaluator.screen(choices)
    # the base (body 0) carries the mounts; its rows are rx and rz (y is vertical)
    assert evaluator.layout.tilt_rows == [[3, 5]]
    want = np.array(
        [
            reference.evaluate(problem, evaluator.space.types_of(choice))["tilt"]
            for choice in choices
        ]
    )
    # one static solve on each side (the batch whitened, the kernel on the assembled matrix):
    # 1e-9 relative. The head's sideways static motion is of the tilt's size on most designs
    # (checked by the last assertion: |x| > 1 % of the tilt changes the norm by > 5e-5
    # relative), so reading it into the tilt breaks the 1e-9.
    np.testing.assert_allclose(screen.tilt_rad, want, rtol=1e-9)
    assert np.all(want > 1e-5)
    head_x = np.array([_head_x(problem, evaluator.space.types_of(c)) for c in choices])
    assert np.sum(np.abs(head_x) > 0.01 * want) > len(choices) // 2


def _head_x(problem, types) -> float:
    """The head's static x translation [m] (coordinate 6 of 12), by the kernel."""
    from mountopt.analysis import build_study
    from mountopt.analysis.statics import static_summary

    return float(static_summary(build_study(problem, types=types)).state.coordinates[6])


def test_the_tilt_limit_of_a_two_body_machine_keeps_exactly_the_designs_the_kernel_keeps():
    free = BatchEvaluator(design_space(_problem())).screen(
        np.array(list(itertools.product(range(3), repeat=4)))
    )
    limit = float(np.median(free.tilt_rad))  # the median design sits on the limit: closed
    problem = _problem(limit)
    evaluator = BatchEvaluator(design_space(problem))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    flags = evaluator.screen(choices).tilt_ok
    want = [
        reference.evaluate(problem, evaluator.space.types_of(choice))["checks"]["tilt"]
        for choice in choices
    ]
    # away from the limit the verdicts agree; the median design is judged on its own value
    on_edge = np.isclose(free.tilt_rad, limit, rtol=1e-9)
    np.testing.assert_array_equal(flags[~on_edge], np.array(want)[~on_edge])
    assert flags[on_edge].all()
    assert 0 < flags.sum() < len(choices)
