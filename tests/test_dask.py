"""Monte Carlo on a Dask distributed cluster (issue 5): ``montecarlo --scheduler ADDRESS`` gives
the same records as the local run, trial by trial, in the same order.

A ``LocalCluster`` on loopback (two worker processes, one thread each) stands in for a real
cluster; its address goes through the same code path as ``--scheduler`` (the CLI). Two real
trials of the 10 cm case (seed 11: both kitted, ≈10–13 s of CPU each, the cheapest of the parts
that kit reliably), so that the two workers may finish out of order; the local run they are
compared with is the suite's shared serial run of that seed (``shared_runs``).
"""

from __future__ import annotations

import json

import pytest
from shared_runs import GROUP_MC_CASE, MC_CASE, montecarlo_case_run

from drake_kitting.cli import main

distributed = pytest.importorskip("distributed")

ARGS = [*MC_CASE, "--no-progress"]
ARGS[ARGS.index("--trials") + 1] = "2"


@pytest.mark.slow
@GROUP_MC_CASE
def test_dask_cluster_gives_the_same_records_as_the_local_run(tmp_path):
    local = json.loads(montecarlo_case_run().read_text())[:2]
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        dask = tmp_path / "dask.json"
        code_dask = main([*ARGS, "--scheduler", cluster.scheduler_address, "--json", str(dask)])
    assert code_dask == (0 if all(r["success"] for r in local) else 1)
    # Every float bit for bit: the same draws, the same simulation, the same order.
    records = json.loads(dask.read_text())
    assert records == local
    assert [r["trial"] for r in records] == [0, 1]
    assert records[0] != records[1]
