"""``analyze``'s design checks read every excitation kind, as ``solve`` does.

``max_displacement`` is judged over every operation × order × excitation (constant force,
rotating unbalance, torque tabled over speed at order 3, force at order 0.5) through
:func:`mountopt.analysis.speed.running_cases`. ``analyze``'s ``design_checks`` value must equal
the batched engine's value (what ``solve`` constrains) design by design, and an independent
per-case direct solve of the written model.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.batch import BatchEvaluator
from mountopt.dynamics import assemble
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..batch.cases import catalog, random_designs, reference
from .test_engine_running import EXCITATIONS, running_box

# Both sides solve the same linear systems exactly (engine: batched direct solves; analyze:
# modal sums or direct solves); they agree to ~1e-12 measured. 1e-8 as the engine's own
# comparison with analyze (tests/excitations/test_engine_running.py), for tabled types.
DISPLACEMENT_RTOL = 1e-8


def _check(result, name):
    return next(c for c in result.design_checks if c.constraint == name)


def _with_limits(kind: str, excitations=None):
    data = running_box(kind).model_dump()
    if excitations is not None:
        data["excitations"] = excitations
    data["design"].update(max_displacement=1e-4, max_transmissibility=0.5)
    return load_problem_dict(data, catalog=catalog(kind))


@pytest.mark.parametrize("kind", ["linear", "loss", "tables"])
def test_max_displacement_check_equals_the_engine_over_every_kind(kind):
    problem = _with_limits(kind)
    designs = random_designs(problem, 5, seed=11)
    evaluator = BatchEvaluator(design_space(problem))
    force, disp = evaluator.responses(designs)
    for d, groups in enumerate(designs):
        checked = reference(problem, groups)
        value = _check(checked, "max_displacement").value
        assert value == pytest.approx(disp[d], rel=DISPLACEMENT_RTOL)
        assert _check(checked, "max_displacement").ok == bool(disp[d] <= 1e-4)
        t_check = _check(checked, "max_transmissibility")
        assert t_check.value == pytest.approx(force[d], rel=DISPLACEMENT_RTOL)


def _direct_displacement(problem, groups) -> float:
    """max |u(point)| · a over every case by a plain complex solve per speed (no modal sum)."""
    from mountopt.analysis.speed import running_cases
    from mountopt.analysis.statics import static_summary

    space = design_space(problem)
    study = build_study(problem, types=space.types_of(np.asarray(groups)))
    model = static_summary(study).model
    mat = assemble(model)
    body = [b.name for b in model.bodies].index(study.design.point_body)
    jac = model.point_jacobian(body, np.asarray(study.design.point, dtype=float))
    worst = 0.0
    for case in running_cases(study):
        q = case.excitation.unit_load(model)
        for w, a in zip(case.omega, case.amplitude, strict=True):
            if not np.isfinite(a):
                continue
            z = mat.stiffness + 1j * mat.hysteretic - w**2 * mat.mass + 1j * w * mat.damping
            u = jac @ np.linalg.solve(z, q)
            worst = max(worst, float(np.linalg.norm(u) * a))
    return worst


def test_max_displacement_check_equals_a_plain_direct_solve():
    problem = _with_limits("loss")
    for groups in random_designs(problem, 3, seed=5):
        value = _check(reference(problem, groups), "max_displacement").value
        # independent: dense complex solve per speed; same exact systems, round-off only
        assert value == pytest.approx(_direct_displacement(problem, groups), rel=1e-9)


def test_unbalance_alone_is_not_the_constant_force_reading():
    """The old check read only constant forces: with an unbalance and a torque only, it gave
    no value; now it reads them (a value, and it grows with the unbalance)."""
    kinds = [e for e in EXCITATIONS if e.get("kind") in ("unbalance", "torque")]
    problem = _with_limits("linear", kinds)
    groups = random_designs(problem, 1, seed=3)[0]
    value = _check(reference(problem, groups), "max_displacement").value
    assert value is not None and value > 0.0
    doubled = [
        dict(e, mass_radius=2 * e["mass_radius"]) if "mass_radius" in e else e for e in kinds
    ]
    problem2 = _with_limits("linear", doubled)
    value2 = _check(reference(problem2, groups), "max_displacement").value
    assert value2 > value * (1 + 1e-6)
