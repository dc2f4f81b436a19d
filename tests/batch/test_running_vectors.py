"""The running cases' floor-force and motion vectors by the compiled verified solve.

``BatchEvaluator.running_responses`` (the ``floor_force`` objective, and T and the
displacement whenever the forces are not one constant set over one range) reads the complex
total floor force Σ_s f_s and the design-point motion per speed and excitation from
:meth:`ResponseKernel.running_vectors`. Where numba is installed, designs without frequency
tables take :func:`mountopt.batch.compiled.direct_vectors` (L D Lᵀ per design and speed,
complex loads for the rotating unbalance, every solution verified by its backward error);
tabled designs and any design failing the check take LAPACK through
:meth:`ResponseKernel.vectors`, the path every design took before.

Proved here, on random designs of the box with every excitation kind (a constant force, a
rotating unbalance, a tabled torque at order 3, a tabled force at order 0.5) over two ranges,
tilted mounts, linear, lossy, overdamped and tabled candidates:

- the compiled vectors equal LAPACK's, component by component, to 1e-12 of each vector's
  norm;
- the ``floor_force`` objective equals ``analyze``'s ``floor_force_n`` to 1e-12;
- designs without tables are served by the compiled solve (none falls back to LAPACK);
- a design the backward-error check rejects is re-solved by LAPACK (its values are LAPACK's
  exactly, even where the compiled output was garbage); without numba every design takes
  LAPACK.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator, compiled
from mountopt.batch.candidates import per_mount
from mountopt.optimize import design_space

from ..excitations.test_engine_running import running_box
from .cases import box, random_designs, reference

pytestmark = pytest.mark.skipif(not compiled.available, reason="numba is not installed")

# Both sides are backward-stable solves of the same complex symmetric system (backward error
# ≤ 1e-12 checked for the compiled side, ~1e-16 for LAPACK's pivoted LU); on these damped
# 6-coordinate systems the condition numbers are modest and the measured difference is
# ≤ 1e-14 of the vector's norm. 1e-12 leaves a margin of 100 and still fails on any dropped or
# sign-flipped term (those change the vectors at order 1).
VECTOR_RTOL = 1e-12
KINDS = ["linear", "loss", "tables", "overdamped"]


def _inputs(evaluator, designs):
    screen = evaluator.screen(designs)
    choice, k, factor = evaluator._state(designs, screen)
    b = per_mount(evaluator.candidates.b, choice)
    eta = per_mount(evaluator.candidates.eta, choice)
    return choice, k, b, eta, factor


def _lapack(evaluator, args, group):
    z = evaluator.kernel.mount_coefficients(*args, group.omega)
    return evaluator.kernel.vectors(z, group.omega, group.loads_hat)


def _close(a, b):
    """Component-wise difference relative to each vector's Euclidean norm."""
    scale = np.linalg.norm(b, axis=-1, keepdims=True)
    return float(np.max(np.abs(a - b) / scale))


@pytest.mark.parametrize("kind", KINDS)
def test_compiled_running_vectors_equal_lapack_vectors(kind):
    problem = running_box(kind)
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 300, seed=3))
    for group in evaluator._running_loads:
        total, motion = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
        want_total, want_motion = _lapack(evaluator, args, group)
        assert _close(total, want_total) <= VECTOR_RTOL
        assert _close(motion, want_motion) <= VECTOR_RTOL


def test_without_a_design_point_only_the_force_is_returned():
    problem = box("loss", point=False)
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 50, seed=4))
    group = evaluator._running_loads[0]
    total, motion = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
    want, _ = _lapack(evaluator, args, group)
    assert motion is None
    assert _close(total, want) <= VECTOR_RTOL


@pytest.mark.parametrize("kind", ["linear", "loss", "overdamped"])
def test_designs_without_tables_pass_the_check_and_never_reach_lapack(kind, monkeypatch):
    """The compiled path really serves them (else the comparison above would test LAPACK
    against itself): every solve passes its backward-error check, none is re-solved."""
    problem = running_box(kind)
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 200, seed=5))
    want = [_lapack(evaluator, args, group) for group in evaluator._running_loads]

    def refuse(*a):
        raise AssertionError("a design without tables was re-solved by LAPACK")

    monkeypatch.setattr(evaluator.kernel, "vectors", refuse)
    for group, (want_total, _) in zip(evaluator._running_loads, want, strict=True):
        total, _ = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
        assert _close(total, want_total) <= VECTOR_RTOL


@pytest.mark.parametrize("kind", KINDS)
def test_floor_force_objective_equals_analyze(kind):
    problem = running_box(kind)
    designs = random_designs(problem, 12, seed=11)
    evaluator = BatchEvaluator(design_space(problem))
    force = evaluator.floor_force(designs)
    for d, groups in enumerate(designs):
        # analyze: the per-design numpy kernel (its own solves per excitation); both exact,
        # measured agreement ≤ 2e-14.
        assert force[d] == pytest.approx(reference(problem, groups).floor_force_n, rel=1e-12)


def test_a_design_failing_the_backward_check_is_resolved_by_lapack(monkeypatch):
    problem = running_box("loss")
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 40, seed=8))
    group = evaluator._running_loads[0]
    original = compiled.direct_vectors

    def failing(*a):
        total, motion, ok = original(*a)
        ok[::3] = False
        total[::3] = np.nan  # what a failed factorisation might leave
        motion[::3] = np.nan
        return total, motion, ok

    monkeypatch.setattr(compiled, "direct_vectors", failing)
    total, motion = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
    want_total, want_motion = _lapack(evaluator, args, group)
    rejected = np.arange(40) % 3 == 0
    np.testing.assert_array_equal(total[rejected], want_total[rejected])
    np.testing.assert_array_equal(motion[rejected], want_motion[rejected])
    assert _close(total[~rejected], want_total[~rejected]) <= VECTOR_RTOL


def test_without_numba_every_design_takes_lapack(monkeypatch):
    problem = running_box("linear")
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 20, seed=9))
    group = evaluator._running_loads[0]
    monkeypatch.setattr(compiled, "available", False)
    total, motion = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
    want_total, want_motion = _lapack(evaluator, args, group)
    np.testing.assert_array_equal(total, want_total)
    np.testing.assert_array_equal(motion, want_motion)


def test_running_responses_do_not_depend_on_the_step():
    """Steps of one design, of seven and the default (sized by ``running_batch``) give the same
    values: the compiled solve treats each design alone and the maxima are per design; only the
    batched BLAS products building the operators (``ResponseKernel.operators``) may round a
    row differently with the batch's row count (measured: 1–2 ulp), hence 1e-14 and not
    equality. A step that mixes up rows changes values at order 1."""
    problem = running_box("loss")
    designs = random_designs(problem, 60, seed=12)
    evaluator = BatchEvaluator(design_space(problem))
    assert evaluator.kernel.running_batch(101, 2) > 60  # the default: one step here
    default = evaluator.running_responses(designs)
    for step in (1, 7):
        other = evaluator.running_responses(designs, chunk=step)
        for name in ("transmissibility", "displacement", "floor_force"):
            np.testing.assert_allclose(
                getattr(other, name), getattr(default, name), rtol=1e-14, atol=0
            )


def test_a_catalogue_of_tabled_types_only_takes_lapack_for_every_design():
    """No design is left for the compiled solve (an empty batch there), all go to LAPACK."""
    problem = box("rising", objective="floor_force")
    evaluator = BatchEvaluator(design_space(problem))
    args = _inputs(evaluator, random_designs(problem, 12, seed=13))
    group = evaluator._running_loads[0]
    total, motion = evaluator.kernel.running_vectors(*args, group.omega, group.loads_hat)
    want_total, want_motion = _lapack(evaluator, args, group)
    np.testing.assert_array_equal(total, want_total)
    np.testing.assert_array_equal(motion, want_motion)
