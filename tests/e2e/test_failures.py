"""A node killed mid-run, and Ctrl-C: the launcher says what happened, leaves no process
behind and keeps a readable log."""

import shutil
import signal
import warnings

import pytest

from e2e_support import (assert_no_children, manifest, popen, wait_for_progress, write_scenario)

LONG = 60.0  # long enough never to finish while the tests act


@pytest.fixture
def long_scenario(tmp_path, binaries):
    return write_scenario(tmp_path / "cubic_long.toml", LONG)


def _readable(log_path, tmp_path):
    from fcswarm.lcmlog import read_log
    log = read_log(log_path)
    assert len(log.truth.step) > 0
    # the same log cut in the middle of an event reads up to the last whole one
    cut = tmp_path / "cut.lcmlog"
    data = log_path.read_bytes()
    cut.write_bytes(data[: len(data) - 37])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        part = read_log(cut)
    assert any("truncated" in str(x.message) for x in w)
    assert 0 < len(part.truth.step) <= len(log.truth.step)
    return log


def test_node_killed(long_scenario, tmp_path):
    out = tmp_path / "out"
    p = popen("run", long_scenario, "--out", out)
    try:
        wait_for_progress(out, 0.5, p)
        node = next(x for x in manifest(out)["processes"] if x["name"] == "node 3")
        import os
        os.kill(node["pid"], signal.SIGKILL)
        so, se = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            p.communicate(timeout=30)
    assert p.returncode != 0, f"exit 0 after a node was killed:\n{so}\n{se}"
    assert p.returncode == 128 + signal.SIGKILL, (p.returncode, se)
    assert "node 3" in se and "SIGKILL" in se, se
    assert_no_children(out)
    log = _readable(out / "run.lcmlog", tmp_path)
    assert log.status != "ok"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt(long_scenario, tmp_path, sig):
    out = tmp_path / "out"
    p = popen("run", long_scenario, "--out", out)
    try:
        wait_for_progress(out, 0.5, p)
        p.send_signal(sig)
        so, se = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 130, f"exit {p.returncode}:\n{so}\n{se}"
    assert "interrupted" in se, se
    assert_no_children(out)
    log = _readable(out / "run.lcmlog", tmp_path)
    assert log.status.startswith("interrupted"), log.status  # the plant's END record is in
    assert (out / "scenario.toml").is_file() and (out / "logs" / "plant.log").is_file()


def test_batch_interrupt(long_scenario, tmp_path):
    out = tmp_path / "out"
    p = popen("batch", long_scenario, "--out", out)
    try:
        wait_for_progress(out, 0.5, p, log="batch.log")
        p.send_signal(signal.SIGINT)
        so, se = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 130, f"exit {p.returncode}:\n{so}\n{se}"
    assert_no_children(out)
    assert (out / "run.lcmlog").exists()


def test_launcher_killed(long_scenario, tmp_path):
    """Even a SIGKILL of the launcher leaves no child running (PR_SET_PDEATHSIG)."""
    import os
    import time
    from e2e_support import alive
    out = tmp_path / "out"
    p = popen("run", long_scenario, "--out", out)
    wait_for_progress(out, 0.5, p)
    pids = [x["pid"] for x in manifest(out)["processes"]]
    p.kill()
    p.communicate(timeout=10)
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(alive(x) for x in pids):
        time.sleep(0.1)
    assert not [x for x in pids if alive(x)], "children outlived the launcher"
    assert_no_children(out)


def test_plant_diverges(tmp_path, binaries):
    """The literal paper diverges within seconds (SPEC sec 8): both modes exit with the
    plant's code 3, say so, and record the same truth up to the divergence."""
    from e2e_support import REPO, assert_same_records, fcswarm, payloads
    from fcswarm.lcmlog import read_log
    scenario = write_scenario(tmp_path / "literal.toml", 10.0,
                              base=REPO / "sitl" / "scenarios" / "cubic_literal.toml")
    rec = {}
    for mode in ("run", "batch"):
        out = tmp_path / mode
        r = fcswarm(mode, scenario, "--out", out, timeout=60)
        assert r.returncode == 3, f"{mode}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
        assert "diverged" in r.stderr and ("plant" if mode == "run" else "batch") in r.stderr
        assert read_log(out / "run.lcmlog").status.startswith("diverged")
        rec[mode] = payloads(out / "run.lcmlog")
        if mode == "run":
            assert_no_children(out)
    assert_same_records(rec["run"]["truth"], rec["batch"]["truth"], "truth_t")
