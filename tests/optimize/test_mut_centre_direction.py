"""`centrebound._direction` at a zero centre force (issue 19, mutation testing).

A mutant dividing by |r| also where |r| = 0 survived: the node's bound is then 0 either way
(``np.where(size > 0, …, 0)``), but the direction is nan and numpy warns. Reference: the
definitions of the module docstring — ũ = f₀/|f₀| for T and ũ = e^{−iθ} r/|r| for the floor
force, each taken as 0 where the force is 0 — and Re ũᴴf₀ = |f₀| (T) or peak(f₀) (floor).
"""

from __future__ import annotations

import warnings

import numpy as np

from mountopt.optimize.centrebound import _direction


def test_a_zero_centre_force_has_a_zero_direction_and_the_others_are_unit_vectors():
    rng = np.random.default_rng(2)
    f0 = rng.normal(size=(5, 3)) + 1j * rng.normal(size=(5, 3))
    f0[2] = 0.0
    for quantity in ("transmissibility", "floor_force"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no 0/0 anywhere
            size, u = _direction(f0, quantity)
        assert size[2] == 0.0 and np.all(u[2] == 0.0)
        rest = np.delete(np.arange(5), 2)
        np.testing.assert_allclose(np.linalg.norm(u[rest], axis=1), 1.0, rtol=1e-14)
        # Re ũᴴf₀ is the size: |f₀| for T; for the floor force the peak over the phase of
        # Re(e^{iφ}f₀), here by a dense scan (4,001 phases: 1e-6 relative)
        along = np.real(np.sum(u.conj() * f0, axis=1))
        np.testing.assert_allclose(along, size, rtol=1e-12, atol=0.0)
        if quantity == "transmissibility":
            np.testing.assert_allclose(size, np.linalg.norm(f0, axis=1), rtol=1e-14)
        else:
            phi = np.linspace(0.0, np.pi, 4001)
            peak = np.abs(np.real(np.exp(1j * phi)[None, :, None] * f0[:, None, :]))
            peak = np.linalg.norm(peak, axis=2).max(axis=1)
            np.testing.assert_allclose(size, peak, rtol=1e-6)
