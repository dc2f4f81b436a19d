"""Modes with known free motions, on a full (coupled) mass matrix.

``support.undamped_modes_with_free`` solves C φ = ω² M φ in mass-scaled coordinates
y = Lᵀ δ (M = L Lᵀ, L lower triangular). With a CoG away from the reference point, or products
of inertia, M has off-diagonal terms and L is a full lower triangle: each triangular solve
must read the lower triangle. The machines of the other free-motion tests have diagonal mass
matrices, where any triangle gives the same answer.

Reference: ``scipy.linalg.eigh(C, M)``, the generalised symmetric solver, which shares no code
with the function (no Cholesky of ours, no deflation of the free motions). Random dense
symmetric positive definite M and positive semi-definite C with a chosen null space F
(C F = 0) stand for any machine with free motions: the function reads only M, C and F.
"""

import numpy as np
import pytest
import scipy.linalg

from mountopt.dynamics.support import undamped_modes_with_free


def _machine(rng: np.random.Generator, n: int, k: int):
    """Dense M (condition ≤ about 1e3), C ⪰ 0 with C F = 0 for the k columns F."""
    a = rng.standard_normal((n, n))
    mass = a @ a.T + n * np.eye(n)
    free = rng.standard_normal((n, k))
    basis = scipy.linalg.null_space(free.T)  # (n, n − k): C lives on the complement of F
    weights = rng.uniform(1.0, 100.0, n - k)
    stiffness = basis @ np.diag(weights) @ basis.T
    return mass, stiffness, free


@pytest.mark.parametrize("k", [1, 2, 3])
def test_the_modes_on_a_coupled_mass_matrix_are_the_generalised_eigenpairs(k):
    rng = np.random.default_rng(8100 + k)
    for _ in range(100):
        n = int(rng.integers(k + 2, 9))
        mass, stiffness, free = _machine(rng, n, k)
        assert np.abs(np.tril(np.linalg.cholesky(mass), -1)).max() > 0.1  # L is not diagonal
        modes = undamped_modes_with_free(mass, stiffness, free)
        reference = np.sqrt(np.clip(scipy.linalg.eigh(stiffness, mass, eigvals_only=True), 0, None))
        # the k free motions at exactly 0, then the elastic frequencies ascending; the
        # reference's zero eigenvalues come out at round-off (|λ| ≲ 1e-13·λ_max), so only the
        # elastic ones are compared, to 1e-9 of the largest (condition ≤ 1e5 here: about 1e3
        # times the round-off of a dense eigensolver)
        assert np.all(modes.omega[:k] == 0.0)
        scale = reference[-1]
        np.testing.assert_allclose(modes.omega[k:], reference[k:], rtol=0, atol=1e-9 * scale)
        # mass-normalised shapes that solve C φ = ω² M φ
        phi = modes.shapes
        np.testing.assert_allclose(phi.T @ mass @ phi, np.eye(n), rtol=0, atol=1e-9)
        residual = stiffness @ phi - mass @ phi * modes.omega**2
        assert np.abs(residual).max() <= 1e-9 * scale**2 * np.abs(mass).max()
        # the free shapes span the given free motions
        span = np.linalg.lstsq(free, phi[:, :k], rcond=None)[0]
        np.testing.assert_allclose(free @ span, phi[:, :k], rtol=0, atol=1e-9)
