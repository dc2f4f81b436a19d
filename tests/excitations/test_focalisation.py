"""Roll decoupling with the inclination free: IPOPT on the CasADi model against the textbook
focal-point angle, derivatives against central differences, the kernel's re-check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.dynamics import assemble
from mountopt.dynamics.inclination import roll_coupling, roll_motion, translational_rows
from mountopt.model.loading import load_problem_dict
from mountopt.symbolic.focal import RollProgram, decouple_roll

from .test_tilt import COG_Y, K_P, K_Q, A, v_mounting

PAIRS = [["M0", "M1"], ["M0", "M2"], ["M0", "M3"]]


def formula_angles(h: float = COG_Y, a: float = A, r: float = K_P / K_Q) -> tuple[float, float]:
    """Both angles whose focal height h(θ) = a (r − 1) tan θ / (1 + r tan² θ) equals h:
    the roots of h r T² − a (r − 1) T + h = 0 in T = tan θ."""
    disc = math.sqrt(a * a * (r - 1) ** 2 - 4 * h * h * r)
    return tuple(math.atan((a * (r - 1) + s * disc) / (2 * h * r)) for s in (-1.0, 1.0))


def _problem(lo_deg: float, hi_deg: float, start_deg: float):
    data = v_mounting(
        start_deg, dofs=["x", "y", "rz"], extra={"min": f"{lo_deg} deg", "max": f"{hi_deg} deg"}
    )
    data["analysis"]["torque_axis"] = [0.0, 0.0, 1.0]
    data["design"] = {"pairs": PAIRS}
    return load_problem_dict(data)


@pytest.mark.parametrize(("lo", "hi", "start", "root"), [(0, 30, 20, 0), (35, 70, 40, 1)])
def test_optimised_angle_puts_the_focal_point_at_the_cog(lo, hi, start, root):
    expected = formula_angles()[root]  # 6.89° and 54.06° for r = 6, a = 0.45 m, h = 0.25 m
    result = decouple_roll(_problem(lo, hi, start), "focal")
    assert result.status == "locally optimal", result.message
    for name in ("M0", "M1", "M2", "M3"):
        # IPOPT's tolerance 1e-12 on a smooth objective with a double root: the angle is good
        # to about √1e-12 relative; 1e-6 rad is far below any mounting tolerance.
        assert result.angles_rad[name] == pytest.approx(expected, abs=1e-6)
    assert result.coupling < 1e-12
    assert result.coupling_start > 1e-4


def test_angle_and_position_derivatives_match_central_differences():
    data = v_mounting(20.0, extra={"min": "0 deg", "max": "45 deg"})
    for m in data["mounts"]:
        m["region"] = {"min": [x - 0.1 for x in m["at"]], "max": [x + 0.1 for x in m["at"]]}
    data["analysis"] = {"torque_axis": [1.0, 0.2, 0.4]}
    problem = load_problem_dict(data)
    model = build_study(problem).model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    axes = [np.asarray(m.tilt.axis) for m in problem.mounts]
    bounds = np.tile([-1.0, 1.0], (4, 1))
    boxes = np.array(
        [np.stack([np.array(m.at) - 1, np.array(m.at) + 1], 1) for m in problem.mounts]
    )
    rng = np.random.default_rng(2)
    for kind in ("focal", "roll"):
        program = RollProgram(
            model, free, axes, bounds, boxes, np.array([1.0, 0.2, 0.4]), kind, [None] * 4
        )
        for _ in range(20):
            t = rng.uniform(-0.4, 0.4, 4)
            p = np.array([m.at for m in problem.mounts]) + rng.uniform(-0.1, 0.1, (4, 3))
            grad = np.array(program.gradient(p.ravel(), t)).ravel()
            x = np.concatenate([t, p.ravel()])
            h = 1e-6
            numeric = np.empty_like(x)
            for i in range(len(x)):
                up, down = x.copy(), x.copy()
                up[i] += h
                down[i] -= h
                f_up = float(program.objective(up[4:], up[:4]))
                f_down = float(program.objective(down[4:], down[:4]))
                numeric[i] = (f_up - f_down) / (2 * h)
            # central differences: truncation O(h²) ≈ 1e-12 times the third derivative, round-off
            # ≈ 1e-16 · f / h: 1e-6 of the gradient's size covers both.
            scale = np.abs(grad).max()
            np.testing.assert_allclose(grad, numeric, atol=1e-6 * scale, rtol=1e-5)


def test_symbolic_coupling_equals_the_kernel():
    # The CasADi objective at angles t and positions p against the numpy kernel's
    # roll_coupling of build_study with the same angles and positions.
    data = v_mounting(10.0, extra={"min": "0 deg", "max": "45 deg"})
    data["analysis"] = {"torque_axis": [1.0, 0.2, 0.4]}
    problem = load_problem_dict(data)
    model = build_study(problem).model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    axes = [np.asarray(m.tilt.axis) for m in problem.mounts]
    boxes = np.array([np.stack([np.array(m.at)] * 2, 1) for m in problem.mounts])
    rng = np.random.default_rng(4)
    for kind in ("focal", "roll"):
        program = RollProgram(
            model, free, axes, np.zeros((4, 2)), boxes, np.array([1.0, 0.2, 0.4]), kind, [None] * 4
        )
        for _ in range(30):
            t = rng.uniform(-0.15, 0.5, 4)
            p = np.array([m.at for m in problem.mounts]) + rng.uniform(-0.2, 0.2, (4, 3))
            angles = {m.name: math.radians(10.0) + t[i] for i, m in enumerate(problem.mounts)}
            positions = {m.name: p[i] for i, m in enumerate(problem.mounts)}
            kernel_model = build_study(problem, positions=positions, angles=angles).model
            mats = assemble(kernel_model)
            expected = roll_coupling(
                mats.stiffness,
                mats.mass,
                roll_motion(kernel_model, np.array([1.0, 0.2, 0.4])),
                translational_rows(kernel_model),
                kind,
            )
            assert float(program.objective(p.ravel(), t)) == pytest.approx(expected, rel=1e-9)
