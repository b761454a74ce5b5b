"""The interactive HTML report in a real headless browser (Debian's chromium): the page
loads offline without script errors and draws every plot."""

import re
import shutil
import subprocess
import tempfile

import pytest
from test_figures import FaultyRun

from fcswarm import cli
from fcswarm.html import report_html
from fcswarm.report.runs import loaded

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--virtual-time-budget=15000", "--dump-dom"]
BROWSER_TIMEOUT_S = 180


def _chromium():
    exe = shutil.which("chromium")
    if exe is None:
        pytest.fail("chromium not found: `make deps` installs it (scripts/deps.sh APT_PACKAGES)")
    return exe


def _dom(page):
    with tempfile.TemporaryDirectory() as profile:
        p = subprocess.run([_chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"file://{page}"],
                           capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S)
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout, p.stderr


VERDICT = {"id": "fake.small", "section": "fake", "claim": "x stays under 5 m", "verdict": "not held",
           "evidence": "x = 7 m <b>", "numbers": {"x": 7.0}}


@pytest.fixture(scope="module", params=["analyze", "report"])
def page(request, tmp_path_factory):
    """report.html of `fcswarm analyze --html`, and that of `fcswarm report --html`
    (report_html of a section and the run)."""
    d = tmp_path_factory.mktemp("html")
    r = FaultyRun()
    r.write(d / "run.lcmlog")
    if request.param == "analyze":
        assert cli.main(["analyze", str(d / "run.lcmlog"), "--out", str(d / "out"), "--no-plots", "--html"]) == 0
        return d / "out" / "report.html"
    sections = [{"id": "fake", "title": "Fake — one number", "verdicts": [VERDICT]}]
    path = report_html(sections, {"cubic": loaded(r.path)}, str(d / "report.html"), "fcswarm report --only fake")
    text = open(path).read()
    assert "<td>x stays under 5 m</td>" in text and "x = 7 m &lt;b&gt;" in text and "not held" in text
    return d / "report.html"


def test_the_page_is_one_file_that_needs_no_network(page):
    text = page.read_text()
    assert not re.search(r"<script[^>]+src=", text), "a script loaded from elsewhere"
    assert not re.search(r"<link[^>]+href=", text), "a style sheet loaded from elsewhere"
    assert text.count("plotly-graph-div") >= 2


def test_the_page_loads_without_errors_and_draws_every_plot(page):
    dom, stderr = _dom(page)
    errors = re.search(r'<html[^>]*data-js-errors="([^"]*)"', dom)
    assert errors is None, errors.group(1)
    assert "Uncaught" not in stderr
    dom = re.sub(r"<script.*?</script>", "", dom, flags=re.S)  # what was drawn, not the code
    plots = re.split(r'<div id="[^"]+" class="plotly-graph-div', dom)[1:]
    assert len(plots) == 2  # the linked time series and the 3-D trajectories
    series, trajectories = plots
    assert series.count('class="main-svg"') >= 2 and series.count('class="ytick') > 0
    assert series.count('class="legendtext"') >= 12 and "UAV 12 (F)" in series
    assert "t [s]" in series and "actuator faults 1.5 s" in series and "sensor faults 2.5 s" in series
    assert "gl-container" in trajectories and "<canvas" in trajectories
    assert "no-webgl" not in dom  # plotly's message where WebGL is missing
