"""Monte Carlo on a Dask distributed cluster (issue 5): ``montecarlo --scheduler ADDRESS`` gives
the same records as the local run, trial by trial, in the same order.

A ``LocalCluster`` on loopback (two worker processes, one thread each) stands in for a real
cluster; its address goes through the same code path as ``--scheduler`` (the CLI). Two real
trials of the 10 cm case (seed 11: both kitted, ≈10–13 s of CPU each, the cheapest of the parts
that kit reliably), so that the two workers may finish out of order.
"""

from __future__ import annotations

import json

import pytest

from drake_kitting.cli import main

distributed = pytest.importorskip("distributed")

ARGS = ["montecarlo", "--part", "resin_case_10cm", "--trials", "2", "--seed", "11", "--no-progress"]


@pytest.mark.slow
def test_dask_cluster_gives_the_same_records_as_the_local_run(tmp_path):
    local = tmp_path / "local.json"
    code_local = main([*ARGS, "--json", str(local)])
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        dask = tmp_path / "dask.json"
        code_dask = main([*ARGS, "--scheduler", cluster.scheduler_address, "--json", str(dask)])
    assert code_dask == code_local
    # Byte for byte: the same draws, the same simulation, the same order.
    assert dask.read_text() == local.read_text()
    records = json.loads(dask.read_text())
    assert [r["trial"] for r in records] == [0, 1]
    assert records[0] != records[1]
