"""`nonlinear.linear_matrices`: the matrices about a curved-mount operating point (issue 19).

No selected test called the function (mutmut: "no tests"). The reference shares no code with
`mountopt`: the static compression from scipy's own PCHIP of the curve's points and
`scipy.optimize.brentq`, the tangent from that interpolant's derivative, and the 6 × 6
matrices summed mount by mount from the motion u + θ × r of each mount point (numpy.cross).
"""

from __future__ import annotations

import numpy as np
import scipy.interpolate
import scipy.optimize

from mountopt.dynamics import ElasticElement, Model, box_body
from mountopt.dynamics.nonlinear import ForceDeflectionCurve, linear_matrices, operating_point

DEFLECTION = np.array([0.0, 0.002, 0.004, 0.006, 0.008, 0.010])  # m
FORCE = np.array([0.0, 700.0, 1600.0, 2900.0, 4800.0, 7600.0])  # N, progressive
STIFFNESS = np.array([2.0e5, 5.0e5, 3.0e5])  # N/m, local x, y (load axis), z
DAMPING = np.array([300.0, 800.0, 400.0])  # N s/m
RATIO = 1.3  # dynamic-to-static stiffness ratio
CORNERS = [(0.5, 0.3), (0.5, -0.3), (-0.5, 0.3), (-0.5, -0.3)]  # mount (x, z) [m]


def _machine() -> Model:
    """A 1,152 kg box, its centre of gravity 0.5 m above four vertical mounts placed
    symmetrically about it (so each carries a quarter of the weight)."""
    body = box_body("box", (1.2, 0.6, 0.8), (0.0, 0.5, 0.0), 2000.0)
    mounts = [
        ElasticElement(f"M{i}", 0, None, (x, 0.0, z), stiffness=STIFFNESS, damping=DAMPING)
        for i, (x, z) in enumerate(CORNERS)
    ]
    return Model((body,), tuple(mounts))


def _summed(per_axis: np.ndarray, cog: np.ndarray) -> np.ndarray:
    """Σ over the mounts of Gᵀ diag(per_axis) G, G's column j the motion of the mount point
    for a unit coordinate j: translation e_j[:3] plus rotation e_j[3:] × (P − c)."""
    total = np.zeros((6, 6))
    for x, z in CORNERS:
        r = np.array([x, 0.0, z]) - cog
        g = np.array([e[:3] + np.cross(e[3:], r) for e in np.eye(6)]).T  # (3, 6)
        total += g.T @ np.diag(per_axis) @ g
    return total


def test_linear_matrices_are_those_about_the_curve_tangent_at_the_static_compression():
    model = _machine()
    body = model.bodies[0]
    curve = ForceDeflectionCurve(DEFLECTION, FORCE)
    point = operating_point(model, dict.fromkeys(range(4), curve), dict.fromkeys(range(4), RATIO))
    matrices = linear_matrices(point)

    spline = scipy.interpolate.PchipInterpolator(DEFLECTION, FORCE)
    quarter = body.mass * model.gravity / 4.0
    d = scipy.optimize.brentq(lambda s: spline(s) - quarter, 0.0, DEFLECTION[-1], xtol=1e-15)
    tangent = float(spline.derivative()(d))
    # the other local axes keep their ratio to the load axis (DESIGN §5, nonlinear mounts)
    dynamic = STIFFNESS * tangent * RATIO / STIFFNESS[1]
    cog = np.array([0.0, 0.5, 0.0])

    # Newton stops at 1e-12 relative equilibrium and brentq at 1e-15 m: the tangents agree
    # to about 1e-10 relative (F'' d-error / F'); 1e-8 leaves a margin and still fails a
    # dropped ratio (30 %), a static slope (k_y instead of F') or a missing mount (25 %).
    np.testing.assert_allclose(matrices.stiffness, _summed(dynamic, cog), rtol=1e-8, atol=1e-3)
    np.testing.assert_allclose(matrices.damping, _summed(DAMPING, cog), rtol=1e-12, atol=1e-9)
    mass = np.zeros((6, 6))
    mass[:3, :3] = body.mass * np.eye(3)
    a = np.array([1.2, 0.6, 0.8])
    mass[3:, 3:] = body.mass / 12.0 * np.diag([a[1] ** 2 + a[2] ** 2, a[0] ** 2 + a[2] ** 2,
                                               a[0] ** 2 + a[1] ** 2])  # fmt: skip
    np.testing.assert_allclose(matrices.mass, mass, rtol=1e-12, atol=1e-9)
    # the compression it linearised about is the reference's (1e-9 m of a ~5 mm compression)
    np.testing.assert_allclose(point.static.compression, d, atol=1e-9)
