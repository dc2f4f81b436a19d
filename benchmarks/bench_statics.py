"""The curve-type static solve of the batched engine on the 2-body genset (issue 13).

Designs/s by CPU time, in one process, on the same random designs of
``instances.genset(6, 10)``: the batch-wide secant loop as it stood (every design iterates
until the worst converges, up to 60 steps), the per-design active set alone, and the
Newton warm start with the secant check (today's module). Both for ``static_state`` alone
and for the engine's whole screen (``BatchEvaluator.screen``, frequencies on).

Run: ``PYTHONPATH=. OPENBLAS_NUM_THREADS=1 python benchmarks/bench_statics.py [designs]``.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager

import numpy as np

from benchmarks import instances
from mountopt.batch import BatchEvaluator, statics
from mountopt.optimize import design_space


def _batch_wide(layout, tables, choice, scale=None):
    """The loop before the active set: one convergence test, a max over the whole batch."""
    factor = statics._scale(choice, scale)
    k = statics.per_mount(tables.k, choice) * factor[..., None]
    index, bases = statics._free_motions(layout, k)
    translational = layout.jacobians[:, :3].reshape(-1, layout.jacobians.shape[-1])
    for _ in range(statics._SECANT_ITERATIONS):
        _, compression = statics._solve(layout, k, index, bases, translational)
        updated = statics._secant_update(tables, choice, factor, compression, k)
        change, k = statics._relative_change(updated, k).max(), updated
        if change < statics._SECANT_RTOL:
            break
    return compression


@contextmanager
def _newton(iterations: int):
    saved = statics._NEWTON_ITERATIONS
    statics._NEWTON_ITERATIONS = iterations
    try:
        yield
    finally:
        statics._NEWTON_ITERATIONS = saved


def _rate(function, count: int) -> float:
    start = time.process_time()
    function()
    return count / (time.process_time() - start)


def main() -> None:
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    evaluator = BatchEvaluator(design_space(instances.load(instances.genset(6, 10))))
    rng = np.random.default_rng(0)
    groups = np.stack([rng.integers(0, n, count) for n in evaluator.space.group_sizes], axis=1)
    choice = evaluator.space.mount_indices(groups)
    layout, tables = evaluator.layout, evaluator.candidates
    rates = {}
    rates["static, batch-wide secant"] = _rate(lambda: _batch_wide(layout, tables, choice), count)
    with _newton(0):
        rates["static, active-set secant"] = _rate(
            lambda: statics.static_state(layout, tables, choice), count
        )
    rates["static, Newton + secant check"] = _rate(
        lambda: statics.static_state(layout, tables, choice), count
    )
    screen = _rate(lambda: evaluator.screen(groups), count)
    rates["screen, Newton + secant check"] = screen
    # The screen before = the screen now with its static solve swapped for the old one's
    # cost: 1/rate_before = 1/screen + 1/static_old − 1/static_new (same designs, same run).
    before = 1.0 / (
        1.0 / screen
        + 1.0 / rates["static, batch-wide secant"]
        - 1.0 / rates["static, Newton + secant check"]
    )
    rates["screen, batch-wide secant"] = before
    for name, rate in rates.items():
        print(f"{name:32s} {rate:10.0f} designs/s (CPU)")
    new, old = rates["static, Newton + secant check"], rates["static, batch-wide secant"]
    print(f"static: {new / old:.1f}x; screen: {screen / before:.1f}x")


if __name__ == "__main__":
    main()
