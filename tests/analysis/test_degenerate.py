"""Degenerate models, each against an independent reference (issue: hardening)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mountopt import analyze, load_problem
from mountopt.analysis import analyze_study, build_study
from mountopt.dynamics import assemble, response_direct
from mountopt.model.loading import load_problem_dict

MASS = 400.0
INERTIA = [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 40.0]]


def _box(mounts, cog=(0.0, 0.0, 0.0), inertia=INERTIA, excitation=True, speed=None):
    data = {
        "name": "degenerate",
        "bodies": [{"name": "box", "mass": MASS, "cog": list(cog), "inertia": inertia}],
        "mounts": mounts,
        "analysis": {"band": [0.5, 30.0], "points": 60},
    }
    if excitation:
        data["excitations"] = [
            {
                "name": "f",
                "body": "box",
                "at": [0.1, 0.2, 0.05],
                "direction": [0.2, 1.0, 0.1],
                "amplitude": 50.0,
            }
        ]
    if speed:
        data["operation"] = {"speed_range": list(speed)}
    return load_problem_dict(data)


def _mount(name, at, k=(2e5, 5e5, 2e5), b=(0.0, 0.0, 0.0)):
    return {"name": name, "body": "box", "at": list(at), "stiffness": list(k), "damping": list(b)}


def test_mounts_on_a_line_are_reported_as_a_free_rotation():
    # Three mounts on the x axis, CoG on it too: nothing resists rotation about x
    # (points on the axis do not move). Reference: the rigid-body null space of C.
    problem = _box([_mount(f"M{i}", (x, 0.0, 0.0)) for i, x in enumerate((-0.5, 0.0, 0.5))])
    result = analyze(problem)
    free = [m for m in result.modes if m.free]
    assert len(free) == 1 and free[0].frequency_hz == 0.0 and free[0].dominant == "rx"
    assert any("rotation about x of body 'box'" in w for w in result.warnings)
    # the other five modes are genuine frequencies
    assert all(m.frequency_hz > 1.0 for m in result.modes if not m.free)


def test_stiff_joints_next_to_soft_mounts_keep_low_modes_accurate():
    # 1e12 N/m joints, 1e5 N/m mounts: the suspension modes equal those of the merged body to
    # about k_mount/k_joint = 1e-7 (tolerance 1e-6; round-off ε·cond ≈ 1e-9).
    from mountopt.dynamics import undamped_modes

    from ..dynamics.reference_models import joined_and_merged

    joined, merged = joined_and_merged(1e12)
    a, b = assemble(joined), assemble(merged)
    f_joined = undamped_modes(a.mass, a.stiffness).frequency_hz[:6]
    f_merged = undamped_modes(b.mass, b.stiffness).frequency_hz
    np.testing.assert_allclose(f_joined, f_merged, rtol=1e-6)


def test_repeated_frequencies_give_orthogonal_stable_shapes():
    # Square layout, kx = kz and Ixx = Izz, CoG in the mount plane: x/z and rx/rz are
    # exactly repeated. Shapes must be M-orthonormal and the same on every run.
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.4))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    problem = _box(mounts)
    first, second = analyze(problem), analyze(problem)
    freqs = np.array([m.frequency_hz for m in first.modes])
    assert np.sum(np.isclose(freqs[:, None], freqs[None, :], rtol=1e-9)) > len(freqs)
    shapes = np.array([m.shape for m in first.modes]).T
    study = build_study(problem)
    mass = assemble(study.model).mass
    np.testing.assert_allclose(shapes.T @ mass @ shapes, np.eye(6), atol=1e-10)
    np.testing.assert_array_equal(shapes, np.array([m.shape for m in second.modes]).T)


def test_overdamped_bounce_is_two_real_roots_named_partners():
    # Bounce decoupled (symmetric, CoG in the mount plane) with proportional damping ζ = 2:
    # its roots are λ = −ω(ζ ± √(ζ²−1)) (closed form of the single-coordinate overdamped
    # oscillator), with one shape. DESIGN §5: each real root is an entry of its own
    # (overdamped, ζ = 1); the extension names the partner and gives √(λ₁λ₂) = ω and
    # −(λ₁+λ₂)/(2ω) = ζ. 1e-9: an eigenvalue solve of a well-conditioned 12×12 pencil.
    k_y = 5e5
    omega = np.sqrt(4 * k_y / MASS)
    b_y = 2.0 * 2 * np.sqrt(4 * k_y * MASS) / 4  # per mount, so that ζ = Σb/(2√(Σk m)) = 2
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), b=(10.0, b_y, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    result = analyze(_box(mounts))
    entries = result.damped_modes
    target = omega / (2 * np.pi)
    over = [
        (p, m)
        for p, m in enumerate(entries)
        if m.overdamped and m.pair_natural_frequency_hz == pytest.approx(target, rel=1e-6)
    ]
    expected = sorted(omega * (2.0 + np.array([-1.0, 1.0]) * np.sqrt(3.0)) / (2 * np.pi))
    np.testing.assert_allclose([m.natural_frequency_hz for _, m in over], expected, rtol=1e-9)
    (p1, slow), (p2, fast) = over
    assert (slow.partner, fast.partner) == (p2, p1)
    for m in (slow, fast):
        assert m.damping_ratio == 1.0 and m.damped_frequency_hz == 0.0
        assert m.pair_damping_ratio == pytest.approx(2.0, rel=1e-9)
    # b_y also overdamps the two rocking modes (rx, rz): 3 complex pairs + 6 real roots = 12
    real = sum(m.overdamped for m in entries)
    assert real == 6 and 2 * (len(entries) - real) + real == 12
    # every real root here has a partner, and partners name each other
    assert all(entries[m.partner].partner == p for p, m in enumerate(entries) if m.overdamped)
    # the undamped bounce is matched to one of its two roots, the others one-to-one
    matched = [m.damped_mode for m in result.modes]
    assert len(set(matched)) == 6
    bounce = min(result.modes, key=lambda m: abs(m.frequency_hz - target))
    assert bounce.damped_mode in (p1, p2) and bounce.damping_ratio == 1.0


def test_real_roots_of_different_shapes_are_not_paired():
    # Two overdamped coordinates at different frequencies (x and y bounce of a box with
    # CoG in the mount plane, rotational inertia tiny so that rotations are decoupled): four
    # real roots, each pair has its own shape; no root may be paired across coordinates.
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), k=(2e5, 5e5, 3e5), b=(2e4, 3e4, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    result = analyze(_box(mounts))
    entries = result.damped_modes
    over = [p for p, m in enumerate(entries) if m.overdamped]
    assert len(over) >= 4
    study = build_study(_box(mounts))
    matrices = assemble(study.model)
    from mountopt.dynamics import damped_modes, modal_assurance

    modes = damped_modes(matrices.mass, matrices.damping, matrices.stiffness)
    real = modes.overdamped()
    lam = np.abs(modes.eigenvalues[real])
    for p in over:
        partner = entries[p].partner
        if partner is None:
            continue
        # independent check: the partners' shapes (found by their |λ|) agree to MAC ≥ 0.99
        i = real[np.argmin(np.abs(lam - 2 * np.pi * entries[p].natural_frequency_hz))]
        j = real[np.argmin(np.abs(lam - 2 * np.pi * entries[partner].natural_frequency_hz))]
        u = modes.displacement_vectors
        assert modal_assurance(matrices.mass, u[:, [i]], u[:, [j]])[0, 0] >= 0.99
        assert entries[partner].partner == p


def test_critically_damped_mode_falls_back_to_the_direct_solve():
    # ζ = 1 exactly on the decoupled bounce: a double root with one eigenvector (defective
    # state matrix). The analysis must say so and use the direct solve, which it equals.
    k_y = 5e5
    b_y = 1.0 * 2 * np.sqrt(4 * k_y * MASS) / 4
    mounts = [
        _mount(f"M{i}", (sx * 0.4, 0.0, sz * 0.3), b=(10.0, b_y, 10.0))
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    problem = _box(mounts)
    result = analyze(problem)
    assert result.responses[0].method == "direct"
    assert any("defective" in w for w in result.warnings)
    study = build_study(problem)
    model = study.model
    (exc,) = study.excitations
    omega = 2 * np.pi * np.array(result.responses[0].frequency_hz)
    delta = response_direct(
        assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
    )
    u = delta @ model.point_jacobian(0, model.elements[0].position).T
    np.testing.assert_allclose(
        result.responses[0].mounts[0].displacement_m["y"], np.abs(u[:, 1]), rtol=1e-10
    )
    analyze_study(study)  # and the lower-level entry point does not raise either


# -- issue 15, items 1–3 and 16: free motions found before any solve, named by every command --

ROOT = Path(__file__).resolve().parents[2]

UNDER_SUPPORTED = {
    # name: (mounts, expected free motions as (kind, axis) pairs)
    "one_mount": ([_mount("M", (0.0, 0.0, 0.0))], 3),
    "two_mounts": ([_mount("A", (-0.4, 0.0, 0.0)), _mount("B", (0.4, 0.0, 0.0))], 1),
    "collinear": ([_mount(f"M{i}", (x, 0.0, 0.0)) for i, x in enumerate((-0.5, 0.0, 0.5))], 1),
    "no_x_stiffness": (
        [
            _mount(f"M{i}", p, k=(0.0, 5e5, 2e5))
            for i, p in enumerate([(-0.4, 0.0, -0.3), (0.4, 0.0, -0.3), (0.0, 0.0, 0.4)])
        ],
        1,
    ),
}


def _file(tmp_path, mounts, band=(0.0, 30.0), types=False):
    """A box problem file through the CLI (TOML), band from 0 Hz, as the default is."""
    lines = [
        'name = "degenerate"',
        "[[bodies]]",
        'name = "box"',
        f"mass = {MASS}",
        "cog = [0.0, 0.3, 0.0]",
        "inertia = [[40.0, 0, 0], [0, 60.0, 0], [0, 0, 40.0]]",
        "[analysis]",
        f"band = [{band[0]}, {band[1]}]",
        "points = 31",
        "[operation]",
        "speed_range = [20.0, 40.0]",
        "[[excitations]]",
        'name = "f"',
        'body = "box"',
        "at = [0.1, 0.2, 0.05]",
        "direction = [0.2, 1.0, 0.1]",
        "amplitude = 50.0",
    ]
    if types:
        lines.insert(1, f'catalogs = ["{ROOT / "catalogs" / "es.toml"}"]')
    for m in mounts:
        lines += ["[[mounts]]", f'name = "{m["name"]}"', 'body = "box"', f"at = {m['at']}"]
        if types:
            lines.append('types = ["ES 1x50", "ES 2x50"]')
        else:
            lines += [f"stiffness = {m['stiffness']}", f"damping = {[100.0] * 3}"]
    path = tmp_path / "problem.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _cli(*args):
    done = subprocess.run(
        [sys.executable, "-m", "mountopt.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    return done


@pytest.mark.parametrize("name", sorted(UNDER_SUPPORTED))
def test_under_supported_model_on_the_default_band_names_its_free_motions(tmp_path, name):
    # Before: numpy's "Singular matrix" from the direct solve at 0 Hz. Now: exit 0, the free
    # motions as 0 Hz modes and warnings, the 0 Hz response null, every other one finite and
    # equal to a direct solve (second method, rtol 1e-9).
    mounts, expected = UNDER_SUPPORTED[name]
    path = _file(tmp_path, mounts)
    done = _cli("analyze", path, "--json")
    assert done.returncode == 0, done.stderr
    assert "RuntimeWarning" not in done.stderr and "Warning:" not in done.stderr
    document = json.loads(done.stdout)
    free = [m for m in document["modes"] if m["frequency_hz"] == 0.0]
    assert len(free) == expected
    named = [w for w in document["warnings"] if w.startswith("under-supported")]
    assert len(named) == expected
    response = document["responses"][0]
    assert response["frequency_hz"][0] == 0.0
    y = response["mounts"][0]["displacement_m"]["y"]
    assert y[0] is None and all(v is not None and np.isfinite(v) for v in y[1:])
    problem = load_problem_dict(
        {
            "name": "degenerate",
            "bodies": [{"name": "box", "mass": MASS, "cog": [0, 0.3, 0], "inertia": INERTIA}],
            "mounts": [{k: v for k, v in m.items()} | {"damping": [100.0] * 3} for m in mounts],
        }
    )
    model = build_study(problem).model
    study = build_study(load_problem(path))
    (exc,) = study.excitations
    omega = 2 * np.pi * np.array(response["frequency_hz"][1:])
    delta = response_direct(
        assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
    )
    u = delta @ model.point_jacobian(0, model.elements[0].position).T
    np.testing.assert_allclose(y[1:], np.abs(u[:, 1]), rtol=1e-9)


@pytest.mark.parametrize("command", ["solve", "sweep"])
def test_solve_and_sweep_of_a_two_mount_layout_name_the_free_motion(tmp_path, command):
    mounts, _ = UNDER_SUPPORTED["two_mounts"]
    path = _file(tmp_path, mounts, types=True)
    args = [command, path] + (["--out", tmp_path / "t.csv"] if command == "sweep" else [])
    done = _cli(*args)
    assert done.returncode == 0, done.stderr
    assert "Singular matrix" not in done.stderr
    assert (
        "warning: under-supported: the mounts do not restrain rotation about x of body 'box'"
        in done.stderr
    )
    if command == "sweep":
        text = (tmp_path / "t.csv").read_text().splitlines()
        header = text[0].split(",")
        f1 = header.index('"f1_hz"')
        assert all(float(row.split(",")[f1]) == 0.0 for row in text[1:])


def test_stiff_joints_converge_and_sweep_agrees_with_analyze(tmp_path):
    # 1e10 N/m joints (10× the shipped lathe's): the static solve converged nowhere before
    # (null loads, mode 4 at 7.382 instead of 7.153 Hz). Now analyze converges, and the
    # sweep's batched solver of the same design gives the same modes and loads (to 1e-6:
    # both solve the same equilibrium; the sweep's fixed point stops at 1e-13 change).
    text = (ROOT / "problems" / "lathe-select.toml").read_text()
    text = text.replace("1e9, 1e9, 1e9", "1e10, 1e10, 1e10")
    text = text.replace('"../catalogs/', f'"{ROOT}/catalogs/')
    import re

    text = re.sub(r"types = \[[^\]]*\]", 'types = ["ES 3x50"]', text)
    path = tmp_path / "lathe-stiff.toml"
    path.write_text(text)
    problem = load_problem(path)
    result = analyze(problem)
    assert not any("did not converge" in w for w in result.warnings)
    assert all(np.isfinite(m.static_load_n) for m in result.mounts)
    import mountopt

    table = mountopt.sweep(problem)
    row = table.iloc[0]
    f_sweep = [row[f"f{i}_hz"] for i in range(1, 7)]
    np.testing.assert_allclose(f_sweep, [m.frequency_hz for m in result.modes[:6]], rtol=1e-6)
    for m in result.mounts:
        assert row[f"load_{m.name}_n"] == pytest.approx(m.static_load_n, rel=1e-6)


def test_one_exit_code_per_fault_across_commands(tmp_path):
    # A model fault (here: a mount stiffness whose assembled matrix overflows) is exit 2 with
    # one error line in analyze, solve and sweep alike; before, analyze said 1 and solve 2.
    mounts = [
        _mount(f"M{i}", (x, 0.0, z), k=(1e308, 1e308, 1e308))
        for i, (x, z) in enumerate([(-0.4, -0.3), (0.4, -0.3), (0.0, 0.4)])
    ]
    path = _file(tmp_path, mounts)
    codes = {}
    for command in ("analyze", "solve", "sweep"):
        extra = ["--out", tmp_path / "t.csv"] if command == "sweep" else []
        done = _cli(command, path, *extra)
        codes[command] = done.returncode
        errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
        assert len(errors) == 1, done.stderr
        assert "Traceback" not in done.stderr
    assert codes["analyze"] == 2


def test_numerical_failure_is_exit_1_with_its_meaning():
    from mountopt.cli.faults import failure

    message, code = failure(np.linalg.LinAlgError("Singular matrix"), "p.toml", "analysis")
    assert code == 1
    assert message.startswith("p.toml: analysis failed: the linear algebra failed")
    assert "double precision" in message
    message, code = failure(ValueError("mount M: bad"), "p.toml", "solve")
    assert (message, code) == ("p.toml: mount M: bad", 2)


def test_response_memory_is_estimated_and_refused_before_computing(tmp_path):
    # Before: points × mounts × excitations took a 36 KB problem to 8 GB. Now the product is
    # bounded: the estimate and how to lower it, exit 2, before anything is computed.
    from mountopt.analysis.analyze import MAX_RESPONSE_VALUES, response_values

    mounts = [
        _mount(f"M{i}", (float(round(np.cos(i) * 0.5, 6)), 0.0, float(round(np.sin(i) * 0.5, 6))))
        for i in range(100)
    ]
    path = _file(tmp_path, mounts)
    text = path.read_text().replace("points = 31", "points = 100000")
    excitation = text[text.index("[[excitations]]") : text.index("[[mounts]]")]
    extra = "".join(excitation.replace('name = "f"', f'name = "f{i}"') for i in range(30))
    path.write_text(text.replace("[[mounts]]", extra + "[[mounts]]", 1))
    problem = load_problem(path)
    assert response_values(problem) > MAX_RESPONSE_VALUES
    assert path.stat().st_size < 40_000
    done = _cli("analyze", path, "--json")
    assert done.returncode == 2 and done.stdout == ""
    (line,) = [x for x in done.stderr.splitlines() if x.startswith("error:")]
    assert "analysis.points" in line and "GB" in line and "lower analysis.points to" in line
    # the bound is exact: one point fewer than the suggestion fits
    fits = int(line.split("lower analysis.points to ")[1].split(" ")[0].replace(",", ""))
    smaller = load_problem_dict(
        problem.model_dump(mode="json") | {"analysis": {"band": [0.0, 30.0], "points": fits}}
    )
    assert response_values(smaller) <= MAX_RESPONSE_VALUES
