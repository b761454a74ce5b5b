"""The neighbour fields of telemetry_t (n_neighbours, neighbour_ids, neighbour_age): through
the log reader, and as the batch binary records them."""

import os
import subprocess
from pathlib import Path

import lcm
import numpy as np
import pytest

from fcswarm.lcmlog import read_log

REPO = Path(__file__).resolve().parents[2]
BATCH = Path(os.environ.get("FCSWARM_BIN_DIR", REPO / "build" / "host" / "sitl")) / "fcswarm-batch"
CUBIC = REPO / "sitl" / "scenarios" / "cubic.toml"


def _neighbours(k, n):
    """(n_neighbours, ids[8], ages[8]) the test log gives UAV index n at step k."""
    m = 1 + n % 8
    ids = [(n + 1 + j) % 12 + 1 for j in range(m)] + [0] * (8 - m)
    ages = [0 if k == 0 else (k + j) % 5 + 1 for j in range(m)] + [0] * (8 - m)
    return m, ids, ages


def test_neighbour_fields_round_trip(run, tmp_path):
    path = tmp_path / "nbr.lcmlog"
    log = lcm.EventLog(str(path), "w")
    steps = 30
    for k in range(steps):
        log.write_event(0, "TRUTH", run.truth(k).encode())
        for n in range(12):
            tm = run.telemetry(k, n)
            tm.n_neighbours, tm.neighbour_ids, tm.neighbour_age = _neighbours(k, n)
            if n == 4 and k == 7:
                tm.neighbour_age[0] = 1000  # the largest age the firmware allows
            log.write_event(0, f"TEL_{n + 1}", tm.encode())
    log.close()
    te = read_log(path).telemetry
    assert te.neighbour_ids.shape == (steps, 12, 8) and te.neighbour_age.shape == (steps, 12, 8)
    assert te.n_neighbours.shape == (steps, 12)
    for k in range(steps):
        for n in range(12):
            m, ids, ages = _neighbours(k, n)
            if n == 4 and k == 7:
                ages[0] = 1000
            assert te.n_neighbours[k, n] == m
            assert te.neighbour_ids[k, n].tolist() == ids
            assert te.neighbour_age[k, n].tolist() == ages
    # the other fields are where they were
    assert te.l1[5, 11, 0] == pytest.approx(5.0 + 0.05 + 0.1)
    assert (te.total_used[:, :] == 2).all()


def test_absent_telemetry_reads_as_minus_one(run, tmp_path):
    path = tmp_path / "gap.lcmlog"
    log = lcm.EventLog(str(path), "w")
    for k in range(3):
        log.write_event(0, "TRUTH", run.truth(k).encode())
        if k != 1:
            log.write_event(0, "TEL_1", run.telemetry(k, 0).encode())
    log.close()
    te = read_log(path).telemetry
    assert (te.neighbour_age[1, 0] == -1).all() and te.n_neighbours[1, 0] == -1
    assert (te.neighbour_age[0, 0] == 0).all() and te.n_neighbours[0, 0] == 0


@pytest.mark.usefixtures("sitl_bins")  # fails when it is missing
def test_batch_records_neighbour_age_one_from_step_one(tmp_path):
    path = tmp_path / "cubic.lcmlog"
    r = subprocess.run([str(BATCH), str(CUBIC), "--log", str(path), "--duration", "2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    log = read_log(path)
    te = log.telemetry
    assert te.present.all() and len(te.step) >= 150 and te.step[0] == 0
    info = log.run_info
    edges = list(zip(info["edge_receiver"].tolist(), info["edge_sender"].tolist()))
    for n, i in enumerate(log.ids.tolist()):
        senders = [s for rcv, s in edges if rcv == i and s != 0]  # 0: the target
        m = int(te.n_neighbours[0, n])
        assert m == len(senders) >= 1, f"UAV {i}"
        assert (te.n_neighbours[:, n] == m).all()
        ids = te.neighbour_ids[:, n]
        assert (ids == ids[0]).all() and sorted(ids[0, :m].tolist()) == sorted(senders), f"UAV {i}"
        assert (ids[:, m:] == 0).all()
        age = te.neighbour_age[:, n]
        assert (age[0] == 0).all(), f"UAV {i}: step 0 has no neighbour message"
        assert (age[1:, :m] == 1).all(), f"UAV {i}: age != 1 from step 1 on"
        assert (age[:, m:] == 0).all()
    # the counters agree: step 0 misses every neighbour, later steps none
    assert (te.step_missing[0] == te.n_neighbours[0]).all()
    assert (te.step_missing[1:] == 0).all() and (te.step_used[1:] == te.n_neighbours[1:]).all()
