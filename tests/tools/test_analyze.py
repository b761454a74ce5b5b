"""`fcswarm analyze` end to end on the synthetic log: metrics.json (SPEC sec 6) and plots."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from fcswarm import cli
from fcswarm.metrics import canonical_edges, containment_weights, laplacian, split_laplacian
from synthetic import STEPS

WINDOW_KEYS = {"leader_formation_err_max_m", "leader_formation_err_rms_m",
               "leader_dfte_err_max_m", "follower_dfte_err_max_m", "tracking_err_max_m",
               "follower_hull_dist_max_m", "err_p_max", "err_q_max", "fteso_err_rms_mps2"}
TOP_KEYS = {"scenario", "duration_s", "dt_s", "seed", "nonfinite_samples", "windows",
            "convergence_time_s", "final_l1_max", "saturation", "chattering"}


@pytest.fixture(scope="module")
def analysed(run, tmp_path_factory):
    out = tmp_path_factory.mktemp("analysis")
    assert cli.main(["analyze", run.path, "--out", str(out)]) == 0
    return out, json.loads((out / "metrics.json").read_text())


def test_metrics_json_has_the_spec_keys(analysed):
    out, m = analysed
    assert TOP_KEYS <= set(m)
    assert list(m["windows"]) == ["0-4", "2-4", "3-4"]
    for w in m["windows"].values():
        assert WINDOW_KEYS <= set(w)
    assert set(m["saturation"]["fraction"]) == {"T", "alpha", "phi"}
    assert {"longest_s", "fraction"} <= set(m["saturation"])
    assert {"u_sw_mean_abs_step", "mu_mean_abs_step"} <= set(m["chattering"])
    for png in ("trajectory.png", "errors.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_metrics_have_the_known_values(analysed, run):
    _, m = analysed
    assert (m["scenario"], m["seed"], m["duration_s"], m["dt_s"]) == ("synthetic", 42, 4.0, 0.01)
    assert m["nonfinite_samples"] == 0 and m["status"] == "ok"
    assert m["convergence_time_s"] == pytest.approx(1.0)
    assert m["final_l1_max"] == pytest.approx(5 + 3.99 + 0.1, rel=1e-6)
    w0, w2 = m["windows"]["0-4"], m["windows"]["2-4"]
    assert w0["leader_formation_err_max_m"] == pytest.approx(10.0)
    assert w2["leader_formation_err_max_m"] == pytest.approx(1.0)
    assert w0["leader_formation_err_rms_m"] == pytest.approx(math.sqrt((100 * 100 + 300) / 400))
    assert w2["leader_dfte_err_max_m"] == pytest.approx(math.sqrt(1.25), abs=1e-3)
    assert w0["tracking_err_max_m"] == pytest.approx(0.5, abs=1e-3)
    assert w0["follower_hull_dist_max_m"] == pytest.approx(15.0, abs=1e-6)
    assert w0["err_p_max"] == pytest.approx(10 / math.hypot(100, 25))
    assert w0["err_q_max"] == pytest.approx(0.1)
    assert w0["fteso_err_rms_mps2"] == pytest.approx(0.5, abs=1e-5)
    assert m["saturation"]["fraction"] == pytest.approx({"T": 60 / (STEPS * 12), "alpha": 0, "phi": 0})
    assert m["saturation"]["longest_s"] == pytest.approx(0.5)
    assert m["saturation"]["per_uav"]["3"]["T"]["longest_s"] == pytest.approx(0.5)
    assert m["chattering"]["u_sw_mean_abs_step"] == pytest.approx(2 / 36)
    assert m["chattering"]["mu_mean_abs_step"] == pytest.approx(60 / ((STEPS - 1) * 36), rel=1e-6)
    assert m["topology_problems"] == []


def test_follower_dfte_error_against_an_independent_computation(analysed, run):
    _, m = analysed
    b = split_laplacian(laplacian(canonical_edges(), list(range(13))), 8)
    W = containment_weights(b)
    worst = 0.0
    for k in range(0, STEPS, 7):
        pL = np.array([run.state(k, n)[0] + [0, 0, 0.5] for n in range(8)])
        pF = np.array([run.state(k, n)[0] + [0, 0, 0.5] for n in range(8, 12)])
        worst = max(worst, np.linalg.norm(pF - W @ pL, axis=1).max())
    assert m["windows"]["0-4"]["follower_dfte_err_max_m"] == pytest.approx(worst, rel=1e-3)


def test_bad_log_is_a_clear_error(tmp_path, capsys):
    assert cli.main(["analyze", str(tmp_path / "missing.lcmlog"), "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "missing.lcmlog" in err and "error" in err
    assert not (tmp_path / "metrics.json").exists()


def test_module_entry_point(run, tmp_path):
    r = subprocess.run([sys.executable, "-m", "fcswarm", "analyze", run.path, "--out",
                        str(tmp_path), "--no-plots"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "metrics.json").exists() and not (tmp_path / "errors.png").exists()


def test_truth_only_log_without_run_info(run, tmp_path):
    path = run.write_truth_only(tmp_path / "truth_only.lcmlog")
    out = tmp_path / "out"
    assert cli.main(["analyze", str(path), "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["seed"] is None and m["status"] == "incomplete"
    assert m["dt_s"] == pytest.approx(0.01) and m["duration_s"] == pytest.approx(0.19)
    w = m["windows"][list(m["windows"])[0]]
    assert w["leader_formation_err_max_m"] == pytest.approx(10.0)
    assert w["follower_hull_dist_max_m"] == pytest.approx(15.0)
    assert w["follower_dfte_err_max_m"] is None and w["fteso_err_rms_mps2"] is None
    assert m["final_l1_max"] is None and m["telemetry_missing_samples"] == 20 * 12
    assert m["topology_problems"]
