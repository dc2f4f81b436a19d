"""The constant-force responses of tabled designs take LAPACK steps within WORK_BYTES, and a
speed profile is refused by name where it is undefined (``BatchEvaluator.responses``; issue 19).

Survivors:

- mutmut_89 sized the tabled designs' steps for the method of the untabled ones (``chosen``,
  the compiled solve where numba is installed) instead of the direct solve they take: with
  numba, one step of every tabled design, whose per-frequency impedances then hold
  step × F × E × 2n² complex at once (the compiled budget is ~800× the direct one at n = 6).
  The values are the same; the memory is not bounded.
- mutmut_8 changed the message refusing ``profile=True`` without constant forces.

Reference: the per-design work of the direct path written out, F × E × max(12n, 2n²) × 16 B
(``ResponseKernel._batch``: the impedance and the right-hand sides, complex), for the 600 kg
box whose soft and hard types carry frequency tables (``batch/cases.box("tables")``), measured
from the steps the kernel is actually called with.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.batch.responses import WORK_BYTES
from mountopt.optimize import design_space

from ..excitations.test_engine_running import running_box
from .cases import box

COMPLEX = 16  # bytes of one complex128


def test_tabled_designs_take_direct_steps_within_the_work_budget():
    evaluator = BatchEvaluator(design_space(box("tables")))
    assert evaluator.constant_forces
    rng = np.random.default_rng(89)
    designs = rng.choice([0, 2], size=(80, 4))  # soft and hard: every mount tabled
    assert evaluator.candidates.has_table(evaluator.space.mount_indices(designs)).all()
    kernel = evaluator.kernel
    steps, coefficients = [], kernel.mount_coefficients

    def spy(choice, *args):
        steps.append(len(choice))
        return coefficients(choice, *args)

    kernel.mount_coefficients = spy
    force, _ = evaluator.responses(designs)
    n, n_exc = kernel.n, len(evaluator.layout.amplitudes)
    per_design = len(evaluator.speed_omega) * n_exc * max(12 * n, 2 * n * n) * COMPLEX
    assert sum(steps) == len(designs)
    assert all(size * per_design <= WORK_BYTES for size in steps), steps
    assert all((size + 1) * per_design > WORK_BYTES for size in steps[:-1]), steps  # not wasted
    assert len(steps) > 1  # the budget did split the batch
    # The steps do not change the values: the same designs in one call each.
    one_by_one = np.array([evaluator.responses(d[None])[0][0] for d in designs[:5]])
    np.testing.assert_allclose(force[:5], one_by_one, rtol=1e-12)


def test_a_speed_profile_without_constant_forces_is_refused_by_name():
    evaluator = BatchEvaluator(design_space(running_box("loss")))
    assert not evaluator.constant_forces
    with pytest.raises(ValueError) as caught:
        evaluator.responses(np.zeros((1, 4), int), profile=True)
    assert str(caught.value) == "a speed profile needs constant forces over one speed range"
