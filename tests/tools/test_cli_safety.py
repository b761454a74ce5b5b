"""Safety of results: options out of range are refused naming the option and its range,
`summary` refuses what is not a metrics file, `--version` says what runs; and analysis
trusts nothing in a log it has not checked: a truncated, malformed or inconsistent record
is reported with its byte offset, and a forged truth record cannot change a metric
silently."""

import json
import os
import shutil
import subprocess
import sys

import lcm
import numpy as np
import pytest

from fcswarm import logcheck, runbase, sitlbin
from fcswarm.lcmlog import read_log
from synthetic import DT, STEPS, SyntheticRun

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def fcswarm(*args, timeout=300):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "tools"), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "fcswarm", *map(str, args)], capture_output=True,
                          text=True, env=env, cwd=ROOT, timeout=timeout, stdin=subprocess.DEVNULL)


def one_line_error(r, *words):
    """Exit non-zero, stderr one line naming each of words, no traceback."""
    assert r.returncode != 0, r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr and "Warning" not in r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# ------------------------------------------------------------------ options

@pytest.mark.parametrize("args,option,expect", [
    (["batch", "x.toml", "--out", "{tmp}/o", "--timeout", "-5"], "--timeout", "> 0"),
    (["run", "x.toml", "--out", "{tmp}/o", "--timeout", "0"], "--timeout", "> 0"),
    (["run", "x.toml", "--out", "{tmp}/o", "--node-timeout", "nan"], "--node-timeout", "> 0"),
    (["analyze", "x.lcmlog", "--out", "{tmp}/o", "--threshold", "-1"], "--threshold", "> 0"),
    (["sweep", "sigma0", "0", "--scenario", "x.toml", "--jobs", "0"], "--jobs", ">= 1"),
    (["montecarlo", "--scenario", "x.toml", "--jobs", "-2"], "--jobs", ">= 1"),
    (["montecarlo", "--scenario", "x.toml", "--runs", "0"], "--runs", ">= 1"),
    (["montecarlo", "--scenario", "x.toml", "--seed", "-1"], "--seed", ">= 0"),
    (["report", "--only", "bogus,fig5", "--out", "{tmp}/r"], "--only", "fig5"),
    (["report", "--jobs", "0", "--out", "{tmp}/r"], "--jobs", ">= 1"),
])
def test_options_out_of_range_are_refused_before_anything_is_made(tmp_path, args, option, expect):
    r = fcswarm(*[a.format(tmp=tmp_path) for a in args])
    line = one_line_error(r, option, expect)
    assert r.returncode == 2, line
    assert not os.listdir(tmp_path)  # no directory left behind


def test_version_names_the_package_firmware_and_lcm():
    r = fcswarm("--version")
    assert r.returncode == 0, r.stderr
    line = r.stdout.strip()
    assert line.startswith("fcswarm 0.") and "firmware " in line and "LCM 1.5.3" in line


# ------------------------------------------------------------------ summary

@pytest.mark.parametrize("content,why", [
    (b'{"a": 1}', "not a metrics.json"),
    (b"[1, 2, 3]", "not a metrics.json"),
    (b"{not json", "not JSON"),
    (b"\x89PNG\r\n\x1a\n\x00\xff", "not a text file"),
])
def test_summary_refuses_what_is_not_a_metrics_file(tmp_path, content, why):
    f = tmp_path / "m.json"
    f.write_bytes(content)
    one_line_error(fcswarm("summary", f), str(f), why)


def test_summary_names_a_missing_file(tmp_path):
    one_line_error(fcswarm("summary", tmp_path / "nope.json"), "nope.json", "cannot read")


# ------------------------------------------------------------------ output directories

def test_a_non_empty_out_dir_is_refused_and_force_clears_it(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "metrics.json").write_text("{}")
    (out / "logs").mkdir()
    (out / "logs" / "old.log").write_text("old")
    with pytest.raises(sitlbin.LaunchError, match=r"--out .*run: not empty \(logs, metrics.json\); give --force"):
        runbase.prepare_out_dir(out, force=False)
    assert (out / "metrics.json").exists()  # nothing replaced
    runbase.prepare_out_dir(out, force=True)
    assert out.is_dir() and not os.listdir(out)  # no stale metrics.json beside a new log
    runbase.prepare_out_dir(tmp_path / "new" / "dir", force=False)  # missing: made
    assert (tmp_path / "new" / "dir").is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(sitlbin.LaunchError, match="not a directory"):
        runbase.prepare_out_dir(tmp_path / "file", force=True)


def test_force_never_clears_the_working_directory(tmp_path, monkeypatch):
    (tmp_path / "keep").write_text("x")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(sitlbin.LaunchError, match="will not clear"):
        runbase.prepare_out_dir(tmp_path, force=True)
    assert (tmp_path / "keep").exists()


# ------------------------------------------------------------------ logs that lie

@pytest.fixture(scope="module")
def clean(run, tmp_path_factory):
    out = tmp_path_factory.mktemp("clean")
    r = fcswarm("analyze", run.path, "--out", out, "--no-plots")
    assert r.returncode == 0, r.stderr
    return json.loads((out / "metrics.json").read_text())


def _event(tmp_path, channel, data):
    """The bytes of one LCM log event."""
    one = tmp_path / "one-event.lcmlog"
    log = lcm.EventLog(str(one), "w", overwrite=True)
    log.write_event(0, channel, data)
    log.close()
    return one.read_bytes()


def _append(src, dst, channel, data):
    shutil.copy(src, dst)
    with open(dst, "ab") as f:
        f.write(_event(dst.parent, channel, data))
    return os.path.getsize(src)  # the offset of the appended event


def _forged_truth(run, step, shift):
    msg = run.truth(step)
    for u in msg.uav:
        u.p = (np.asarray(u.p) + shift).tolist()
    return msg.encode()


def test_a_forged_truth_record_is_detected_not_averaged_in(run, clean, tmp_path):
    # one record for step 100, 10 km off, appended at the end: today it replaces step 100
    path = tmp_path / "forged.lcmlog"
    at = _append(run.path, path, "FCSWARM_TRUTH", _forged_truth(run, 100, [1e4, 0, 0]))
    r = fcswarm("analyze", path, "--out", tmp_path / "a", "--no-plots")
    one_line_error(r, str(path), f"byte {at}", "truth_t step 100", "inconsistent")
    assert not (tmp_path / "a" / "metrics.json").exists()
    # --partial: analysed without it, so the metric is the clean one, and the refusal is kept
    r = fcswarm("analyze", path, "--out", tmp_path / "b", "--no-plots", "--partial")
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "b" / "metrics.json").read_text())
    first = list(clean["windows"])[0]
    assert m["windows"][first]["leader_formation_err_max_m"] == clean["windows"][first]["leader_formation_err_max_m"]
    assert [p["offset"] for p in m["log_problems"]] == [at]


def test_a_repeated_step_right_after_the_original_keeps_the_original(run, tmp_path):
    data = open(run.path, "rb").read()
    k = sum(run.event_sizes[:1 + 13 * 100 + 3 + 1])  # after step 100's truth (run_info, 13/step, 3 cmds)
    forged = _event(tmp_path, "FCSWARM_TRUTH", _forged_truth(run, 100, [1e4, 0, 0]))
    path = tmp_path / "inserted.lcmlog"
    path.write_bytes(data[:k] + forged + data[k:])
    with pytest.warns(UserWarning, match="repeats the step"):
        log = read_log(path)
    assert [p.offset for p in log.problems] == [k]
    np.testing.assert_array_equal(log.truth.p[100, 0], run.state(100, 0)[0])


def test_truth_out_of_step_order_and_off_its_time_are_refused(run, tmp_path):
    types = run.types
    path = tmp_path / "order.lcmlog"
    log = lcm.EventLog(str(path), "w")
    log.write_event(0, "RI", run.run_info(0, "running").encode())
    for k in (0, 1, 2, 5, 3, 6):  # 3 after 5: out of order
        log.write_event(0, "T", run.truth(k).encode())
    bad = run.truth(7)
    bad.t = 7 * DT + 0.5  # not step * dt
    log.write_event(0, "T", bad.encode())
    log.close()
    with pytest.warns(UserWarning):
        rl = read_log(path)
    assert rl.truth.step.tolist() == [0, 1, 2, 5, 6]
    texts = [p.text for p in rl.problems]
    assert len(texts) == 2 and "out of step order" in texts[0] and "not step * dt" in texts[1]
    assert all(p.kind == "inconsistent" for p in rl.problems)


@pytest.mark.parametrize("keep", [0.5, 20])  # half of it; 20 bytes: its step field cut
@pytest.mark.parametrize("kind", ["run_info_t", "truth_t", "telemetry_t"])
def test_a_truncated_record_is_reported_with_its_offset(run, tmp_path, kind, keep):
    good = {"run_info_t": run.run_info(1, "ok"), "truth_t": run.truth(STEPS - 1),
            "telemetry_t": run.telemetry(STEPS - 1, 0)}[kind].encode()
    path = tmp_path / f"short_{kind}.lcmlog"
    cut = good[:int(len(good) * keep) if keep < 1 else keep]
    at = _append(run.path, path, "X", cut)  # a whole event, its record cut
    r = fcswarm("analyze", path, "--out", tmp_path / "a", "--no-plots")
    one_line_error(r, str(path), f"byte {at}", kind, "malformed")
    # the launcher's census reads it too, and says where
    truth, tel, warns = logcheck.log_census(path)
    assert len(truth) == STEPS and any(f"byte {at}" in w for w in warns)


def test_a_truncated_log_is_one_line_and_non_zero(run, tmp_path):
    path = tmp_path / "cut.lcmlog"
    data = open(run.path, "rb").read()
    path.write_bytes(data[:-50])
    r = fcswarm("analyze", path, "--out", tmp_path / "a", "--no-plots")
    one_line_error(r, str(path), "truncated", f"byte {len(data) - run.event_sizes[-1]}", "--partial")
    r = fcswarm("analyze", path, "--out", tmp_path / "b", "--no-plots", "--partial")
    assert r.returncode == 0 and "truncated" in r.stderr and "Traceback" not in r.stderr


def test_batch_into_a_non_empty_out_dir_is_refused_then_forced(tmp_path):
    import re
    cubic = open(os.path.join(ROOT, "sitl", "scenarios", "cubic.toml")).read()
    short = tmp_path / "short.toml"
    short.write_text(re.sub(r"(?m)^duration_s\s*=\s*[^#\n]*", "duration_s = 0.5", cubic, count=1))
    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").write_text('{"old": true}')
    env_bin = os.path.join(ROOT, "build", "host", "sitl")
    if not os.path.exists(os.path.join(env_bin, "fcswarm-batch")):
        pytest.fail(f"SITL binaries missing in {env_bin} (`make tools-tests` builds them)")
    line = one_line_error(fcswarm("batch", short, "--out", out, "--quiet"), f"--out {out}",
                          "not empty (metrics.json)", "--force")
    assert os.listdir(out) == ["metrics.json"], line  # nothing replaced
    r = fcswarm("batch", short, "--out", out, "--quiet", "--force")
    assert r.returncode == 0, r.stderr
    assert sorted(os.listdir(out)) == ["logs", "run.lcmlog", "scenario.toml"]  # no stale metrics
