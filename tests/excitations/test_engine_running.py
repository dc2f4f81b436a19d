"""The batched engine's responses over speed against ``analyze``, for every excitation kind.

``solve`` and ``sweep`` read the floor-force ratio T, the largest total floor force and the
isolation verdict from the batched engine (:class:`mountopt.batch.BatchEvaluator`); ``analyze``
computes them design by design with the numpy kernel (modal sums or direct solves per
excitation, :mod:`mountopt.analysis.speed`). Both must agree on designs with a constant
force, a rotating unbalance (a complex force vector growing with Ω²), a torque tabled over
speed at order 3 and a force tabled over speed at order 0.5, acting in two operating ranges,
on linear, lossy and frequency-dependent candidates and with tilted mounts.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..batch.cases import catalog, random_designs, reference
from ..optimize.small_problems import box_problem

# Both sides are exact (direct solves here, modal sums or direct solves in the kernel);
# measured agreement ~1e-12; 1e-8 leaves room for the kernel's own-frequency iterations.
RESPONSE_RTOL = 1e-8

EXCITATIONS = [
    {
        "name": "f",
        "body": "box",
        "at": [0.3, 0.7, 0.1],
        "direction": [0.2, 1.0, 0.1],
        "amplitude": 100.0,
    },
    {
        "name": "crank",
        "kind": "unbalance",
        "body": "box",
        "at": [0.2, 0.6, 0.0],
        "axis": [1.0, 0.0, 0.0],
        "mass_radius": 2.0e-3,
    },
    {
        "name": "firing",
        "kind": "torque",
        "body": "box",
        "at": [0.2, 0.6, 0.0],
        "axis": [1.0, 0.0, 0.0],
        "order": 3,
        "amplitude_table": {
            "speed_hz": [20.0, 30.0, 45.0, 70.0],
            "amplitude": [40.0, 55.0, 90.0, 120.0],
        },
    },
    {
        "name": "half",
        "body": "box",
        "at": [-0.4, 0.5, 0.2],
        "direction": [0.0, 1.0, 0.3],
        "order": 0.5,
        "amplitude_table": {"speed_hz": [20.0, 40.0, 70.0], "amplitude": [30.0, 60.0, 45.0]},
    },
]
OPERATIONS = [
    {"name": "idle", "speed_range": [22.0, 28.0], "orders": [0.5, 1, 3]},
    {"name": "rated", "speed_range": [48.0, 62.0], "orders": [1, 3]},
]


def running_box(kind: str, tilt: bool = True, point: bool = True):
    """The 600 kg box with every excitation kind over two ranges, candidates of one kind."""
    data = box_problem().model_dump()
    data["excitations"] = EXCITATIONS
    data.pop("operation", None)
    data["operation"] = OPERATIONS
    if tilt:
        for i, mount in enumerate(data["mounts"]):
            mount["tilt"] = {"axis": [1.0, 0.0, 0.0], "angle": 0.1 + 0.15 * i}
    if point:
        data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    return load_problem_dict(data, catalog=catalog(kind))


@pytest.mark.parametrize("kind", ["linear", "loss", "tables", "overdamped"])
def test_engine_floor_force_and_ratio_equal_analyze(kind):
    problem = running_box(kind)
    designs = random_designs(problem, 6, seed=7)
    evaluator = BatchEvaluator(design_space(problem))
    screen = evaluator.screen(designs)
    running = evaluator.running_responses(designs, screen=screen)
    force, _ = evaluator.responses(designs, screen=screen)
    for d, groups in enumerate(designs):
        checked = reference(problem, groups)
        assert running.transmissibility[d] == pytest.approx(
            checked.transmissibility, rel=RESPONSE_RTOL
        )
        assert force[d] == running.transmissibility[d]
        assert running.floor_force[d] == pytest.approx(checked.floor_force_n, rel=RESPONSE_RTOL)
        assert bool(screen.isolation_ok[d]) == checked.isolation.ok
        assert screen.isolation_ratio[d] == pytest.approx(checked.isolation.ratio, rel=1e-9)


@pytest.mark.parametrize("alone", range(len(EXCITATIONS)))
def test_each_kind_alone_equals_analyze(alone):
    """Each excitation on its own (in the combination one case may dominate the maxima)."""
    data = running_box("loss").model_dump()
    data["excitations"] = [EXCITATIONS[alone]]
    data["operation"] = [dict(op, orders=[EXCITATIONS[alone].get("order", 1)]) for op in OPERATIONS]
    if EXCITATIONS[alone].get("order") == 0.5:
        data["operation"] = data["operation"][:1]  # its table covers the idle range only
    problem = load_problem_dict(data, catalog=catalog("loss"))
    designs = random_designs(problem, 4, seed=alone)
    evaluator = BatchEvaluator(design_space(problem))
    running = evaluator.running_responses(designs)
    for d, groups in enumerate(designs):
        checked = reference(problem, groups)
        assert running.floor_force[d] == pytest.approx(checked.floor_force_n, rel=RESPONSE_RTOL)
        if checked.transmissibility is None:  # a torque: no force ratio
            assert np.isnan(running.transmissibility[d])
        else:
            assert running.transmissibility[d] == pytest.approx(
                checked.transmissibility, rel=RESPONSE_RTOL
            )


@pytest.mark.parametrize("kind", ["linear", "loss", "tables"])
def test_running_path_equals_fast_path_on_constant_forces(kind):
    """On constant forces over one range the running cases reproduce the fast kernels'
    T and design-point displacement (modal sums, compiled or LAPACK solves), and the floor
    force is at most T·A (the peak over a cycle is at most the complex vector's norm)."""
    data = box_problem().model_dump()
    data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    problem = load_problem_dict(data, catalog=catalog(kind))
    evaluator = BatchEvaluator(design_space(problem))
    assert evaluator.constant_forces
    designs = random_designs(problem, 12, seed=1)
    force, disp = evaluator.responses(designs)
    running = evaluator.running_responses(designs)
    np.testing.assert_allclose(running.transmissibility, force, rtol=RESPONSE_RTOL)
    np.testing.assert_allclose(running.displacement, disp, rtol=RESPONSE_RTOL)
    assert np.all(running.floor_force <= 100.0 * force * (1 + 1e-12))
    assert np.all(running.floor_force >= 100.0 * force / np.sqrt(2) * (1 - 1e-12))


def test_speed_subset_is_a_lower_bound():
    problem = running_box("loss")
    designs = random_designs(problem, 8, seed=5)
    evaluator = BatchEvaluator(design_space(problem))
    full = evaluator.running_responses(designs)
    part = evaluator.running_responses(designs, speeds=np.arange(0, 101, 10))
    for a, b in (
        (part.floor_force, full.floor_force),
        (part.transmissibility, full.transmissibility),
        (part.displacement, full.displacement),
    ):
        assert np.all(a <= b * (1 + 1e-12))
