"""The type search on several processes (``solve --workers``) and its independence of order.

What is proven: ``ranked`` — the ``keep`` smallest (objective, choice) pairs — is the same for
one process, for several, and for any batch size (the order in which subtrees are searched),
and its first entry equals plain enumeration of every design without bounds or symmetry.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mountopt.optimize import design_space, solve
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .small_problems import box_problem

ROOT = Path(__file__).resolve().parents[2]


def _ranked(result):
    return [(value, tuple(int(c) for c in choice)) for value, choice in result.ranked]


def _random_types(rng, count: int) -> dict:
    """``count`` linear types, some of them exact duplicates (objective ties)."""
    types = {}
    for t in range(count):
        if t and rng.random() < 0.3:  # a duplicate under another name: ties in every objective
            k, b, r, p = types[f"t{int(rng.integers(t))}"]
        else:
            f = float(rng.uniform(0.4, 4.0))
            k = [1.0e5 * f * rng.uniform(0.7, 1.3), 2.0e5 * f, 1.2e5 * f * rng.uniform(0.7, 1.3)]
            b = [150.0 * f**0.5, 400.0 * f**0.5, 150.0 * f**0.5]
            r = [300.0 * f * rng.uniform(0.5, 1.5), 2500.0 * f * rng.uniform(0.6, 1.6)]
            p = float(rng.integers(5, 9))  # few distinct prices: cost ties
        types[f"t{t}"] = (k, b, r, p)
    return types


def random_box(seed: int):
    """(problem, objective, rng): a random 4-mount box with 4–6 types (duplicates among them,
    so objectives tie), random centre of gravity (some symmetric: mirror orbits), speed band
    and objective; the generator is returned for the caller's further draws."""
    rng = np.random.default_rng(seed)
    types = _random_types(rng, int(rng.integers(4, 7)))
    objective = ("transmissibility", "cost")[seed % 2]
    symmetric = seed % 3 == 0
    problem = box_problem(
        x0=0.0 if symmetric else float(rng.uniform(-0.2, 0.2)),
        z0=0.0 if symmetric else float(rng.uniform(-0.1, 0.1)),
        speed=(float(rng.uniform(15, 35)), float(rng.uniform(40, 80))),
        ratio=float(rng.uniform(1.2, 1.6)),
        candidates=tuple(types),
        objective=objective,
        types=types,
    )
    return problem, objective, rng


@pytest.mark.parametrize("seed", range(12))
def test_workers_and_batches_give_the_ranked_designs_of_enumeration(seed):
    # Random boxes (random_box). Tolerance: the searches must agree exactly (same floats,
    # same choices); enumeration, which evaluates in other batch shapes, to 1e-12 relative.
    problem, objective, rng = random_box(seed)
    evaluator = LayoutEvaluator(design_space(problem))
    keep = int(rng.integers(1, 6))
    one = search_types(evaluator, objective, keep=keep)
    small_batches = search_types(evaluator, objective, keep=keep, batch=int(rng.integers(2, 9)))
    two = search_types(evaluator, objective, keep=keep, workers=2, batch=5)
    plain = search_types(evaluator, objective, keep=10**6, use_bounds=False, use_symmetry=False)
    assert _ranked(small_batches) == _ranked(one)
    assert _ranked(two) == _ranked(one)
    if plain.best is None:
        assert one.best is None and two.best is None
    else:
        assert one.objective == pytest.approx(plain.objective, rel=1e-12, abs=0.0)
        # the optimum is among the enumeration's designs of that value (mirror images tie)
        best = [c for v, c in _ranked(plain) if v <= plain.objective * (1 + 1e-12)]
        assert _ranked(one)[0][1] in best
    # every design is accounted for: screened, cut or skipped as a mirror image
    assert two.evaluated + two.pruned + two.orbits_skipped == evaluator.space.size


def test_workers_share_the_incumbent_and_cut():
    # Cost objective on the 81-design box: the shared incumbent lets the workers cut by the
    # additive cost bound, as one process does.
    problem = box_problem(objective="cost")
    evaluator = LayoutEvaluator(design_space(problem))
    two = search_types(evaluator, "cost", workers=2, batch=2)
    one = search_types(evaluator, "cost")
    assert _ranked(two) == _ranked(one)
    assert two.pruned > 0


def test_cli_workers_equal_one_worker():
    # The whole command: same status, objective and types with --workers 2 as with 1.
    problem = ROOT / "problems" / "compressor-skid.toml"

    def run(*extra):
        out = subprocess.run(
            [sys.executable, "-m", "mountopt.cli", "solve", str(problem), "--json", "-q", *extra],
            capture_output=True,
            text=True,
            check=True,
        )
        return json.loads(out.stdout)

    one, two = run(), run("--workers", "2")
    assert two["status"] == one["status"] == "optimal"
    assert two["objective"] == one["objective"]
    assert [m["type"] for m in two["mounts"]] == [m["type"] for m in one["mounts"]]


def test_solve_workers_library_call():
    problem = box_problem()
    assert solve(problem, workers=2).objective == solve(problem).objective
