"""Speed of the lathe analysis: modes + 501-point FRF at all mounts.

Baselines, measured in the same process on the same model, each doing the same work (assembly,
undamped modes, displacement and floor force at every mount on every frequency):

1. **competent** (leads): one stacked ``numpy.linalg.solve`` of the dynamic stiffness over
   all frequencies at once, the project's own direct path ``mount_forces(modes=None)``;
2. naive: a Python loop of ``scipy.linalg.solve`` per frequency.

Prints both ratios and the agreement of the three results; see benchmarks/README.md for the
recorded figures. Then the cost and the gain of condensing stiff joints
(:mod:`mountopt.dynamics.condensation`): the undamped modes by the full solver alone against
the full solver plus the condensed iteration of the low modes, on the lathe (10¹² N/m joints)
and on a skid with a 10 g sensor on 10¹² N/m joints, with each one's largest error on the
six suspension modes against the merged-body model (the limit k_J → ∞, from which the
written model differs by about k_M / k_J ≈ 1e-6).
Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_analysis.py``).
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np
import scipy.linalg

import mountopt
from mountopt.analysis import build_study, mount_forces
from mountopt.dynamics import assemble, damped_modes, undamped_modes

ROOT = Path(__file__).resolve().parents[1]


def best_of(func, repeats: int = 30) -> float:
    """Median wall time of ``func`` over ``repeats`` calls, after one warm-up [s]."""
    func()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def measure(name: str) -> None:
    """Time the lathe problem ``name`` and print the figures."""
    study = build_study(mountopt.load_problem(ROOT / "problems" / name))
    model = study.model
    excitation = study.excitations[0]
    omega = 2 * np.pi * study.frequency_hz

    def modal_pipeline():
        m = assemble(dataclasses.replace(model))  # a fresh model: Jacobians not cached
        undamped_modes(m.mass, m.stiffness)
        modes = damped_modes(m.mass, m.damping, m.stiffness, m.hysteretic)
        return mount_forces(model, m, modes, excitation, omega)

    def stacked_direct():
        m = assemble(dataclasses.replace(model))
        undamped_modes(m.mass, m.stiffness)
        return mount_forces(model, m, None, excitation, omega)

    def scipy_loop():
        m = assemble(dataclasses.replace(model))
        undamped_modes(m.mass, m.stiffness)
        load = model.point_load(excitation.body, excitation.point, excitation.force)
        output = np.vstack([model.point_jacobian(e.first_body, e.position) for e in model.mounts])
        return np.array([output @ scipy.linalg.solve(m.dynamic_stiffness(w), load) for w in omega])

    fast = modal_pipeline()
    direct = stacked_direct()
    slow = scipy_loop()
    agree = np.max(np.abs(fast.displacement.reshape(len(omega), -1) - slow)) / np.max(np.abs(slow))
    agree_direct = np.max(np.abs(fast.displacement - direct.displacement)) / np.max(
        np.abs(direct.displacement)
    )
    agree_force = np.max(np.abs(fast.force - direct.force)) / np.max(np.abs(direct.force))
    t_fast = best_of(modal_pipeline)
    t_direct = best_of(stacked_direct, repeats=10)
    t_slow = best_of(scipy_loop, repeats=5)
    t_full = best_of(
        lambda: mountopt.analyze(mountopt.load_problem(ROOT / "problems" / name)), repeats=10
    )
    print(
        f"{name}: n = {model.n_dofs} coordinates, {len(omega)} frequencies, "
        f"{len(model.mounts)} mounts"
    )
    print(f"  modes + FRF (modal sum, eq. 28)       : {1e3 * t_fast:8.3f} ms")
    print(f"  modes + FRF (stacked numpy solve)     : {1e3 * t_direct:8.3f} ms")
    print(f"  modes + FRF (scipy solve loop)        : {1e3 * t_slow:8.3f} ms")
    print(f"  ratio stacked solve / modal (leading) : {t_direct / t_fast:8.1f} x")
    print(f"  ratio scipy loop / modal              : {t_slow / t_fast:8.1f} x")
    print(f"  max rel. difference, modal vs stacked : {agree_direct:8.1e} (displacement)")
    print(f"                                        : {agree_force:8.1e} (floor force)")
    print(f"  max rel. difference, modal vs loop    : {agree:8.1e}")
    print(f"  whole `analyze` incl. loading         : {1e3 * t_full:8.3f} ms")


def _merged_error(model, frequency_hz: np.ndarray, free: int) -> float:
    """Largest relative difference of the six suspension modes from the merged-body model."""
    from mountopt.dynamics import Model, combine_bodies

    merged = Model((combine_bodies("m", list(model.bodies)),), model.mounts, dofs=model.dofs)
    b = assemble(merged)
    reference = undamped_modes(b.mass, b.stiffness).frequency_hz[free:]
    n = len(reference)
    return float(np.max(np.abs(frequency_hz[free : free + n] / reference - 1.0)))


def measure_condensation() -> None:
    """Time and accuracy of the undamped modes with and without the condensed iteration."""
    import sys

    from mountopt.dynamics import free_motions_of, undamped_modes_with_free
    from mountopt.dynamics.condensation import undamped_modes_condensed

    sys.path.insert(0, str(ROOT))
    from tests.dynamics.test_condensation import skid_with_sensor

    cases = [
        ("lathe.toml", build_study(mountopt.load_problem(ROOT / "problems" / "lathe.toml")).model),
        ("skid + 10 g sensor, 1e12 N/m joints", skid_with_sensor(1e12, 1e12)),
    ]
    print("stiff joints condensed (undamped modes only):")
    for label, model in cases:
        m = assemble(model)
        free = free_motions_of(model).vectors

        def full(m=m, free=free):
            return undamped_modes_with_free(m.mass, m.stiffness, free)

        def condensed(model=model, m=m, free=free):
            return undamped_modes_condensed(model, m, free)[0]

        t_full = best_of(full, repeats=20)
        t_condensed = best_of(condensed, repeats=20)
        replaced = undamped_modes_condensed(model, m, free)[1]
        k = free.shape[1]
        print(f"  {label}: n = {model.n_dofs}, {replaced} low modes recomputed")
        print(f"    full solver                      : {1e3 * t_full:8.3f} ms")
        print(f"    full solver + condensed iteration : {1e3 * t_condensed:8.3f} ms")
        e_full = _merged_error(model, full().frequency_hz, k)
        e_condensed = _merged_error(model, condensed().frequency_hz, k)
        print(
            f"    error vs merged-body model       : {e_full:8.1e} (full) "
            f"{e_condensed:8.1e} (condensed)"
        )


def measure_condensation_in_analyze() -> None:
    """The whole ``analyze`` of the lathe with the condensed iteration and with it skipped."""
    import mountopt.dynamics.condensation as condensation

    problem = mountopt.load_problem(ROOT / "problems" / "lathe.toml")
    t_on = best_of(lambda: mountopt.analyze(problem), repeats=7)
    skip = condensation.FLOOR_SKIP
    condensation.FLOOR_SKIP = float("inf")  # the floor test then always skips it
    try:
        t_off = best_of(lambda: mountopt.analyze(problem), repeats=7)
    finally:
        condensation.FLOOR_SKIP = skip
    print(
        f"  analyze(lathe), loaded problem: {1e3 * t_on:8.1f} ms with, {1e3 * t_off:8.1f} ms "
        f"without the condensed iteration: ratio {t_on / t_off:.2f}"
    )


def main() -> None:
    for name in ("lathe.toml", "lathe-3dof.toml"):
        measure(name)
    measure_condensation()
    measure_condensation_in_analyze()


if __name__ == "__main__":
    main()
