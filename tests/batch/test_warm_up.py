"""The install's warm-up leaves every kernel compiled: a first sweep then compiles nothing.

``make`` runs :func:`mountopt.batch.compiled.warm_up` after installing. Numba compiles one
version of a kernel per argument type (read-only arrays being another type) and caches it on
disk; the warm-up is honest only if the engine's real calls then hit that cache. Proved with
two fresh processes sharing an empty ``NUMBA_CACHE_DIR``: the first runs the warm-up alone;
the second runs a sweep whose objective is ``floor_force`` (the compiled T kernel and the
running vectors, with a design point, a rotating unbalance's complex load and lossy types)
and a yield screen (the inertia kernel), and reports no cache miss on any kernel.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mountopt.batch import compiled

pytestmark = pytest.mark.skipif(not compiled.available, reason="numba is not installed")

ROOT = Path(__file__).resolve().parents[2]

WARM = "from mountopt.batch.compiled import warm_up; warm_up()"

FIRST_USE = """
import json
import numpy as np
from mountopt.batch import BatchEvaluator, compiled, inertia
from mountopt.optimize import design_space
from mountopt.sweep import run_sweep
from tests.batch.cases import box, random_designs
from tests.excitations.test_engine_running import running_box

for problem in (box("loss", objective="floor_force"), running_box("loss")):
    run_sweep(problem, limit=40, load=False)
problem = box("linear")
BatchEvaluator(design_space(problem)).feasible_share(random_designs(problem, 1)[0], 0.1, 20)
out = {}
for name, dispatcher in (
    ("responses", compiled._compiled),
    ("inertia", inertia._compiled),
):
    stats = dispatcher.stats
    out[name] = [sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]
print(json.dumps(out))
"""


def _run(code: str, cache: Path) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_after_the_warm_up_a_first_sweep_loads_every_kernel_and_compiles_none(tmp_path):
    _run(WARM, tmp_path)
    counts = json.loads(_run(FIRST_USE, tmp_path).strip().splitlines()[-1])
    for hits, misses in counts.values():
        assert misses == 0 and hits >= 1, counts
