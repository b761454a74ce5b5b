"""The log reader on a log written with lcm.EventLog, whole and cut short."""

import shutil

import lcm
import numpy as np
import pytest

from fcswarm.lcmlog import LogError, iter_events, read_log
from synthetic import DT, IDS, STEPS, SyntheticRun


def test_events_match_lcm_eventlog(run):
    ours = [(c, bytes(d)) for _, _, c, d in iter_events(run.path)]
    theirs = [(e.channel, e.data) for e in lcm.EventLog(run.path, "r")]
    assert ours == theirs
    assert len(ours) == len(run.event_sizes)


def test_truth_telemetry_and_run_info(run):
    log = read_log(run.path)
    assert log.ids.tolist() == IDS
    assert log.is_leader.tolist() == [True] * 8 + [False] * 4
    tr, te = log.truth, log.telemetry
    assert tr.step.tolist() == list(range(STEPS))
    np.testing.assert_allclose(tr.t, np.arange(STEPS) * DT)
    assert tr.p.shape == (STEPS, 12, 3) and tr.eta_m.shape == (STEPS, 12, 2)
    assert tr.present.all() and te.present.all()
    for k in (0, 137, STEPS - 1):
        for n in (0, 7, 11):
            p, q, h, hd = run.state(k, n)
            np.testing.assert_allclose(tr.p[k, n], p)
            np.testing.assert_allclose(tr.h_dot[k, n], hd)
            np.testing.assert_allclose(te.p_est[k, n], p + [0, 0, 0.5], rtol=1e-6)
    np.testing.assert_allclose(tr.p0[:, 0], 10 * tr.t)
    np.testing.assert_allclose(tr.qdot[5, 3], [0.4, -0.2, 0.25])
    assert tr.is_leader[0].tolist() == [1] * 8 + [0] * 4
    assert te.l1[-1, 11, 0] == pytest.approx(5 + (STEPS - 1) * DT + 0.1, rel=1e-6)
    assert te.thrust[120, 2] == 25.0 and te.saturated[120, 2] == 1
    assert te.total_used.dtype.kind == "i" and (te.total_used == 2).all()
    info = log.run_info
    assert info["scenario"] == "synthetic" and info["seed"] == 42 and info["phase"] == 0
    assert info["ids"].tolist() == IDS and info["n_edges"] == len(info["edge_sender"])
    assert 'name = "synthetic"' in info["scenario_toml"]
    assert log.run_info_end["status"] == "ok" and log.status == "ok"
    assert log.channels["FCSWARM_TRUTH"] == ("truth_t", STEPS)
    cmds = log.records("command_t")
    assert cmds["step"].tolist() == [0, 1, 2] and (cmds["thrust"] == 10).all()


def cut(run, tmp_path, offset_in_last):
    """A copy of the log cut offset_in_last bytes into its last event."""
    whole = sum(run.event_sizes)
    path = tmp_path / "cut.lcmlog"
    shutil.copy(run.path, path)
    with open(path, "r+b") as f:
        f.truncate(whole - run.event_sizes[-1] + offset_in_last)
    return path


@pytest.mark.parametrize("offset", [10, 28 + 5, 200])  # in the header, the channel, the data
def test_truncated_log_reads_every_whole_event(run, tmp_path, offset):
    path = cut(run, tmp_path, offset)
    with pytest.warns(UserWarning, match="truncated log"):
        events = list(iter_events(path))
    assert len(events) == len(run.event_sizes) - 1
    with pytest.warns(UserWarning, match="truncated"):
        log = read_log(path)
    assert len(log.truth.step) == STEPS
    assert log.run_info_end is None and log.status == "incomplete"


def test_a_crash_mid_run(tmp_path):
    r = SyntheticRun()
    path = r.write(tmp_path / "short.lcmlog", steps=30)
    with open(path, "r+b") as f:  # cut inside the 30th step's telemetry
        f.truncate(sum(r.event_sizes[:-1]) - r.event_sizes[-2] // 2)
    with pytest.warns(UserWarning, match="truncated"):
        log = read_log(path)
    assert log.truth.step[-1] == 29
    assert log.telemetry.present[:29].all() and not log.telemetry.present[29].all()
    assert np.isnan(log.telemetry.l1[29, 11]).all()


def test_garbage_between_events_is_skipped(run, tmp_path):
    data = open(run.path, "rb").read()
    k = run.event_sizes[0] + run.event_sizes[1]
    path = tmp_path / "damaged.lcmlog"
    path.write_bytes(data[:k] + b"\x00garbage\x01" + data[k:])
    with pytest.warns(UserWarning, match="damaged log"):
        events = list(iter_events(path))
    assert len(events) == len(run.event_sizes)


def test_bad_inputs_name_the_file(tmp_path):
    missing = tmp_path / "nope.lcmlog"
    with pytest.raises(LogError, match="nope.lcmlog: cannot open"):
        read_log(missing)
    empty = tmp_path / "empty.lcmlog"
    empty.write_bytes(b"")
    with pytest.raises(LogError, match="empty.lcmlog: empty"):
        read_log(empty)
    text = tmp_path / "notes.txt"
    text.write_text("hello, not a log\n" * 4)
    with pytest.raises(LogError, match="notes.txt: not an LCM log"):
        read_log(text)


def test_a_log_without_truth(tmp_path):
    r = SyntheticRun()
    path = tmp_path / "tel.lcmlog"
    log = lcm.EventLog(str(path), "w")
    log.write_event(0, "FCSWARM_TELEMETRY_1", r.telemetry(0, 0).encode())
    log.write_event(0, "OTHER", b"\x01" * 16)
    log.close()
    with pytest.raises(LogError, match=r"tel.lcmlog: no truth_t records .*FCSWARM_TELEMETRY_1"):
        read_log(path)
    assert read_log(path, require_truth=False).truth is None
