"""fcswarm-batch --summary: the Monte Carlo figures computed in the batch equal the
Python definitions (montecarlo._summarise over the log of the same run), for a run that
completes, one with faults drawn as a campaign draws them, and one that diverges."""

import json
import os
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
    base = C.load_doc(str(REPO / "sitl/scenarios/cubic.toml"))
    C.set_duration(base, 30)
    doc, _ = C.draw_montecarlo(base, 12345)
    path = tmp_path / "mc.toml"
    C.write_scenario(doc, str(path))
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
