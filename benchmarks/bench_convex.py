"""Speed of the convex window bound (cvxpy + Clarabel): first check and DPP re-solves.

Moved here from tests/optimize/test_convex.py (the suite asserts no timing). What is timed, on
the asymmetric box (6 coordinates) and the lathe (condensed onto the pedestal): one
``WindowBound`` build + first check (problem build, DPP compile, Clarabel), then 30 re-solves
on random partial assignments (complete ones skip the SDP). The baseline in the same process
is the first check itself: the ratio first / re-solve is what DPP buys.

Run: ``.venv/bin/python benchmarks/bench_convex.py``.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

import mountopt
from mountopt.analysis import build_study
from mountopt.dynamics import ElasticElement, Model, box_body
from mountopt.optimize.convex import WindowBound

ROOT = Path(__file__).resolve().parents[1]
TWO_PI = 2.0 * np.pi
UNORDERED = np.array([[1.0e5, 6.0e5, 1.0e5], [3.0e5, 2.0e5, 3.0e5], [2.0e5, 4.0e5, 2.0e5]])


def box_model() -> Model:
    """The asymmetric box of tests/optimize/test_convex.py."""
    body = box_body("box", (1.2, 0.6, 0.8), (0.05, 0.5, -0.03), 2000.0)
    points = [(0.5, 0.0, 0.3), (0.55, 0.0, -0.3), (-0.5, 0.0, 0.32), (-0.45, 0.0, -0.3)]
    mounts = [
        ElasticElement(f"M{i + 1}", 0, None, p, stiffness=(2e5, 5e5, 3e5))
        for i, p in enumerate(points)
    ]
    return Model((body,), tuple(mounts))


def measure(name: str, model: Model, mounts: list[int], candidates) -> None:
    omega = TWO_PI * 7.0
    start = time.perf_counter()
    bound = WindowBound(model, mounts, candidates, omega)
    first = bound.check()
    first_s = time.perf_counter() - start
    rng = np.random.default_rng(0)
    times = []
    for _ in range(30):
        fixed = {
            int(p): int(rng.integers(0, len(candidates[p])))
            for p in rng.choice(4, size=int(rng.integers(0, 4)), replace=False)
        }
        start = time.perf_counter()
        bound.check(fixed)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    print(
        f"{name}: first check {first_s * 1e3:.1f} ms (solver call {first.solve_time_s * 1e3:.1f}"
        f" ms), DPP re-solve median {median * 1e3:.2f} ms, ratio first / re-solve "
        f"{first_s / median:.1f}x"
    )


def main() -> None:
    box = box_model()
    measure("box (6 coordinates)", box, [0, 1, 2, 3], [UNORDERED] * 4)
    lathe = build_study(mountopt.load_problem(ROOT / "problems" / "lathe.toml")).model
    mounts = [i for i, e in enumerate(lathe.elements) if e.is_mount]
    candidates = [
        np.array([lathe.elements[s].stiffness / 3.0, lathe.elements[s].stiffness]) for s in mounts
    ]
    measure("lathe (condensed onto the pedestal)", lathe, mounts, candidates)


if __name__ == "__main__":
    main()
