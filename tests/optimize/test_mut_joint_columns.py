"""The joint program's data (:mod:`mountopt.optimize.joint`) against the numpy kernel.

- ``running_columns``: the ``norm`` columns are the speeds of every force and unbalance case
  with a positive amplitude (as ``analyze`` reads T), the ``peak`` columns every case's speeds;
  evaluated at the model's design through the CasADi floor-force map, each case's largest
  column equals ``analyze``'s figure of that (operation, excitation, order): T for ``norm``, the
  floor force [N] for ``peak``. The machine lists a torque first, then a force whose amplitude
  table is 0 below 15 Hz, then an unbalance, over two operating ranges: a torque must not end
  the columns, and a zero amplitude must not add speeds whose ratio is undefined.
- ``solve_method``: LDLᵀ without pivoting exactly when C + H (viscous plus hysteretic damping)
  is positive definite, else dense QR; the definiteness is known by construction here.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.analysis.speed import running_cases
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize.joint import running_columns, solve_method

from .small_problems import catalog

casadi = pytest.importorskip("casadi")

from mountopt.symbolic import SymbolicMounts  # noqa: E402

EXCITATIONS = [
    {
        "name": "torque",
        "kind": "torque",
        "body": "box",
        "at": [0.0, 0.45, 0.0],
        "axis": [1.0, 0.0, 0.0],
        "amplitude": 200.0,
    },
    {
        "name": "force",
        "kind": "force",
        "body": "box",
        "at": [0.3, 0.7, 0.1],
        "direction": [0.2, 1.0, 0.1],
        # 0 N up to 15 Hz (PCHIP keeps a flat segment flat), then rising to 150 N
        "amplitude_table": {"speed_hz": [0.0, 15.0, 20.0, 45.0], "amplitude": [0, 0, 100, 150]},
    },
    {
        "name": "unbalance",
        "kind": "unbalance",
        "body": "box",
        "at": [-0.2, 0.6, 0.0],
        "axis": [1.0, 0.0, 0.0],
        "mass_radius": 2e-3,
    },
]
OPERATION = [
    {"name": "low", "speed_range": [8.0, 30.0], "orders": [1]},
    {"name": "high", "speed_range": [35.0, 40.0], "orders": [1, 2]},
]


def _problem(excitations=EXCITATIONS):
    """The 600 kg box on four soft mounts (modes 5–9 Hz), the listed excitations."""
    data = box_machine(
        "box", 600.0, [0.12, 0.45, 0.03], corner_points(0.6, 0.4), size=(1.4, 0.7, 0.9)
    )
    for mount in data["mounts"]:
        mount["type"] = "soft"
    data["excitations"] = excitations
    data.pop("operation", None)
    data["operation"] = OPERATION
    data["design"] = {"isolation_ratio": 1.2}
    return load_problem_dict(data, catalog=catalog())


def _symbolic(study):
    model = study.model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    return SymbolicMounts(model, free, None)


def _column_values(mounts, columns) -> np.ndarray:
    """|F| (norm) or the peak over a cycle (peak) of every column at the model's design."""
    evaluate = mounts.floor_force_map(columns.data.shape[1], gram=True)
    pp, qq, pq = np.array(
        evaluate(
            mounts.positions0.ravel(),
            mounts.stiffness0.ravel(),
            mounts.damping0.ravel(),
            columns.data,
        )
    )
    if columns.kind == "norm":
        return np.sqrt(pp + qq)
    # λ_max of [[p·p, p·q], [p·q, q·q]] (mountopt.dynamics.excitation.peak_force)
    return np.sqrt(0.5 * (pp + qq) + np.sqrt(0.25 * (pp - qq) ** 2 + pq**2))


def _figures(result) -> dict:
    return {(f.operation, f.excitation, f.order): f for f in result.operations}


@pytest.mark.parametrize("kind", ["norm", "peak"])
def test_each_case_s_columns_give_analyze_s_figure_of_that_case(kind):
    problem = _problem()
    study = build_study(problem)
    mounts = _symbolic(study)
    columns = running_columns(mounts, study, kind)
    assert columns is not None and columns.kind == kind
    cases = running_cases(study)
    # the layout the test relies on: a torque case before a force case in each range, and
    # speeds with a zero force amplitude in the low range
    assert [c.excitation.name for c in cases[:3]] == ["torque", "force", "unbalance"]
    low_force = cases[1].amplitude
    assert np.any(low_force == 0.0) and np.any(low_force > 0.0)
    blocks = []
    for case in cases:
        if kind == "norm" and case.excitation.is_moment:
            continue  # torques have no force ratio
        # norm: T is defined where the amplitude is positive; peak: every (finite) speed
        keep = case.amplitude > 0 if kind == "norm" else np.isfinite(case.amplitude)
        blocks.append((case, case.omega[keep]))
    expected_omega = np.concatenate([omega for _, omega in blocks])
    np.testing.assert_array_equal(columns.data[0], expected_omega)
    values = _column_values(mounts, columns)
    figures = _figures(analyze(problem))
    start = 0
    for case, omega in blocks:
        block = values[start : start + len(omega)]
        start += len(omega)
        figure = figures[(case.forcing.operation, case.excitation.name, case.forcing.order)]
        expected = figure.transmissibility if kind == "norm" else figure.floor_force_n
        # the same linear systems solved two ways (CasADi's LDLᵀ, the kernel's modal sum or
        # direct solve): round-off only
        assert block.max() == pytest.approx(expected, rel=1e-9), case.excitation.name


def test_the_norm_columns_hold_no_torque_and_are_none_with_only_torques():
    torque_only = _problem(EXCITATIONS[:1])
    study = build_study(torque_only)
    mounts = _symbolic(study)
    assert running_columns(mounts, study, "norm") is None
    peak = running_columns(mounts, study, "peak")
    assert peak is not None and peak.data.shape[1] == sum(
        len(c.omega) for c in running_cases(study)
    )


def _damped_problem(damping=None, loss_factor=None):
    """The box on four mounts of one type with the given viscous damping or loss factor."""
    entry = {"name": "D", "stiffness": [1.0e5, 2.0e5, 1.2e5], "source": "test"}
    if damping is not None:
        entry["damping"] = damping
    if loss_factor is not None:
        entry["loss_factor"] = loss_factor
    data = box_machine(
        "box", 600.0, [0.12, 0.45, 0.03], corner_points(0.6, 0.4), size=(1.4, 0.7, 0.9)
    )
    for mount in data["mounts"]:
        mount["type"] = "D"
    types = Catalog.from_data([("d.toml", {"family": "D", "types": [entry]})])
    return load_problem_dict(data, catalog=types)


@pytest.mark.parametrize(
    ("damping", "loss_factor", "method"),
    [
        ([150.0, 400.0, 150.0], None, "ldl"),  # dampers on every axis at four corners: C > 0
        (None, 0.1, "ldl"),  # hysteretic only: H = η K > 0
        (None, None, "qr"),  # undamped: C + H = 0
        ([0.0, 400.0, 0.0], None, "qr"),  # vertical dampers only: x, z and yaw undamped
    ],
    ids=["viscous-all-axes", "loss-factor", "undamped", "vertical-only"],
)
def test_the_symbolic_solve_is_ldl_exactly_when_the_damping_is_definite(
    damping, loss_factor, method
):
    model = build_study(_damped_problem(damping, loss_factor)).model
    assert solve_method(model) == method
