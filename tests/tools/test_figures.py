"""`fcswarm analyze` writes every figure of a run (plots.FIGURES), as PNG and with --pdf as PDF."""

import json
import os
import tomllib

import numpy as np
import pytest
from conftest import REPO
from synthetic import SyntheticRun

from fcswarm import cli, plots
from fcswarm.analysis import error_series
from fcswarm.lcmlog import read_log

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def figures(run, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    assert cli.main(["analyze", run.path, "--out", str(out), "--pdf"]) == 0
    return out


def test_every_figure_as_png_and_pdf(figures):
    assert {"trajectory", "errors", "relative_errors", "states", "commands", "fteso", "gains",
            "sliding", "neighbour_age", "neighbour_drops"} <= set(plots.FIGURES)
    for name in plots.FIGURES:
        assert (figures / f"{name}.png").read_bytes()[:8] == PNG, name
        assert (figures / f"{name}.pdf").read_bytes()[:5] == b"%PDF-", name


def test_metrics_json_lists_the_files(figures):
    files = json.loads((figures / "metrics.json").read_text())["files"]
    expect = ["metrics.json"] + [f"{n}.{e}" for n in plots.FIGURES for e in ("png", "pdf")]
    assert files == expect
    assert sorted(p.name for p in figures.iterdir()) == sorted(expect)


def test_no_pdf_without_the_flag_and_the_summary_names_the_files(run, tmp_path, capsys):
    assert cli.main(["analyze", run.path, "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    for name in plots.FIGURES:
        assert (tmp_path / f"{name}.png").exists() and not (tmp_path / f"{name}.pdf").exists()
        assert f"{name}.png" in printed
    assert "metrics.json" in printed
    files = json.loads((tmp_path / "metrics.json").read_text())["files"]
    assert len(files) == 1 + len(plots.FIGURES)


def test_no_plots_lists_metrics_only(run, tmp_path):
    assert cli.main(["analyze", run.path, "--out", str(tmp_path), "--no-plots", "--pdf"]) == 0
    assert json.loads((tmp_path / "metrics.json").read_text())["files"] == ["metrics.json"]
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.json"]


def test_envelope_keeps_spikes_and_bounds_the_points():
    K = 50_000
    t = np.arange(K) * 0.01
    y = np.ones(K)
    y[12_345] = 0.0  # one step without a usable message
    y[40_000] = 7.0
    y[:10] = np.nan
    tt, yy = plots._envelope(t, y)
    assert len(tt) == len(yy) <= plots._MAX_POINTS
    assert np.nanmin(yy) == 0.0 and np.nanmax(yy) == 7.0
    assert tt[np.nanargmin(yy)] == t[12_345] and tt[np.nanargmax(yy)] == t[40_000]
    assert np.all(np.diff(tt) >= 0)
    short = plots._envelope(t[:100], y[:100])
    assert short[0] is t[:100] or np.array_equal(short[0], t[:100])


def test_figures_of_a_log_without_run_info_or_telemetry(run, tmp_path):
    path = run.write_truth_only(tmp_path / "truth_only.lcmlog")
    out = tmp_path / "out"
    assert cli.main(["analyze", str(path), "--out", str(out)]) == 0
    for name in plots.FIGURES:
        assert (out / f"{name}.png").read_bytes()[:8] == PNG, name


# --------------------------------------------------------------------------- what the figures show

FAULTY_SCENARIO = """name = "synthetic"
[faults]
enabled = true
actuator = [{ onset_s = 1.5, eta_min = 0.7, bias_n = -5.0, rate_per_s = 1.5 },
            { onset_s = 1.5, eta_min = 0.75, bias_deg = 0.5, rate_per_s = 1.5 },
            { onset_s = 1.5, eta_min = 0.75, bias_deg = 5.0, rate_per_s = 1.5 }]
sensor = [{ onset_s = 2.5, eta_min = 0.8, bias_deg = 5.0, rate_per_s = 1.0 },
          { onset_s = 2.5, eta_min = 0.8, bias_deg = 5.0, rate_per_s = 1.0 }]
"""


class FaultyRun(SyntheticRun):
    """The synthetic run whose logged scenario has actuator faults from 1.5 s and sensor
    faults from 2.5 s, and whose plant applies 8 N where 10 N are commanded."""

    def run_info(self, phase, status):
        ri = super().run_info(phase, status)
        ri.scenario_toml = FAULTY_SCENARIO
        return ri

    def truth(self, k):
        msg = super().truth(k)
        for u in msg.uav:
            u.mu_cmd = [10.0, 0.03, 0.0]
            u.mu_applied = [8.0 if k * 0.01 >= 1.5 else 10.0, 0.03, 0.0]
        return msg


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    r = FaultyRun()
    r.write(tmp_path_factory.mktemp("faulty") / "run.lcmlog")
    log = read_log(r.path)
    return log, error_series(log)


@pytest.fixture
def captured(monkeypatch):
    """The matplotlib figures plots._save is given, {file name: figure}, kept open."""
    figs = {}

    def keep(fig, path, pdf=False):
        figs[os.path.basename(path)] = fig
        return [path]

    monkeypatch.setattr(plots, "_save", keep)
    yield figs
    for f in figs.values():
        plots.plt.close(f)


def _time_axes(fig):
    return [a for a in fig.axes if a.get_visible() and a.name != "3d"]


TIME_FIGURES = ("errors", "relative_errors", "states", "commands", "fteso", "gains", "sliding")


def test_fault_onsets_come_from_the_scenario():
    doc = tomllib.loads((REPO / "sitl" / "scenarios" / "cubic.toml").read_text())
    assert plots.fault_onsets_of_scenario(doc) == {"actuator": [60.0], "sensor": [120.0]}
    doc["uav"][0]["faults"] = {"actuator": [{"onset_s": 30.0}, {}, {}]}
    doc["uav"][1]["faults"] = {"enabled": False, "sensor": [{"onset_s": 7.0}, {}]}
    assert plots.fault_onsets_of_scenario(doc) == {"actuator": [30.0, 60.0], "sensor": [120.0]}
    doc["faults"]["enabled"] = False  # UAV 1's own table does not re-enable them
    assert plots.fault_onsets_of_scenario(doc) == {"actuator": [], "sensor": []}
    doc["uav"][2]["faults"] = {"enabled": True}
    assert plots.fault_onsets_of_scenario(doc) == {"actuator": [60.0], "sensor": [120.0]}


def test_every_time_plot_marks_the_fault_onsets_and_has_y_labels(faulty, captured, tmp_path):
    log, series = faulty
    plots.run_figures(log, series, str(tmp_path), threshold=5.0)
    for name, fig in captured.items():
        for ax in fig.axes:
            if ax.get_visible() and ax.name != "3d":
                assert ax.get_ylabel().strip(), f"{name}: an axes without a y-label"
    for name in TIME_FIGURES:
        for ax in _time_axes(captured[name + ".png"]):
            marks = {l.get_gid(): l.get_xdata()[0] for l in ax.lines if (l.get_gid() or "").startswith("fault_")}
            assert marks == {"fault_actuator": 1.5, "fault_sensor": 2.5}, name


def test_error_plots_draw_the_claims_thresholds(faulty, captured, tmp_path):
    log, series = faulty
    plots.run_figures(log, series, str(tmp_path), threshold=5.0)

    def thresholds(name):
        return [[l.get_ydata()[0] for l in ax.lines if l.get_gid() == "threshold"] for ax in captured[name].axes]

    assert thresholds("errors.png")[0] == [5.0]
    assert thresholds("relative_errors.png") == [[0.01], [0.01]]


def test_commands_overlay_commanded_and_applied_with_the_limits_shaded(faulty, captured, tmp_path):
    log, series = faulty
    plots.commands_png(log, str(tmp_path / "commands.png"))
    ax = captured["commands.png"].axes[0]
    lines = {l.get_gid(): l for l in ax.lines}
    cmd, app = lines["mu_cmd_3"], lines["mu_applied_3"]
    t = np.asarray(app.get_xdata())
    assert set(np.asarray(cmd.get_ydata())) == {10.0}
    assert np.all(np.asarray(app.get_ydata())[t >= 1.5] == 8.0) and np.all(np.asarray(app.get_ydata())[t < 1.49] == 10.0)
    shades = [p for p in ax.patches if p.get_gid() == "limit_shade"]
    assert len(shades) == 2
    lo, hi = sorted(shades, key=lambda p: p.get_y())
    assert lo.get_y() + lo.get_height() == pytest.approx(0.0) and hi.get_y() == pytest.approx(25.0)


def test_neighbour_figures_give_one_number_per_uav(faulty, captured, tmp_path):
    log, _ = faulty
    plots.neighbour_drops_png(log, str(tmp_path / "d.png"))
    plots.neighbour_age_png(log, str(tmp_path / "a.png"))
    (ax,) = captured["d.png"].axes
    missing = [p for p in ax.patches if p.get_gid() == "bar_missing"]
    assert len(missing) == 12
    assert [p.get_height() for p in missing] == list(np.nanmax(log.telemetry.total_missing, axis=0).astype(float))
    assert len(captured["a.png"].axes) == 2
    assert all(len(a.patches) == 12 for a in captured["a.png"].axes)
