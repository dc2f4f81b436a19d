"""The process pool and Dask give the same rows as the in-process executor."""

from __future__ import annotations

import pandas as pd
import pytest

import mountopt
from mountopt.sweep import run_sweep

from ..optimize.small_problems import box_problem


@pytest.fixture(scope="module")
def reference():
    return mountopt.sweep(box_problem(), chunk=10)


def test_process_pool_gives_identical_rows(reference, tmp_path):
    out = tmp_path / "box.parquet"
    run = run_sweep(box_problem(), out, workers=2, chunk=10)
    # chunks of a millisecond: too short for a helper, so this process did them all and says
    # so; tests/sweep/test_workers.py makes the helpers compute
    assert run.executor == "in-process" and run.workers == 1
    pd.testing.assert_frame_equal(run.table.to_pandas(), reference, check_exact=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out), reference, check_exact=True)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_dask_local_cluster_gives_identical_rows(reference):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        by_client = mountopt.sweep(box_problem(), scheduler=client, chunk=10)
        by_address = run_sweep(box_problem(), scheduler=cluster.scheduler_address, chunk=10)
    assert by_address.executor == "dask"
    pd.testing.assert_frame_equal(by_client, reference, check_exact=True)
    pd.testing.assert_frame_equal(by_address.table.to_pandas(), reference, check_exact=True)
