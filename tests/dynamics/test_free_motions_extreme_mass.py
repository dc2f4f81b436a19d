"""Free motions M-orthonormalised without the Gram matrix (found by the issue-15 fuzz run).

``degenerate_model`` drew a box of 10¹² kg with 10⁻⁹ kg m² on one mount (three free
rotations): the Gram matrix FᵀMF of the free motions squares that spread, its computed
eigenvalues came out negative and the free shapes were nan (a RuntimeWarning, then nan in the
result). The QR of Lᵀ F (M = LLᵀ) has no square root to fail.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics import (
    ElasticElement,
    Model,
    RigidBody,
    assemble,
    free_motions_of,
    undamped_modes_with_free,
)


@pytest.mark.parametrize(
    ("mass", "inertia"), [(1e12, 1e-9), (1e-2, 1e12), (1e6, 1e-9), (100.0, 1.0)]
)
def test_free_shapes_are_finite_and_mass_normalised(mass, inertia):
    body = RigidBody("b", mass, np.array([0.0, 0.3, 0.0]), inertia * np.diag([1.0, 1.3, 0.8]))
    mount = ElasticElement("M", 0, None, (0.1, 0.0, -0.2), stiffness=(1e5, 2e5, 3e5))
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
