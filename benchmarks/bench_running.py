"""Batched responses over speed (every excitation kind) against per-design analysis.

Run: ``.venv/bin/python benchmarks/bench_running.py``. Problem: the 600 kg box of the tests
on four mounts with three lossy candidate types each (81 designs), a constant force, a rotating
unbalance, a tabled torque at order 3 and a tabled force at order 0.5 over two operating
ranges (7 running cases × 101 speeds). Timed (median of 3, same process):

- **engine**: ``BatchEvaluator.running_responses`` on all 81 designs at once (stacked direct
  solves over designs and speeds, complex unit loads);
- **per-design baseline**: ``analyze_study`` of each design's own study, which computes the
  same T and floor force (plus everything else ``analyze`` reports) one design at a time.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mountopt.analysis import analyze_study, build_study  # noqa: E402
from mountopt.batch import BatchEvaluator  # noqa: E402
from mountopt.optimize import design_space  # noqa: E402
from tests.excitations.test_engine_running import running_box  # noqa: E402


def median_time(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    problem = running_box("loss")
    space = design_space(problem)
    designs = (
        np.array(np.meshgrid(*[range(n) for n in space.group_sizes]))
        .reshape(len(space.group_sizes), -1)
        .T
    )
    evaluator = BatchEvaluator(space)
    engine = median_time(lambda: evaluator.running_responses(designs))
    running = evaluator.running_responses(designs)

    def per_design():
        return [
            analyze_study(build_study(problem, types=space.types_of(g))).floor_force_n
            for g in designs
        ]

    baseline = median_time(per_design, repeats=1)
    reference = np.array(per_design())
    diff = float(np.max(np.abs(running.floor_force - reference) / reference))
    print(
        f"{len(designs)} designs: engine {engine * 1e3:.0f} ms, per-design analyze "
        f"{baseline * 1e3:.0f} ms, ratio {baseline / engine:.1f}x, max rel. diff {diff:.1e}"
    )


if __name__ == "__main__":
    main()
