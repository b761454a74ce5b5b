"""`fcswarm analyze` writes every figure of a run (plots.FIGURES), as PNG and with --pdf as PDF."""

import json

import numpy as np
import pytest

from fcswarm import cli, plots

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
