"""Exact type search against exhaustive vectorised enumeration, on 10⁴, 10⁶ and 10⁸ designs.

A single-body machine (1800 kg) on 4, 6 or 8 mounts, each choosing among 10 catalogue types
(stiffness graded by a factor 1.25, load ratings and prices growing with stiffness). Both
methods use the same batched numpy evaluator; the search adds Loewner frequency bounds, the
additive cost bound and mirror symmetry. Enumeration's time is measured on the full space up to
10⁶ designs; at 10⁸ its rate is measured on 2·10⁶ designs and multiplied out (a full run would
take hours); the optimum there is the search's, certified by its exhaustiveness over the cut
tree. Run: ``.venv/bin/python benchmarks/bench_solve.py``.

``--cli [instances]``: issue 13's targets, the command line timed in fresh processes in one
run: ``mountopt solve --workers 1``, ``--workers 2`` and ``mountopt sweep --responses
feasible`` on the same space (instances of ``benchmarks/instances.py``: ``free`` = 6 × 10
where isolation never binds, ``big`` = 8 × 10 = 10⁸, ``heavy`` = the same at 3000 kg (a
non-trivial optimum, fewer cuts), ``genset`` = the 2-body kind 6 × 10).
A sweep of more than ``--sweep-limit`` designs is timed on its first designs (``--limit``)
and extrapolated linearly (its cost per design does not depend on the design); a solve
longer than ``--solve-limit`` seconds is stopped by ``--time-limit`` and reported as such.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator


def problem(n_mounts: int, n_types: int = 10, objective: str = "cost"):
    types = []
    for t in range(n_types):
        f = 1.25**t
        types.append(
            {
                "name": f"T{t}",
                "stiffness": [1.2e5 * f, 3.0e5 * f, 1.6e5 * f],
                "damping": [300.0 * f**0.5, 900.0 * f**0.5, 300.0 * f**0.5],
                "load_range": [600.0 * f, 4000.0 * f],
                "price": 20.0 + 6.0 * t,
                "source": "benchmark",
            }
        )
    catalog = Catalog.from_data([("bench.toml", {"family": "B", "types": types})])
    xs = np.linspace(-0.9, 0.9, n_mounts // 2)
    mounts = [
        {"name": f"M{i}", "body": "m", "at": [x, 0.0, z], "types": [t["name"] for t in types]}
        for i, (x, z) in enumerate(itertools.product(xs, (-0.45, 0.45)))
    ]
    mass = 1800.0
    data = {
        "name": f"bench {n_mounts}",
        "bodies": [
            {
                "name": "m",
                "mass": mass,
                "cog": [0.13, 0.5, 0.0],
                "inertia": [[mass * 0.12, 0, 0], [0, mass * 0.3, 0], [0, 0, mass * 0.25]],
            }
        ],
        "mounts": mounts,
        "analysis": {"points": 11},
        "excitations": [
            {
                "name": "f",
                "body": "m",
                "at": [0.4, 1.0, 0.0],
                "direction": [0.0, 1.0, 0.0],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": [22.0, 60.0]},
        "design": {"objective": objective, "isolation_ratio": 2.0},
    }
    return load_problem_dict(data, catalog=catalog)


def enumerate_all(evaluator: LayoutEvaluator, limit: int | None = None, chunk: int = 20000):
    """Plain vectorised enumeration: screen every design, cost of the feasible ones."""
    space = evaluator.space
    sizes = space.group_sizes
    total = int(np.prod(sizes)) if limit is None else limit
    prices = np.array([[c.price for c in m.candidates] for m in space.mounts])
    best = np.inf
    start = time.perf_counter()
    for first in range(0, total, chunk):
        idx = np.arange(first, min(first + chunk, total))
        choice = np.stack(np.unravel_index(idx, sizes), axis=1)
        ok = evaluator.screen(choice).feasible
        if ok.any():
            cost = prices[np.arange(len(sizes)), choice[ok]].sum(axis=1)
            best = min(best, float(cost.min()))
    return best, time.perf_counter() - start


def main() -> None:
    print(
        f"{'designs':>10} {'search [s]':>11} {'evaluated':>10} {'cut':>12} "
        f"{'enumeration [s]':>16} {'ratio':>7}  optimum (search / enumeration)"
    )
    for n_mounts in (4, 6, 8):
        prob = problem(n_mounts)
        evaluator = LayoutEvaluator(design_space(prob))
        total = evaluator.space.size
        result = search_types(evaluator, "cost")
        if total <= 10**6:
            best, t_enum = enumerate_all(evaluator)
            label = f"{result.objective:.2f} / {best:.2f}"
            measured = ""
        else:
            sample = 2 * 10**6
            _, t_sample = enumerate_all(evaluator, limit=sample)
            t_enum = t_sample * total / sample
            label = f"{result.objective:.2f} / (not run)"
            measured = f" (rate measured on {sample:.0e})"
        print(
            f"{total:>10.0e} {result.seconds:>11.3f} {result.evaluated:>10} "
            f"{result.pruned:>12} {t_enum:>16.2f} {t_enum / result.seconds:>7.1f}  "
            f"{label}{measured}"
        )


MOUNTOPT = str(Path(sys.executable).with_name("mountopt"))


#: CPU seconds (user + system) of the last :func:`_timed` run's process and its children.
LAST_CPU = [0.0]


def _timed(args: list[str]) -> tuple[float, dict | None]:
    """Wall time of one CLI run in a fresh process, and its JSON (None if not JSON); its CPU
    time (user + system, with its worker processes) goes to ``LAST_CPU``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    clock = time.perf_counter()
    done = subprocess.run([MOUNTOPT, *args], capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - clock
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    LAST_CPU[0] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    try:
        return seconds, json.loads(done.stdout)
    except json.JSONDecodeError:
        return seconds, None


def heavy() -> tuple[dict, list[dict]]:
    """The 8 × 10 = 10⁸ single body at 3000 kg: its optimum is not the cheapest corner of the
    space, and far fewer nodes are cut than at 1800 kg (issue 13's stop-21 note)."""
    sys.path.insert(0, str(Path(__file__).parent))
    import instances

    data, types = instances.single_body(8, 10)
    mass = 3000.0
    data["name"] += " (3000 kg)"
    data["bodies"][0]["mass"] = mass
    data["bodies"][0]["inertia"] = [[mass * 0.12, 0, 0], [0, mass * 0.3, 0], [0, 0, mass * 0.25]]
    return data, types


def heavy_floor() -> tuple[dict, list[dict]]:
    """:func:`heavy` with the ``floor_force`` objective (the centre bound's floor form)."""
    data, types = heavy()
    data["design"]["objective"] = "floor_force"
    return data, types


def cli_targets(names: list[str], sweep_limit: int, solve_limit: float) -> None:
    """Time solve (1 and 2 workers) against the screened sweep on each instance."""
    sys.path.insert(0, str(Path(__file__).parent))
    import instances

    builders = {
        "free": lambda: instances.single_body(6, 10, isolation_binds=False),
        "big": lambda: instances.single_body(8, 10),
        "heavy": heavy,
        "genset": lambda: instances.genset(6, 10),
        # the floor_force objective (the node bound on the floor force): isolation never
        # binds, 10⁶ designs; and the 10⁸ single body
        "free-floor": lambda: instances.single_body(
            6, 10, isolation_binds=False, objective="floor_force"
        ),
        "big-floor": lambda: instances.single_body(8, 10, objective="floor_force"),
        "heavy-floor": heavy_floor,
    }
    folder = Path(tempfile.mkdtemp())
    for name in names:
        path = instances.write_files(folder, builders[name](), name)
        rows = {}
        for workers in (1, 2):
            seconds, out = _timed(
                [
                    *("solve", str(path), "--json", "-q", "--workers", str(workers)),
                    *("--time-limit", str(solve_limit)),
                ]
            )
            rows[f"solve --workers {workers}"] = (seconds, out, LAST_CPU[0])
        table = folder / f"{name}.parquet"
        seconds, out = _timed(
            [
                *("sweep", str(path), "-o", str(table), "--responses", "feasible", "--json"),
                *("-q", "--limit", str(sweep_limit), "--yes"),
            ]
        )
        sweep_cpu = LAST_CPU[0]
        size = rows["solve --workers 1"][1]["search"]["designs"]
        swept = min(size, sweep_limit)
        sweep_seconds = seconds * size / swept
        best = None
        if out is not None and out.get("best"):
            best = out["best"][0].get("objective")
        print(f"== {name}: {size:.3g} designs (load average {os.getloadavg()[0]:.2f})")
        print(
            f"  sweep --responses feasible: {seconds:.1f} s wall, {sweep_cpu:.1f} s CPU on "
            f"{swept} designs"
            + (f", extrapolated {sweep_seconds:.0f} s" if swept < size else "")
            + f"; best {best}"
        )
        for label, (t, res, cpu) in rows.items():
            s = res["search"] if res else {}
            print(
                f"  {label}: {t:.1f} s wall, {cpu:.1f} s CPU, status {res and res['status']}, "
                "objective "
                f"{res and res['objective']}, evaluated {s.get('evaluated')}, cut "
                f"{s.get('pruned')}, speed-subset cut {s.get('response_cut')}; "
                f"sweep / solve {sweep_seconds / t:.2f}"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--cli",
        nargs="*",
        help="instances: free, big, heavy, genset, free-floor, big-floor, heavy-floor",
    )
    parser.add_argument("--sweep-limit", type=int, default=10**6)
    parser.add_argument("--solve-limit", type=float, default=1800.0)
    options = parser.parse_args()
    if options.cli is None:
        main()
    else:
        cli_targets(
            options.cli or ["free", "big", "genset"], options.sweep_limit, options.solve_limit
        )
