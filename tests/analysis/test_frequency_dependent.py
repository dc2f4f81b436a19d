"""Frequency-dependent mounts (rubber tables over frequency) in analyze."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.dynamics import assemble, response_direct, undamped_modes
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict

K = [2.0e5, 5.0e5, 3.0e5]


def _problem(table=None, eta=(0.1, 0.1, 0.1), band=(0.5, 40.0), types=None):
    spec = {"name": "R", "stiffness": K, "loss_factor": list(eta), "source": "test"}
    if table is not None:
        spec["frequency_table"] = table
    catalog = Catalog.from_data([("t.toml", {"family": "T", "types": types or [spec]})])
    mass = 500.0
    data = {
        "name": "rubber",
        "bodies": [
            {
                "name": "b",
                "mass": mass,
                "cog": [0.07, 0.4, -0.03],
                "inertia": [[60.0, 0, 0], [0, 90.0, 0], [0, 0, 70.0]],
            }
        ],
        "mounts": [
            {"name": f"M{i}", "body": "b", "at": [sx * 0.5, 0.0, sz * 0.35], "type": "R"}
            for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
        ],
        "analysis": {"band": list(band), "points": 80},
        "excitations": [
            {
                "name": "f",
                "body": "b",
                "at": [0.2, 0.6, 0.1],
                "direction": [0.1, 1.0, 0.3],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": [20.0, 40.0]},
    }
    return load_problem_dict(data, catalog=catalog)


def _flat(problem_result):
    return np.array(
        [m.displacement_m[a] for m in problem_result.responses[0].mounts for a in "xyz"]
    )


def test_frequency_independent_table_reproduces_the_constant_case():
    # A table whose rows are all the catalogue values: the same modes and responses
    # (modal sum for the constant case, direct solves for the table: agree to round-off).
    table = {
        "frequency_hz": [0.0, 100.0],
        "stiffness": [K, K],
        "loss_factor": [[0.1] * 3, [0.1] * 3],
    }
    constant = analyze(_problem())
    tabled = analyze(_problem(table))
    np.testing.assert_allclose(
        [m.frequency_hz for m in tabled.modes], [m.frequency_hz for m in constant.modes], rtol=1e-10
    )
    np.testing.assert_allclose(_flat(tabled), _flat(constant), rtol=1e-8, atol=1e-15)
    assert tabled.responses[0].method.startswith("direct")
    assert constant.responses[0].method == "modal"


RISING = {
    "frequency_hz": [1.0, 5.0, 10.0, 20.0, 50.0],
    "stiffness": [[k * f for k in K] for f in (0.8, 0.95, 1.0, 1.1, 1.3)],
    "loss_factor": [[e] * 3 for e in (0.08, 0.1, 0.12, 0.14, 0.18)],
}


def test_modes_use_the_table_at_their_own_frequency():
    result = analyze(_problem(RISING))
    study = build_study(_problem(RISING))
    table = next(iter(study.tables.values()))  # every mount has the same type
    # Self-consistency, checked by the plain kernel: with every mount at the table's values
    # at f_r, the r-th natural frequency of the pencil is f_r again.
    for r, mode in enumerate(result.modes):
        k, _, _ = (v[0] for v in table.at(np.array([mode.frequency_hz])))
        elements = tuple(replace(e, stiffness=k) for e in study.model.elements)
        m = assemble(replace(study.model, elements=elements))
        f = undamped_modes(m.mass, m.stiffness).frequency_hz[r]
        assert mode.frequency_hz == pytest.approx(f, rel=1e-9)
    assert any("own frequency" in w for w in result.warnings)


def test_response_at_each_frequency_uses_the_table_values():
    # Direct reference at a few frequencies: a constant-property model with the table's
    # values at that frequency, solved by the kernel's receptance.
    problem = _problem(RISING, band=(2.0, 40.0))
    result = analyze(problem)
    study = build_study(problem)
    table = next(iter(study.tables.values()))
    freqs = np.array(result.responses[0].frequency_hz)
    (exc,) = study.excitations
    for i in (0, 17, 45, 79):
        k, eta, b = (v[0] for v in table.at(freqs[i : i + 1]))
        elements = tuple(
            replace(e, stiffness=k, loss_factor=eta, damping=b) for e in study.model.elements
        )
        model = replace(study.model, elements=elements)
        omega = np.array([2 * np.pi * freqs[i]])
        delta = response_direct(
            assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
        )
        u = delta @ model.point_jacobian(0, model.elements[0].position).T
        got = [result.responses[0].mounts[0].displacement_m[a][i] for a in "xyz"]
        np.testing.assert_allclose(got, np.abs(u[0]), rtol=1e-9)


def test_outside_the_table_warns():
    result = analyze(_problem(RISING, band=(0.5, 80.0)))
    assert any("covers 1–50 Hz" in w for w in result.warnings)


STIFFNESS_ONLY = {
    "frequency_hz": RISING["frequency_hz"],
    "stiffness": RISING["stiffness"],
}


def _direct_reference(problem, loss_factor, damping):
    """Mount-point displacement amplitudes (nf, m, 3) of a direct solve per frequency, each
    mount with the table's stiffness at that frequency and the given constant η and b."""
    study = build_study(problem)
    table_rows = np.array(STIFFNESS_ONLY["stiffness"], dtype=float)
    f_table = np.array(STIFFNESS_ONLY["frequency_hz"], dtype=float)
    from scipy.interpolate import PchipInterpolator

    (exc,) = study.excitations
    freqs = study.frequency_hz
    out = np.empty((len(freqs), len(study.model.mounts), 3))
    for i, f in enumerate(freqs):
        k = PchipInterpolator(f_table, table_rows, axis=0)(np.clip(f, f_table[0], f_table[-1]))
        elements = tuple(
            replace(e, stiffness=k, loss_factor=loss_factor, damping=damping)
            for e in study.model.elements
        )
        model = replace(study.model, elements=elements)
        omega = np.array([2 * np.pi * f])
        delta = response_direct(
            assemble(model), model.point_load(exc.body, exc.point, exc.force), omega
        )[0]
        for s, e in enumerate(model.mounts):
            out[i, s] = np.abs(model.point_jacobian(0, e.position) @ delta)
    return out


def _mount_displacements(result):
    return np.array(
        [[m.displacement_m[a] for a in "xyz"] for m in result.responses[0].mounts]
    ).transpose(2, 0, 1)


def test_a_table_without_damping_rows_keeps_the_types_loss_factor():
    # Issue 14.1: the table gives stiffness only; the type's loss factor 0.15 must act at every
    # frequency. Reference: a direct solve per frequency with the table's stiffness (PCHIP,
    # computed here independently) and η = 0.15. 1e-9: both are direct solves of the same
    # matrices, only the interpolation is repeated.
    eta = (0.15, 0.15, 0.15)
    problem = _problem(STIFFNESS_ONLY, eta=eta, band=(2.0, 40.0))
    got = _mount_displacements(analyze(problem))
    damped = _direct_reference(problem, np.array(eta), np.zeros(3))
    undamped = _direct_reference(problem, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(got, damped, rtol=1e-9, atol=1e-18)
    # The bug it guards against: the undamped peak is far higher (not a test that cannot fail).
    assert undamped.max() > 1.5 * damped.max()


def test_a_table_without_damping_rows_keeps_the_types_viscous_damping():
    spec = {"name": "R", "stiffness": K, "damping": [800.0, 2000.0, 900.0], "source": "test"}
    spec["frequency_table"] = STIFFNESS_ONLY
    problem = _problem(band=(2.0, 40.0), types=[spec])
    got = _mount_displacements(analyze(problem))
    reference = _direct_reference(problem, np.zeros(3), np.array(spec["damping"]))
    np.testing.assert_allclose(got, reference, rtol=1e-9, atol=1e-18)


def test_a_parallel_type_scales_the_constant_damping_of_a_table():
    # 3 in parallel: stiffness rows and the constant damping ×3, loss factor unchanged.
    spec = {"name": "R", "stiffness": K, "damping": [800.0, 2000.0, 900.0], "source": "test"}
    spec["frequency_table"] = STIFFNESS_ONLY
    triple = {"name": "R3", "parallel": {"type": "R", "count": 3}, "source": "test"}
    problem = _problem(types=[spec, triple])
    table = problem.catalog.lookup("R3").frequency_table
    study_table = build_study(problem, types={"M0": problem.catalog["R3"]}).tables
    only = study_table[0]  # element 0 is mount M0 (no joints)
    np.testing.assert_allclose(only.damping, np.tile([2400.0, 6000.0, 2700.0], (5, 1)))
    np.testing.assert_allclose(only.stiffness, np.array(table.stiffness))
    np.testing.assert_allclose(only.loss_factor, 0.0)
