"""The type search on Dask (``solve --scheduler``) gives the ranked designs of one process.

What is proven: on random boxes (duplicate types, so objectives tie; some mirror-symmetric),
the search as tasks of a local Dask cluster — by client and by scheduler address — returns
the same ``ranked`` as ``--workers 1`` (the same floats and choices: the final ranking is
re-evaluated in one batch by the parent), accounts for every design, and the command line with
``--scheduler local`` gives the status, objective and types of ``--workers 1``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .test_parallel import _ranked, random_box

ROOT = Path(__file__).resolve().parents[2]
distributed = pytest.importorskip("distributed")

pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0"
    ) as local:
        yield local


def _box(seed: int):
    problem, objective, rng = random_box(seed)
    return LayoutEvaluator(design_space(problem)), objective, int(rng.integers(1, 6))


@pytest.mark.parametrize("seed", range(6))
def test_dask_search_gives_the_ranked_designs_of_one_process(cluster, seed):
    evaluator, objective, keep = _box(seed)
    one = search_types(evaluator, objective, keep=keep)
    with distributed.Client(cluster) as client:
        by_client = search_types(evaluator, objective, keep=keep, batch=5, scheduler=client)
    by_address = search_types(evaluator, objective, keep=keep, scheduler=cluster.scheduler_address)
    assert _ranked(by_client) == _ranked(one)
    assert _ranked(by_address) == _ranked(one)
    for result in (by_client, by_address):
        assert result.evaluated + result.pruned + result.orbits_skipped == evaluator.space.size


def test_cli_scheduler_local_equals_one_worker_and_a_bad_address_exits_2():
    problem = ROOT / "problems" / "compressor-skid.toml"

    def run(*extra, check=True):
        return subprocess.run(
            [sys.executable, "-m", "mountopt.cli", "solve", str(problem), "--json", "-q", *extra],
            capture_output=True,
            text=True,
            check=check,
        )

    one = json.loads(run().stdout)
    dask = json.loads(run("--scheduler", "local", "--workers", "2").stdout)
    assert dask["status"] == one["status"] == "optimal"
    assert dask["objective"] == one["objective"]
    assert [m["type"] for m in dask["mounts"]] == [m["type"] for m in one["mounts"]]
    bad = run("--scheduler", "nowhere", check=False)
    assert bad.returncode == 2
    assert "--scheduler" in bad.stderr and "Traceback" not in bad.stderr
