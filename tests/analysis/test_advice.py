"""What-to-change advice: every proposed stiffness change is confirmed by a full analysis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.analysis import analyze_study, build_study
from mountopt.analysis.advice import MARGIN, advise
from mountopt.analysis.scaling import scaled_study
from mountopt.analysis.statics import static_summary
from mountopt.model.loading import load_problem_dict

ROOT = Path(__file__).resolve().parents[2]


def _box(rng: np.random.Generator, speeds=(12.0, 20.0)) -> dict:
    """A random box on four to six explicit mounts (stiff enough to be NOT isolated)."""
    size = rng.uniform(0.4, 1.8, 3)
    n = int(rng.integers(4, 7))
    mounts = []
    for i in range(n):
        angle = 2 * np.pi * i / n + rng.uniform(-0.2, 0.2)
        at = [0.5 * size[0] * np.cos(angle), 0.0, 0.5 * size[2] * np.sin(angle)]
        mounts.append(
            {
                "name": f"M{i + 1}",
                "body": "box",
                "at": at,
                "stiffness": rng.uniform(0.5, 4.0, 3).tolist(),
                "damping": [300.0] * 3,
            }
        )
    mass = float(rng.uniform(100, 3000))
    scale = mass * 4 * np.pi**2 * rng.uniform(8, 16) ** 2 / n  # vertical modes ~ 8–16 Hz
    for m in mounts:
        m["stiffness"] = [float(v * scale / 2) for v in m["stiffness"]]
    return {
        "name": "box",
        "bodies": [
            {
                "name": "box",
                "box": {"size": size.tolist(), "center": [0.0, 0.5 * size[1] + 0.05, 0.0]},
                "density": mass / float(np.prod(size)),
            }
        ],
        "mounts": mounts,
        "analysis": {"band": [0.5, 50.0], "points": 50},
        "operation": {"speed_range": list(speeds)},
    }


def _confirmed(problem, factor: float):
    """The changed design through the whole analysis (not the advice's own re-analysis)."""
    study = build_study(problem)
    return analyze_study(scaled_study(study, {m.name: factor for m in study.mounts}, {}))


def test_lathe_softening_is_confirmed_by_a_full_analysis():
    problem = mountopt.load_problem(ROOT / "problems" / "lathe.toml")
    result = mountopt.analyze(problem)
    advice = advise(result)
    assert advice.isolated is False
    assert [m.frequency_hz for m in advice.offending] == list(result.isolation.offending_hz)
    soften = next(c for c in advice.changes if c.action == "soften")
    assert 0 < soften.factor < 1 and soften.isolated
    again = _confirmed(problem, soften.factor)
    assert again.isolation.ok is True
    np.testing.assert_allclose(
        [m.frequency_hz for m in again.modes], soften.frequencies_hz, rtol=1e-9
    )
    assert max(m.static_deflection_m for m in again.mounts) == pytest.approx(
        soften.max_deflection_m, rel=1e-9
    )


def test_offending_modes_name_the_mounts_holding_their_strain_energy():
    problem = mountopt.load_problem(ROOT / "problems" / "lathe.toml")
    result = mountopt.analyze(problem)
    study = result.study
    model = static_summary(study).model  # the modes are those of the operating point
    jac = model.element_jacobians
    k6 = np.array([e.stiffness6 for e in model.elements])
    mounts = [i for i, e in enumerate(model.elements) if e.is_mount]
    for mode in advise(result).offending:
        phi = np.asarray(result.modes[mode.number - 1].shape)
        energy = (k6 * (jac @ phi) ** 2).sum(axis=1)  # 2 × strain energy per element
        shares = energy[mounts] / energy.sum()
        by_name = dict(zip([m.name for m in study.mounts], shares, strict=True))
        for name, share in mode.mounts:
            assert share == pytest.approx(by_name[name], rel=1e-9)
        top = max(by_name, key=by_name.__getitem__)
        assert mode.mounts[0][1] == pytest.approx(by_name[top], rel=1e-12)


def test_isolated_design_gets_no_change():
    result = mountopt.analyze(mountopt.load_problem(ROOT / "problems" / "lathe-select.toml"))
    advice = advise(result)
    assert advice.isolated is True and not advice.changes and not advice.offending


def test_random_machines_every_change_reported_isolated_is():
    rng = np.random.default_rng(2016)
    seen = 0
    for _ in range(12):
        problem = load_problem_dict(_box(rng))
        result = mountopt.analyze(problem)
        if result.isolation.ok:
            continue
        advice = advise(result)
        for change in advice.changes:
            again = _confirmed(problem, change.factor)
            assert again.isolation.ok is change.isolated
            if change.action == "soften":
                # a mounts-only rigid body: f ∝ √c exactly, so when every mode starts below
                # the window's top the first step lands on the target (the highest offending
                # mode at the lower edge ÷ MARGIN); modes above it may need a further step
                lo, hi = result.isolation.window_hz
                first = (lo / MARGIN / max(result.isolation.offending_hz)) ** 2
                if max(m.frequency_hz for m in result.modes) < hi:
                    assert change.factor == pytest.approx(first, rel=1e-6)
                else:
                    assert change.factor <= first * (1 + 1e-9)
            seen += 1
    assert seen >= 6
