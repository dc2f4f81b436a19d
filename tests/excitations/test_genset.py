"""The shipped genset problem: ``analyze --json`` against an independent model written here,
and the roll decoupling with free inclination against a dense angle scan."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mountopt import load_problem
from mountopt.cli.app import app

GENSET = Path(__file__).resolve().parents[2] / "problems" / "genset.toml"
G = 9.80665


def _rot(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _cross(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


class Independent:
    """The genset written out by hand: one rigid body, four mounts, the problem's numbers
    read from the TOML (not through mountopt's model)."""

    def __init__(self, data: dict, angle: float | None = None):
        body = data["bodies"][0]
        self.cog = np.array(body["cog"])
        self.mass = np.zeros((6, 6))
        self.mass[:3, :3] = body["mass"] * np.eye(3)
        self.mass[3:, 3:] = np.array(body["inertia"])
        kp = {"EM 1200": ([2.0e5, 1.2e6, 2.0e5], [700.0, 2600.0, 700.0])}
        self.mounts = []
        for m in data["mounts"]:
            k, b = kp[m["type"]]
            theta = math.radians(float(m["tilt"]["angle"].split()[0])) if angle is None else angle
            axes = np.eye(3) @ _rot(m["tilt"]["axis"], theta).T  # rows: turned local axes
            r = np.array(m["at"]) - self.cog
            jac = axes @ np.hstack([np.eye(3), -_cross(r)])  # e = R (u_C + φ × r)
            self.mounts.append((jac, np.array(k), np.array(b), axes, np.array(m["at"])))
        self.stiffness = sum(j.T @ np.diag(k) @ j for j, k, _, _, _ in self.mounts)
        self.damping = sum(j.T @ np.diag(b) @ j for j, _, b, _, _ in self.mounts)

    def response(self, load: np.ndarray, omega: np.ndarray):
        """Mount displacements (F, 4, 3) and forces to the floor (F, 4, 3), complex."""
        disp, force = [], []
        for w in omega:
            z = self.stiffness - w * w * self.mass + 1j * w * self.damping
            delta = np.linalg.solve(z, load)
            d, f = [], []
            for jac, k, b, axes, _ in self.mounts:
                e = jac @ delta
                d.append(axes.T @ e)
                f.append(axes.T @ ((k + 1j * w * b) * e))
            disp.append(d)
            force.append(f)
        return np.array(disp), np.array(force)


def _unbalance_load(at, cog, axis):
    # rotating force (u − i v) per unit amplitude, any u ⟂ axis (magnitudes do not depend on it)
    a = np.asarray(axis, float)
    u = np.array([0.0, 1.0, 0.0])
    v = np.cross(a, u)
    f = u - 1j * v
    return np.concatenate([f, np.cross(np.asarray(at) - cog, f)])


def _peak(f):
    """max over t of |Re(f e^{iωt})|, here by a fine phase grid (brute force)."""
    phases = np.exp(1j * np.linspace(0, 2 * np.pi, 3600, endpoint=False))
    return np.linalg.norm((f[..., None, :] * phases[:, None]).real, axis=-1).max(axis=-1)


@pytest.fixture(scope="module")
def analysed():
    import tomllib

    data = tomllib.loads(GENSET.read_text())
    result = CliRunner().invoke(app, ["analyze", str(GENSET), "--json"])
    assert result.exit_code == 0, result.output
    return data, json.loads(result.stdout)


def test_genset_responses_match_an_independent_model(analysed):
    data, doc = analysed
    ref = Independent(data)
    unbalance, torque = doc["responses"]
    assert (unbalance["kind"], unbalance["order"]) == ("unbalance", 1.0)
    assert (torque["kind"], torque["order"]) == ("torque", 3.0)
    # speeds: from the lowest to the highest speed of the operations, 501 points
    speed = np.array(unbalance["speed_hz"])
    np.testing.assert_allclose(speed, np.linspace(750 / 60, 1575 / 60, 501), rtol=1e-12)
    np.testing.assert_allclose(torque["frequency_hz"], 3 * np.array(torque["speed_hz"]), rtol=1e-14)

    ex = {e["name"]: e for e in data["excitations"]}
    u_mr = 150.0 * 0.016 / (2 * np.pi * 25.0)  # ISO 1940 G16 of 150 kg at 1500 rpm [kg m]
    omega = 2 * np.pi * speed
    amp = u_mr * omega**2
    np.testing.assert_allclose(unbalance["amplitude"], amp, rtol=1e-12)
    cog = ref.cog
    disp, force = ref.response(_unbalance_load(ex["crank unbalance"]["at"], cog, [1, 0, 0]), omega)
    disp, force = disp * amp[:, None, None], force * amp[:, None, None]
    _compare(unbalance, disp, force)

    from scipy.interpolate import PchipInterpolator

    table = ex["firing torque"]["amplitude_table"]
    rpm = [float(s.split()[0]) / 60 for s in table["speed_hz"]]
    t_amp = PchipInterpolator(rpm, table["amplitude"])(np.array(torque["speed_hz"]))
    np.testing.assert_allclose(torque["amplitude"], t_amp, rtol=1e-12)
    load = np.concatenate([np.zeros(3), [1.0, 0.0, 0.0]])
    disp, force = ref.response(load, 2 * np.pi * np.array(torque["frequency_hz"]))
    _compare(torque, disp * t_amp[:, None, None], force * t_amp[:, None, None])


def _compare(response, disp, force):
    # 1e-5 relative to each curve's peak: the contract's tolerance for responses; the two
    # computations differ in method (modal sum against direct solve) only by round-off.
    for s, mount in enumerate(response["mounts"]):
        for k, axis in enumerate("xyz"):
            got = np.array(mount["displacement_m"][axis])
            want = np.abs(disp[:, s, k])
            np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5 * want.max())
            got = np.array(mount["force_n"][axis])
            want = np.abs(force[:, s, k])
            np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5 * want.max())
    total = force.sum(axis=1)
    want = _peak(total)  # brute-force phase grid: 4e-7 relative
    np.testing.assert_allclose(response["floor_force_n"], want, rtol=1e-5)


def test_genset_isolation_names_every_range_and_order(analysed):
    _, doc = analysed
    iso = doc["isolation"]
    assert [(r["operation"], r["order"]) for r in iso["ranges"]] == [
        ("idle", 1.0),
        ("idle", 3.0),
        ("rated", 1.0),
        ("rated", 3.0),
    ]
    assert iso["ok"] is True and iso["breaking"] == []
    idle = iso["ranges"][0]
    assert idle["forcing_hz"] == pytest.approx([12.5, 15.0])
    assert idle["window_hz"] == pytest.approx([12.5 / 1.4142, 15.0 * 1.4142])
    assert max(m["frequency_hz"] for m in doc["modes"]) < idle["window_hz"][0]
    figures = {(f["operation"], f["excitation"]): f for f in doc["operations"]}
    assert set(figures) == {
        ("idle", "crank unbalance"),
        ("idle", "firing torque"),
        ("rated", "crank unbalance"),
        ("rated", "firing torque"),
    }
    assert doc["floor_force_n"] == pytest.approx(max(f["floor_force_n"] for f in figures.values()))


def test_free_inclination_matches_a_dense_angle_scan():
    # The IPOPT answer (all four angles paired) against a scan of the common angle over
    # [0°, 45°] in 0.05° steps with the same constraints (every suspension mode below the
    # idle window, load ratings), both measured by the kernel's coupling.
    import tomllib

    from mountopt.analysis import build_study
    from mountopt.analysis.statics import static_summary
    from mountopt.dynamics import assemble, undamped_modes
    from mountopt.dynamics.inclination import roll_coupling, roll_motion, translational_rows
    from mountopt.symbolic.focal import decouple_roll

    problem = load_problem(GENSET)
    result = decouple_roll(problem, "focal")
    assert result.status == "locally optimal", result.message
    f_max = 12.5 / 1.4142
    best = (np.inf, None)
    data = tomllib.loads(GENSET.read_text())
    names = [m["name"] for m in data["mounts"]]
    for angle in np.radians(np.arange(0.0, 45.0001, 0.05)):
        study = build_study(problem, angles=dict.fromkeys(names, angle))
        mats = assemble(study.model)
        freqs = undamped_modes(mats.mass, mats.stiffness).frequency_hz
        loads = static_summary(study).load
        if freqs.max() > f_max or not all(3000 <= v <= 9000 for v in loads):
            continue
        value = roll_coupling(
            mats.stiffness,
            mats.mass,
            roll_motion(study.model, np.array([1.0, 0, 0])),
            translational_rows(study.model),
            "focal",
        )
        best = min(best, (value, angle), key=lambda x: x[0])
    angles = set(round(v, 12) for v in result.angles_rad.values())
    assert len(angles) == 1  # mirror pairs share the angle
    (chosen,) = angles
    assert abs(chosen - best[1]) <= math.radians(0.05)  # within one scan step
    assert result.coupling <= best[0] * (1 + 1e-9)  # the continuous optimum is not worse


def test_solve_on_the_genset_focalises_through_the_cli():
    # [design] objective = "focalisation": solve runs the roll program and re-analyses.
    result = CliRunner().invoke(app, ["solve", str(GENSET), "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["status"] == "feasible" and "not proven" in doc["message"]
    angles = {m["tilt_rad"] for m in doc["mounts"]}
    assert len(angles) == 1 and math.degrees(angles.pop()) == pytest.approx(38.01, abs=0.01)
    assert doc["objective"] < 1e-12
    assert doc["isolation"]["ok"] is True and len(doc["isolation"]["ranges"]) == 4


def test_roll_objective_needs_a_torque_axis():
    import tomllib

    from mountopt.model import InputError
    from mountopt.model.loading import load_problem_dict

    data = tomllib.loads(GENSET.read_text())
    del data["analysis"]["torque_axis"]
    with pytest.raises(InputError) as info:
        load_problem_dict(data, base_dir=GENSET.parent)
    assert info.value.field == "design.objective"


@pytest.mark.parametrize("objective", ["floor_force", "transmissibility"])
def test_solve_floor_force_with_free_inclination_matches_a_dense_angle_scan(objective):
    # solve's outer angle search (1° scan refined by Brent to 0.01°, every inner answer
    # re-checked by the kernel) on the genset with its crank unbalance and tabled 3× firing
    # torque over idle and rated, against a scan of the common angle through analyze: 1°
    # over [30°, 60°], then 0.05° around the best. Over this range floor force and T have an
    # interior minimum (the floor force near 46°, set by the idle unbalance; T near 50°).
    import tomllib

    from mountopt import analyze
    from mountopt.model.loading import load_problem_dict
    from mountopt.optimize import solve
    from mountopt.optimize.angles import with_angles

    data = tomllib.loads(GENSET.read_text())
    for mount in data["mounts"]:
        mount["tilt"].update(angle="40 deg", min="30 deg", max="60 deg")
    data["design"]["objective"] = objective
    problem = load_problem_dict(data, base_dir=GENSET.parent)
    names = [m.name for m in problem.mounts]

    def value(angle_deg: float) -> float:
        result = analyze(with_angles(problem, dict.fromkeys(names, math.radians(angle_deg))))
        if not all(c.ok for c in result.design_checks):
            return math.inf
        return result.floor_force_n if objective == "floor_force" else result.transmissibility

    coarse = min((value(a), a) for a in np.arange(30.0, 60.0001, 1.0))
    fine = min((value(a), a) for a in np.arange(coarse[1] - 1.0, coarse[1] + 1.0001, 0.05))
    assert 31.0 < fine[1] < 59.0  # an interior optimum: not decided by the bounds

    result = solve(problem)
    assert result.status == "feasible" and "not proven" in result.message
    (chosen,) = {round(m.tilt_rad, 12) for m in result.mounts}  # the pairs share one angle
    # at least as good as the 0.05° scan, and within one of its steps of the scan's best
    assert result.objective <= fine[0] * (1 + 1e-9)
    assert abs(math.degrees(chosen) - fine[1]) <= 0.05 + 1e-9
    assert value(math.degrees(chosen)) == pytest.approx(result.objective, rel=1e-9)
