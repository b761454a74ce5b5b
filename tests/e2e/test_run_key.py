"""The SITL's own traffic authenticated with a per-run key (issue 10; sitl/common/fc_runkey.h,
PROTOCOL.md "The run key").

- A live 12-UAV run (the plant writing the log, as `fcswarm run` has it) attacked on its
  control channels by a peer that answers every real command (the UAV's telemetry) and
  every real sensors message at once with a plausible forgery for the same UAV and step,
  untagged or tagged with another run's key, replays each real datagram verbatim (its
  valid tag, the same step), and sends shutdowns (untagged, another run's) to every
  group: truth and telemetry stay bit-identical to the batch run, every process refuses
  every forgery it received as a tag failure (notag/badtag, by the run key, before any
  decoding), and every datagram of the run's own channels the peer overheard carries the
  tag Python's hashlib computes with the run's key.
- `fcswarm run`: the key is nowhere but in the processes' memory: not in any file of the
  run directory, nor in /proc/PID/cmdline or /proc/PID/environ of the children.
- A hand-started process without a key says once that it is unauthenticated; a bad key
  descriptor is refused.
"""

import base64
import os
import subprocess
import threading
import time

import pytest

from e2e_support import BIN_DIR, assert_same_records, batch_payloads, payloads, write_scenario
from hostile_peer import CONTROL_FORGED, SHUTDOWNS, attacked_run

FORGED_DATAGRAMS = 20_000


@pytest.fixture(scope="module")
def scenario(binaries, tmp_path_factory):
    # 30 s at real time: the Python peer answers ~24 real datagrams per step with 5 of its own
    return write_scenario(tmp_path_factory.mktemp("runkey") / "cubic30.toml", 30.0)


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    return batch_payloads(scenario, tmp_path_factory.mktemp("runkey_ref") / "batch.lcmlog")


@pytest.fixture(scope="module")
def attacked(scenario, tmp_path_factory):
    return attacked_run(scenario, tmp_path_factory.mktemp("runkey_run"), BIN_DIR, FORGED_DATAGRAMS,
                        classes=",".join(CONTROL_FORGED + SHUTDOWNS), max_rtf=1.0, logger=False)


def test_forged_and_replayed_control_traffic_changes_nothing(attacked, reference):
    r = attacked["report"]
    print(f"\ncontrol-channel forgeries: {r['total']} in {r['wall_s']} s by class {r['sent']}; "
          f"kernel drops {attacked['kernel_drops']}; run's own datagrams overheard {r['run_tags']}")
    assert attacked["peer_rc"] == 0, r
    assert attacked["run_keyed"] and r["run_keyed"]
    assert not r["ended_early"], "the run ended before the attack was complete"
    assert r["total"] >= FORGED_DATAGRAMS
    assert all(r["sent"].get(c, 0) > 0 for c in CONTROL_FORGED + SHUTDOWNS), r["sent"]
    bad = {name: rc for name, rc in attacked["rc"].items() if rc != 0}
    assert not bad, f"exit codes {bad} (a forged shutdown obeyed would end the nodes early)"
    got = payloads(attacked["log"])
    assert len(got["truth"]) == 3000
    assert_same_records(got["truth"], reference["truth"], "truth", "attacked", "batch")
    assert_same_records(got["telemetry"], reference["telemetry"], "telemetry", "attacked", "batch")


def test_every_forgery_is_refused_by_the_run_key(attacked):
    """Each process's tag refusals (notag + badtag) equal the forgeries sent to the groups
    and channels it joined, less at most the kernel's drops: no valid datagram (the run's
    own, the peer's same-run replays) is refused for its tag, none forged is let through."""
    expected = attacked["report"]["expected_tag"]
    drops = attacked["kernel_drops"]
    assert expected.get("plant", 0) > 0 and all(expected.get(f"node{i}", 0) > 0 for i in range(1, 13))
    for name, want in sorted(expected.items()):
        if name not in attacked["rx"]:
            continue  # no such process in this run (the logger: the plant writes the log)
        counts = attacked["rx"][name] or {}
        got = counts.get("notag", 0) + counts.get("badtag", 0)
        assert want - drops <= got <= want, (name, counts, want, drops)
        print(f"  {name}: refused {got} of {want} forgeries by their tag ({counts})")


def test_the_run_tags_every_datagram_of_its_own_channels(attacked):
    """What the peer overheard on the run's groups (its own channels, neighbour messages
    apart) verifies with the run's key as runkey.py computes the tag: every publisher tags,
    and the trailer is the documented BLAKE2s-128(channel || 0 || payload)."""
    tags = attacked["report"]["run_tags"]
    assert tags["valid"] > 1000 and tags["invalid"] == 0, tags


def _children(pid):
    """Pids whose parent is pid (Linux /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except (OSError, ValueError, IndexError):
                pass
    return out


def test_the_run_key_is_in_no_file_command_line_or_environment(tmp_path, binaries, monkeypatch):
    """`fcswarm run` in this process with a key we know (runkey.new_key patched): while it
    runs, every child's /proc/PID/cmdline and environ are read; afterwards every file of
    the run directory. The key appears nowhere, raw, in hex or in base64."""
    from fcswarm import cli, runkey

    key = bytes(range(0x41, 0x41 + runkey.KEY_BYTES))  # printable: found in text files too
    monkeypatch.setattr(runkey, "new_key", lambda: key)
    forms = [key, key.hex().encode(), key.hex().upper().encode(), base64.b64encode(key)]
    scenario = write_scenario(tmp_path / "cubic3.toml", 3.0)
    seen, stop = {}, threading.Event()

    def watch():
        while not stop.is_set():
            for pid in _children(os.getpid()):
                try:
                    with open(f"/proc/{pid}/cmdline", "rb") as f:
                        cmd = f.read()
                    with open(f"/proc/{pid}/environ", "rb") as f:
                        env = f.read()
                except OSError:
                    continue
                seen[pid] = (cmd, env)
            time.sleep(0.05)

    th = threading.Thread(target=watch, daemon=True)
    th.start()
    try:
        rc = cli.main(["run", str(scenario), "--out", str(tmp_path / "out"), "--quiet"])
    finally:
        stop.set()
        th.join(5)
    assert rc == 0
    keyed = [cmd for cmd, _ in seen.values() if b"--run-key-fd" in cmd]
    assert len(keyed) >= 13, f"saw {len(keyed)} keyed children of {len(seen)}"  # plant + 12 nodes
    for pid, (cmd, env) in seen.items():
        for form in forms:
            assert form not in cmd and form not in env, (pid, cmd)
    files = [p for p in (tmp_path / "out").rglob("*") if p.is_file()]
    assert any(p.name == "launch.json" for p in files) and any(p.suffix == ".lcmlog" for p in files)
    for p in files:
        data = p.read_bytes()
        for form in forms:
            assert form not in data, p


def test_a_process_without_a_run_key_says_so_once(tmp_path, binaries):
    r = subprocess.run([str(BIN_DIR / "fcswarm-node"), "--id", "1", "--bus", "udpm://239.255.77.1:30500?ttl=0",
                        "--timeout", "0.3"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 4, r.stderr
    assert r.stderr.count("no run key (--run-key-fd): the SITL's own traffic is not authenticated") == 1, r.stderr


@pytest.mark.parametrize("n", [0, 31, 33])
def test_a_run_key_of_the_wrong_length_is_refused(binaries, n):
    rd, wr = os.pipe()
    os.write(wr, b"k" * n)
    os.close(wr)
    try:
        r = subprocess.run([str(BIN_DIR / "fcswarm-node"), "--id", "1", "--bus", "udpm://239.255.77.1:30500?ttl=0",
                            "--run-key-fd", str(rd), "--timeout", "0.3"], capture_output=True, text=True,
                           timeout=30, pass_fds=(rd,))
    finally:
        os.close(rd)
    assert r.returncode == 2, r.stderr
    assert "the run key must be exactly 32 bytes" in r.stderr and "k" * 8 not in r.stderr, r.stderr


@pytest.mark.parametrize("value", ["99", "x", ""])
def test_a_bad_run_key_descriptor_is_refused(binaries, value):
    r = subprocess.run([str(BIN_DIR / "fcswarm-plant"), "sitl/scenarios/cubic.toml", "--bus",
                        "udpm://239.255.77.1:30500?ttl=0", "--run-key-fd", value], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 2 and "--run-key-fd" in r.stderr, r.stderr
