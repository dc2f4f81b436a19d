"""Roll decoupling of the genset: IPOPT over the mount angle against a dense numpy scan.

Both answer "which common tilt angle of the four mounts best focalises the genset's roll with
every suspension mode below the idle window and the load ratings kept" (problems/genset.toml).

- **mountopt**: ``decouple_roll(problem, "focal")`` — IPOPT on the CasADi model from nine
  starts, each answer re-checked with the numpy kernel.
- **baseline**: a competent numpy scan of the angle in 0.05° steps (901 angles): stiffness
  matrices of all angles by one tensor contraction, all eigenvalues by one stacked
  ``numpy.linalg.eigvalsh`` on M^{-1/2} C M^{-1/2}, the coupling vectorised, loads by one
  stacked solve; the best feasible angle.

Run: ``.venv/bin/python benchmarks/bench_roll.py``. Prints times, their ratio and the two angles.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from mountopt import load_problem
from mountopt.analysis import build_study
from mountopt.dynamics.inclination import roll_motion, rotation_about, translational_rows
from mountopt.symbolic.focal import decouple_roll

GENSET = Path(__file__).resolve().parents[1] / "problems" / "genset.toml"


def dense_scan(problem, step_deg: float = 0.05):
    """The numpy baseline (module notes): best feasible common angle and its coupling."""
    study = build_study(problem, angles={m.name: 0.0 for m in problem.mounts})
    model = study.model
    mass = model.mass_matrix()
    angles = np.radians(np.arange(0.0, 45.0 + 1e-9, step_deg))
    weight = sum(b.mass for b in model.bodies) * model.gravity
    mounts = [
        (e, np.asarray(m.tilt.axis)) for e, m in zip(model.mounts, problem.mounts, strict=True)
    ]
    k = np.zeros((len(angles), 6, 6))
    gravity = model.gravity_load()
    g_all = []
    for e, axis in mounts:
        rot = np.array([rotation_about(axis, a) for a in angles])  # (A, 3, 3)
        axes = e.axes @ rot.transpose(0, 2, 1)  # R₀ Rot(a, θ)ᵀ, (A, 3, 3)
        r = e.position - model.bodies[e.first_body].cog
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        g = np.einsum("aij,jk->aik", axes, np.hstack([np.eye(3), -skew]))  # (A, 3, 6)
        k += np.einsum("aji,j,ajk->aik", g, e.stiffness, g)
        g_all.append((g, e.stiffness))
    w = np.linalg.inv(np.linalg.cholesky(mass))
    freqs = np.sqrt(np.abs(np.linalg.eigvalsh(w @ k @ w.T))) / (2 * np.pi)
    delta = np.linalg.solve(k, np.broadcast_to(gravity, (len(angles), 6))[..., None])[..., 0]
    loads = np.stack([-(np.einsum("ai,ai->a", g[:, 1], delta)) * s[1] for g, s in g_all], axis=1)
    psi = roll_motion(model, np.array(problem.analysis.torque_axis))
    rows = translational_rows(model)
    c_psi = k @ psi
    energy = c_psi @ psi
    force = c_psi[:, rows]
    coupling = (force * force).sum(1) / (
        energy * np.trace(k[:, rows][:, :, rows], axis1=1, axis2=2)
    )
    feasible = (
        (freqs.max(axis=1) <= 12.5 / 1.4142) & (loads >= 3000).all(1) & (loads <= 9000).all(1)
    )
    assert abs(loads.sum(1).mean()) > 0.5 * weight  # loads are along tilted axes: < weight
    best = int(np.argmin(np.where(feasible, coupling, np.inf)))
    return angles[best], coupling[best]


def _median_time(fn, runs: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), out


def main() -> None:
    problem = load_problem(GENSET)
    dense_scan(problem)
    decouple_roll(problem, "focal")  # warm-up: CasADi code generation of the first build
    t_scan, (angle_scan, c_scan) = _median_time(lambda: dense_scan(problem), 5)
    t_ipopt, result = _median_time(lambda: decouple_roll(problem, "focal"), 3)
    (angle_ipopt,) = set(round(v, 12) for v in result.angles_rad.values())
    print(
        f"dense numpy scan (901 angles): {t_scan * 1e3:.1f} ms, angle "
        f"{math.degrees(angle_scan):.3f}°, coupling {c_scan:.3g}"
    )
    print(
        f"decouple_roll (IPOPT, 9 starts, kernel re-check): {t_ipopt * 1e3:.1f} ms, angle "
        f"{math.degrees(angle_ipopt):.3f}°, coupling {result.coupling:.3g}"
    )
    print(f"ratio IPOPT / scan: {t_ipopt / t_scan:.1f}")


if __name__ == "__main__":
    main()
