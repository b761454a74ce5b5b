"""A node killed mid-run, and Ctrl-C: the launcher says what happened, leaves no process
behind and keeps a readable log."""

import shutil
import signal
import warnings

import pytest

from conftest import (assert_no_children, manifest, popen, wait_for_progress, write_scenario)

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
    _readable(out / "run.lcmlog", tmp_path)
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
