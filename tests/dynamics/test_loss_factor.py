"""Hysteretic damping (loss factor) on rotational stiffness and in eq. 34 (issue 14.9)."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt import analyze
from mountopt.dynamics import (
    ElasticElement,
    Model,
    RigidBody,
    assemble,
    damped_modes,
    mount_damping_ratio,
    response_direct,
)
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict

INERTIA = np.diag([30.0, 45.0, 25.0])


def _torsion_model(rotational_loss_factor=None):
    """A body held only in rotation about x by one mount at its CoG (kept: rx)."""
    body = RigidBody("b", 200.0, np.zeros(3), INERTIA)
    mount = ElasticElement(
        "M",
        0,
        None,
        np.zeros(3),
        stiffness=[1e5, 1e5, 1e5],
        rotational_stiffness=[4e4, 0.0, 0.0],
        loss_factor=[0.2, 0.2, 0.2],
        rotational_loss_factor=rotational_loss_factor,
    )
    return Model((body,), (mount,), dofs=("rx",))


def test_loss_factor_damps_rotational_stiffness_by_default():
    # Single-coordinate torsion: θ/T = 1 / (k_r (1 + iη) − Ω² I) (closed form), η = 0.2 from
    # the translational loss factor, since the element does not say otherwise. 1e-12: a 1×1 solve.
    model = _torsion_model()
    m = assemble(model)
    assert m.hysteretic[0, 0] == pytest.approx(0.2 * 4e4, rel=1e-15)
    omega = np.linspace(1.0, 80.0, 7)
    got = response_direct(m, np.array([1.0]), omega)[:, 0]
    expected = 1.0 / (4e4 * (1 + 0.2j) - omega**2 * INERTIA[0, 0])
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_rotational_loss_factor_overrides():
    m = assemble(_torsion_model(rotational_loss_factor=[0.05, 0.0, 0.0]))
    assert m.hysteretic[0, 0] == pytest.approx(0.05 * 4e4, rel=1e-15)
    assert not np.any(assemble(_torsion_model([0.0, 0.0, 0.0])).hysteretic)


def test_complex_mode_of_hysteretic_torsion_is_the_closed_form():
    # λ² = −(k_r/I)(1 + iη): ζ = −Re λ/|λ| = sin(arctan(η)/2) (closed form, 1e-12).
    m = assemble(_torsion_model())
    modes = damped_modes(m.mass, m.damping, m.stiffness, m.hysteretic)
    (r,) = modes.oscillating()
    assert modes.damping_ratio[r] == pytest.approx(np.sin(np.arctan(0.2) / 2), rel=1e-12)
    assert abs(modes.eigenvalues[r]) == pytest.approx(
        np.sqrt(4e4 / INERTIA[0, 0]) * (1 + 0.04) ** 0.25, rel=1e-12
    )


def test_eq34_with_a_loss_factor_is_its_equivalent_viscous_damping():
    # b_eq = η c / ω at ω = √(c/m): ζ = b / (2√(cm)) + η/2 (closed form).
    c, m, b, eta = 1.5e6, 1200.0, 4000.0, 0.12
    assert mount_damping_ratio(b, c, m, eta) == pytest.approx(
        b / (2 * np.sqrt(c * m)) + eta / 2, rel=1e-14
    )
    assert mount_damping_ratio(0.0, c, m, eta) == pytest.approx(0.06, rel=1e-14)
    assert mount_damping_ratio(b, c, m) == pytest.approx(b / (2 * np.sqrt(c * m)), rel=1e-14)


def _catalog_problem(extra):
    spec = {
        "name": "R",
        "stiffness": [2e5, 5e5, 3e5],
        "rotational_stiffness": [3e3, 1e3, 2e3],
        "loss_factor": 0.15,
        "source": "test",
        **extra,
    }
    catalog = Catalog.from_data([("t.toml", {"family": "T", "types": [spec]})])
    data = {
        "name": "one mount",
        "bodies": [{"name": "b", "mass": 500.0, "cog": [0, 0.3, 0], "inertia": INERTIA.tolist()}],
        "mounts": [
            {"name": f"M{i}", "body": "b", "at": [sx * 0.4, 0.0, sz * 0.3], "type": "R"}
            for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
        ],
    }
    return load_problem_dict(data, catalog=catalog)


def test_catalogue_rotational_loss_factor_reaches_the_model():
    from mountopt.analysis import build_study

    default = build_study(_catalog_problem({})).model.mounts[0]
    np.testing.assert_array_equal(default.rotational_loss_factor, [0.15] * 3)
    given = build_study(_catalog_problem({"rotational_loss_factor": [0.0, 0.02, 0.0]}))
    np.testing.assert_array_equal(given.model.mounts[0].rotational_loss_factor, [0, 0.02, 0])
    h = assemble(given.model).hysteretic
    # reference: Σ_s G_sᵀ diag(η k, η_r k_r) G_s by hand
    expected = np.zeros((6, 6))
    for e in given.model.mounts:
        g = given.model.element_jacobian(e)
        w = np.concatenate([0.15 * e.stiffness, [0.0, 0.02 * e.rotational_stiffness[1], 0.0]])
        expected += g.T @ (w[:, None] * g)
    np.testing.assert_allclose(h, expected, rtol=1e-12, atol=1e-9)


def test_analyze_reports_eq34_with_the_loss_factor():
    result = analyze(_catalog_problem({}))
    for m in result.mounts:
        c = m.operating_stiffness_n_per_m[1]
        mass = m.static_load_n / 9.80665
        assert m.damping_ratio == pytest.approx(0.15 / 2, rel=1e-12)  # b = 0: ζ = η/2
        assert mass > 0 and c > 0


def test_parallel_type_inherits_the_rotational_loss_factor():
    base = {
        "name": "R",
        "stiffness": [2e5, 5e5, 3e5],
        "rotational_stiffness": [3e3, 1e3, 2e3],
        "loss_factor": 0.15,
        "rotational_loss_factor": [0.01, 0.02, 0.03],
        "source": "test",
    }
    triple = {"name": "R3", "parallel": {"type": "R", "count": 3}, "source": "test"}
    catalog = Catalog.from_data([("t.toml", {"family": "T", "types": [base, triple]})])
    r3 = catalog.lookup("R3")
    assert r3.rotational_loss_factor == (0.01, 0.02, 0.03)
    assert r3.loss_factor6 == (0.15, 0.15, 0.15, 0.01, 0.02, 0.03)
    assert catalog.lookup("R").loss_factor6[3:] == (0.01, 0.02, 0.03)
    plain = Catalog.from_data([("t.toml", {"family": "T", "types": [{**base, "name": "P"}]})])
    assert plain.lookup("P").rotational_loss_factor == (0.01, 0.02, 0.03)
    no_override = {k: v for k, v in base.items() if k != "rotational_loss_factor"}
    default = Catalog.from_data([("t.toml", {"family": "T", "types": [no_override]})])
    assert default.lookup("R").loss_factor6 == (0.15,) * 6
