"""A refused scenario: `fcswarm run` and `fcswarm batch` print the loader's `file:key:`
message, exit 2, start nothing and leave no run.lcmlog."""

import os
import re

import pytest

from e2e_support import CUBIC, fcswarm, with_absolute_key_file

# (case, edit of cubic.toml's text, expected key)
CASES = [
    ("missing_key", lambda t: re.sub(r"^duration_s\s*=.*\n", "", t, count=1, flags=re.M),
     "run.duration_s"),
    ("unknown_key", lambda t: re.sub(r"^(seed\s*=.*\n)", r"\1bogus_key = 3\n", t, count=1,
                                     flags=re.M), "run.bogus_key"),
    ("wrong_type", lambda t: re.sub(r"^dt_s\s*=.*$", 'dt_s = "fast"', t, count=1, flags=re.M),
     "run.dt_s"),
    # Assumption 2: no leader hears the target
    ("assumption2", lambda t: re.sub(r"^\s*\[1, 0\], \[5, 0\],.*\n", "", t, count=1, flags=re.M),
     "topology"),
]


@pytest.fixture
def marker_bin(tmp_path, binaries):
    """A bin directory whose plant, node, batch and logger only record that they ran."""
    d = tmp_path / "bin"
    d.mkdir()
    marker = tmp_path / "started.txt"
    os.symlink(binaries / "fcswarm-scenario", d / "fcswarm-scenario")
    for name in ("fcswarm-plant", "fcswarm-node", "fcswarm-batch", "lcm-logger"):
        p = d / name
        p.write_text(f'#!/bin/sh\necho "{name} $*" >> "{marker}"\nexit 0\n')
        p.chmod(0o755)
    return {"FCSWARM_BIN_DIR": d, "FCSWARM_LCM_LOGGER": d / "lcm-logger"}, marker


@pytest.mark.parametrize("mode", ["run", "batch"])
@pytest.mark.parametrize("case,edit,key", CASES, ids=[c[0] for c in CASES])
def test_refused(tmp_path, marker_bin, mode, case, edit, key):
    env_extra, marker = marker_bin
    bad = tmp_path / f"{case}.toml"
    bad.write_text(edit(with_absolute_key_file(CUBIC.read_text(), CUBIC)))
    assert bad.read_text() != CUBIC.read_text(), "the edit changed nothing"
    out = tmp_path / "out"
    r = fcswarm(mode, bad, "--out", out, env_extra=env_extra, timeout=60)
    assert r.returncode == 2, f"exit {r.returncode}:\n{r.stdout}\n{r.stderr}"
    first = r.stderr.splitlines()[0]
    assert first.startswith(f"{bad}:{key}: "), first
    assert not marker.exists(), f"processes were started: {marker.read_text()}"
    assert not (out / "run.lcmlog").exists()


def test_refused_with_real_binaries(tmp_path, binaries):
    bad = tmp_path / "bad.toml"
    bad.write_text(CASES[2][1](with_absolute_key_file(CUBIC.read_text(), CUBIC)))
    out = tmp_path / "out"
    r = fcswarm("run", bad, "--out", out, timeout=60)
    assert r.returncode == 2 and r.stderr.startswith(f"{bad}:run.dt_s: "), r.stderr
    assert not (out / "run.lcmlog").exists() and not (out / "logs").exists()


def test_not_toml_and_missing_file(tmp_path, marker_bin):
    env_extra, marker = marker_bin
    junk = tmp_path / "junk.toml"
    junk.write_text("x = = 3\n")
    r = fcswarm("batch", junk, "--out", tmp_path / "o", env_extra=env_extra)
    assert r.returncode == 2 and r.stderr.startswith(f"{junk}:1:"), r.stderr
    r = fcswarm("run", tmp_path / "nope.toml", "--out", tmp_path / "o", env_extra=env_extra)
    assert r.returncode == 2 and r.stderr.startswith(f"{tmp_path / 'nope.toml'}:"), r.stderr
    assert not marker.exists()
