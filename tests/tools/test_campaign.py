"""Sweeps and Monte Carlo campaigns: the draws of sec 4.4, and both end to end on short runs."""

import csv
import json
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from fcswarm import campaign as C

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CUBIC = os.path.join(ROOT, "sitl", "scenarios", "cubic.toml")
BIN = os.path.join(ROOT, "build", "host", "sitl")
needs_bins = pytest.mark.usefixtures("sitl_bins")  # fails when they are missing


def test_montecarlo_draws_stay_in_the_ranges_of_sec_4_4():
    base = C.load_doc(CUBIC)
    seeds = C.run_seeds(7, 50)
    assert len(set(seeds)) == 50 and seeds == C.run_seeds(7, 50)
    T = base["run"]["duration_s"]
    for seed in seeds:
        doc, drawn = C.draw_montecarlo(base, seed)
        assert doc["run"]["seed"] == seed and drawn["seed"] == seed
        assert doc["airframe"] == base["airframe"]  # the controller keeps the nominal model
        for u in doc["uav"]:
            for k in ("cd0", "cl0", "cl_alpha_per_deg"):
                assert 0.7 * base["airframe"][k] <= u["airframe"][k] <= 1.3 * base["airframe"][k]
            act, sen = u["faults"]["actuator"], u["faults"]["sensor"]
            assert len({f["onset_s"] for f in act}) == 1 and len({f["onset_s"] for f in sen}) == 1
            for f in act + sen:
                assert 0.05 * T <= f["onset_s"] <= 0.75 * T
            for f, loss in zip(act, C.MC_ACT_LOSS):
                assert 1 - loss <= f["eta_min"] <= 1
            assert -5.0 <= act[0]["bias_n"] <= 0.0
            assert abs(act[1]["bias_deg"]) <= 2.0 and abs(act[2]["bias_deg"]) <= 5.0
            for f in sen:
                assert 0.8 <= f["eta_min"] <= 1 and abs(f["bias_deg"]) <= 5.0
    # different seeds draw different faults, the same seed the same ones
    a, _ = C.draw_montecarlo(base, seeds[0])
    b, _ = C.draw_montecarlo(base, seeds[1])
    c, _ = C.draw_montecarlo(base, seeds[0])
    assert a != b and a == c


def test_sweep_aliases_edit_the_right_keys():
    base = C.load_doc(CUBIC)
    d = C.derive(base, "sigma1", 0.8)
    sw = d["controller"]["switching"]
    assert sw["sigma1"] == 0.8 and abs(sw["sigma2"] - 0.6) < 1e-12 and abs(sw["epsilon"] - 5.0) < 1e-12
    assert "l1_max" not in sw  # 48 is inside the E21 bound at sigma1 = 0.8
    # at sigma1 = 0.6 the E21 bound 0.6 * 2 * 0.05^0.4 / 0.01 = 36.2 is below 48: the clamp follows
    sw6 = C.derive(base, "sigma1", 0.6)["controller"]["switching"]
    assert 36.0 <= sw6["l1_max"] <= 0.6 * 2 * 0.05 ** 0.4 / 0.01
    assert C.derive(base, "estimator", "smc")["controller"]["dfte"]["sigma0"] == 0.0
    d = C.derive(base, "limit_scale", 0.8)
    assert d["limits"]["thrust_max_n"] == 20.0 and abs(d["limits"]["phi_max_deg"] - 48.0) < 1e-12
    assert C.derive(base, "wind.mean_speed_mps", 6.0)["wind"]["mean_speed_mps"] == 6.0
    assert base["limits"]["thrust_max_n"] == 25.0  # the base is not modified
    with pytest.raises(KeyError):
        C.derive(base, "nosuch", 1)
    with pytest.raises(ValueError):
        C.derive(base, "estimator", "kalman")


def _fcswarm(*args, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "tools"),
               FCSWARM_LCMGEN=os.path.join(ROOT, "build", "host", "lcmgen", "python"), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "fcswarm", *args], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=600)


@needs_bins
def test_sweep_end_to_end(tmp_path):
    r = _fcswarm("sweep", "sigma0", "0", "0.5", "--scenario", CUBIC, "--out", str(tmp_path),
                 "--duration", "2", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    sw = json.loads((tmp_path / "sweep.json").read_text())
    assert [x["value"] for x in sw["runs"]] == ["0", "0.5"]
    assert all(x["status"] == "ok" for x in sw["runs"])
    assert (tmp_path / "sweep_sigma0.png").stat().st_size > 10000
    for name in ("cubic_sigma0_0", "cubic_sigma0_0.5"):
        m = json.loads((tmp_path / name / "metrics.json").read_text())
        assert m["duration_s"] == 2.0 and m["steps"] == 200
        with open(tmp_path / name / "scenario.toml", "rb") as f:
            assert tomllib.load(f)["controller"]["dfte"]["sigma0"] == float(name.rsplit("_", 1)[1])
    # the comparison is taken over the run's last window (3T/4 .. T)
    assert sw["runs"][0]["metrics"]["window"] == list(m["windows"])[-1]


@needs_bins
def test_sweep_refuses_a_bad_value_before_running(tmp_path):
    r = _fcswarm("sweep", "sigma0", "1.5", "--scenario", CUBIC, "--out", str(tmp_path), "--duration", "2")
    assert r.returncode == 2
    assert "controller.dfte.sigma0" in r.stderr
    assert not list(tmp_path.rglob("run.lcmlog"))


@needs_bins
def test_three_run_montecarlo_end_to_end_and_resumable(tmp_path):
    args = ("montecarlo", "--scenario", CUBIC, "--runs", "3", "--duration", "4", "--out", str(tmp_path),
            "--jobs", "2", "--seed", "11")
    r = _fcswarm(*args)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(x["run"]) for x in rows] == [0, 1, 2]
    seeds = C.run_seeds(11, 3)
    assert [int(x["seed"]) for x in rows] == seeds
    for i, seed in enumerate(seeds):
        d = tmp_path / "runs" / f"{i:04d}"
        params = json.loads((d / "params.json").read_text())
        assert params["seed"] == seed and len(params["uavs"]) == 12
        with open(d / "scenario.toml", "rb") as f:
            assert tomllib.load(f)["run"]["seed"] == seed
        z = np.load(d / "uav1.npz")
        assert len(z["t"]) == len(z["uav1_err"]) and z["t"][-1] > 3.5
        assert not (d / "run.lcmlog").exists()  # deleted once summarised
    assert (tmp_path / "montecarlo.png").stat().st_size > 10000
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("summary.json")}
    r2 = _fcswarm(*args)
    assert r2.returncode == 0, r2.stderr
    assert {p: p.stat().st_mtime_ns for p in tmp_path.rglob("summary.json")} == stamps  # not redone


def test_e21_bound_and_presets_come_from_the_firmware():
    # fcswarm-scenario evaluates fc_switching_l1_bound in single precision: within float
    # rounding (a few ulp of 36.2) of the double evaluation of 0.6 * 2 ds^(1 - sigma1) / dt
    for ds, s1, dt in [(0.05, 0.6, 0.01), (0.05, 0.7, 0.01), (1e-3, 0.7, 0.01), (0.05, 0.7, 0.02)]:
        want = 0.6 * 2.0 * ds ** (1.0 - s1) / dt
        assert abs(C.l1_bound(ds, s1, dt) - want) <= 4 * 2.0 ** -23 * want
    # the presets differ exactly in the SPEC E20 keys a file may set
    d = {k: C.preset_value("default", k) for k in C._preset("default")}
    lit = {k: C.preset_value("literal", k) for k in C._preset("literal")}
    assert d.keys() == lit.keys()
    assert {k for k in d if d[k] != lit[k]} == {
        "controller.comms.predict_neighbours", "controller.fteso.input", "controller.nitsm.integral",
        "controller.switching.adaptation", "controller.switching.delta_s", "controller.alloc.mode",
        *C.EXTENSION_KEYS}  # X1, X2 (issue 13): on in the default, not in the paper
    with pytest.raises(KeyError, match="controller.switching.l1max"):
        C.preset_value("default", "controller.switching.l1max")


def _need_bins():
    if not os.path.exists(os.path.join(BIN, "fcswarm-batch")):
        pytest.fail(f"SITL binaries missing in {BIN} (`make tools-tests` builds them)")


def test_a_resume_of_another_montecarlo_campaign_is_refused(tmp_path):
    # before: the 1 s runs were kept under a campaign.json saying 2 s, exit 0
    _need_bins()
    out = tmp_path / "mc"
    base = ("montecarlo", "--runs", "1", "--jobs", "1", "--seed", "3", "--out", str(out))
    r = _fcswarm(*base, "--scenario", CUBIC, "--duration", "1")
    assert r.returncode == 0, r.stderr
    summary = (out / "runs" / "0000" / "summary.json").read_text()
    r = _fcswarm(*base, "--scenario", CUBIC, "--duration", "2")
    assert r.returncode == 2
    assert "another campaign" in r.stderr and "duration_s 1.0 -> 2.0" in r.stderr, r.stderr
    planar = os.path.join(ROOT, "sitl", "scenarios", "planar.toml")
    r = _fcswarm(*base, "--scenario", planar, "--duration", "1")
    assert r.returncode == 2 and "scenario_sha256" in r.stderr and "duration_s" not in r.stderr, r.stderr
    r = _fcswarm(*base[:-4], "--seed", "4", "--out", str(out), "--scenario", CUBIC, "--duration", "1")
    assert r.returncode == 2 and "base_seed 3 -> 4" in r.stderr, r.stderr
    assert (out / "runs" / "0000" / "summary.json").read_text() == summary  # nothing redone
    # the same campaign resumes, with more runs too (run i's seed depends on i only)
    r = _fcswarm(*base[:2], "2", *base[3:], "--scenario", CUBIC, "--duration", "1")
    assert r.returncode == 0, r.stderr
    assert (out / "runs" / "0000" / "summary.json").read_text() == summary


def test_a_sweep_into_another_campaign_or_a_foreign_directory_is_refused(tmp_path):
    _need_bins()
    out = tmp_path / "sw"
    r = _fcswarm("sweep", "sigma0", "0.5", "--scenario", CUBIC, "--out", str(out), "--duration", "1")
    assert r.returncode == 0, r.stderr
    r = _fcswarm("sweep", "sigma1", "0.8", "--scenario", CUBIC, "--out", str(out), "--duration", "1")
    assert r.returncode == 2 and "param 'sigma0' -> 'sigma1'" in r.stderr, r.stderr
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    r = _fcswarm("sweep", "sigma0", "0.5", "--scenario", CUBIC, "--out", str(foreign), "--duration", "1")
    assert r.returncode == 2 and "not a campaign directory" in r.stderr, r.stderr
    assert os.listdir(foreign) == ["notes.txt"]
