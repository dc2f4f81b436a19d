"""Free motions M-orthonormalised without the Gram matrix (found by the issue-15 fuzz run).

``degenerate_model`` drew a box of 10¹² kg with 10⁻⁹ kg m² on one mount (three free
rotations): the Gram matrix FᵀMF of the free motions squares that spread, its computed
eigenvalues came out negative and the free shapes were nan (a RuntimeWarning, then nan in the
result); at 10¹⁰ kg with 10⁻⁷ kg m² the projected mass QᵀMQ of the complement lost its
definiteness (LinAlgError from the eigen-solver). Both are gone in the mass-scaled coordinates
y = Lᵀ δ (M = LLᵀ): a QR of Lᵀ F and a standard symmetric eigenproblem on its complement.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from mountopt.dynamics import (
    ElasticElement,
    Model,
    RigidBody,
    assemble,
    free_motions_of,
    undamped_modes_with_free,
)

CASES = [
    (1e12, 1e-9, 1e5),
    (1e-2, 1e12, 1e5),
    (1e6, 1e-9, 1e5),
    (100.0, 1.0, 1e5),
    # the two failures of the degenerate_model run (seed 151216), stiffness 1 N/m
    (10.0**9.951736739188169, 10.0**-6.713693929747584, 1.0),
    (1e9, 1e-7, 1.0),
]


@pytest.mark.parametrize(("mass", "inertia", "k"), CASES)
def test_free_shapes_are_finite_and_mass_normalised(mass, inertia, k):
    body = RigidBody("b", mass, np.array([0.1, 0.3, 0.05]), inertia * np.diag([1.0, 1.3, 0.8]))
    mount = ElasticElement("M", 0, None, (0.1, 0.0, -0.2), stiffness=(k, 2 * k, 3 * k))
    model = Model((body,), (mount,))
    a = assemble(model)
    free = free_motions_of(model)
    assert free.count == 3
    modes = undamped_modes_with_free(a.mass, a.stiffness, free.vectors)
    assert np.all(np.isfinite(modes.shapes)) and np.all(np.isfinite(modes.omega))
    assert np.all(modes.omega[:3] == 0.0) and np.all(modes.omega[3:] > 0.0)
    # Each free shape has unit kinetic energy; the tolerance is the conditioning of the mass
    # matrix's spread (ε · m / I up to 1e5 here would be hopeless; the factor keeps 1e-3).
    energy = np.einsum("ir,ij,jr->r", modes.shapes[:, :3], a.mass, modes.shapes[:, :3])
    np.testing.assert_allclose(energy, 1.0, rtol=1e-3)
    # the restrained modes against the plain generalised eigen-solver (the second method),
    # to its floor ε ω²_max on ω² (here up to 1e13 (rad/s)²: the stiff modes of a tiny
    # inertia on the mount)
    plain = np.sqrt(np.clip(scipy.linalg.eigh(a.stiffness, a.mass, eigvals_only=True), 0, None))
    floor = 100 * np.finfo(float).eps * plain[-1] ** 2
    np.testing.assert_allclose(modes.omega[3:] ** 2, plain[3:] ** 2, rtol=1e-9, atol=floor)
