"""fcswarm scenario generate: N-UAV scenarios in the pattern of the canonical topology,
accepted by the scenario loader, with Assumptions 2/3 and the neighbour bound holding,
the canonical topology reproduced at N = 12, and a generated swarm that converges."""

import json
import os
import subprocess
import sys
import tomllib
from collections import defaultdict, deque
from pathlib import Path

import pytest

from fcswarm import generate as G

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("FCSWARM_BIN_DIR", REPO / "build" / "host" / "sitl"))
FC_MAX_NEIGHBOURS = 8  # firmware/include/fc_controller.h


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=str(REPO / "tools"))
    return subprocess.run([sys.executable, "-m", "fcswarm", *map(str, args)], capture_output=True, text=True,
                          env=env, timeout=300)


def _structure(doc):
    roles = {u["id"]: u["role"] for u in doc["uav"]}
    heard = defaultdict(set)
    for e in doc["topology"]["edges"]:
        heard[e[0]].add(e[1])
    return roles, heard


@pytest.mark.parametrize("n", [2, 3, 12, 100, 1000])  # ids above 511 fit the bus (FC_BUS_MAX_ID 65535)
def test_generated_scenario_is_valid(tmp_path, n):
    path = tmp_path / f"g{n}.toml"
    r = _cli("scenario", "generate", n, "--out", path, "--duration", 10)
    assert r.returncode == 0, r.stderr
    assert f"{n} UAVs" in r.stdout  # fcswarm-scenario check's own line
    doc = tomllib.loads(path.read_text())
    roles, heard = _structure(doc)
    leaders = [i for i, r_ in roles.items() if r_ == "leader"]
    followers = [i for i, r_ in roles.items() if r_ == "follower"]
    assert len(roles) == n and len(leaders) == max(1, round(2 * n / 3))
    assert sorted(roles) == list(range(1, n + 1))
    for i in roles:  # the firmware's compile-time bound (the target is not counted)
        assert len(heard[i] - {0}) <= FC_MAX_NEIGHBOURS
    hearers = [i for i in leaders if 0 in heard[i]]
    assert hearers and all(roles[i] == "leader" for i in hearers)
    assert len(hearers) == len(range(1, len(leaders) + 1, 4))  # a quarter of the leaders
    # Assumption 2: every leader is reached from a target hearer over leader links
    seen, todo = set(hearers), deque(hearers)
    while todo:
        a = todo.popleft()
        for b in leaders:
            if a in heard[b] and b not in seen:
                seen.add(b)
                todo.append(b)
    assert seen == set(leaders)
    # Assumption 3: every follower hears a leader
    assert all(heard[f] & set(leaders) for f in followers)


def test_twelve_reproduces_the_canonical_topology():
    doc = G.generate(12)
    canonical = tomllib.loads((REPO / "sitl/scenarios/cubic.toml").read_text())
    as_set = lambda d: {tuple(e[:2]) for e in d["topology"]["edges"]}
    assert as_set(doc) == as_set(canonical)
    assert [u["role"] for u in doc["uav"]] == [u["role"] for u in canonical["uav"]]
    assert [u["formation"]["phase_deg"] for u in doc["uav"][:8]] == \
        [u["formation"]["phase_deg"] for u in canonical["uav"][:8]]


def test_bad_arguments_are_refused(tmp_path):
    for args, what in (((1,), "N must be >= 2"), ((10, "--leaders", 11), "--leaders"),
                       ((10, "--target-share", 0), "--target-share")):
        r = _cli("scenario", "generate", *args, "--out", tmp_path / "x.toml")
        assert r.returncode == 2 and what in r.stderr, r.stderr
        assert not (tmp_path / "x.toml").exists()


def test_a_generated_24_uav_swarm_converges(tmp_path):
    # the paper's claim (leaders under 5 m, followers inside the leaders' hull) for a
    # swarm twice the canonical size on two stacked rings
    path, summ = tmp_path / "g24.toml", tmp_path / "s.json"
    assert _cli("scenario", "generate", 24, "--out", path).returncode == 0
    r = subprocess.run([str(BIN / "fcswarm-batch"), str(path), "--summary", str(summ), "--log-every", "10",
                        "--progress-every", "0"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    s = json.loads(summ.read_text())
    assert s["last_quarter_leader_formation_err_max_m"] < 5.0
    # within a metre of the hull: containment, up to the followers' own tracking error
    assert s["last_quarter_follower_hull_dist_max_m"] < 1.0
