"""Campaigns on a Dask cluster: a real `dask scheduler` and two `dask worker` processes
on localhost run a small Monte Carlo campaign and a sweep; every run's result equals the
local campaign's, and a worker killed mid-campaign leaves every run completed once."""

import os
import threading
import time
from pathlib import Path

import pytest

from fcswarm import montecarlo as MC
from fcswarm import sweep as SW
from fcswarm.cluster import ProcessCluster

REPO = Path(__file__).resolve().parents[2]
SCENARIO = str(REPO / "sitl" / "scenarios" / "cubic.toml")
KEYS = ("rc", "status", "t_end_s", "final_leader_formation_err_max_m", "last_quarter_leader_formation_err_max_m",
        "last_quarter_follower_hull_dist_max_m", "final_uav1_formation_err_m", "l1_max", "convergence_time_s",
        "nonfinite")


@pytest.fixture
def cluster(tmp_path):
    c = ProcessCluster(tmp_path, 2, env={"PYTHONPATH": str(REPO / "tools")})
    yield c
    c.close()


def _same_runs(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra["run"] == rb["run"] and ra["seed"] == rb["seed"]
        for k in KEYS:
            assert ra.get(k) == rb.get(k), (ra["run"], k, ra.get(k), rb.get(k))


def test_montecarlo_on_the_cluster_equals_the_local_campaign(cluster, tmp_path):
    local = MC.run_campaign(SCENARIO, str(tmp_path / "local"), runs=6, jobs=2, duration=5)
    remote = MC.run_campaign(SCENARIO, str(tmp_path / "remote"), runs=6, duration=5, scheduler=cluster.address)
    _same_runs(local, remote)
    assert {r["worker"] for r in remote} <= set(cluster.worker_addresses)
    assert all(r["worker"] == "local" for r in local)
    # resumable: a second call finds every run done and runs nothing
    again = MC.run_campaign(SCENARIO, str(tmp_path / "remote"), runs=6, duration=5, scheduler=cluster.address)
    _same_runs(remote, again)


def test_a_worker_killed_mid_campaign_leaves_every_run_completed_once(cluster, tmp_path):
    runs, out = 10, tmp_path / "mc"
    result = {}

    def campaign():
        result["runs"] = MC.run_campaign(SCENARIO, str(out), runs=runs, duration=40, scheduler=cluster.address)

    t = threading.Thread(target=campaign)
    t.start()
    deadline = time.monotonic() + 120
    while len(list(out.glob("runs/*/summary.json"))) < 2:  # kill once results are coming in
        assert time.monotonic() < deadline, "no run finished within 120 s"
        assert t.is_alive(), "the campaign ended before a worker could be killed"
        time.sleep(0.05)
    done_before = len(list(out.glob("runs/*/summary.json")))
    cluster.kill(cluster.workers[0])
    t.join(timeout=600)
    assert not t.is_alive(), "the campaign did not finish within 600 s after the kill"
    assert done_before < runs, "every run had finished before the kill"
    got = result["runs"]
    assert [r["run"] for r in got] == list(range(runs))  # each run once, in order
    assert all(r["status"] == "ok" for r in got)
    survivors = {r["worker"] for r in got[-1:]}
    assert survivors <= set(cluster.worker_addresses)
    local = MC.run_campaign(SCENARIO, str(tmp_path / "local"), runs=runs, jobs=2, duration=40)
    _same_runs(local, got)


def test_sweep_on_the_cluster_equals_the_local_sweep(cluster, tmp_path):
    local = SW.run_sweep("sigma0", ["0", "0.5"], SCENARIO, str(tmp_path / "local"), jobs=2, duration=3)
    remote = SW.run_sweep("sigma0", ["0", "0.5"], SCENARIO, str(tmp_path / "remote"), duration=3,
                          scheduler=cluster.address)
    for a, b in zip(local, remote):
        assert a["status"] == b["status"] == "ok"
        assert a["metrics"]["convergence_time_s"] == b["metrics"]["convergence_time_s"]
        assert a["metrics"]["windows"] == b["metrics"]["windows"]
        assert a["curves"] == b["curves"]
    assert (tmp_path / "local" / "sweep_sigma0.png").stat().st_size > 0
    assert (tmp_path / "remote" / "sweep_sigma0.png").stat().st_size > 0
