"""The compiled kernels are cached on disk: a second process loads them instead of compiling.

- Two fresh processes with ``NUMBA_CACHE_DIR`` set to an empty folder (so the test reads no
  cache left by earlier runs): the first compiles the response kernel and the inertia
  kernel (cache misses), the second loads both (cache hits, no miss).
- Where numba finds no writable place for its cache it refuses ``cache=True`` with a
  RuntimeError; :func:`mountopt.batch.compiled.jit` then compiles in memory, and the
  function still runs.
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

SCRIPT = """
import json
import numpy as np
from mountopt.batch import compiled, inertia
n = 3
k = np.eye(n)[None] * 4.0
z = np.zeros((1, n, n))
pk = np.zeros((1, 3, n), complex)
compiled.direct_responses(k, z, z + 0.1 * np.eye(n), pk, pk, None, np.ones((1, n)), np.ones(2))
inertia.negative_pivots(k, np.array([1.0, 5.0]))
out = {}
for name, dispatcher in (("responses", compiled._compiled), ("inertia", inertia._compiled)):
    stats = dispatcher.stats
    out[name] = [sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]
print(json.dumps(out))
"""


def _run(cache: Path) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_second_process_loads_the_compiled_kernels_instead_of_compiling(tmp_path):
    first = _run(tmp_path)
    second = _run(tmp_path)
    for name in ("responses", "inertia"):
        assert first[name][1] >= 1, first  # compiled (and written to the cache)
        assert second[name] == [second[name][0], 0] and second[name][0] >= 1, second


def test_without_a_writable_cache_location_the_kernel_is_compiled_in_memory(monkeypatch):
    from numba.core import caching

    monkeypatch.setattr(caching.CacheImpl, "_locator_classes", [])

    def twice_plus_one(x):
        return 2.0 * x + 1.0

    with pytest.raises(RuntimeError):  # what numba does with cache=True here
        compiled.numba.njit(cache=True)(twice_plus_one)
    function = compiled.jit(twice_plus_one)
    assert function(np.float64(3.0)) == 7.0
