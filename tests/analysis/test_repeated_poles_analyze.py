"""The crafted repeated-pole case through ``analyze``: direct solve, verified, and right.

One mount at the centre of gravity with C = κM and B = βM (an inertia with products of inertia,
the mount's local axes along its principal axes): the six damped poles coincide, and eq. (28)
with the solver's eigenvectors was wrong by 80 % and more. ``analyze`` must say so and use
the direct solve; its mount displacements must equal an independent stacked solve of the same
model.
"""

from __future__ import annotations

import numpy as np

import mountopt
from mountopt.analysis import build_study
from mountopt.model.loading import load_problem_dict

MASS = 120.0
INERTIA = (4.0, 6.0, 5.0)
KAPPA = (2 * np.pi * 9.0) ** 2  # rad²/s²: every undamped mode at 9 Hz
BETA = 0.1 * 2 * np.sqrt(KAPPA)  # every mode at ζ = 0.1


def _rotation() -> np.ndarray:
    """A proper rotation (det +1) about an oblique axis by 0.7 rad (Rodrigues)."""
    axis = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(0.7) * k + (1 - np.cos(0.7)) * k @ k


def _problem():
    cog = [0.1, 0.4, -0.2]
    q = _rotation()
    inertia = q @ np.diag(INERTIA) @ q.T  # principal axes: the columns of q
    data = {
        "name": "repeated",
        "bodies": [
            {
                "name": "b",
                "mass": MASS,
                "cog": cog,
                "inertia": inertia.tolist(),
            }
        ],
        "mounts": [
            {
                "name": "M",
                "body": "b",
                "at": cog,
                "axes": q.T.tolist(),  # rows: local x, y, z along the principal axes
                "stiffness": [KAPPA * MASS] * 3,
                "damping": [BETA * MASS] * 3,
                "rotational_stiffness": [KAPPA * i for i in INERTIA],
                "rotational_damping": [BETA * i for i in INERTIA],
            }
        ],
        "analysis": {"band": [1.0, 30.0], "points": 59},
        "excitations": [
            {
                "name": "f",
                "body": "b",
                "at": [0.4, 0.7, 0.1],
                "direction": [0.3, 1.0, -0.2],
                "amplitude": 100.0,
            }
        ],
    }
    return load_problem_dict(data)


def test_repeated_poles_are_solved_directly_and_match_an_independent_solve():
    problem = _problem()
    result = mountopt.analyze(problem)
    assert result.responses[0].method == "direct"
    assert any("repeated poles" in w for w in result.warnings)
    # Independent: Z(Ω) = C − Ω²M + iΩB stacked over the band, solved by numpy, then the
    # mount point's motion G δ (the mount sits at the centre of gravity: u = translations).
    study = build_study(problem)
    model = study.model
    matrices = mountopt.dynamics.assemble(model)
    omega = 2 * np.pi * study.frequency_hz
    z = matrices.stiffness[None] - omega[:, None, None] ** 2 * matrices.mass[None]
    z = z + 1j * omega[:, None, None] * matrices.damping[None]
    h = problem.excitations[0]
    load = model.point_load(0, np.asarray(h.at), 100.0 * np.asarray(h.direction))
    delta = np.linalg.solve(z, np.broadcast_to(load, (len(omega), 6))[..., None])[..., 0]
    expected = np.abs(delta[:, :3])
    got = np.array([result.responses[0].mounts[0].displacement_m[a] for a in "xyz"]).T
    # 1e-9: two direct solves of a 6×6 system, condition ≤ 1/(2ζ) = 5 at resonance
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12 * expected.max())
