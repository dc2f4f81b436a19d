"""The joint program: IPOPT over tilt angles and positions together under every running case.

- Its constraint derivatives in positions and angles are CasADi's exact ones: checked against
  central differences (norm and peak forms, tilt groups sharing one angle, a region).
- Its floor force and ratio at any (positions, angles) equal ``analyze``'s (the kernel).
- The static loads on the tilted load axes follow the angle exactly as the kernel's.
- ``solve`` with a free inclination, which starts it from the best points of a 1° scan, is
  never worse than a dense scan (1°, then 0.05° around the best) through ``analyze``, on random
  small machines with an unbalance and a torque over two ranges; mirror pairs stay mirrored.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve
from mountopt.optimize.angles import angle_groups, with_angles
from mountopt.optimize.joint import running_columns

casadi = pytest.importorskip("casadi")

from mountopt.symbolic import SymbolicMounts  # noqa: E402
from mountopt.symbolic.running import RunningProgram  # noqa: E402

NAMES = ("FL", "FR", "RL", "RR")
PAIRS = [["FL", "FR"], ["RL", "RR"], ["FL", "RL"]]


def machine(seed: int, objective: str = "floor_force", lo: float = 10.0, hi: float = 40.0):
    """A random rigid machine on four mirrored inclined mounts, an unbalance at 1× and a
    torque at 2× over two operating ranges (SI units)."""
    rng = np.random.default_rng(seed)
    mass = rng.uniform(300.0, 900.0)
    size = rng.uniform([1.0, 0.6, 0.7], [1.8, 1.0, 1.2])
    inertia = np.diag(mass / 12 * (size[[1, 0, 0]] ** 2 + size[[2, 2, 1]] ** 2))
    inertia[0, 1] = inertia[1, 0] = rng.uniform(-0.05, 0.05) * inertia[0, 0]
    ratio = rng.uniform(3.0, 8.0)
    k_c = 355.0 * mass * rng.uniform(0.6, 1.2)  # four mounts: vertical mode near 5-7 Hz
    a, b = rng.uniform(0.5, 0.9), rng.uniform(0.35, 0.6)
    mounts = []
    for name, (sx, sz) in zip(NAMES, [(1, 1), (1, -1), (-1, 1), (-1, -1)], strict=True):
        mounts.append(
            {
                "name": name,
                "body": "b",
                "at": [sx * a, 0.0, sz * b],
                "type": "V",
                "tilt": {
                    "axis": [-float(sz), 0.0, 0.0],
                    "angle": f"{lo} deg",
                    "min": f"{lo} deg",
                    "max": f"{hi} deg",
                },
            }
        )
    cog = [rng.uniform(-0.1, 0.1), rng.uniform(0.3, 0.6), 0.0]
    data = {
        "name": f"random-{seed}",
        "bodies": [{"name": "b", "mass": mass, "cog": cog, "inertia": inertia.tolist()}],
        "mounts": mounts,
        "analysis": {"points": 11, "torque_axis": [1.0, 0.0, 0.0]},
        "excitations": [
            {
                "name": "unbalance",
                "kind": "unbalance",
                "body": "b",
                "at": [rng.uniform(-0.3, 0.3), cog[1] + 0.1, 0.0],
                "axis": [1.0, 0.0, 0.0],
                "mass_radius": rng.uniform(1e-3, 5e-3),
            },
            {
                "name": "torque",
                "kind": "torque",
                "body": "b",
                "at": [0.0, cog[1], 0.0],
                "axis": [1.0, 0.0, 0.0],
                "order": 2,
                "amplitude": rng.uniform(50.0, 400.0),
            },
        ],
        "operation": [
            {"name": "idle", "speed_range": [16.0, 20.0], "orders": [1, 2]},
            {"name": "rated", "speed_range": [30.0, 36.0], "orders": [1, 2]},
        ],
        "design": {"objective": objective, "isolation_ratio": 1.4142, "pairs": PAIRS},
    }
    types = [
        {
            "name": "V",
            "stiffness": [k_c / ratio, k_c, k_c / ratio],
            "damping": [0.02 * k_c / ratio / 6, 0.02 * k_c / 6, 0.02 * k_c / ratio / 6],
            "source": "test",
        }
    ]
    catalog = Catalog.from_data([("v.toml", {"family": "V", "types": types})])
    return load_problem_dict(data, catalog=catalog)


def _program(problem, kind: str, region: bool = True):
    """The joint program on the problem's mounts, one angle per mirror pair (two groups)."""
    study = build_study(problem)
    model = study.model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    axes = [np.asarray(m.tilt.axis, float) for m in problem.mounts]
    mounts = SymbolicMounts(model, free, axes)
    half = np.zeros((4, 3))
    if region:
        half[:, [0, 2]] = 0.05
    program = RunningProgram(
        mounts,
        mounts.positions0,
        half,
        [(0, 1), (2, 3)],
        np.array([[-0.3, 0.3], [-0.3, 0.3]]),
        mounts.stiffness0,
        mounts.damping0,
        running_columns(mounts, study, kind),
        None,
        2 * math.pi * 16.0 / 1.4142,
        load_ranges=np.tile([100.0, 1e5], (4, 1)),
        max_static_deflection=0.05,
    )
    return program, mounts, study


@pytest.mark.parametrize("kind", ["norm", "peak"])
def test_position_and_angle_derivatives_equal_central_differences(kind):
    problem = machine(3)
    program, _, _ = _program(problem, kind)
    rng = np.random.default_rng(1)
    n_zu = program.n_z + program.n_u
    for _ in range(3):
        x = program.initial_point(
            program.positions(rng.uniform(-0.8, 0.8, program.n_z)), rng.uniform(-0.2, 0.2, 2)
        )
        exact = np.array(program.jacobian(x))[:, :n_zu]
        h = 1e-6
        numeric = np.empty_like(exact)
        for j in range(n_zu):
            up, down = x.copy(), x.copy()
            up[j] += h
            down[j] -= h
            g_up = np.array(program.constraints(up)).ravel()
            g_down = np.array(program.constraints(down)).ravel()
            numeric[:, j] = (g_up - g_down) / (2 * h)
        # central differences: truncation h²·g''' ~ 1e-12, round-off ε·|g|/h ~ 1e-10 per unit
        # of |g| (rows are scaled to order one); 1e-6 of the largest entry of each column
        scale = np.abs(exact).max(axis=0) + 1.0
        assert np.abs(numeric - exact).max(axis=0) == pytest.approx(0.0, abs=1e-6 * scale.max())
        assert np.all(np.abs(numeric - exact) <= 1e-6 * scale)


@pytest.mark.parametrize("kind", ["norm", "peak"])
def test_program_objective_equals_analyze_at_any_angles(kind):
    problem = machine(5)
    program, _, _ = _program(problem, kind, region=False)
    reference = math.radians(10.0)
    for u in ([0.0, 0.0], [0.2, 0.05], [0.3, -0.1]):
        angles = {name: reference + u[0 if name in ("FL", "FR") else 1] for name in NAMES}
        result = analyze(with_angles(problem, angles))
        expected = result.floor_force_n if kind == "peak" else result.transmissibility
        value = program.value(np.zeros(0), np.array(u))
        # the same linear systems solved two ways (symbolic LDLᵀ, kernel modal sum/direct):
        # round-off only
        assert value == pytest.approx(expected, rel=1e-9)


def test_static_loads_follow_the_angle_as_the_kernel():
    problem = machine(7)
    study = build_study(problem)
    model = study.model
    free = [s for s, e in enumerate(model.elements) if e.is_mount]
    mounts = SymbolicMounts(model, free, [np.asarray(m.tilt.axis, float) for m in problem.mounts])
    rng = np.random.default_rng(2)
    for _ in range(4):
        t = rng.uniform(-0.15, 0.5, 4)
        loads = np.array(
            mounts.static(mounts.positions0.ravel(), mounts.stiffness0.ravel(), t)[1]
        ).ravel()
        angles = {m.name: m.tilt.design_angle + t[i] for i, m in enumerate(problem.mounts)}
        kernel = static_summary(build_study(problem, angles=angles)).load
        # one linear static solve each (symbolic and numpy): round-off only
        assert loads == pytest.approx(kernel, rel=1e-10)


def _scan_value(problem, objective, degrees):
    names = [m.name for m in problem.mounts]
    result = analyze(with_angles(problem, dict.fromkeys(names, math.radians(degrees))))
    if not all(c.ok for c in result.design_checks):
        return math.inf
    return result.floor_force_n if objective == "floor_force" else result.transmissibility


@pytest.mark.parametrize(
    ("seed", "objective"), [(13, "floor_force"), (14, "floor_force"), (12, "transmissibility")]
)
def test_solve_with_free_angles_is_never_worse_than_a_dense_scan(seed, objective):
    problem = machine(seed, objective)
    coarse = min((_scan_value(problem, objective, a), a) for a in np.arange(10.0, 40.0001, 1.0))
    assert math.isfinite(coarse[0]), "the test needs a feasible angle"
    fine = min(
        (_scan_value(problem, objective, a), a)
        for a in np.arange(max(coarse[1] - 1.0, 10.0), min(coarse[1] + 1.0, 40.0) + 1e-9, 0.05)
    )
    result = solve(problem)
    assert result.status == "feasible" and "not proven" in result.message
    chosen = {round(m.tilt_rad, 12) for m in result.mounts}
    assert len(chosen) == 1  # the mirror pairs share one angle (mirrored axes)
    # never worse than the 0.05° scan (1e-9: the kernel's figures for the same design)
    assert result.objective <= fine[0] * (1 + 1e-9)
    assert _scan_value(problem, objective, math.degrees(chosen.pop())) == pytest.approx(
        result.objective, rel=1e-9
    )
    joint = result.search["angles"]["joint"]
    assert joint["starts"] >= 1 and all(run["verified"] for run in joint["runs"])


def test_joint_program_chooses_the_genset_angle():
    """On the shipped genset (floor force, range 30°-60°: an interior optimum), the answer
    comes from the joint program and is a converged IPOPT run."""
    problem = _genset(30.0, 60.0)
    assert len(angle_groups(problem)) == 1
    result = solve(problem)
    joint = result.search["angles"]["joint"]
    assert joint["chosen"] == "joint program"
    assert "locally optimal" in result.message and "not proven global" in result.message
    (chosen,) = {round(m.tilt_rad, 12) for m in result.mounts}
    assert 31.0 < math.degrees(chosen) < 59.0


def _genset(low_deg: float, high_deg: float, rating_n: float | None = None):
    """The shipped genset, objective floor_force, angle range [low, high]; optionally the
    EM 1200's load rating capped at rating_n [N]."""
    import tomllib
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "problems" / "genset.toml"
    data = tomllib.loads(path.read_text())
    for mount in data["mounts"]:
        mount["tilt"].update(angle=f"{low_deg} deg", min=f"{low_deg} deg", max=f"{high_deg} deg")
    data["design"]["objective"] = "floor_force"
    catalog = None
    if rating_n is not None:
        data.pop("catalogs")
        em = {
            "name": "EM 1200",
            "stiffness": [2.0e5, 1.2e6, 2.0e5],
            "damping": [700.0, 2600.0, 700.0],
            "load_range": [3000.0, rating_n],
            "source": "test",
        }
        catalog = Catalog.from_data([("em.toml", {"family": "EM", "types": [em]})])
    return load_problem_dict(data, base_dir=path.parent, catalog=catalog)


def test_load_rating_on_the_tilted_axis_limits_the_joint_answer():
    """With the front mounts' rating capped at 7.55 kN (their load on the tilted axis is
    7.52 kN at 44°, 7.64 kN at 46°), the floor-force optimum at 46.18° is out of reach: the
    joint program stops where the rating binds, and no angle of a scan through analyze (1°,
    and 0.05° where the rating starts to bind) that meets every check is better."""
    problem = _genset(40.0, 50.0, rating_n=7550.0)
    result = solve(problem)
    joint = result.search["angles"]["joint"]
    assert joint["chosen"] == "joint program"
    assert any(run["ipopt"] == "Solve_Succeeded" for run in joint["runs"])
    (chosen,) = {round(m.tilt_rad, 12) for m in result.mounts}
    loads = {m.name: m.static_load_n for m in result.mounts}
    # the rating binds: IPOPT aims 1e-6 of the range inside it
    assert max(loads.values()) == pytest.approx(7550.0, rel=1e-5)
    assert max(loads.values()) <= 7550.0
    assert 44.0 < math.degrees(chosen) < 46.0
    names = [m.name for m in problem.mounts]
    best = math.inf
    # 1° over the range, 0.05° around where the rating starts to bind
    for degrees in np.concatenate([np.arange(40.0, 50.0001, 1.0), np.arange(43.0, 45.0001, 0.05)]):
        checked = analyze(with_angles(problem, dict.fromkeys(names, math.radians(degrees))))
        if all(c.ok for c in checked.design_checks):
            best = min(best, checked.floor_force_n)
    assert result.objective <= best * (1 + 1e-9)


def test_smoothed_peak_rows_bound_the_exact_peak_from_above_by_at_most_epsilon():
    """The peak-force rows are λ_max(G)/t₀² − τ² with ε² under the root: on random positions
    and angles (60 points × 404 columns), each row exceeds the exact one by 0 to ε, so a
    point the program admits meets the exact constraint."""
    from mountopt.symbolic.running import SMOOTHING

    problem = machine(9)
    program, _, _ = _program(problem, "peak")
    rng = np.random.default_rng(4)
    for _ in range(60):
        z = rng.uniform(-1.0, 1.0, program.n_z)
        u = rng.uniform(-0.3, 0.3, program.n_u)
        x = program.initial_point(program.positions(z), u)
        pp, qq, pq = np.array(program._value(z, u))
        exact = 0.5 * (pp + qq) + np.sqrt(0.25 * (pp - qq) ** 2 + pq**2)
        t0, tau = program._t0, x[program.n_z + program.n_u]
        rows = np.array(program.constraints(x)).ravel()[: len(pp)]
        excess = rows - (exact / t0**2 - tau**2)
        # √(a² + ε²) − |a| ∈ [0, ε]; round-off of rows of order one: 1e-13
        assert excess.min() >= -1e-13
        assert excess.max() <= SMOOTHING + 1e-13
