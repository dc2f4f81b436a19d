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
3. **Response optima.** The same sub-box check for ``bench_solve.py``'s ``heavy`` (T) and
   ``heavy-floor`` (floor force) instances, whose optima rest on the node bounds of
   :mod:`mountopt.optimize.nodebound` and :mod:`mountopt.optimize.centrebound`: every box
   holding the optimal design has exactly the optimum as its minimum (to 1e-12), and no box
   without it goes lower.

Run: ``.venv/bin/python benchmarks/bench_solve_extrapolation.py [--slices N] [--boxes N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

try:  # run as a script from the repository root or as a module
    import instances
    from bench_solve import heavy, heavy_floor, problem
except ImportError:  # pragma: no cover
    from benchmarks import instances
    from benchmarks.bench_solve import heavy, heavy_floor, problem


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


def box_designs(subsets: list[np.ndarray]) -> np.ndarray:
    """Every design of the product of the per-mount type subsets, (D, mounts)."""
    grids = np.meshgrid(*subsets, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def random_box(optimal: np.ndarray, n_types: int, rng) -> tuple[bool, list[np.ndarray]]:
    """A random sub-box of 3 types per mount: with probability ½ it holds the ``optimal``
    design (its type and 2 others per mount), else one random mount gets 3 other types."""
    contains = bool(rng.integers(2))
    excluded = -1 if contains else int(rng.integers(len(optimal)))
    subsets = []
    for mount, opt_type in enumerate(optimal):
        others = rng.choice([t for t in range(n_types) if t != opt_type], 3, replace=False)
        chosen = others if mount == excluded else np.r_[opt_type, others[:2]]
        subsets.append(np.sort(chosen))
    return contains, subsets


def enumerate_box(evaluator, subsets: list[np.ndarray]) -> float:
    """Lowest feasible cost over the product of the per-mount type subsets."""
    choice = box_designs(subsets)
    prices = np.array([[c.price for c in m.candidates] for m in evaluator.space.mounts])
    ok = evaluator.screen(choice).feasible
    if not ok.any():
        return np.inf
    return float(prices[np.arange(choice.shape[1]), choice[ok]].sum(axis=1).min())


def heavier(mass: float):
    """`bench_solve.problem(8)` with the machine's mass (and inertia) scaled to ``mass`` [kg]."""
    base = problem(8)
    data = base.to_dict()
    body = data["bodies"][0]
    factor = mass / body["mass"]
    body["mass"] = mass
    body["inertia"] = [[factor * v for v in row] for row in body["inertia"]]
    return load_problem_dict(data, catalog=base.catalog)


def check_rates(evaluator, slices: int, rounds: int, size: int, rng) -> None:
    """Designs/s of the corner bench_solve samples and of random slices, best of ``rounds``
    interleaved rounds (the machine's load changes by the minute; interleaving shares it)."""
    total = evaluator.space.size
    starts = [0] + [int(rng.integers(1, total // size)) * size for _ in range(slices)]
    seconds = np.full(len(starts), np.inf)
    for _ in range(rounds):
        for i, first in enumerate(starts):
            seconds[i] = min(seconds[i], enumerate_range(evaluator, first, size)[1])
    rates = size / seconds
    sizes = evaluator.space.group_sizes
    for first, rate in zip(starts, rates, strict=True):
        where = np.unravel_index(first, sizes)[:3]
        print(f"  slice at index {first:>10,} (M0..M2 = {list(map(int, where))}): {rate:,.0f}/s")
    print(
        f"  slices / corner rate {rates[1:].min() / rates[0]:.2f}–{rates[1:].max() / rates[0]:.2f};"
        f" 10⁸ enumeration {total / rates[0]:.0f} s at the corner's rate, "
        f"{total / rates[1:].mean():.0f} s at the slices' mean rate"
    )


def check_optimum(evaluator, boxes: int, rng) -> None:
    """Random 3⁸ sub-boxes enumerated in full against the search's optimum."""
    result = search_types(evaluator, "cost")
    optimum, optimal = result.objective, np.asarray(result.best)
    print(
        f"  search: optimum {optimum:.2f}, design {optimal.tolist()}, {result.evaluated:,} "
        f"evaluated, {result.seconds:.1f} s"
    )
    n_types = evaluator.space.group_sizes[0]
    inside = outside = 0
    gaps = []
    for _ in range(boxes):
        contains, subsets = random_box(optimal, n_types, rng)
        best = enumerate_box(evaluator, subsets)
        if contains:
            inside += 1
            assert best == optimum, (subsets, best)
        else:
            outside += 1
            assert best >= optimum, (subsets, best)
            gaps.append(best - optimum)
    finite = [g for g in gaps if np.isfinite(g)]
    print(
        f"  {inside} sub-boxes containing the optimal design: minimum {optimum:.2f} in each; "
        f"{outside} with one mount kept off its optimal type: none cheaper "
        f"(closest +{min(finite, default=np.inf):.2f}, {len(gaps) - len(finite)} infeasible)"
    )


def box_response_min(evaluator, subsets: list[np.ndarray], objective: str) -> float:
    """Lowest feasible T (or floor force [N]) over the product of the per-mount subsets."""
    choice = box_designs(subsets)
    ok = evaluator.screen(choice).feasible
    if not ok.any():
        return np.inf
    if objective == "transmissibility":
        return float(evaluator.transmissibility(choice[ok]).min())
    return float(evaluator.floor_force(choice[ok]).min())


def check_response_optimum(instance, objective: str, boxes: int, rng) -> None:
    """Random 3⁸ sub-boxes of a response instance enumerated against the search's optimum."""
    evaluator = LayoutEvaluator(design_space(instances.load(instance())))
    started = time.process_time()
    result = search_types(evaluator, objective)
    optimum, optimal = result.objective, np.asarray(result.best)
    print(
        f"  search: optimum {optimum!r}, design {optimal.tolist()}, "
        f"{time.process_time() - started:.1f} s CPU"
    )
    n_types = evaluator.space.group_sizes[0]
    inside, gaps = 0, []
    for _ in range(boxes):
        contains, subsets = random_box(optimal, n_types, rng)
        best = box_response_min(evaluator, subsets, objective)
        if contains:  # the same design's value by the same engine: equal to rounding
            inside += 1
            assert abs(best - optimum) <= 1e-12 * optimum, (subsets, best, optimum)
        else:
            assert best >= optimum * (1 - 1e-12), (subsets, best, optimum)
            gaps.append(best / optimum - 1)
    finite = [g for g in gaps if np.isfinite(g)]
    print(
        f"  {inside} sub-boxes containing the optimal design: minimum = optimum in each; "
        f"{len(gaps)} with one mount kept off its optimal type: none lower "
        f"(closest +{100 * min(finite, default=np.inf):.2f} %, {len(gaps) - len(finite)} "
        "infeasible)"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slices", type=int, default=4, help="random slices to time")
    parser.add_argument("--size", type=int, default=2 * 10**5, help="designs per slice")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    parser.add_argument("--boxes", type=int, default=40, help="random 3⁸ sub-boxes")
    parser.add_argument(
        "--response-boxes", type=int, default=100, help="random 3⁸ sub-boxes of heavy(-floor)"
    )
    args = parser.parse_args(argv)
    rng = np.random.default_rng(2026)
    evaluator = LayoutEvaluator(design_space(problem(8)))
    print("1. enumeration rate, bench_solve's 8-mount problem (1800 kg):")
    check_rates(evaluator, args.slices, args.rounds, args.size, rng)
    print("2. optimum, bench_solve's problem (1800 kg):")
    check_optimum(evaluator, args.boxes, rng)
    print("2b. optimum, the same machine at 3000 kg (the cheapest design is overloaded):")
    check_optimum(LayoutEvaluator(design_space(heavier(3000.0))), args.boxes, rng)
    print("3. optimum of bench_solve's heavy (T) and heavy-floor (floor force), 10⁸ designs:")
    check_response_optimum(heavy, "transmissibility", args.response_boxes, rng)
    check_response_optimum(heavy_floor, "floor_force", args.response_boxes, rng)


if __name__ == "__main__":
    main()
