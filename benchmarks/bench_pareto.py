"""``mountopt.pareto_front`` (ties within 1e-9) against a vectorised brute-force filter.

Tables of N random designs with k objectives, half of the values tied to round-off with
another row (as the mirror images of a symmetric machine are). Every figure is measured in
this run:

1. **brute force**: the definition, row against all rows, numpy-vectorised over the rows
   (one N-vector comparison per row; O(N²·k));
2. **nondominated**: :func:`mountopt.sweep.pareto.nondominated` (archive of uncovered rows in
   lexicographic blocks, then dominance within the archive);
3. **streamed**: :class:`mountopt.sweep.pareto.ParetoFront` fed chunks of 10 000 rows, as a
   sweep does (memory: the archive, not the table).

Both must give the same rows. Run: ``.venv/bin/python benchmarks/bench_pareto.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mountopt.sweep.pareto import RTOL, ParetoFront, nondominated  # noqa: E402


def brute_force(values: np.ndarray) -> np.ndarray:
    keep = np.ones(len(values), dtype=bool)
    for i, a in enumerate(values):
        tied = np.abs(values - a) <= RTOL * np.maximum(np.abs(values), np.abs(a))
        no_worse = np.all((values <= a) | tied, axis=1)
        better = np.any((values < a) & ~tied, axis=1)
        keep[i] = not np.any(no_worse & better)
    return keep


def table(n: int, k: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    values = rng.random((n, k))
    twins = rng.random(n) < 0.5
    partner = rng.integers(0, n, n)
    values[twins] = values[partner[twins]] * (1 + rng.uniform(-2, 2, (twins.sum(), k)) * RTOL)
    return values


def timed(f, *args):
    start = time.perf_counter()
    out = f(*args)
    return out, time.perf_counter() - start


def streamed(values: np.ndarray) -> np.ndarray:
    import pandas as pd

    frame = pd.DataFrame(values, columns=[f"o{i}" for i in range(values.shape[1])])
    frame["design"] = np.arange(len(frame))
    frame["feasible"] = True
    acc = ParetoFront(list(frame.columns[: values.shape[1]]))
    for start in range(0, len(frame), 10_000):
        acc.add(frame.iloc[start : start + 10_000])
    mask = np.zeros(len(frame), dtype=bool)
    mask[acc.front["design"].to_numpy()] = True
    return mask


def main() -> None:
    print("| N | k | front | brute force | nondominated | ratio | streamed | same rows |")
    print("|---|---|---|---|---|---|---|---|")
    for n, k in ((2_000, 2), (10_000, 2), (10_000, 3)):
        values = table(n, k, seed=n + k)
        expected, t_brute = timed(brute_force, values)
        got, t_fast = timed(nondominated, values)
        chunked, t_stream = timed(streamed, values)
        same = bool(np.array_equal(got, expected) and np.array_equal(chunked, expected))
        print(
            f"| {n:,} | {k} | {int(expected.sum())} | {t_brute:.3f} s | {t_fast:.4f} s | "
            f"{t_brute / t_fast:.0f}× | {t_stream:.3f} s | {same} |"
        )


if __name__ == "__main__":
    main()
