"""`batch/modes.worst_decoupling`: the decoupling figure of the batched engine (issue 19).

No selected test called it (mutmut: "no tests"). The reference is written out here from the
definition (DESIGN §5, decoupling): for each mode φ of K φ = ω² M φ (scipy's generalised
eigh on K = Σ Gᵀ diag(k) G and the box's M of `optimize/plain_reference.py`, no mountopt code),
the kinetic-energy share of coordinate j is φ_j (Mφ)_j / φᵀMφ; the figure is the smallest,
over the six modes, of the largest share. One body, so the machine-level rigid fit is the
body's own motion.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.linalg

from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes, worst_decoupling
from mountopt.optimize import design_space

from ..optimize.plain_reference import BoxCase, _jacobian
from ..optimize.small_problems import TYPES, box_problem

CASE = BoxCase(x0=0.17, z0=-0.06)
NAMES = ("soft", "medium", "hard")


def _plain_worst(types: tuple[str, ...]) -> float:
    ax, ay, az = CASE.size
    m = CASE.mass
    mass = np.diag([m, m, m, m / 12 * (ay**2 + az**2), m / 12 * (ax**2 + az**2),
                    m / 12 * (ax**2 + ay**2)])  # fmt: skip
    cog = np.array([CASE.x0, CASE.height, CASE.z0])
    stiffness = sum(
        _jacobian(np.array(p), cog).T @ np.diag(TYPES[t][0]) @ _jacobian(np.array(p), cog)
        for p, t in zip(CASE.points, types, strict=True)
    )
    _, shapes = scipy.linalg.eigh(stiffness, mass)
    energy = shapes * (mass @ shapes)  # (coordinate, mode)
    shares = energy / energy.sum(axis=0)
    return float(shares.max(axis=0).min())


def test_the_batched_worst_decoupling_is_the_plain_kinetic_energy_figure_of_every_design():
    evaluator = BatchEvaluator(design_space(box_problem(x0=CASE.x0, z0=CASE.z0)))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    mounts = evaluator.space.mount_indices(choices)
    k = evaluator.operating_point(choices).stiffness
    # the engine's stiffness is the catalogue's (no curve, no dynamic ratio): the reference
    # builds K from the catalogue numbers themselves
    for d, choice in enumerate(choices):
        np.testing.assert_array_equal(k[d, :, :3], [TYPES[NAMES[c]][0] for c in choice])
    _, vectors = natural_modes(
        evaluator.layout, evaluator.candidates, mounts, k, np.ones(mounts.shape), vectors=True
    )
    got = worst_decoupling(evaluator.layout, vectors)
    want = [_plain_worst(tuple(NAMES[c] for c in choice)) for choice in choices]
    # Two eigen-solutions of the same 6×6 problem (whitened eigh vs. scipy's generalised
    # eigh): the shares agree to ~1e-12; 1e-9 absolute on a share in [1/6, 1]. A mode read
    # without the back-transformation φ = L⁻ᵀv (v itself, or L⁻¹v) changes shares by 1e-2.
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-9)
    assert np.ptp(want) > 0.05  # the designs differ: a constant would not pass
