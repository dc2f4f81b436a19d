"""Modal sensitivities ∂f/∂k against central finite differences and the Euler identity."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.analysis import build_study
from mountopt.analysis.sensitivity import (
    frequency_sensitivity,
    mount_scale_sensitivity,
    strain_energy_shares,
)
from mountopt.analysis.statics import static_summary
from mountopt.dynamics import ElasticElement, Model, RigidBody, assemble, undamped_modes

ROOT = Path(__file__).resolve().parents[2]


def _modes(model: Model):
    matrices = assemble(model)
    return undamped_modes(matrices.mass, matrices.stiffness)


def _with_stiffness(model: Model, s: int, j: int, delta: float) -> Model:
    e = model.elements[s]
    k6 = e.stiffness6.copy()
    k6[j] += delta
    changed = replace(e, stiffness=k6[:3], rotational_stiffness=k6[3:])
    elements = (*model.elements[:s], changed, *model.elements[s + 1 :])
    return replace(model, elements=elements)


def _random_machine(rng: np.random.Generator) -> Model:
    """One rigid body, arbitrary inertia and CoG, 3–6 mounts, some inclined, all six axes."""
    mass = rng.uniform(50, 5000)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moments = rng.uniform(1.0, 1.9, 3) * mass * 0.1  # any two sum to more than the third
    inertia = q @ np.diag(moments) @ q.T
    inertia = 0.5 * (inertia + inertia.T)
    body = RigidBody("m", mass, rng.uniform(-0.2, 0.2, 3) + np.array([0, 0.4, 0]), inertia)
    mounts = []
    for i in range(rng.integers(3, 7)):
        angle = rng.uniform(-0.5, 0.5)
        axes = np.array(
            [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
        )
        mounts.append(
            ElasticElement(
                f"M{i}",
                0,
                None,
                np.array([rng.uniform(-1, 1), 0.0, rng.uniform(-1, 1)]),
                axes,
                rng.uniform(1e5, 2e6, 3),
                rotational_stiffness=rng.uniform(0, 5e3, 3),
            )
        )
    return Model((body,), tuple(mounts))


def _check_against_fd(model: Model, rel_gap: float = 1e-3) -> int:
    modes = _modes(model)
    freq = modes.frequency_hz
    sens = frequency_sensitivity(model, modes.shapes, freq)
    gaps = np.diff(freq) / freq[1:]
    simple = np.ones(len(freq), bool)
    simple[1:] &= gaps > rel_gap
    simple[:-1] &= gaps > rel_gap  # repeated frequencies have no derivative
    checked = 0
    for s, e in enumerate(model.elements):
        for j in range(6):
            k = e.stiffness6[j]
            if k == 0:
                continue
            h = 1e-5 * k
            fd = (
                _modes(_with_stiffness(model, s, j, h)).frequency_hz
                - _modes(_with_stiffness(model, s, j, -h)).frequency_hz
            ) / (2 * h)
            # central difference: truncation O(h²) ~ 1e-10 relative, round-off of the
            # eigen-solver ~ 1e-15 f / h; compare on the scale f/k of a full change
            scale = freq[simple] / k
            np.testing.assert_allclose(
                sens[simple, s, j], fd[simple], rtol=1e-4, atol=1e-6 * scale.max()
            )
            checked += 1
    return checked


def test_lathe_sensitivities_match_finite_differences():
    study = build_study(mountopt.load_problem(ROOT / "problems" / "lathe.toml"))
    model = static_summary(study).model
    mounts = tuple(e for e in model.elements if e.is_mount)
    # the mounts only: joint stiffness (1e9) derivatives are below the FD resolution
    modes = _modes(model)
    sens = frequency_sensitivity(model, modes.shapes, modes.frequency_hz)
    for s, e in enumerate(model.elements):
        if not e.is_mount:
            continue
        for j in range(3):
            # a larger step than for the mounts-only machines: the 1e9 N/m joints make the
            # eigenvalues' round-off ~ eps·λ_max, which a small step would amplify
            h = 1e-3 * e.stiffness[j]
            fd = (
                _modes(_with_stiffness(model, s, j, h)).frequency_hz
                - _modes(_with_stiffness(model, s, j, -h)).frequency_hz
            ) / (2 * h)
            # truncation O(h²) ~ 1e-6 relative; atol on the scale f/k of the mode
            scale = modes.frequency_hz[:6].max() / e.stiffness[j]
            np.testing.assert_allclose(sens[:6, s, j], fd[:6], rtol=1e-4, atol=1e-5 * scale)
    assert len(mounts) == 4


def test_random_machines_match_finite_differences():
    rng = np.random.default_rng(16)
    checked = sum(_check_against_fd(_random_machine(rng)) for _ in range(25))
    assert checked > 25 * 3 * 6  # every mount, every axis with stiffness


def test_euler_identity_and_strain_energy_shares():
    # ω² = φᵀKφ is homogeneous of degree 1 in the stiffnesses: Σ k ∂f/∂k = f/2, and the
    # relative scale sensitivity of each mount is half its strain-energy share.
    rng = np.random.default_rng(7)
    for _ in range(50):
        model = _random_machine(rng)
        modes = _modes(model)
        freq = modes.frequency_hz
        sens = frequency_sensitivity(model, modes.shapes, freq)
        k6 = np.array([e.stiffness6 for e in model.elements])
        np.testing.assert_allclose((sens * k6).sum(axis=(1, 2)), freq / 2, rtol=1e-9)
        shares = strain_energy_shares(model, modes.shapes)
        np.testing.assert_allclose(shares.sum(axis=1), 1.0, rtol=1e-12)
        scale = mount_scale_sensitivity(model, modes.shapes, freq)
        np.testing.assert_allclose(scale / freq[:, None], shares / 2, rtol=1e-9, atol=1e-15)


def test_zero_frequency_gives_nan_not_inf():
    model = _random_machine(np.random.default_rng(1))
    modes = _modes(model)
    freq = modes.frequency_hz.copy()
    freq[0] = 0.0
    sens = frequency_sensitivity(model, modes.shapes, freq)
    assert np.isnan(sens[0]).all() and np.isfinite(sens[1:]).all()


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_uniform_scaling_of_a_mounts_only_machine_scales_frequency_by_root(factor):
    # closed form: K → cK leaves the shapes and multiplies ω by √c, so ∂f/∂ln c = f/2 exactly
    model = _random_machine(np.random.default_rng(3))
    modes = _modes(model)
    scale = mount_scale_sensitivity(model, modes.shapes, modes.frequency_hz).sum(axis=1)
    np.testing.assert_allclose(scale, modes.frequency_hz / 2, rtol=1e-9)
    scaled = replace(
        model,
        elements=tuple(
            replace(
                e,
                stiffness=factor * e.stiffness,
                rotational_stiffness=factor * e.rotational_stiffness,
            )
            for e in model.elements
        ),
    )
    np.testing.assert_allclose(
        _modes(scaled).frequency_hz, np.sqrt(factor) * modes.frequency_hz, rtol=1e-9
    )
