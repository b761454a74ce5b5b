"""A hostile peer against a live multi-process run (tests/e2e/hostile_peer.py), the
canonical cubic's test key on (authentication of the neighbour link, issue 10) and a run
key handed to every process (its own channels' datagrams tagged, fc_runkey.h): the
malformed datagrams on those channels are refused by the run key first (notag/badtag),
one count each as before, by every subscriber (the logger too).

Asserted, for >= 10^5 datagrams of the malformed classes: no process crashes, the run
completes, its truth records are bit-identical to the same run without the attacker (the
batch run of the same scenario, itself bit-identical to a clean multi-process run:
test_runs.py), and every malformed datagram a process received is counted by it as
rejected (by the checked-decode layer, or by authentication for the plausible neighbour
messages of a far step).

Asserted, for >= 10^5 forged and replayed neighbour messages (a stolen tag on other
values, no tag, a tag of another key, replays 5 and 100 steps old): the same, and every
one a node received is accounted for by its authentication (refused, by reason, or a
resend of a stored message, which is never used twice).

Measured, not asserted: the forged classes together (neighbour and control channels; the
control-channel forgeries are asserted in test_run_key.py), whose effect on the formation
error is printed; the same neighbour attack without authentication:
tests/e2e/attack_report.py (docs/results/attack.md).
"""

import math
import subprocess

import pytest

from e2e_support import BIN_DIR, assert_same_records, batch_payloads, payloads, write_scenario
from hostile_peer import NEIGHBOUR_FORGED, attacked_run, formation_error, max_deviation, truth_by_step

MALFORMED_DATAGRAMS = 100_000
FORGED_DATAGRAMS = 100_000
VERIFY_FIELDS = ("auth_bad_tag", "auth_replay", "auth_old_epoch", "auth_stale", "auth_unknown_sender",
                 "auth_malformed")
# the checked decode's refusals of neighbour datagrams (fc_node_count_rx): telemetry field ->
# the reason of the node's rx exit line
RX_FIELDS = {"auth_wrong_fingerprint": "fingerprint", "auth_nonfinite": "nonfinite",
             "auth_truncated": "truncated", "auth_trailing": "trailing", "auth_bad_length": "length",
             "auth_wrong_sender": "id"}
AUTH_FIELDS = VERIFY_FIELDS + tuple(RX_FIELDS)


@pytest.fixture(scope="module")
def scenario(binaries, tmp_path_factory):
    # 40 s of the 12-UAV cubic paced at 2x real time (20 s): it outlasts the attack
    # (10^5 datagrams at 8000/s, 12.5 s, after 1 s of capture)
    return write_scenario(tmp_path_factory.mktemp("hostile") / "cubic40.toml", 40.0)


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    return batch_payloads(scenario, tmp_path_factory.mktemp("hostile_ref") / "batch.lcmlog")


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


def without_auth_counts(tel):
    """Telemetry records with their authentication counters zeroed (re-encoded): what the
    attacker changes in them, apart from which nothing may differ."""
    from fcswarm import lcmgen

    tel_t = lcmgen.load()["telemetry_t"]
    out = {}
    for k, v in tel.items():
        m = tel_t.decode(v)
        for f in AUTH_FIELDS:
            setattr(m, f, 0)
        out[k] = m.encode()
    return out


def test_truth_is_bit_identical_to_the_run_without_the_attacker(attacked, reference):
    got = payloads(attacked["log"])
    assert len(got["truth"]) == 4000
    assert_same_records(got["truth"], reference["truth"], "truth", "attacked", "batch")
    assert_same_records(without_auth_counts(got["telemetry"]), without_auth_counts(reference["telemetry"]),
                        "telemetry", "attacked", "batch")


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
    assert attacked["run_keyed"] and attacked["report"]["run_keyed"]
    tag_refusals = sum((c or {}).get("badtag", 0) + (c or {}).get("notag", 0) for c in attacked["rx"].values())
    assert tag_refusals > 0, "the run key refused nothing"
    assert_authentication_accounts(attacked)


def assert_authentication_accounts(run):
    """Each node's authentication refused (or recognised as a resend of a stored message)
    every datagram the peer sent to its neighbours' groups that only authentication can
    refuse, less at most the kernel's drops; a refusal of a valid message would put it
    above (the bound holds up to the resends those drops cause)."""
    expected = run["report"]["expected_auth"]
    assert run["report"]["auth"] and run["key_file"], "the run did not authenticate"
    drops = run["kernel_drops"]
    for name, want in sorted(expected.items()):
        counts = run["auth"].get(name) or {}
        got = sum(v for k, v in counts.items() if k != "accepted")
        assert want - drops <= got <= want + drops, (name, counts, want, drops)
        print(f"  {name}: authentication accounts for {got} of {want}: "
              + ", ".join(f"{k} {v}" for k, v in counts.items() if v and k != "accepted"))
    return expected


@pytest.fixture(scope="module")
def forged(scenario, tmp_path_factory):
    # the forged neighbour classes answer the run's own traffic (12 messages per step, 5
    # forgeries each): 10^5 of them take ~1700 steps; 40 s at 2x real time outlasts them
    return attacked_run(scenario, tmp_path_factory.mktemp("hostile_forged"), BIN_DIR, FORGED_DATAGRAMS,
                        classes=",".join(NEIGHBOUR_FORGED), max_rtf=2.0)


def test_forged_and_replayed_neighbour_messages_change_nothing(forged, reference):
    r = forged["report"]
    print(f"\nforged neighbour messages: {r['total']} in {r['wall_s']} s ({r['rate']}/s) by class "
          f"{r['sent']}; kernel drops {forged['kernel_drops']}")
    assert forged["peer_rc"] == 0, r
    assert not r["ended_early"], "the run ended before the attack was complete"
    assert r["total"] >= FORGED_DATAGRAMS and all(r["sent"].get(c, 0) > 0 for c in NEIGHBOUR_FORGED), r["sent"]
    bad = {name: rc for name, rc in forged["rc"].items() if rc != 0}
    assert not bad, f"exit codes {bad}"
    got = payloads(forged["log"])
    assert_same_records(got["truth"], reference["truth"], "truth", "attacked", "batch")
    assert_same_records(without_auth_counts(got["telemetry"]), without_auth_counts(reference["telemetry"]),
                        "telemetry", "attacked", "batch")
    expected = assert_authentication_accounts(forged)
    assert all(expected.get(f"node{i}", 0) > 0 for i in range(1, 13))


def test_the_refusals_reach_the_telemetry(forged):
    """The last telemetry record of each node carries its refusals by reason (at most those
    of its exit line: a few may come after its last step)."""
    from fcswarm import lcmgen

    tel_t = lcmgen.load()["telemetry_t"]
    last = {}
    for (uav, step), v in payloads(forged["log"])["telemetry"].items():
        if step >= last.get(uav, (-1, None))[0]:
            last[uav] = (step, v)
    for uav, (_, v) in sorted(last.items()):
        m = tel_t.decode(v)
        exit_line = forged["auth"].get(f"node{uav}") or {}
        assert m.auth_on == 1
        assert m.auth_bad_tag > 0, (uav, exit_line)
        for f in VERIFY_FIELDS:
            assert getattr(m, f) <= exit_line.get(f[len("auth_"):], 0), (uav, f, getattr(m, f), exit_line)
        assert_rx_fields_within_the_exit_line(m, forged["rx"].get(f"node{uav}") or {}, uav)


def last_telemetry(log):
    from fcswarm import lcmgen

    tel_t = lcmgen.load()["telemetry_t"]
    last = {}
    for (uav, step), v in payloads(log)["telemetry"].items():
        if step >= last.get(uav, (-1, None))[0]:
            last[uav] = (step, v)
    return {uav: tel_t.decode(v) for uav, (_, v) in last.items()}


def assert_rx_fields_within_the_exit_line(m, rx_line, uav):
    """A node's neighbour-datagram refusals in telemetry are among its rx refusals (every
    channel) of the same reason: at most those of its exit line."""
    for f, reason in RX_FIELDS.items():
        assert getattr(m, f) <= rx_line.get(reason, 0), (uav, f, getattr(m, f), rx_line)


def test_malformed_neighbour_datagrams_reach_the_telemetry_by_reason(attacked):
    """The malformed datagrams the peer sent to the neighbour groups are in the nodes'
    telemetry by reason (telemetry_t auth_wrong_fingerprint .. auth_wrong_sender, issue 10),
    each within the node's exit-line count of that reason, and some of them there are."""
    total = {f: 0 for f in RX_FIELDS}
    for uav, m in sorted(last_telemetry(attacked["log"]).items()):
        assert_rx_fields_within_the_exit_line(m, attacked["rx"].get(f"node{uav}") or {}, uav)
        for f in RX_FIELDS:
            total[f] += getattr(m, f)
    print(f"\n  neighbour datagrams refused before authentication, all nodes: {total}")
    assert total["auth_wrong_fingerprint"] > 0 and total["auth_truncated"] > 0 and total["auth_nonfinite"] > 0, total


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
