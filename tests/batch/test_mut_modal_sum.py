"""The modal method of the batched engine (``ResponseKernel._modal_pairs``, the pole pairs of a
real state matrix combined) at every speed, against a plain per-design solve.

The engine checks each design's modal force at its worst speed only against a direct solve
and re-solves the design directly when they disagree. That check hides a wrong modal sum: the
design is then served by the direct solve, correct but slow, and a wrong sum that happens to
agree at the checked speed (for example at Ω = 1 rad/s, where Ω² = Ω / Ω) is returned as it
is. So the sum itself is compared here, speed by speed, with:

- the plain reference of ``optimize/plain_reference.py`` (numpy/scipy per design, no mountopt
  code) for the floor-force ratio |Σ_s f_s| / A at each running speed;
- the batched direct solve (``ResponseKernel._direct``, a second method) for the force and the
  design-point displacement, including Ω = 1 rad/s;

and through the engine's public ``responses(method="modal")``: no design of these damped,
well-separated machines fails the check, so none is re-solved directly.

Written for issue 19: a mutant that wrote Ω / Ω for Ω² in the damping's part of the modal
force survived (the check sent every design to the direct solve).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.batch.candidates import per_mount
from mountopt.batch.responses import ResponseKernel
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.plain_reference import SPEEDS, BoxCase, evaluate
from ..optimize.small_problems import box_problem, catalog

CANDIDATES = ("soft", "medium", "hard")
# Modal sum against direct solve: both exact, on 6 coordinates with modes well apart (damping
# ratios of a few %); measured agreement ≤ 5e-14 relative. 1e-9 is far below any changed term
# (the damping's force is ~1e-2 of the total at the first speeds).
RTOL = 1e-9


def _problem(case: BoxCase):
    data = box_problem(x0=case.x0, z0=case.z0, speed=case.speed, ratio=case.ratio).model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    return load_problem_dict(data, catalog=catalog())


def _designs(count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, len(CANDIDATES), size=(count, 4))


def _kernel_inputs(evaluator: BatchEvaluator, designs: np.ndarray):
    choice, k, _ = evaluator._state(designs, evaluator.screen(designs))
    b = per_mount(evaluator.candidates.b, choice)
    eta = per_mount(evaluator.candidates.eta, choice)
    return evaluator.kernel.operators(k, b, eta)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_modal_sum_equals_the_plain_force_ratio_at_every_running_speed(seed):
    rng = np.random.default_rng(seed)
    low = float(rng.uniform(10.0, 30.0))
    case = BoxCase(x0=float(rng.uniform(-0.3, 0.3)), z0=float(rng.uniform(-0.2, 0.2)),
                   speed=(low, 2.2 * low))  # fmt: skip
    evaluator = BatchEvaluator(design_space(_problem(case)))
    designs = _designs(8, seed)
    k_hat, h_hat, b_hat, pk, pb = _kernel_inputs(evaluator, designs)
    assert h_hat is None  # no loss factors: the real state matrix of the pole-pair sum
    speeds = np.linspace(*case.speed, SPEEDS)[::4]
    force, _, ok = evaluator.kernel._modal_pairs(k_hat, b_hat, pk, pb, 2 * np.pi * speeds)
    assert ok.all()
    for d, choice in enumerate(designs):
        types = tuple(CANDIDATES[c] for c in choice)
        # the plain reference's ratio at one speed s: its range reduced to [s, s]
        plain = [evaluate(BoxCase(case.x0, case.z0, (s, s)), types).transmissibility
                 for s in speeds]  # fmt: skip
        np.testing.assert_allclose(force[d, :, 0], plain, rtol=RTOL)


def test_the_modal_sum_equals_the_direct_solve_in_force_and_displacement_at_any_frequency():
    case = BoxCase(x0=0.21, z0=-0.13)
    evaluator = BatchEvaluator(design_space(_problem(case)))
    designs = _designs(30, 5)
    k_hat, h_hat, b_hat, pk, pb = _kernel_inputs(evaluator, designs)
    # Ω = 1 rad/s (Ω² = Ω), below, through and above the suspension modes (3–15 Hz)
    omega = np.array([0.3, 1.0, 2.0 * np.pi * 4.0, 2.0 * np.pi * 9.0, 2.0 * np.pi * 60.0])
    force, disp, ok = evaluator.kernel._modal_pairs(k_hat, b_hat, pk, pb, omega)
    want_force, want_disp = evaluator.kernel._direct(k_hat, h_hat, b_hat, pk, pb, omega)
    assert ok.all()
    np.testing.assert_allclose(force, want_force, rtol=RTOL)
    np.testing.assert_allclose(disp, want_disp, rtol=RTOL)


def test_modal_responses_serve_every_design_without_the_direct_fallback(monkeypatch):
    # The public path: responses(method="modal") over the 101 speeds equals the direct
    # method, and no design is sent to the direct solve by the worst-speed check.
    evaluator = BatchEvaluator(design_space(_problem(BoxCase(x0=-0.17, z0=0.08))))
    designs = _designs(60, 9)
    want = evaluator.responses(designs, method="direct", profile=True)
    original = ResponseKernel._direct
    redone = []

    def counting(self, k_hat, *args):
        redone.append(len(k_hat))
        return original(self, k_hat, *args)

    monkeypatch.setattr(ResponseKernel, "_direct", counting)
    got = evaluator.responses(designs, method="modal", profile=True)
    assert redone == []
    for g, w in zip(got, want, strict=True):
        np.testing.assert_allclose(g, w, rtol=RTOL)
