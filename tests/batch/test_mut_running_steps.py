"""The running responses are computed in steps whose work arrays keep to WORK_BYTES.

:meth:`ResponseKernel.running_batch` sizes the steps of
:meth:`BatchEvaluator.running_responses` for the path the designs take in
:meth:`ResponseKernel.running_vectors`: tabled designs go to LAPACK, whose impedances take
(F, n, n) complex per design and excitation set (``running_batch`` budgets 2n² complex per
design, speed and excitation), the rest (where numba is installed) to the compiled solve,
whose outputs are two (F, E, 3) complex arrays per design (about twice that at once). Proved
here on the 600 kg box with every excitation kind over two ranges (``running_box``: five groups
of one or two excitations, 101 speeds each), measured from the arrays actually built:

- with frequency-table candidates (every design tabled), every LAPACK impedance stack holds
  one whole step, and step × F × E × 2n² × 16 B ≤ WORK_BYTES; the steps are the largest that
  fit (a step one design larger would not), so the budget is met and not wasted;
- with linear candidates and numba, no impedance is built and the steps are budgeted for the
  compiled outputs, step × F × E × 3 × 16 × 4 B ≤ WORK_BYTES, again the largest that fit.

Issue 19: ``compiled.available and not tables`` → ``or`` passed every selected test; it sizes
the tabled designs' LAPACK steps for the compiled outputs, 6× the budget at n = 6.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator, compiled
from mountopt.batch.responses import WORK_BYTES
from mountopt.optimize import design_space

from ..excitations.test_engine_running import running_box

COMPLEX = 16  # bytes of one complex128


def _steps(kind: str, designs: np.ndarray):
    """Per running_vectors call: (designs, speeds, excitations), and the impedance stacks'
    shapes; the responses of the whole batch."""
    evaluator = BatchEvaluator(design_space(running_box(kind)))
    kernel = evaluator.kernel
    calls, stacks = [], []
    vectors, impedance = kernel.running_vectors, kernel._impedance

    def spy_vectors(choice, k, b, eta, factor, omega, loads_hat):
        calls.append((len(choice), len(omega), len(loads_hat)))
        return vectors(choice, k, b, eta, factor, omega, loads_hat)

    def spy_impedance(coefficients, omega):
        z = impedance(coefficients, omega)
        stacks.append(z.shape)
        return z

    kernel.running_vectors, kernel._impedance = spy_vectors, spy_impedance
    evaluator.running_responses(designs)
    return evaluator, calls, stacks


def _check_steps(calls, count: int, per_design) -> None:
    """The steps of each group cover the designs in order, each within the budget and every
    one but a group's last the largest within it."""
    groups: list[list[tuple[int, int, int]]] = []
    done = count
    for call in calls:
        if done == count:  # a new group of excitations starts at design 0
            groups.append([])
            done = 0
        groups[-1].append(call)
        done += call[0]
    assert done == count
    for group in groups:
        for i, (size, n_freq, n_exc) in enumerate(group):
            assert size * per_design(n_freq, n_exc) <= WORK_BYTES
            if i < len(group) - 1:
                assert (size + 1) * per_design(n_freq, n_exc) > WORK_BYTES


def test_tabled_designs_take_lapack_steps_within_the_work_budget():
    rng = np.random.default_rng(19)
    designs = rng.choice([0, 2], size=(80, 4))  # types 0 and 2 carry frequency tables
    evaluator, calls, stacks = _steps("tables", designs)
    n = evaluator.kernel.n
    assert evaluator.kernel.tables.has_table(evaluator.space.mount_indices(designs)).all()

    def lapack(n_freq, n_exc):
        return n_freq * n_exc * 2 * n * n * COMPLEX

    _check_steps(calls, len(designs), lapack)
    # every design of a step went to LAPACK: one impedance stack per step, the step whole
    assert [shape[0] for shape in stacks] == [size for size, _, _ in calls]
    assert all(shape[1:] == (f, n, n) for shape, (_, f, _) in zip(stacks, calls, strict=True))
    assert max(size for size, _, _ in calls) < len(designs)  # the budget did split the batch


@pytest.mark.skipif(not compiled.available, reason="numba is not installed")
def test_designs_without_tables_take_compiled_steps_within_the_work_budget():
    rng = np.random.default_rng(20)
    designs = rng.integers(0, 3, size=(300, 4))
    _, calls, stacks = _steps("linear", designs)
    assert stacks == []  # none went to LAPACK

    def outputs(n_freq, n_exc):
        return n_freq * n_exc * 3 * COMPLEX * 4

    _check_steps(calls, len(designs), outputs)
    assert max(size for size, _, _ in calls) < len(designs)
