"""[network] end to end: an impaired run (loss, latency, jitter, an outage, a crash and
restart of one UAV's flight computer) is bit-identical in batch and multi-process mode,
the launcher really kills the crashed node and starts a new one; with on_timeout = "hold"
a node process that dies (SIGKILL) is restarted and rejoins, one that is stopped
(SIGSTOP/SIGCONT) resumes and rejoins, and the run completes with the event in its log."""

import os
import re
import signal
from pathlib import Path

import numpy as np
import pytest

from e2e_support import (CUBIC, REPO, assert_no_children, assert_same_records, fcswarm, manifest,
                         payloads, popen, scenario_text, wait_for_progress)

LOSSY = REPO / "sitl" / "scenarios" / "cubic_lossy.toml"
DT = 0.01


def _with(text, edits):
    for old, new in edits:
        assert old in text, f"no {old!r} in the scenario"
        text = text.replace(old, new, 1)
    return text


@pytest.fixture(scope="module")
def lossy_short(tmp_path_factory, binaries):
    """cubic_lossy in 3 s: its outage (UAV 3, 0.5-1.2 s) and crash (UAV 5, 1.0-1.5 s)
    moved inside."""
    text = _with(scenario_text(3.0, LOSSY), [
        ("from_s = 80.0", "from_s = 0.5"), ("to_s = 90.0", "to_s = 1.2"),
        ("at_s = 100.0", "at_s = 1.0"), ("restart_s = 105.0", "restart_s = 1.5")])
    path = tmp_path_factory.mktemp("scenario") / "cubic_lossy_3s.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def lossy_runs(lossy_short, tmp_path_factory):
    out = {}
    for mode in ("batch", "run"):
        d = tmp_path_factory.mktemp(mode)
        r = fcswarm(mode, lossy_short, "--out", d, "--quiet", timeout=180)
        assert r.returncode == 0, f"{mode}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
        out[mode] = (d, payloads(d / "run.lcmlog"))
    return out


def test_impaired_run_is_bit_identical(lossy_runs):
    b, m = lossy_runs["batch"][1], lossy_runs["run"][1]
    # UAV 5 sends no telemetry while it is down (steps 100..149)
    assert len(b["truth"]) == 300 and len(b["telemetry"]) == 12 * 300 - 50
    assert not any((5, k) in b["telemetry"] for k in range(100, 150))
    assert (5, 99) in b["telemetry"] and (5, 150) in b["telemetry"]
    assert_same_records(m["truth"], b["truth"], "truth_t")
    assert_same_records(m["telemetry"], b["telemetry"], "telemetry_t")


def test_impaired_run_loses_what_the_model_says(lossy_runs):
    """The controller sees the radio: messages older than one step, missing neighbours,
    and UAV 5's command held (its failsafe) exactly while it is down."""
    from fcswarm.lcmlog import read_log
    log = read_log(lossy_runs["run"][0] / "run.lcmlog")
    ids = list(log.ids)
    held = log.truth.cmd_held[:, ids.index(5)]
    steps = log.truth.step
    assert (held[(steps >= 100) & (steps < 150)] == 1).all()
    assert (held[(steps < 100) | (steps >= 150)] == 0).all()
    others = [i for i in range(len(ids)) if ids[i] != 5]
    assert (log.truth.cmd_held[:, others] == 0).all()
    # latency 5..7 steps: after the first messages arrive no neighbour is younger than 5
    age = log.telemetry.neighbour_age[steps >= 20]
    used = age[age > 0]
    assert used.min() >= 5, used.min()
    # 20 % loss: missing neighbours are counted
    assert np.nansum(log.telemetry.step_missing) > 0


def test_the_launcher_killed_and_restarted_the_crashed_node(lossy_runs):
    out = lossy_runs["run"][0]
    m = manifest(out)
    ev = [(e["what"], e["uav"], e.get("step")) for e in m["events"]]
    assert ev == [("crash", 5, 100), ("restart", 5, 150)], ev
    procs = {p["name"]: p for p in m["processes"]}
    assert procs["node 5"]["returncode"] == -signal.SIGKILL
    assert procs["node 5 (restart 1)"]["returncode"] == 0
    assert procs["node 5 (restart 1)"]["pid"] != procs["node 5"]["pid"]
    # the 50 steps UAV 5 was down are not counted as telemetry the logger lost
    assert m["log_check"]["missing_telemetry"] == 0 and m["log_check"]["missing_truth"] == 0, m["log_check"]
    assert_no_children(out)


# ------------------------------------------------------------------ unscheduled deaths

@pytest.fixture
def hold_scenario(tmp_path, binaries):
    """The cubic for 20 s with on_timeout = "hold" and a 1 s timeout, run paced at 5 x real
    time (_run_and_act): 4 s, longer than the stops below (unpaced, the lockstep runs at
    25-40 x and the plant, not waiting for a held UAV, ends before the stop does)."""
    text = _with(scenario_text(20.0, CUBIC), [
        ("timeout_s = 5.0", "timeout_s = 1.0"), ('on_timeout = "stop"', 'on_timeout = "hold"')])
    path = tmp_path / "cubic_hold.toml"
    path.write_text(text)
    return path


def _run_and_act(scenario, out, act):
    p = popen("run", scenario, "--out", out, "--quiet", "--max-rtf", "5")
    try:
        wait_for_progress(out, 1.0, p)
        node = next(x for x in manifest(out)["processes"] if x["name"] == "node 3")
        act(node["pid"])
        so, se = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            p.communicate(timeout=30)
    return p.returncode, so, se


def _held_then_back(log):
    ids = list(log.ids)
    held = log.truth.cmd_held[:, ids.index(3)]
    assert held.sum() > 0, "UAV 3 was never held"
    assert (held[-100:] == 0).all(), "UAV 3 did not come back"
    return held


def test_a_killed_node_is_restarted_and_rejoins(hold_scenario, tmp_path):
    from fcswarm.lcmlog import read_log
    out = tmp_path / "out"
    rc, so, se = _run_and_act(hold_scenario, out, lambda pid: os.kill(pid, signal.SIGKILL))
    assert rc == 0, f"exit {rc}\n{so}\n{se}"
    m = manifest(out)
    died = [e for e in m["events"] if e["what"] == "died"]
    assert len(died) == 1 and died[0]["uav"] == 3 and "SIGKILL" in died[0]["how"], m["events"]
    rejoined = [e for e in m["events"] if e["what"] == "rejoin"]
    assert [e["uav"] for e in rejoined] == [3], m["events"]
    assert "node 3" in se and "rejoins" in se, se
    log = read_log(out / "run.lcmlog")
    assert log.status.startswith("ok"), log.status
    assert re.search(r"UAV 3 rejoined at step (\d+)", log.status), log.status
    assert "never came back" not in log.status
    _held_then_back(log)
    assert_no_children(out)


def test_a_stopped_node_resumes_and_rejoins(hold_scenario, tmp_path):
    import time
    from fcswarm.lcmlog import read_log
    out = tmp_path / "out"

    def stop_for_a_while(pid):
        os.kill(pid, signal.SIGSTOP)
        time.sleep(3.0)  # three times the timeout: the plant holds UAV 3 meanwhile
        os.kill(pid, signal.SIGCONT)

    rc, so, se = _run_and_act(hold_scenario, out, stop_for_a_while)
    assert rc == 0, f"exit {rc}\n{so}\n{se}"
    # it either caught up step by step or, finding the plant further on, rejoined there
    # ("rejoining there" in node-3.log); either way its commands count again
    plant_log = (out / "logs" / "plant.log").read_text()
    assert re.search(r"UAV 3 is back at step \d+", plant_log), plant_log
    log = read_log(out / "run.lcmlog")
    assert log.status.startswith("ok; held"), log.status
    assert "UAV 3:" in log.status and "never came back" not in log.status, log.status
    _held_then_back(log)
    assert_no_children(out)


# ------------------------------------------------------------------ kernel loss

def _namespaces():
    import subprocess
    r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True, timeout=30)
    return [ln.split()[0] for ln in r.stdout.splitlines() if ln.strip()]


def test_lockstep_under_kernel_loss_is_bit_identical(lossy_short, lossy_runs, tmp_path):
    """5 % of every datagram dropped by the kernel (eBPF filter on the loopback of the
    run's own network namespace): the transport recovers every loss (sensors, commands,
    telemetry, neighbour messages, start-up, the crashed UAV's restart), so the run
    completes and equals the batch bit for bit; the namespace is gone afterwards."""
    assert os.geteuid() == 0, "--kernel-loss needs root (ip netns, tc): run the e2e tests as root"
    out = tmp_path / "kl"
    r = fcswarm("run", lossy_short, "--out", out, "--quiet", "--kernel-loss", "5%", timeout=180)
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    m = manifest(out)
    kl = m["kernel_loss"]
    assert kl["probability"] == 0.05 and "eBPF" in kl["filter"], kl
    assert kl["netns"] not in _namespaces()
    rec = payloads(out / "run.lcmlog")
    b = lossy_runs["batch"][1]
    assert_same_records(rec["truth"], b["truth"], "truth_t")
    assert_same_records(rec["telemetry"], b["telemetry"], "telemetry_t")
    assert_no_children(out)


def test_kernel_loss_filter_drops_the_set_fraction(tmp_path):
    """The filter itself: 20000 multicast datagrams on the namespace's loopback, 10 %
    dropped within 5 binomial standard deviations (0.0106)."""
    import subprocess
    import sys
    from fcswarm import kernelloss
    assert os.geteuid() == 0, "--kernel-loss needs root (ip netns, tc): run the e2e tests as root"
    kl = kernelloss.KernelLoss(0.1, tmp_path).create()
    try:
        probe = tmp_path / "probe.py"
        probe.write_text(PROBE)
        r = subprocess.run(kl.argv_prefix() + [sys.executable, str(probe)], capture_output=True,
                           text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        sent, got = map(int, r.stdout.split())
    finally:
        kl.remove()
    assert kl.name not in _namespaces()
    loss = 1.0 - got / sent
    assert abs(loss - 0.1) < 5 * (0.1 * 0.9 / sent) ** 0.5, (sent, got, loss)


PROBE = '''
import socket, struct
grp, port, n = "239.255.1.2", 30001, 20000
r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
r.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
r.bind(("", port))
r.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
             struct.pack("4sl", socket.inet_aton(grp), socket.INADDR_ANY))
r.setblocking(False)
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
got = 0
for i in range(n):  # receive as we go: no receive-buffer overflow counts as loss
    s.sendto(b"x" * 100, (grp, port))
    try:
        while True:
            r.recv(2000)
            got += 1
    except BlockingIOError:
        pass
r.settimeout(0.5)
try:
    while True:
        r.recv(2000)
        got += 1
except socket.timeout:
    pass
print(n, got)
'''


# ------------------------------------------------------------------ real time

def test_realtime_run_under_kernel_loss(tmp_path, binaries):
    """`--realtime --kernel-loss 10%`: no lockstep, nothing recovered: the kernel's losses
    are the radio's. The run completes at wall-clock rate and the loss measured from the
    run matches the setting: of the telemetry messages the nodes published (each node
    says how many steps it computed), the plant received (in time, or late, which it
    counts) 1 - P within 5 binomial standard deviations. (Telemetry is one datagram; a
    node that is descheduled past its step skips steps, which is lateness, not loss, so
    the count starts from what was published.) The formation stays bounded: every UAV
    within 50 m of where the lossless batch has it (10 % loss for 4 s moves a UAV by a few
    metres; a diverging one leaves by hundreds)."""
    from fcswarm.lcmlog import read_log
    assert os.geteuid() == 0, "--kernel-loss needs root (ip netns, tc): run the e2e tests as root"
    p_loss = 0.1
    scenario = tmp_path / "cubic_4s.toml"
    scenario.write_text(scenario_text(4.0, CUBIC))
    out = tmp_path / "rt"
    # half real time: 20 ms of wall clock per step
    r = fcswarm("run", scenario, "--out", out, "--quiet", "--realtime", "0.5", "--kernel-loss", "10%",
                timeout=180)
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    log = read_log(out / "run.lcmlog")
    st = re.search(r"realtime: (\d+) commands late \(an earlier step's applied\), (\d+) missing, "
                   r"(\d+) telemetry late", log.status)
    assert st, log.status
    assert len(log.truth.step) == 400
    computed = 0
    for i in log.ids:
        text = (out / "logs" / f"node-{int(i)}.log").read_text()
        m = re.search(r"realtime: computed (\d+) steps, skipped (\d+)", text)
        assert m, text
        computed += int(m.group(1))
    received = int(log.telemetry.present.sum()) + int(st.group(3))
    measured = 1.0 - received / computed
    sigma = (p_loss * (1 - p_loss) / computed) ** 0.5
    assert abs(measured - p_loss) < 5 * sigma, (measured, p_loss, sigma, received, computed)
    b = fcswarm("batch", scenario, "--out", tmp_path / "b", "--quiet", timeout=120)
    assert b.returncode == 0, b.stderr
    ref = read_log(tmp_path / "b" / "run.lcmlog")
    dist = np.linalg.norm(log.truth.p - ref.truth.p, axis=-1)
    assert np.nanmax(dist) < 50.0, np.nanmax(dist)


# ------------------------------------------------------------------ two hosts (veth)

class TwoHosts:
    """Two network namespaces joined by a veth pair stand in for two hosts: A (plant and
    UAVs 1-6) and B (UAVs 7-12), multicast routed over the veth (ttl = 1)."""

    def __init__(self, tag, loss=None, work=None):
        import subprocess
        self.sub = subprocess
        self.a, self.b = f"fcs-vethA-{os.getpid()}-{tag}", f"fcs-vethB-{os.getpid()}-{tag}"
        self.cmds = [
            ["ip", "netns", "add", self.a], ["ip", "netns", "add", self.b],
            ["ip", "link", "add", "fcsvA", "netns", self.a, "type", "veth", "peer", "name", "fcsvB",
             "netns", self.b]]
        for ns, dev, ip in ((self.a, "fcsvA", "10.77.0.1/24"), (self.b, "fcsvB", "10.77.0.2/24")):
            x = ["ip", "netns", "exec", ns]
            self.cmds += [x + ["ip", "link", "set", "lo", "up"],
                          x + ["ip", "addr", "add", ip, "dev", dev],
                          x + ["ip", "link", "set", dev, "up"],
                          x + ["ip", "route", "add", "224.0.0.0/4", "dev", dev]]
            if loss is not None:
                from fcswarm import kernelloss
                obj = kernelloss.KernelLoss(loss, work)._build()
                self.cmds += [x + ["tc", "qdisc", "add", "dev", dev, "clsact"],
                              x + ["tc", "filter", "add", "dev", dev, "ingress", "bpf", "direct-action",
                                   "obj", str(obj), "sec", "classifier"]]

    def __enter__(self):
        try:
            for c in self.cmds:
                r = self.sub.run(c, capture_output=True, text=True, timeout=30)
                assert r.returncode == 0, f"{' '.join(c)}: {r.stderr}"
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc):
        for ns in (self.a, self.b):
            self.sub.run(["ip", "netns", "del", ns], capture_output=True, timeout=30)

    def run(self, ns, *args):
        import subprocess
        import sys
        from e2e_support import env
        return subprocess.Popen(["ip", "netns", "exec", ns, sys.executable, "-m", "fcswarm", *map(str, args)],
                                env=env(), cwd=REPO, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("loss", [None, 0.05], ids=["lossless", "5%-loss-on-the-veth"])
def test_two_hosts_over_a_veth_bit_identical(loss, batch_3s, tmp_path):
    """The LAN recipe (--bus ...?ttl=1, --nodes, --no-plant) across two real network
    stacks: the run completes and equals the batch bit for bit; with 5 % loss on the veth
    (both directions) too, the plant writing the log (--plant-log) and recovering."""
    assert os.geteuid() == 0, "the veth test needs root (ip netns): run the e2e tests as root"
    scenario, batch = batch_3s
    url = "udpm://239.255.77.1:7667?ttl=1"
    with TwoHosts("l" if loss else "n", loss, tmp_path) as hosts:
        b = hosts.run(hosts.b, "run", scenario, "--out", tmp_path / "B", "--bus", url, "--no-plant",
                      "--nodes", "7-12", "--quiet")
        extra = ["--plant-log"] if loss else []
        a = hosts.run(hosts.a, "run", scenario, "--out", tmp_path / "A", "--bus", url, "--nodes", "1-6",
                      "--quiet", *extra)
        so_a, se_a = a.communicate(timeout=240)
        so_b, se_b = b.communicate(timeout=60)
    assert a.returncode == 0, f"host A: exit {a.returncode}\n{so_a}\n{se_a}"
    assert b.returncode == 0, f"host B: exit {b.returncode}\n{so_b}\n{se_b}"
    rec = payloads(tmp_path / "A" / "run.lcmlog")
    assert_same_records(rec["truth"], batch["truth"], "truth_t", "two hosts")
    assert_same_records(rec["telemetry"], batch["telemetry"], "telemetry_t", "two hosts")


@pytest.fixture(scope="module")
def batch_3s(tmp_path_factory, binaries):
    d = tmp_path_factory.mktemp("batch3")
    scenario = d / "cubic_3s.toml"
    scenario.write_text(scenario_text(3.0, CUBIC))
    r = fcswarm("batch", scenario, "--out", d / "out", "--quiet", timeout=120)
    assert r.returncode == 0, r.stderr
    return scenario, payloads(d / "out" / "run.lcmlog")


def test_a_crashed_uav_is_back_in_formation_within_20_s(tmp_path, binaries):
    """Issue 9's target: a UAV whose flight computer was down for 5 s (cubic_crash.toml,
    UAV 5 at 100-105 s) is back under 5 m formation error within 20 s of its restart,
    and the swarm's formation over 150-200 s is no worse than 2x the loss-free 2.53 m."""
    from fcswarm.analysis import analyze
    scenario = REPO / "sitl" / "scenarios" / "cubic_crash.toml"
    r = fcswarm("batch", scenario, "--out", tmp_path, "--quiet", timeout=120)
    assert r.returncode == 0, r.stderr
    m = analyze(tmp_path / "run.lcmlog", tmp_path, plots=False)
    (c,) = m["network"]["crash_recovery"]
    assert c["uav"] == 5 and c["first_below_after_restart_s"] is not None, c
    assert c["first_below_after_restart_s"] <= 20.0, c
    assert m["windows"]["150-200"]["leader_formation_err_max_m"] <= 2 * 2.53, m["windows"]["150-200"]
