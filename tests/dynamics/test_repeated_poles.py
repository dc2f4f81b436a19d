"""The modal sum of eq. (28) on repeated and nearly repeated poles, against a direct solve.

Eq. (28) divides each mode's term by its own modal constant a_r = φ_rᵀ A φ_r, which is exact
only when the eigenvectors are A-orthogonal (Φᵀ A Φ diagonal). Distinct poles guarantee it;
repeated ones do not: the eigensolver returns any basis of the eigenspace. The crafted case is
one element at the centre of gravity with C = κM and B = βM (element axes along the principal
axes of inertia, stiffness κ·m and κ·I_i, damping β·m and β·I_i): all six damped poles
coincide, and the modal sum was wrong by 80 % and more while ``is_defective`` said no. The
rule tested here, on many random instances: either the modes are flagged (and the caller
solves directly, with the solve's residual verified) or the modal sum agrees with the direct
solve to 1e-7 relative.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import ElasticElement, Model, RigidBody, assemble, damped_modes
from mountopt.dynamics.response import (
    UnverifiedSolveError,
    response_direct,
    response_modal,
    solve_verified,
)

#: Agreement of the modal sum with the direct solve when the modes are not flagged [-]: the
#: accepted orthogonality defect is 1e-7 and the sum's error is that defect times the ratio
#: of neighbouring modal terms (of order 1 away from the poles sampled here).
AGREEMENT = 1e-6


def _random_inertia(rng: np.random.Generator) -> np.ndarray:
    """An inertia tensor with products of inertia (principal moments within a factor 1.9)."""
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q @ np.diag(rng.uniform(1.0, 1.9, 3) * 10 ** rng.uniform(-1, 2)) @ q.T


def proportional_single_element(rng: np.random.Generator, spread: float = 0.0) -> Model:
    """One body on one element at its centre of gravity with C = κM and B = βM.

    ``spread`` perturbs each of the six stiffnesses by a relative 10^U(…) up to that much, so
    the poles are nearly (not exactly) repeated; 0 makes them coincide exactly.
    """
    mass = 10 ** rng.uniform(0.0, 3.0)
    inertia = _random_inertia(rng)
    moments, axes = np.linalg.eigh(inertia)
    kappa = (2 * np.pi * rng.uniform(2.0, 20.0)) ** 2
    beta = rng.uniform(0.01, 0.4) * 2 * np.sqrt(kappa)
    perturb = 1.0 + spread * rng.uniform(-1.0, 1.0, 6)
    element = ElasticElement(
        "e",
        0,
        None,
        rng.normal(size=3),  # at the centre of gravity, which is placed there
        axes=axes.T,
        stiffness=kappa * mass * perturb[:3],
        damping=[beta * mass] * 3,
        rotational_stiffness=kappa * moments * perturb[3:],
        rotational_damping=beta * moments,
    )
    body = RigidBody("b", mass, element.position, inertia)
    return Model((body,), (element,))


def _frequencies(model: Model) -> np.ndarray:
    """Frequencies from 0.1× to 5× the highest pole, none on a pole [rad/s]."""
    matrices = assemble(model)
    top = np.sqrt(
        np.max(np.linalg.eigvals(np.linalg.solve(matrices.mass, matrices.stiffness)).real)
    )
    return np.linspace(0.1, 5.0, 37) * top


def _relative_difference(model: Model, seed: int) -> tuple[bool, float]:
    """(flagged, max |modal − direct| / max |direct|) for a random load."""
    matrices = assemble(model)
    modes = damped_modes(matrices.mass, matrices.damping, matrices.stiffness, matrices.hysteretic)
    load = np.random.default_rng(seed).normal(size=matrices.mass.shape[0])
    omega = _frequencies(model)
    direct = response_direct(matrices, load, omega)
    modal = response_modal(modes, load, omega)
    error = float(np.max(np.abs(modal - direct)) / np.max(np.abs(direct)))
    return modes.is_defective(matrices.mass, matrices.damping), error


def test_the_crafted_case_breaks_the_unchecked_modal_sum():
    # The reason for the check: without it the sum is wrong far beyond round-off here. If the
    # eigensolver ever returned A-orthogonal bases by itself this would fail, and the check
    # would merely be unneeded, not wrong.
    rng = np.random.default_rng(15)
    errors = [_relative_difference(proportional_single_element(rng), i)[1] for i in range(40)]
    assert max(errors) > 0.1


def test_exactly_repeated_poles_are_flagged_on_many_random_instances():
    rng = np.random.default_rng(1515)
    for i in range(400):
        model = proportional_single_element(rng)
        flagged, error = _relative_difference(model, i)
        assert flagged or error <= AGREEMENT, (i, error)
        # stronger: a coincident pole gives a defect of order one unless the solver happened
        # to return an A-orthogonal basis, in which case the sum is right (checked above)


@pytest.mark.parametrize("spread_exponent", [-13, -11, -9, -7, -5, -3, -1])
def test_nearly_repeated_poles_are_flagged_or_the_sum_agrees(spread_exponent):
    # Poles split by a relative 1e-13 … 1e-1: the computed eigenvectors are accurate to about
    # ε / gap, so close poles give a visible defect and distant ones a sum that agrees.
    rng = np.random.default_rng(100 + spread_exponent)
    flagged_count = 0
    for i in range(150):
        model = proportional_single_element(rng, spread=10.0**spread_exponent)
        flagged, error = _relative_difference(model, i)
        flagged_count += flagged
        assert flagged or error <= AGREEMENT, (i, error)
    if spread_exponent >= -3:
        assert flagged_count == 0  # well separated: the modal sum is used and agrees


def test_well_separated_modes_are_not_flagged():
    # The check must not send every model to the direct solve: generic random models (a box
    # on four random mounts, non-proportional damping) keep eq. (28) and agree with it.
    rng = np.random.default_rng(7)
    for i in range(100):
        inertia = _random_inertia(rng)
        body = RigidBody("b", 10 ** rng.uniform(0, 3), rng.normal(size=3), inertia)
        elements = tuple(
            ElasticElement(
                f"M{j}",
                0,
                None,
                body.cog + rng.normal(size=3),
                stiffness=10 ** rng.uniform(4, 6, 3),
                damping=10 ** rng.uniform(1, 3, 3),
            )
            for j in range(4)
        )
        flagged, error = _relative_difference(Model((body,), elements), i)
        assert not flagged
        assert error <= AGREEMENT


def _backward_error(z, delta, load):
    """‖Z δ − F‖ / (‖Z‖ ‖δ‖ + ‖F‖), Frobenius norms, written out independently."""
    residual = np.linalg.norm(z @ delta - load)
    return residual / (np.linalg.norm(z) * np.linalg.norm(delta) + np.linalg.norm(load))


def test_the_direct_fallback_is_verified_by_its_residual(monkeypatch):
    # A solve that does not meet its backward-error bound is refused, not returned. LU with
    # partial pivoting is backward stable, so a real LAPACK rarely fails the check: a solver
    # that returns a wrong answer (relative error 1e-6, far above 64·n·ε) stands in for one.
    import mountopt.dynamics.response as response

    rng = np.random.default_rng(3)
    good = rng.normal(size=(3, 6, 6)) + 6 * np.eye(6)
    load = rng.normal(size=6)
    exact_solve = np.linalg.solve

    class WrongLinalg:
        def __getattr__(self, name):
            return getattr(np.linalg, name)

        @staticmethod
        def solve(a, b):
            return exact_solve(a, b) * (1 + 1e-6)

    class WrongNumpy:
        linalg = WrongLinalg()

        def __getattr__(self, name):
            return getattr(np, name)

    monkeypatch.setattr(response, "np", WrongNumpy())
    with pytest.raises(UnverifiedSolveError, match="residual check"):
        solve_verified(good.astype(complex), load)
    monkeypatch.undo()

    # A matrix singular to double precision (rank one plus round-off): either refused, or the
    # answer returned meets the backward-error bound (checked here independently).
    v = rng.normal(size=(6, 1)) + 1j * rng.normal(size=(6, 1))
    z = (v @ v.T)[None] + 1e-300 * np.eye(6)[None]
    singular_load = rng.normal(size=6)
    try:
        delta = solve_verified(z, singular_load)
    except (UnverifiedSolveError, np.linalg.LinAlgError):
        pass
    else:
        assert np.all(np.isfinite(delta))
        assert _backward_error(z[0], delta[0], singular_load) <= 64 * 6 * np.finfo(float).eps
    good = rng.normal(size=(3, 6, 6)) + 6 * np.eye(6)
    load = rng.normal(size=6)
    np.testing.assert_allclose(
        solve_verified(good.astype(complex), load),
        np.linalg.solve(good, load[None, :, None])[..., 0],
    )
