"""A hostile peer against a live multi-process run (tests/e2e/hostile_peer.py).

Asserted, for >= 10^5 datagrams of the malformed classes (those every receiver must
reject without authentication): no process crashes, the run completes, its truth records
are bit-identical to the same run without the attacker (the batch run of the same
scenario, itself bit-identical to a clean multi-process run: test_runs.py), and every
malformed datagram a process received is counted by it as rejected.

Measured, not asserted: the forged classes (plausible messages claiming to be a UAV,
replays, forged commands), which only authentication can reject: their effect on the
formation error is printed.
"""

import math
import subprocess

import pytest

from e2e_support import BIN_DIR, assert_same_records, payloads, write_scenario
from hostile_peer import attacked_run

MALFORMED_DATAGRAMS = 100_000


@pytest.fixture(scope="module")
def scenario(binaries, tmp_path_factory):
    # 40 s of the 12-UAV cubic paced at 2x real time (20 s): it outlasts the attack
    # (10^5 datagrams at 8000/s, 12.5 s, after 1 s of capture)
    return write_scenario(tmp_path_factory.mktemp("hostile") / "cubic40.toml", 40.0)


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    log = tmp_path_factory.mktemp("hostile_ref") / "batch.lcmlog"
    r = subprocess.run([str(BIN_DIR / "fcswarm-batch"), str(scenario), "--log", str(log)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return payloads(log)


@pytest.fixture(scope="module")
def attacked(scenario, tmp_path_factory):
    return attacked_run(scenario, tmp_path_factory.mktemp("hostile_run"), BIN_DIR,
                        MALFORMED_DATAGRAMS, classes="malformed", rate=8000.0, max_rtf=2.0)


def test_no_process_crashes_and_the_run_completes(attacked):
    assert attacked["peer_rc"] == 0, attacked["report"]
    assert not attacked["report"]["ended_early"], "the run ended before the attack was complete"
    assert attacked["report"]["total"] >= MALFORMED_DATAGRAMS
    bad = {name: rc for name, rc in attacked["rc"].items() if rc != 0}
    assert not bad, f"exit codes {bad} (negative: killed by that signal)"


def test_truth_is_bit_identical_to_the_run_without_the_attacker(attacked, reference):
    got = payloads(attacked["log"])
    assert len(got["truth"]) == 4000
    assert_same_records(got["truth"], reference["truth"], "truth", "attacked", "batch")
    assert_same_records(got["telemetry"], reference["telemetry"], "telemetry", "attacked", "batch")


def test_every_malformed_datagram_received_is_counted(attacked):
    """Each process's rejections equal the malformed datagrams sent to what it joined
    (hostile_peer's expected_rejected), less at most what the kernel dropped on the host
    (Udp RcvbufErrors) during the run. No valid message was rejected: a false rejection
    would put a process above its expectation."""
    expected = attacked["report"]["expected_rejected"]
    drops = attacked["kernel_drops"]
    print(f"\nhostile peer: {attacked['report']['total']} datagrams in {attacked['report']['wall_s']} s "
          f"({attacked['report']['rate']}/s) by class {attacked['report']['sent']}; kernel drops {drops}")
    for name, counts in sorted(attacked["rx"].items()):
        counts = counts or {"rejected": 0}  # no rx line: nothing refused
        want = expected.get(name, 0)
        assert want - drops <= counts["rejected"] <= want, (name, counts, want, drops)
        print(f"  {name}: rejected {counts['rejected']} of {want} expected: "
              + ", ".join(f"{k} {v}" for k, v in counts.items() if k not in ("accepted", "rejected") and v))
    assert expected.get("plant", 0) > 0 and expected.get("logger", 0) > 0
    assert all(expected.get(f"node{i}", 0) > 0 for i in range(1, 13))


def formation_error(log):
    """Leaders' mean ||p_i - p0 - h_i|| (m) over the run, from the truth records."""
    from fcswarm import lcmgen

    truth_t = lcmgen.load()["truth_t"]
    total, n = 0.0, 0
    for data in payloads(log)["truth"].values():
        m = truth_t.decode(data)
        for u in m.uav:
            if u.is_leader:
                total += math.dist([a - b for a, b in zip(u.p, m.p0)], u.h)
                n += 1
    return total / n


def test_forgeries_are_measured(scenario, reference, tmp_path, binaries):
    """Not asserted (authentication's job, issue 10): the effect of forged neighbour
    messages, replays and forged commands on the formation error."""
    forged_scn = write_scenario(tmp_path / "cubic10.toml", 10.0)
    r = attacked_run(forged_scn, tmp_path / "forged", BIN_DIR, 30_000, classes="forged")
    clean = subprocess.run([str(BIN_DIR / "fcswarm-batch"), str(forged_scn), "--log",
                            str(tmp_path / "clean.lcmlog")], capture_output=True, timeout=300)
    assert clean.returncode == 0
    e_clean = formation_error(tmp_path / "clean.lcmlog")
    e_forged = formation_error(r["log"]) if r["rc"].get("plant") == 0 else float("nan")
    print(f"\nforged classes {r['report'].get('sent')}: plant exit {r['rc'].get('plant')}, "
          f"mean leader formation error {e_forged:.2f} m vs {e_clean:.2f} m without the attacker")
    # what the receivers did reject of them (well-formed forgeries of a wrong step)
    for name, counts in sorted(r["rx"].items()):
        if counts and counts["rejected"]:
            print(f"  {name}: rejected {counts['rejected']} (step {counts.get('step', 0)}, id {counts.get('id', 0)})")
