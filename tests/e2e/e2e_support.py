"""Helpers of the end-to-end tests (tests/e2e): running the fcswarm command, scenario
variants, raw log records, processes. (A module of its own, not conftest, so that the
tests can import it whatever other conftest modules a pytest run collects.)"""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
TOOLS = REPO / "tools"
try:
    import fcswarm  # noqa: F401
except ImportError:  # not installed (pip install -e tools): use the source tree
    sys.path.insert(0, str(TOOLS))
os.environ.setdefault("FCSWARM_LCMGEN", str(REPO / "build" / "host" / "lcmgen" / "python"))

BIN_DIR = Path(os.environ.get("FCSWARM_BIN_DIR") or REPO / "build" / "host" / "sitl")
BINARIES = ("fcswarm-scenario", "fcswarm-plant", "fcswarm-node", "fcswarm-batch", "fcswarm-logger")
CUBIC = REPO / "sitl" / "scenarios" / "cubic.toml"


def env(**extra):
    e = dict(os.environ)
    e["PYTHONPATH"] = str(TOOLS) + (os.pathsep + e["PYTHONPATH"] if e.get("PYTHONPATH") else "")
    e.setdefault("MPLBACKEND", "Agg")
    e.update({k: str(v) for k, v in extra.items()})
    return e


def fcswarm_argv(*args):
    return [sys.executable, "-m", "fcswarm", *map(str, args)]


def fcswarm(*args, timeout=120, env_extra=None):
    """Runs the fcswarm command; a CompletedProcess with text stdout/stderr."""
    return subprocess.run(fcswarm_argv(*args), capture_output=True, text=True, timeout=timeout,
                          env=env(**(env_extra or {})), cwd=REPO, stdin=subprocess.DEVNULL)


def popen(*args, env_extra=None, **kw):
    return subprocess.Popen(fcswarm_argv(*args), env=env(**(env_extra or {})), cwd=REPO,
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def scenario_text(duration_s, base=CUBIC):
    """The text of base with [run] duration_s replaced (nothing else changes)."""
    text = Path(base).read_text()
    run = re.search(r"^\[run\][^\[]*", text, re.M)
    assert run, f"{base}: no [run] table"
    block, n = re.subn(r"^duration_s\s*=\s*[^#\n]*", f"duration_s = {float(duration_s)!r}",
                       run.group(0), count=1, flags=re.M)
    assert n == 1, f"{base}: no [run] duration_s"
    return with_absolute_key_file(text[:run.start()] + block + text[run.end():], base)


def with_absolute_key_file(text, base):
    """text with a relative [network] key_file made absolute against base's directory, so
    that the scenario still names its key file when it is written elsewhere."""
    def absolute(m):
        value = m.group(2)
        if value.startswith("/"):
            return m.group(0)
        return f'{m.group(1)}"{(Path(base).resolve().parent / value).as_posix()}"'
    return re.sub(r'^(key_file\s*=\s*)"([^"]*)"', absolute, text, flags=re.M)


def write_scenario(path, duration_s, base=CUBIC):
    path = Path(path)
    path.write_text(scenario_text(duration_s, base))
    return path


# ------------------------------------------------------------------ logs

def payloads(log_path, unique=True, commands=False):
    """{'truth': {step: bytes}, 'telemetry': {(id, step): bytes}, 'command': {(id, step):
    bytes}} (with commands) of an LCM log: the raw
    encoded messages (fingerprint included), as recorded. Duplicates are an error (unique),
    else the last one is kept (a logger's log of an attacked run: forged copies).

    The keys are read at their fixed offsets (after the 8-byte fingerprint: truth_t utime,
    step; telemetry_t utime, id, step), checked against a full decode of the first record."""
    import struct

    from fcswarm import lcmgen
    from fcswarm.lcmlog import iter_events

    types = lcmgen.load()
    truth_t, tel_t, cmd_t = types["truth_t"], types["telemetry_t"], types["command_t"]
    assert list(truth_t.__slots__[:2]) == ["utime", "step"]
    assert list(tel_t.__slots__[:3]) == ["utime", "id", "step"]
    assert list(cmd_t.__slots__[:3]) == ["utime", "id", "step"]
    fp_truth, fp_tel = truth_t._get_packed_fingerprint(), tel_t._get_packed_fingerprint()
    fp_cmd = cmd_t._get_packed_fingerprint()
    one, two = struct.Struct(">i").unpack_from, struct.Struct(">ii").unpack_from
    truth, tel, cmd = {}, {}, {}
    for _, _, _, data in iter_events(log_path):
        head = data[:8]
        if head == fp_truth:
            step = one(data, 16)[0]
            assert not unique or step not in truth, f"{log_path}: truth of step {step} twice"
            truth[step] = bytes(data)
        elif head == fp_tel:
            key = two(data, 16)
            assert not unique or key not in tel, f"{log_path}: telemetry of UAV {key[0]} step {key[1]} twice"
            tel[key] = bytes(data)
        elif commands and head == fp_cmd:
            key = two(data, 16)
            assert not unique or key not in cmd, f"{log_path}: command of UAV {key[0]} step {key[1]} twice"
            cmd[key] = bytes(data)
    if truth:
        k = min(truth)
        assert truth_t.decode(truth[k]).step == k
    if tel:
        k = min(tel)
        m = tel_t.decode(tel[k])
        assert (m.id, m.step) == k
    if cmd:
        k = min(cmd)
        m = cmd_t.decode(cmd[k])
        assert (m.id, m.step) == k
    out = {"truth": truth, "telemetry": tel}
    if commands:
        out["command"] = cmd
    return out


def assert_same_records(a, b, what, name_a="multi-process", name_b="batch"):
    """Bit-for-bit equality of two {key: bytes} maps, with a readable first difference."""
    only_a = sorted(set(a) - set(b))
    only_b = sorted(set(b) - set(a))
    assert not only_a and not only_b, (
        f"{what}: {len(only_a)} records only in {name_a} (first {only_a[:5]}), "
        f"{len(only_b)} only in {name_b} (first {only_b[:5]})")
    diff = [k for k in sorted(a) if a[k] != b[k]]
    assert not diff, (f"{what}: {len(diff)} of {len(a)} records differ; first at {diff[0]} "
                      f"(byte {next(i for i, (x, y) in enumerate(zip(a[diff[0]], b[diff[0]])) if x != y)})")


# ------------------------------------------------------------------ processes

def manifest(out):
    with open(Path(out) / "logs" / "launch.json") as f:
        return json.load(f)


def alive(pid):
    """True if pid runs (a zombie or a missing /proc entry count as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")


def processes_mentioning(text):
    """pids of live processes whose command line contains text."""
    found = []
    for d in os.listdir("/proc"):
        if not d.isdigit() or int(d) == os.getpid():
            continue
        try:
            with open(f"/proc/{d}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode("utf-8", "replace")
        except OSError:
            continue
        if text in cmd and alive(int(d)):
            found.append((int(d), cmd))
    return found


def assert_no_children(out):
    """Every process of the run's launch.json is gone, nothing mentions its bus URL or
    its scenario copy."""
    m = manifest(out)
    left = [(p["name"], p["pid"]) for p in m["processes"] if p["pid"] and alive(p["pid"])]
    assert not left, f"processes of the run still alive: {left}"
    for marker in filter(None, [m.get("bus"), m.get("scenario")]):
        assert not processes_mentioning(marker), \
            f"processes mentioning {marker} still alive: {processes_mentioning(marker)}"


def wait_for_progress(out, t_min, proc, timeout=60.0, log="plant.log"):
    """Waits until the plant (batch) log reports progress at t >= t_min."""
    path = Path(out) / "logs" / log
    deadline = time.monotonic() + timeout
    pat = re.compile(r"^progress .*\bt=([0-9.eE+-]+)", re.M)
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            out_, err = proc.communicate()
            pytest.fail(f"the launcher ended early ({proc.returncode}) waiting for t >= {t_min}:"
                        f"\n{out_}\n{err}")
        try:
            ts = [float(x) for x in pat.findall(path.read_text(errors="replace"))]
        except OSError:
            ts = []
        if ts and max(ts) >= t_min:
            return max(ts)
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    pytest.fail(f"waited {timeout} s for progress t >= {t_min} in {path}")


def batch_payloads(scenario, log):
    """payloads() of the batch run of scenario, its log written to log: the reference of
    a multi-process run (bit-identical to it)."""
    r = subprocess.run([str(BIN_DIR / "fcswarm-batch"), str(scenario), "--log", str(log)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return payloads(log)
