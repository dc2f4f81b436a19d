"""``solve`` with a roll-decoupling objective returns the kernel's analysis of its answer
(issue 19, survivors of ``optimize/roll.py``'s ``solve_roll``, which no test of the mutation
selection called).

The machine: the V-mounting of ``tests/excitations/test_tilt.py`` (600 kg, four mounts at
(±0.45, 0, ±0.35) m, compression 6e5 N/m and shear 1e5 N/m) with the right pair (M0, M1) of
catalogue type ``pad`` free to tilt over [0°, 30°] and the left pair (M2, M3) stiffness written
inline at a fixed 20° tilt. References, none of them ``solve_roll``'s own code:

- the roll coupling as the plain formula of :func:`mountopt.dynamics.inclination.roll_coupling`'s
  docstring, written out here on the assembled C and M at the returned angles;
- the isolation window in closed form, speed range [25, 40] Hz and ratio √2:
  [25/√2, 40·√2] Hz, and the load margins min(load − 500, 3000 − load) of ``pad``;
- the kernel (``analyze_study``) of the design as written and of the returned design;
- a second, separate run of :func:`mountopt.symbolic.focal.decouple_roll` (IPOPT is
  deterministic: the same iterations).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mountopt.analysis import analyze_study, build_study
from mountopt.dynamics import assemble, undamped_modes
from mountopt.dynamics.inclination import roll_motion, translational_rows
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import solve
from mountopt.symbolic.focal import decouple_roll

A, B = 0.45, 0.35  # m: half spacings of the V across and front to rear
K_P, K_Q = 6.0e5, 1.0e5  # N/m: compression (load axis) and shear stiffness
FIXED = math.radians(20.0)  # rad: the written tilt of every mount
PAD_RANGE = (500.0, 3000.0)  # N: load range of the catalogue type "pad"
FREE = ("M0", "M1")  # tilt {min, max} = [0°, 30°]; M2 and M3 keep their 20°
KIND = {"focalisation": "focal", "roll_decoupling": "roll"}


def _problem(objective: str, speed=(25.0, 40.0), pad_range=PAD_RANGE, angle="20 deg"):
    mounts = []
    for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        name = f"M{i}"
        tilt = {"axis": [0.0, 0.0, float(sx)], "angle": angle}
        if name in FREE:
            tilt |= {"min": "0 deg", "max": "30 deg"}
        mount = {"name": name, "body": "b", "at": [sx * A, 0.0, sz * B], "tilt": tilt}
        if name in FREE:
            mount["type"] = "pad"
        else:
            mount["stiffness"] = [K_Q, K_P, K_Q]
        mounts.append(mount)
    data = {
        "name": "V",
        "bodies": [
            {
                "name": "b",
                "mass": 600.0,
                "cog": [0.0, 0.25, 0.0],
                "inertia": [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 50.0]],
            }
        ],
        "mounts": mounts,
        "excitations": [
            {
                "name": "f",
                "body": "b",
                "at": [0, 0.5, 0],
                "direction": [1, 0, 0],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": list(speed)},
        "analysis": {"torque_axis": [0.0, 0.0, 1.0]},
        "design": {"objective": objective},
    }
    pad = {
        "name": "pad",
        "stiffness": [K_Q, K_P, K_Q],
        "damping": [300.0, 800.0, 300.0],
        "load_range": list(pad_range),
        "price": 1.0,
        "source": "test",
    }
    catalog = Catalog.from_data([("t.toml", {"family": "T", "types": [pad]})])
    return load_problem_dict(data, catalog=catalog)


def _plain_coupling(model, kind: str) -> float:
    """The docstring's formulas written out: focal ‖(Cψ)_T‖² / (ψᵀCψ · tr C_TT); roll
    rᵀM⁻¹r / (λ² ψᵀMψ) with λ = ψᵀCψ / ψᵀMψ and r = Cψ − λMψ."""
    mats = assemble(model)
    c, m = mats.stiffness, mats.mass
    psi = roll_motion(model, np.array([0.0, 0.0, 1.0]))
    rows = translational_rows(model)
    if kind == "focal":
        f = (c @ psi)[rows]
        return float(f @ f / ((psi @ c @ psi) * np.trace(c[np.ix_(rows, rows)])))
    lam = (psi @ c @ psi) / (psi @ m @ psi)
    r = c @ psi - lam * (m @ psi)
    return float(r @ np.linalg.solve(m, r) / (lam**2 * (psi @ m @ psi)))


@pytest.mark.parametrize("objective", ["focalisation", "roll_decoupling"])
def test_feasible_roll_answer_is_the_kernel_analysis_of_its_angles(objective):
    problem = _problem(objective)
    result = solve(problem)
    kind = KIND[objective]
    assert result.status == "feasible", result.message
    assert result.objective_name == objective
    assert result.message.endswith("not proven global; types as written")
    # The written design: all four at 20°, modes below 17.7 Hz, loads inside pad's range.
    written = build_study(problem)
    checked = analyze_study(written)
    assert checked.isolation.ok is True
    assert result.as_written_feasible is True
    # Round-off of a 6 × 6 assembly, the same formula evaluated twice: 1e-9 relative.
    assert result.objective_as_written == pytest.approx(
        _plain_coupling(written.model, kind), rel=1e-9
    )
    assert result.search["coupling_as_written"] == result.objective_as_written

    by_name = {m.name: m for m in result.mounts}
    assert [m.name for m in result.mounts] == ["M0", "M1", "M2", "M3"]
    assert [m.type for m in result.mounts] == ["pad", "pad", "M2", "M3"]  # inline: its name
    for spec in problem.mounts:
        assert by_name[spec.name].at == pytest.approx(tuple(spec.at), abs=0.0)  # no regions
    for name in ("M2", "M3"):  # fixed tilt: the written angle
        assert by_name[name].tilt_rad == pytest.approx(FIXED, abs=1e-15)
    angles = {name: by_name[name].tilt_rad for name in FREE}
    for value in angles.values():  # IPOPT keeps bounds to ~1e-8 rad
        assert -1e-7 <= value <= math.radians(30.0) + 1e-7

    study = build_study(problem, angles=angles)
    assert result.objective == pytest.approx(_plain_coupling(study.model, kind), rel=1e-9)
    assert result.objective <= result.objective_as_written * (1 + 1e-9)  # a start is 20°
    mats = assemble(study.model)
    freqs = np.sort(undamped_modes(mats.mass, mats.stiffness).frequency_hz)
    # The same eigenproblem by the same LAPACK routine family: 1e-9 relative.
    np.testing.assert_allclose([m.frequency_hz for m in result.modes], freqs, rtol=1e-9)
    reanalysed = analyze_study(study)
    for got, ref in zip(result.mounts, reanalysed.mounts, strict=True):
        assert got.static_load_n == pytest.approx(ref.static_load_n, rel=1e-9)
        assert got.load_range_n == (PAD_RANGE if got.name in FREE else None)
    window = [25.0 / math.sqrt(2.0), 40.0 * math.sqrt(2.0)]
    assert result.isolation.ok is True
    assert list(result.isolation.window_hz) == pytest.approx(window, rel=1e-12)
    iso = result.margins["isolation_hz"]
    assert iso["window"] == pytest.approx(window, rel=1e-12)
    assert iso["highest_below_window"] == pytest.approx(freqs.max(), rel=1e-9)
    assert iso["lowest_above_window"] is None
    loads = {m.name: m.static_load_n for m in result.mounts}
    expected = {n: min(loads[n] - PAD_RANGE[0], PAD_RANGE[1] - loads[n]) for n in FREE}
    assert result.margins["load_n"] == pytest.approx(expected, rel=1e-12)

    again = decouple_roll(problem, kind)
    assert set(result.search) == {
        "method",
        "iterations",
        "seconds",
        "coupling_as_written",
        "proven",
        "assumed",
    }
    assert result.search["iterations"] == again.iterations > 0
    assert result.search["proven"] is False
    assert f"({kind})" in result.search["method"]
    assert result.search["assumed"] == [
        "angles and positions: a local search (IPOPT from several starts); types as written"
    ]
    assert "iterations" in result.to_dict()["search"]


def test_roll_search_that_cannot_isolate_names_isolation_and_returns_no_design():
    # Speed range [8, 12] Hz: every mode must lie below 8/√2 = 5.66 Hz, but the vertical
    # mode is above 8 Hz at every tilt in [0°, 30°] (4 (k_p cos²θ + k_q sin²θ) / 600 kg).
    problem = _problem("focalisation", speed=(8.0, 12.0))
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.objective is None
    assert result.mounts == () and result.modes == () and result.margins == {}
    assert result.as_written_feasible is False
    assert result.isolation.ok is False
    assert list(result.isolation.window_hz) == pytest.approx(
        [8.0 / math.sqrt(2.0), 12.0 * math.sqrt(2.0)], rel=1e-12
    )
    reason = result.infeasibility
    assert reason.constraint == "isolation"
    assert "not a proof that none exists" in reason.message
    assert result.message == reason.message
    assert math.isnan(reason.shortfall)
    assert reason.relax == (
        "widen the tilt range",
        "give the mounts regions",
        "choose other mount types",
    )
    assert result.search["proven"] is False
    assert result.objective_as_written == pytest.approx(
        _plain_coupling(build_study(problem).model, "focal"), rel=1e-9
    )


def test_roll_search_that_cannot_carry_the_load_names_roll_decoupling():
    # pad rated [5000, 6000] N while the 600 kg body puts about 1.5 kN on each mount: no tilt
    # helps, the isolation rule holds (modes below 17.7 Hz), so the reason is the search.
    problem = _problem("focalisation", pad_range=(5000.0, 6000.0))
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.isolation.ok is True
    assert result.infeasibility.constraint == "roll decoupling"
    assert result.as_written_feasible is False


def test_roll_search_without_an_answer_returns_a_written_design_that_meets_every_constraint():
    # Speed range [2, 2.5] Hz: the window is [√2, 2.5·√2] = [1.41, 3.54] Hz and every mode
    # of the written design lies above it (the lowest near 3.9 Hz), which the isolation rule
    # allows; the search keeps every mode below 1.41 Hz and finds nothing. The written
    # design is feasible, so "infeasible" would be false (a bug found by this test: solve
    # answered "infeasible" with as_written_feasible true).
    # Written at 5°, where the rejected search answer (about 8.9°) has a lower coupling than
    # the written design: the objective returned must be the written design's.
    problem = _problem("focalisation", speed=(2.0, 2.5), angle="5 deg")
    written = analyze_study(build_study(problem))
    assert written.isolation.ok is True
    assert min(m.frequency_hz for m in written.modes) > 2.5 * math.sqrt(2.0)
    result = solve(problem)
    assert result.status == "feasible", result.message
    assert result.as_written_feasible is True and result.infeasibility is None
    assert result.objective == result.objective_as_written
    assert result.objective == pytest.approx(
        _plain_coupling(build_study(problem).model, "focal"), rel=1e-9
    )
    assert [m.tilt_rad for m in result.mounts] == pytest.approx([math.radians(5.0)] * 4, abs=1e-15)
    assert [m.type for m in result.mounts] == ["pad", "pad", "M2", "M3"]
    for got, spec, ref in zip(result.mounts, problem.mounts, written.mounts, strict=True):
        assert got.at == tuple(spec.at)
        assert got.static_load_n == pytest.approx(ref.static_load_n, rel=1e-12)
    np.testing.assert_allclose(
        [m.frequency_hz for m in result.modes], [m.frequency_hz for m in written.modes], rtol=0
    )
    assert result.isolation.ok is True
    assert result.margins["isolation_hz"]["lowest_above_window"] == pytest.approx(
        min(m.frequency_hz for m in written.modes), rel=1e-12
    )
    assert result.search["proven"] is False
    assert len(result.search["assumed"]) == 2
    assert "below the lowest isolation window" in result.search["assumed"][1]
    assert "not proven optimal" in result.message
