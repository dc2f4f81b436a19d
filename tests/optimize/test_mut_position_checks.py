"""``optimise_positions``: the kernel's re-check of the tilt limit, and the solver statistics.

- A static tilt limit that no position in the region meets is reported: the kernel check
  finds the tilt violated by tilt/max_tilt − 1, with the tilt computed here from a plain
  solve C δ = F_g (not the kernel's ``static_state``), and the answer is neither ``optimal``
  nor ``feasible``.
- ``iterations`` and ``solver_time_s`` are summed over every IPOPT solve (every start and
  every refinement round): they equal the sums of what each solve returned, recorded by a spy
  around :meth:`RunningProgram.solve` (no timing is asserted, only the bookkeeping).
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import ElasticElement, Model, assemble, box_body, tilt_rows
from mountopt.optimize.positions import design_model, optimise_positions
from mountopt.symbolic.running import RunningProgram

pytest.importorskip("casadi")

CORNERS = [(1, 1), (1, -1), (-1, 1), (-1, -1)]
K = np.array([1.5e5, 3.0e5, 1.5e5])  # N/m, local x, y, z
B = np.array([300.0, 900.0, 300.0])  # N s/m
SPEEDS = (10.0, 50.0)  # Hz
#: M1 slides 2 cm in x; the other mounts stay at their corners.
REGION = (np.array([0.5, 0.0, 0.3]), np.array([0.52, 0.0, 0.3]))


def _machine():
    """A long 1800 kg/m³ box, its centre of mass off the mounts' centre (it tilts under its
    weight), on four mounts, two oblique excitations."""
    body = box_body("box", (1.6, 0.8, 0.9), (0.08, 0.6, -0.04), 1800.0)
    mounts = [
        ElasticElement(f"M{i + 1}", 0, None, (sx * 0.5, 0.0, sz * 0.3), stiffness=K, damping=B)
        for i, (sx, sz) in enumerate(CORNERS)
    ]
    model = Model((body,), tuple(mounts))
    loads = [
        (model.point_load(0, np.array([0.1, 0.75, 0.0]), np.array([100.0, 0.0, 0.0])), 100.0),
        (
            model.point_load(0, np.array([0.0, 0.7, 0.1]), np.array([0.0, 30.0, 100.0])),
            float(np.hypot(30.0, 100.0)),
        ),
    ]
    return model, loads


def _tilt(model: Model, x: float) -> float:
    """The box's static tilt with M1 at x [rad]: ‖(θx, θz)‖ of δ = C⁻¹ F_g (plain solve)."""
    design = design_model(model, [0], np.array([[x, 0.0, 0.3]]), K[None, :], B[None, :])
    delta = np.linalg.solve(assemble(design).stiffness, design.gravity_load())
    return float(np.hypot(delta[3], delta[5]))


def _run(model, loads, **kwargs):
    return optimise_positions(
        model, [0], [REGION], K[None, :], B[None, :], loads, SPEEDS, 2 * np.pi * 20.0, **kwargs
    )


def test_a_tilt_limit_no_position_meets_is_reported_violated_by_the_plain_static_tilt():
    model, loads = _machine()
    tilts = [_tilt(model, x) for x in np.linspace(REGION[0][0], REGION[1][0], 21)]
    max_tilt = 0.5 * min(tilts)  # every sampled position tilts at least twice the limit
    assert max_tilt > 1e-4  # a tilt the solvers resolve (about 4.6 mrad here)
    result = _run(model, loads, max_tilt=max_tilt, tilt_rows=tilt_rows(model))
    assert result.status not in ("optimal", "feasible"), result.solver_message
    assert "kernel check: tilt violated" in result.solver_message
    tilt = _tilt(model, float(result.positions[0, 0]))
    # the kernel's static_state and a dense solve agree to round-off (~1e-12 relative)
    assert result.max_violation == pytest.approx(tilt / max_tilt - 1.0, rel=1e-9)
    # the least tilt is at the region's edge, where IPOPT stops (to its 1e-9 tolerance)
    assert result.max_violation >= 1.0 - 1e-6


def test_iterations_and_solver_time_are_summed_over_every_solve(monkeypatch):
    model, loads = _machine()
    outcomes = []
    original = RunningProgram.solve

    def spy(self, x0):
        outcome = original(self, x0)
        outcomes.append(outcome)
        return outcome

    monkeypatch.setattr(RunningProgram, "solve", spy)
    result = _run(model, loads, starts=3, seed=4)
    assert len(outcomes) >= 3  # one solve per start at least
    assert result.iterations == sum(o.iterations for o in outcomes)
    # the same floats added in the same order
    assert result.solver_time_s == sum(o.time_s for o in outcomes)
    assert 0.0 < result.solver_time_s <= result.time_s
