"""The compiled kernels are cached on disk: the install's warm-up compiles them once, and every
later process loads them instead of compiling.

``make`` runs :func:`mountopt.batch.compiled.warm_up` after installing. Numba compiles one
version of a kernel per argument type (read-only arrays being another type) and caches it on
disk; the warm-up is honest only if the engine's real calls then hit that cache. Proved with
two fresh processes sharing an empty ``NUMBA_CACHE_DIR`` (so no cache left by earlier runs is
read):

- the first runs the warm-up alone and compiles the response kernel and the inertia kernel
  (cache misses: they were compiled and written);
- the second runs a sweep whose objective is ``floor_force`` (the compiled T kernel and the
  running vectors, with a design point, a rotating unbalance's complex load and lossy types),
  a direct call of the norms without a design point, and a yield screen (the inertia
  kernel), and reports cache hits and no cache miss on any kernel: it loaded every kernel
  and compiled none.

Both claims share the one compiling process (the costly part: each fresh compile takes
20–40 s under load). Where numba finds no writable place for its cache it refuses
``cache=True`` with a RuntimeError; :func:`mountopt.batch.compiled.jit` then compiles in
memory, and the function still runs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mountopt.batch import compiled

pytestmark = pytest.mark.skipif(not compiled.available, reason="numba is not installed")

ROOT = Path(__file__).resolve().parents[2]

STATS = """
import json
from mountopt.batch import compiled, inertia
out = {}
for name, dispatcher in (("responses", compiled._compiled), ("inertia", inertia._compiled)):
    stats = dispatcher.stats
    out[name] = [sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]
print(json.dumps(out))
"""

WARM = "from mountopt.batch.compiled import warm_up; warm_up()\n" + STATS

FIRST_USE = (
    """
import numpy as np
from mountopt.batch import BatchEvaluator, compiled
from mountopt.optimize import design_space
from mountopt.sweep import run_sweep
from tests.batch.cases import box, random_designs
from tests.excitations.test_engine_running import running_box

for problem in (box("loss", objective="floor_force"), running_box("loss")):
    run_sweep(problem, limit=40, load=False)
n = 3
k = np.eye(n)[None] * 4.0
z = np.zeros((1, n, n))
pk = np.zeros((1, 3, n), complex)
compiled.direct_responses(k, z, z + 0.1 * np.eye(n), pk, pk, None, np.ones((1, n)), np.ones(2))
problem = box("linear")
BatchEvaluator(design_space(problem)).feasible_share(random_designs(problem, 1)[0], 0.1, 20)
"""
    + STATS
)


def _run(code: str, cache: Path) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_warm_up_compiles_every_kernel_once_and_a_later_process_loads_all(tmp_path):
    warm = _run(WARM, tmp_path)
    later = _run(FIRST_USE, tmp_path)
    for name in ("responses", "inertia"):
        assert warm[name][1] >= 1, warm  # compiled (and written to the cache)
        hits, misses = later[name]
        assert misses == 0 and hits >= 1, later  # loaded, compiled nothing


def test_without_a_writable_cache_location_the_kernel_is_compiled_in_memory(monkeypatch):
    from numba.core import caching

    monkeypatch.setattr(caching.CacheImpl, "_locator_classes", [])

    def twice_plus_one(x):
        return 2.0 * x + 1.0

    with pytest.raises(RuntimeError):  # what numba does with cache=True here
        compiled.numba.njit(cache=True)(twice_plus_one)
    function = compiled.jit(twice_plus_one)
    assert function(np.float64(3.0)) == 7.0
