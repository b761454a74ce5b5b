"""A multi-process run and a batch run of one scenario record the same truth and telemetry,
bit for bit; two runs at once on one machine do not hear each other."""

import time
from pathlib import Path

import pytest

from conftest import (assert_no_children, assert_same_records, fcswarm, manifest, payloads,
                      popen, write_scenario)

DURATION = 3.0


@pytest.fixture(scope="module")
def short(tmp_path_factory, binaries):
    return write_scenario(tmp_path_factory.mktemp("scenario") / "cubic_3s.toml", DURATION)


@pytest.fixture(scope="module")
def batch_run(short, tmp_path_factory):
    out = tmp_path_factory.mktemp("batch")
    r = fcswarm("batch", short, "--out", out, timeout=120)
    assert r.returncode == 0, f"fcswarm batch failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return out, payloads(out / "run.lcmlog"), r


@pytest.fixture(scope="module")
def multi_run(short, tmp_path_factory):
    out = tmp_path_factory.mktemp("multi")
    r = fcswarm("run", short, "--out", out, timeout=120)
    assert r.returncode == 0, f"fcswarm run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return out, payloads(out / "run.lcmlog"), r


def test_batch_outputs(batch_run, short):
    out, rec, r = batch_run
    assert (out / "scenario.toml").read_text() == Path(short).read_text()
    assert (out / "logs" / "batch.log").stat().st_size > 0
    assert "done status=ok" in (out / "logs" / "batch.log").read_text()
    n_steps = round(DURATION / 0.01)
    assert len(rec["truth"]) >= n_steps
    assert len(rec["telemetry"]) >= 12 * n_steps


def test_multi_outputs(multi_run, short):
    out, rec, r = multi_run
    assert (out / "scenario.toml").read_text() == Path(short).read_text()
    logs = out / "logs"
    for name in ["plant.log", "logger.log"] + [f"node-{i}.log" for i in range(1, 13)]:
        assert (logs / name).is_file(), f"{name} missing"
    assert "done status=ok" in (logs / "plant.log").read_text()
    m = manifest(out)
    assert m["bus"].startswith("udpm://239.255.") and "ttl=0" in m["bus"]
    assert all(p["returncode"] == 0 for p in m["processes"] if p["name"] != "logger"), m
    assert_no_children(out)
    assert "ok:" in r.stdout


def test_truth_bit_identical(multi_run, batch_run):
    assert_same_records(multi_run[1]["truth"], batch_run[1]["truth"], "truth_t")


def test_telemetry_bit_identical(multi_run, batch_run):
    assert_same_records(multi_run[1]["telemetry"], batch_run[1]["telemetry"], "telemetry_t")


def test_log_analyses(multi_run):
    from fcswarm.lcmlog import read_log
    log = read_log(multi_run[0] / "run.lcmlog")
    assert log.status == "ok"
    assert len(log.ids) == 12 and log.truth.present.all() and log.telemetry.present.all()


def test_two_runs_at_once(short, batch_run, tmp_path):
    outs = [tmp_path / "a", tmp_path / "b"]
    procs = [popen("run", short, "--out", o) for o in outs]
    results = []
    deadline = time.monotonic() + 120
    for p in procs:
        try:
            so, se = p.communicate(timeout=max(1.0, deadline - time.monotonic()))
        except Exception:
            for q in procs:
                q.kill()
            raise
        results.append((p.returncode, so, se))
    for (rc, so, se), o in zip(results, outs):
        assert rc == 0, f"{o}: fcswarm run failed ({rc}):\n{so}\n{se}"
    buses = [manifest(o)["bus"] for o in outs]
    ports = [int(b.split(":")[2].split("?")[0]) for b in buses]
    assert abs(ports[0] - ports[1]) > 1100, buses
    for o in outs:
        assert_no_children(o)
        rec = payloads(o / "run.lcmlog")
        assert_same_records(rec["truth"], batch_run[1]["truth"], f"{o.name} truth_t")
        assert_same_records(rec["telemetry"], batch_run[1]["telemetry"], f"{o.name} telemetry_t")
