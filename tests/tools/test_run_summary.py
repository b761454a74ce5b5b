"""fcswarm-batch --summary: the Monte Carlo figures computed in the batch equal the
Python definitions (montecarlo._summarise over the log of the same run), for a run that
completes, one with faults drawn as a campaign draws them, and one that diverges."""

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fcswarm import campaign as C
from fcswarm import montecarlo as MC
from fcswarm.lcmlog import read_log

REPO = Path(__file__).resolve().parents[2]
BATCH = Path(os.environ.get("FCSWARM_BIN_DIR", REPO / "build" / "host" / "sitl")) / "fcswarm-batch"


def _batch(args):
    assert os.access(BATCH, os.X_OK), f"{BATCH} is not built (make {BATCH.relative_to(REPO)})"
    return subprocess.run([str(BATCH), *map(str, args)], capture_output=True, text=True, timeout=300)


def _drawn(path, seconds, seed):
    """A Monte Carlo draw of the cubic of that duration, written to path."""
    base = C.load_doc(str(REPO / "sitl/scenarios/cubic.toml"))
    C.set_duration(base, seconds)
    doc, _ = C.draw_montecarlo(base, seed)
    C.write_scenario(doc, str(path))
    return path


def _both(scenario, tmp_path, log_every, duration):
    log, summ, series = tmp_path / "run.lcmlog", tmp_path / "s.json", tmp_path / "s.csv"
    r = _batch([scenario, "--log", log, "--summary", summ, "--series", series, "--log-every", log_every,
                "--duration", duration, "--progress-every", "0"])
    py, py_series = MC._summarise(read_log(log))
    return r, json.loads(summ.read_text()), np.genfromtxt(series, delimiter=",", names=True), py, py_series


def _assert_same(cpp, py):
    py = MC._finite(py)
    for k, v in py.items():
        assert k in cpp, k
        if v is None:
            assert cpp[k] is None, (k, cpp[k])
        elif isinstance(v, int):
            assert cpp[k] == v, (k, cpp[k], v)
        else:
            # the same doubles through the same formulas; only the summation order of a
            # norm and the hull's arithmetic may differ: a few ulp of the metres involved
            assert cpp[k] == pytest.approx(v, rel=1e-12, abs=1e-9), (k, cpp[k], v)


def _assert_series(cs, ps):
    assert np.array_equal(cs["t"], ps["t"])
    err = np.stack([cs["uav1_err_x"], cs["uav1_err_y"], cs["uav1_err_z"]], axis=1)
    assert np.allclose(err, ps["uav1_err"], rtol=0, atol=1e-9)
    assert np.array_equal(cs["uav1_V"], ps["uav1_V"])
    assert np.array_equal(cs["uav1_thrust"], ps["uav1_thrust"].astype(float), equal_nan=True)


def test_summary_of_a_completed_run_equals_the_python(tmp_path):
    r, cpp, cs, py, ps = _both(REPO / "sitl/scenarios/cubic.toml", tmp_path, 10, 40)
    assert r.returncode == 0, r.stderr
    assert cpp["samples"] == 401  # steps 0, 10, ..., 3990 and the last, 3999
    assert py["last_quarter_follower_hull_dist_max_m"] is not None
    _assert_same(cpp, py)
    _assert_series(cs, ps)


def test_summary_of_a_monte_carlo_draw_equals_the_python(tmp_path):
    path = _drawn(tmp_path / "mc.toml", 30, 12345)
    r, cpp, cs, py, ps = _both(path, tmp_path, 7, 30)
    assert r.returncode == 0, r.stderr
    _assert_same(cpp, py)
    _assert_series(cs, ps)


def test_summary_of_a_diverged_run_equals_the_python(tmp_path):
    # the literal design diverges within seconds (docs/results): the summary holds the
    # truth of the diverged step, as the log does
    r, cpp, cs, py, ps = _both(REPO / "sitl/scenarios/cubic_literal.toml", tmp_path, 10, 20)
    assert r.returncode == 3, r.stderr
    assert cpp["t_end_s"] < 20 and cpp["t_end_s"] == py["t_end_s"]
    _assert_same(cpp, py)
    _assert_series(cs, ps)


def test_summary_without_a_log(tmp_path):
    summ = tmp_path / "s.json"
    r = _batch([REPO / "sitl/scenarios/cubic.toml", "--summary", summ, "--duration", 5, "--log-every", 10])
    assert r.returncode == 0, r.stderr
    assert json.loads(summ.read_text())["samples"] == 51
    assert not any(p.suffix == ".lcmlog" for p in tmp_path.iterdir())


def test_series_needs_a_summary_and_an_output_is_needed(tmp_path):
    r = _batch([REPO / "sitl/scenarios/cubic.toml", "--log", tmp_path / "r.lcmlog", "--series", tmp_path / "x.csv"])
    assert r.returncode == 2 and "--series needs --summary" in r.stderr
    r = _batch([REPO / "sitl/scenarios/cubic.toml"])
    assert r.returncode == 2 and "no --log or --summary" in r.stderr


def _crash_scenario(tmp_path, duration=6.0):
    """cubic_crash with its crash moved inside a short run (down at 2 s, up at 3 s) and
    a lossy, delayed radio, so the thread split meets a restart, losses and latency."""
    doc = C.load_doc(str(REPO / "sitl/scenarios/cubic_crash.toml"))
    C.set_duration(doc, duration)
    doc["network"]["crash"][0].update({"at_s": 2.0, "restart_s": 3.0})
    doc["network"].update({"loss_prob": 0.2, "delay_s": 0.02})
    path = tmp_path / "crash.toml"
    C.write_scenario(doc, str(path))
    return path


def _outputs(path, d, *options):
    """The log, summary and series bytes of one batch run of path into the new directory d."""
    d.mkdir()
    r = _batch([path, "--log", d / "run.lcmlog", "--summary", d / "s.json", "--series", d / "s.csv",
                "--progress-every", "0", *options])
    assert r.returncode == 0, r.stderr
    return tuple((d / n).read_bytes() for n in ("run.lcmlog", "s.json", "s.csv"))


def test_the_thread_split_leaves_log_and_summary_byte_identical(tmp_path):
    path = _crash_scenario(tmp_path)
    got = {threads: _outputs(path, tmp_path / f"t{threads}", "--threads", threads) for threads in (1, 2, 5)}
    assert got[1] == got[2] == got[5]
    log = read_log(tmp_path / "t2" / "run.lcmlog")
    assert (log.truth.cmd_held == 1).any()  # the crash happened inside the run
    assert log.telemetry.present.all(axis=1).sum() < len(log.truth.t)


def test_skipping_the_tags_in_the_batch_changes_nothing_but_the_cost(tmp_path):
    """The batch's nodes skip the BLAKE2s tags of the messages they hand each other
    (fc_node_set_in_process) and keep every other check: the log, summary and series are
    those of --verify-tags, which signs and verifies every message as a node process does,
    over a crash, losses and a jittered latency that reorders messages."""
    path = _crash_scenario(tmp_path)
    doc = C.load_doc(str(path))
    doc["network"]["jitter_s"] = 0.15
    C.write_scenario(doc, str(path))
    assert _outputs(path, tmp_path / "default", "--threads", 2) == \
        _outputs(path, tmp_path / "verify", "--threads", 2, "--verify-tags")
    log = read_log(tmp_path / "default" / "run.lcmlog")
    assert (log.telemetry.auth_on[log.telemetry.present] == 1).all()  # authentication was on
    assert (log.truth.cmd_held == 1).any()


def test_bad_thread_counts_are_refused():
    for bad in ("0", "-1", "1.5", "65", "x"):
        r = _batch([REPO / "sitl/scenarios/cubic.toml", "--summary", "/dev/null", "--threads", bad])
        assert r.returncode == 2 and "--threads" in r.stderr, (bad, r.stderr)


def test_runs_from_a_list_equal_the_runs_one_by_one(tmp_path):
    drawn = _drawn(tmp_path / "drawn.toml", 4, 777)
    lit = C.load_doc(str(REPO / "sitl/scenarios/cubic_literal.toml"))
    C.set_duration(lit, 20)  # diverges within seconds
    literal = tmp_path / "literal.toml"
    C.write_scenario(lit, str(literal))
    broken = tmp_path / "broken.toml"
    broken.write_text("[run\nname = 'x'\n")
    scenarios = [drawn, literal, broken, _crash_scenario(tmp_path, 4.0)]
    one, lines = [], []
    for j, sc in enumerate(scenarios):
        d = tmp_path / f"one{j}"
        d.mkdir()
        r = _batch([sc, "--summary", d / "s.json", "--series", d / "s.csv", "--log-every", "7",
                    "--progress-every", "0"])
        one.append((r.returncode, r.stderr, d))
        m = tmp_path / f"list{j}"
        m.mkdir()
        lines.append("\t".join(map(str, (sc, m / "s.json", m / "s.csv", m / "err.txt", m / "run.lcmlog"))))
    assert [rc for rc, _, _ in one] == [0, 3, 2, 0]
    lst = tmp_path / "runs.txt"
    lst.write_text("\n".join(lines) + "\n\n")  # an empty line is skipped
    r = _batch(["--runs-from", lst, "--log-every", "7"])
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == [f"run {j} rc={rc}" for j, (rc, _, _) in enumerate(one)]
    for j, (rc, err, d) in enumerate(one):
        m = tmp_path / f"list{j}"
        assert (m / "err.txt").read_text() == err
        for n in ("s.json", "s.csv"):
            assert (m / n).exists() == (d / n).exists(), (j, n)
            if (d / n).exists():
                assert (m / n).read_bytes() == (d / n).read_bytes(), (j, n)
    # the log a list line asks for is the log of the same run with --log
    d = tmp_path / "logged"
    d.mkdir()
    r = _batch([scenarios[0], "--log", d / "run.lcmlog", "--summary", d / "s.json", "--log-every", "7",
                "--progress-every", "0"])
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "list0" / "run.lcmlog").read_bytes() == (d / "run.lcmlog").read_bytes()


@pytest.mark.parametrize("text", ["only\tthree\tfields\n", "a\tb\tc\td\te\tf\n", "a\t\tc\td\n", "a b c d\n"])
def test_bad_run_lists_are_refused(tmp_path, text):
    lst = tmp_path / "runs.txt"
    lst.write_text(text)
    r = _batch(["--runs-from", lst])
    assert r.returncode == 2 and "runs.txt:1: expected" in r.stderr, r.stderr
    assert r.stdout == ""  # nothing ran


def test_runs_from_refuses_a_missing_list_and_single_run_options(tmp_path):
    r = _batch(["--runs-from", tmp_path / "absent.txt"])
    assert r.returncode == 2 and "cannot read" in r.stderr
    lst = tmp_path / "runs.txt"
    lst.write_text("")
    r = _batch(["--runs-from", lst, "--summary", tmp_path / "s.json"])
    assert r.returncode == 2 and "--runs-from takes no" in r.stderr
    r = _batch(["--runs-from", lst])  # an empty list runs nothing
    assert r.returncode == 0 and r.stdout == ""


def test_chunked_campaign_tasks_equal_single_run_tasks(tmp_path):
    from fcswarm.cluster import summary_chunk_task, summary_task
    base = C.load_doc(str(REPO / "sitl/scenarios/cubic.toml"))
    C.set_duration(base, 3)
    texts = []
    for j, seed in enumerate(C.run_seeds(5, 3)):
        doc, _ = C.draw_montecarlo(base, seed)
        p = tmp_path / f"{j}.toml"
        C.write_scenario(doc, str(p))
        texts.append(p.read_text())
    texts.append("not [ toml")
    chunk = summary_chunk_task(texts, 10)
    assert len(chunk) == len(texts)
    for text, got in zip(texts, chunk):
        want = summary_task(text, 10)
        for k in ("rc", "status", "summary", "series"):
            assert got[k] == want[k], k
        # the message names the run's temporary scenario file, whose path differs
        strip = lambda m: re.sub(r"\S*scenario\.toml", "scenario.toml", m)
        assert strip(got["message"]) == strip(want["message"])
    assert [c["rc"] for c in chunk] == [0, 0, 0, 2]
