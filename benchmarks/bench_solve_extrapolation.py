"""Cross-check of `bench_solve.py`'s 10⁸-design figures: the extrapolated enumeration time and
the optimum that no enumeration confirms.

`bench_solve.py` times the enumeration of the 8-mount, 10-type space (10⁸ designs) on its first
2·10⁶ designs and multiplies out; those designs are a corner of the space (M0 and M1 on the two
softest types). Two checks, on the same problem and the same batched evaluator:

1. **Rate.** Enumerate whole slices of 10⁶ designs elsewhere in the space (M0 and M1 fixed to
   random types, the other six mounts over all types: a contiguous index range) and compare
   their designs/s with the corner's. If the rate depends on where the designs lie (the cost
   of the feasible ones is summed, the screen is the same), the extrapolation is off by the
   spread.
2. **Optimum.** Random sub-boxes (each mount restricted to 3 of its 10 types; 3⁸ = 6 561
   designs) enumerated in full: a box that contains the search's optimal design must have
   exactly the search's optimum as its minimum, a box that does not must have no design
   cheaper than it. This checks the bounds and symmetry cuts the search used to certify
   160.00 without evaluating 99.996 % of the space, on boxes it never looked at as such.

Run: ``.venv/bin/python benchmarks/bench_solve_extrapolation.py [--slices N] [--boxes N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

try:  # run as a script from the repository root or as a module
    from bench_solve import enumerate_all, problem
except ImportError:  # pragma: no cover
    from benchmarks.bench_solve import enumerate_all, problem


def enumerate_range(evaluator, first: int, count: int, chunk: int = 20000) -> tuple[float, float]:
    """(lowest feasible cost, seconds) over the flat design indices [first, first + count)."""
    sizes = evaluator.space.group_sizes
    prices = np.array([[c.price for c in m.candidates] for m in evaluator.space.mounts])
    best = np.inf
    start = time.perf_counter()
    for lo in range(first, first + count, chunk):
        idx = np.arange(lo, min(lo + chunk, first + count))
        choice = np.stack(np.unravel_index(idx, sizes), axis=1)
        ok = evaluator.screen(choice).feasible
        if ok.any():
            cost = prices[np.arange(len(sizes)), choice[ok]].sum(axis=1)
            best = min(best, float(cost.min()))
    return best, time.perf_counter() - start


def enumerate_box(evaluator, subsets: list[np.ndarray]) -> float:
    """Lowest feasible cost over the product of the per-mount type subsets."""
    grids = np.meshgrid(*subsets, indexing="ij")
    choice = np.stack([g.ravel() for g in grids], axis=1)
    prices = np.array([[c.price for c in m.candidates] for m in evaluator.space.mounts])
    ok = evaluator.screen(choice).feasible
    if not ok.any():
        return np.inf
    return float(prices[np.arange(choice.shape[1]), choice[ok]].sum(axis=1).min())


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slices", type=int, default=4, help="10⁶-design slices to time")
    parser.add_argument("--boxes", type=int, default=40, help="random 3⁸ sub-boxes")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(2026)
    prob = problem(8)
    evaluator = LayoutEvaluator(design_space(prob))
    total = evaluator.space.size
    result = search_types(evaluator, "cost")
    optimum = result.objective
    optimal = np.asarray(result.best)
    print(f"search: optimum {optimum:.2f}, design {optimal.tolist()}, {result.seconds:.3f} s")

    sample = 2 * 10**6
    _, t_corner = enumerate_all(evaluator, limit=sample)
    corner_rate = sample / t_corner
    print(f"corner (bench_solve's sample, first {sample:.0e}): {corner_rate:,.0f} designs/s")
    rates = []
    for _ in range(args.slices):
        a, b = rng.integers(0, 10, size=2)
        first = int(a * 10**7 + b * 10**6)
        best, seconds = enumerate_range(evaluator, first, 10**6)
        rates.append(10**6 / seconds)
        print(f"slice M0=T{a}, M1=T{b}: {rates[-1]:,.0f} designs/s, lowest cost {best:.2f}")
    rates = np.array(rates)
    print(
        f"slices / corner rate: {rates.min() / corner_rate:.2f}–{rates.max() / corner_rate:.2f}; "
        f"extrapolated 10⁸ time {total / corner_rate:.0f} s (corner) vs "
        f"{total / rates.mean():.0f} s (slices' mean rate)"
    )

    inside = outside = 0
    for _ in range(args.boxes):
        contains = bool(rng.integers(2))
        subsets = []
        for opt_type in optimal:
            others = rng.choice([t for t in range(10) if t != opt_type], size=3, replace=False)
            subsets.append(np.sort(np.r_[opt_type, others[:2]] if contains else others))
        best = enumerate_box(evaluator, subsets)
        if contains:
            inside += 1
            assert best == optimum, (subsets, best)
        else:
            outside += 1
            assert best >= optimum, (subsets, best)
    print(
        f"sub-boxes: {inside} containing the optimal design (minimum = {optimum:.2f} in each), "
        f"{outside} not containing it (none cheaper)"
    )


if __name__ == "__main__":
    main()
