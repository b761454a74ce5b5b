"""The keys of the neighbour-link authentication (issue 10) never leave the key file: a
live multi-process run of the canonical cubic with its test key, its log, its logs
directory and metrics.json, and the command lines of every process on the host while it
runs hold none of the master secret or the per-UAV keys derived from it, raw or in hex;
the nodes do get the key file's path. A run without a key file works and says so once."""

import os
import re
import time
from pathlib import Path

import pytest

from e2e_support import BIN_DIR, CUBIC, fcswarm, popen, write_scenario


from fcswarm import keys  # noqa: E402

TEST_KEY = CUBIC.parent / "test-only.key"


def secrets_of(master, ids):
    """Every byte string that would give a key away: master and derived keys, raw, hex
    (both cases) and the hex of their first half (a partial leak)."""
    out = []
    for k in [master] + [keys.uav_key(master, i) for i in ids]:
        out += [k, k.hex().encode(), k.hex().upper().encode(), k[:16].hex().encode()]
    return out


def leaks(data, secrets):
    return [s[:8].hex() for s in secrets if s in data]


def cmdlines():
    """{pid: command line bytes} of every process of the host that can be read."""
    out = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                out[int(d.name)] = (d / "cmdline").read_bytes()
            except OSError:
                pass
    return out


@pytest.fixture(scope="module")
def live(tmp_path_factory, binaries):
    tmp = tmp_path_factory.mktemp("keys")
    scn = write_scenario(tmp / "cubic_4s.toml", 4.0)
    out = tmp / "run"
    p = popen("run", scn, "--out", out)
    seen, node_lines = {}, []
    deadline = time.monotonic() + 120
    try:
        while p.poll() is None and time.monotonic() < deadline:
            for pid, line in cmdlines().items():
                seen[pid] = line
                if line.startswith(str(BIN_DIR / "fcswarm-node").encode()):  # ours, not another run's
                    node_lines.append(line)
            time.sleep(0.05)
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0, stderr
    a = fcswarm("analyze", out / "run.lcmlog", "--out", out / "analysis", "--no-plots", timeout=300)
    assert a.returncode == 0, a.stderr
    return {"out": out, "cmdlines": seen, "node_lines": node_lines, "stdout": stdout, "stderr": stderr,
            "analyze": a}


def test_the_test_key_is_marked_as_one():
    text = TEST_KEY.read_text()
    assert "TEST KEY" in text and "NOT A SECRET" in text
    for scn in sorted(CUBIC.parent.glob("*.toml")):
        assert re.search(r'^key_file = "test-only.key"', scn.read_text(), re.M), f"{scn} names no key file"


def test_no_key_material_in_logs_metrics_or_command_lines(live):
    master = keys.load_master(TEST_KEY)
    secrets = secrets_of(master, range(1, 13))
    # the nodes were handed the path, not the key
    assert live["node_lines"], "no fcswarm-node process was seen"
    assert all(b"--key-file\0" + str(TEST_KEY.resolve()).encode() in line for line in live["node_lines"])
    for pid, line in live["cmdlines"].items():
        assert not leaks(line, secrets), f"process {pid}'s command line holds key material"
    files = [f for f in live["out"].rglob("*") if f.is_file()]
    assert any(f.name == "metrics.json" for f in files) and any(f.name == "run.lcmlog" for f in files)
    for f in files:
        assert not leaks(f.read_bytes(), secrets), f"{f} holds key material"
    for what in ("stdout", "stderr"):
        assert not leaks(live[what].encode(), secrets), f"the launcher's {what} holds key material"


def test_the_run_authenticated_and_says_so(live):
    text = live["stdout"] + live["stderr"]
    assert text.count("authentication on: key file") == 1, text
    assert "authentication on: no neighbour message refused" in live["analyze"].stdout


def test_a_run_without_a_key_file_works_and_says_so_once(tmp_path, binaries):
    scn = write_scenario(tmp_path / "cubic_nokey.toml", 1.0)
    scn.write_text(re.sub(r"^key_file\s*=.*\n", "", scn.read_text(), flags=re.M))
    r = fcswarm("batch", scn, "--out", tmp_path / "out", timeout=120)
    assert r.returncode == 0, r.stderr
    text = r.stdout + r.stderr
    assert text.count("authentication off") == 1, text
    a = fcswarm("analyze", tmp_path / "out" / "run.lcmlog", "--out", tmp_path / "an", "--no-plots", timeout=120)
    assert "authentication off" in a.stdout
