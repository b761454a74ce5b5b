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


def truth_by_step(log):
    from fcswarm import lcmgen

    truth_t = lcmgen.load()["truth_t"]
    # forged telemetry (forged commands) is recorded beside the real one: not unique
    return {k: truth_t.decode(v) for k, v in payloads(log, unique=False)["truth"].items()}


def formation_error(truth):
    """Leaders' ||p_i - p0 - h_i|| (m): (mean over the run, mean at the last step)."""
    def at(m):
        e = [math.dist([a - b for a, b in zip(u.p, m.p0)], u.h) for u in m.uav if u.is_leader]
        return sum(e) / len(e)
    per_step = [at(truth[k]) for k in sorted(truth)]
    return sum(per_step) / len(per_step), per_step[-1]


def max_deviation(a, b):
    """Largest distance (m) between a UAV's positions in two runs, over steps and UAVs."""
    return max(math.dist(u.p, v.p) for k in a if k in b for u, v in zip(a[k].uav, b[k].uav))


def test_forgeries_are_measured(scenario, reference, tmp_path, binaries):
    """Not asserted (authentication's job, issue 10): the effect of forged neighbour
    messages (p~ + 30 m, same sender and step), replays and forged commands (thrust x 1.5)
    on the formation error, on a 10 s run paced at real time (so that one Python peer
    can answer most of the run's messages)."""
    forged_scn = write_scenario(tmp_path / "cubic10.toml", 10.0)
    r = attacked_run(forged_scn, tmp_path / "forged", BIN_DIR, 30_000, classes="forged", max_rtf=1.0)
    clean = subprocess.run([str(BIN_DIR / "fcswarm-batch"), str(forged_scn), "--log",
                            str(tmp_path / "clean.lcmlog")], capture_output=True, timeout=300)
    assert clean.returncode == 0
    t_clean, t_forged = truth_by_step(tmp_path / "clean.lcmlog"), truth_by_step(r["log"])
    (m_c, f_c), (m_f, f_f) = formation_error(t_clean), formation_error(t_forged)
    differ = sum(1 for k in t_forged if k in t_clean and payloads_equal(t_forged[k], t_clean[k]) is False)
    print(f"\nforged classes {r['report'].get('sent')}: plant exit {r['rc'].get('plant')}, "
          f"{len(t_forged)} truth records, {differ} differ from the run without the attacker; "
          f"leaders' formation error mean {m_f:.2f} m (clean {m_c:.2f}), at 10 s {f_f:.2f} m "
          f"(clean {f_c:.2f}); largest position deviation {max_deviation(t_forged, t_clean):.2f} m")
    for name, counts in sorted(r["rx"].items()):
        if counts and counts["rejected"]:
            print(f"  {name}: rejected {counts['rejected']} (step {counts.get('step', 0)}, id {counts.get('id', 0)})")


def payloads_equal(a, b):
    return a.encode() == b.encode()
