"""`fcswarm scenario generate N`: a valid N-UAV scenario in the pattern of the canonical one.

Everything but the UAVs and the topology comes from a base scenario (default
sitl/scenarios/cubic.toml: airframe, limits, controller, target, wind, disturbance,
faults). The swarm:
- leaders: the first round(2N/3) ids (8 of 12, as in the canonical file), on stacked
  rings of RING leaders each, flying the canonical formation h_i (radius 500 m, rate
  0.02 rad/s, phases (2s - 1) 45 deg, height +25 m for the first half of a ring and
  -25 m for the second), ring j lifted by RING_SPACING_M j and turned by 45 / n_rings deg;
- topology: the leaders form one undirected ring (each hears both ring neighbours),
  every k-th leader hears the target (a share --target-share of them, at least one),
  follower f hears the two consecutive leaders 2f, 2f + 1 (mod the leader count) and the
  followers form an undirected ring (as 9-12 do in the canonical file);
- initial states: each leader at its formation slot around the target's t = 0
  position, each follower at the mean of its two leaders, both displaced by a seeded
  uniform +-JITTER_M, at 20 m/s, path angle and heading 0 (the canonical values).
Assumption 2 holds because the leader ring is connected and some leader hears the
target; Assumption 3 because every follower hears a leader. Every UAV has at most 4
neighbours (FC_MAX_NEIGHBOURS = 8). The result is checked by fcswarm-scenario check.
"""

import math
import os
import subprocess

import numpy as np

from . import campaign as C

RING = 8               # leaders per formation ring (the canonical ring)
RING_SPACING_M = 100.0  # height between stacked rings
JITTER_M = 50.0
RADIUS_M, RATE_RADPS, HEIGHT_M = 500.0, 0.02, 25.0
SPEED_MPS = 20.0


def _target_p0(doc):
    """The target's position at t = 0 from [target] (p0_k = offset + sin_amp sin(ph) + cos_amp cos(ph))."""
    p = []
    for axis in ("x", "y", "z"):
        a = doc["target"].get(axis, {})
        ph = math.radians(a.get("phase_deg", 0.0))
        p.append(a.get("offset_m", 0.0) + a.get("sin_amp_m", 0.0) * math.sin(ph)
                 + a.get("cos_amp_m", 0.0) * math.cos(ph))
    return np.array(p)


def generate(n, base_path=None, leaders=None, target_share=0.25, seed=1, duration=None, name=None):
    """The scenario document of an n-UAV swarm (see the module doc)."""
    if n < 2:
        raise ValueError("N must be >= 2 (a leader and a follower)")
    n_l = leaders if leaders is not None else max(1, round(2 * n / 3))
    if not 1 <= n_l <= n:
        raise ValueError(f"--leaders must be in [1, N = {n}], got {n_l}")
    if not 0.0 < target_share <= 1.0:
        raise ValueError(f"--target-share must be in (0, 1], got {target_share}")
    n_f = n - n_l
    base_path = base_path or os.path.join(C.repo_root(), "sitl", "scenarios", "cubic.toml")
    doc = C.load_doc(base_path)
    doc["run"]["name"] = name or f"generated_{n}"
    if duration:
        C.set_duration(doc, duration)
    rng = np.random.default_rng(seed)
    p0 = _target_p0(doc)
    n_rings = math.ceil(n_l / RING)
    uavs, pos = [], {}
    for i in range(n_l):
        ring, s = divmod(i, RING)
        phase = (2 * s + 1) * 45.0 + ring * 45.0 / n_rings
        height = (HEIGHT_M if s < RING // 2 else -HEIGHT_M) + RING_SPACING_M * ring
        slot = p0 + np.array([RADIUS_M * math.cos(math.radians(phase)), height,
                              RADIUS_M * math.sin(math.radians(phase))])
        p = slot + rng.uniform(-JITTER_M, JITTER_M, 3)
        p[1] = max(p[1], 10.0)  # above ground
        pos[i + 1] = p
        uavs.append({"id": i + 1, "role": "leader", "position_m": [round(float(v), 3) for v in p],
                     "speed_mps": SPEED_MPS, "path_angle_deg": 0.0, "heading_deg": 0.0,
                     "formation": {"radius_m": RADIUS_M, "rate_radps": RATE_RADPS, "phase_deg": phase,
                                   "height_m": height}})
    edges = []
    every = max(1, round(1.0 / target_share))
    for i in range(1, n_l + 1, every):
        edges.append([i, 0])
    if n_l > 1:
        for i in range(1, n_l + 1):
            j = i % n_l + 1
            if j != i and [i, j] not in edges:
                edges += [[i, j], [j, i]] if n_l > 2 or i == 1 else []
    for f in range(n_f):
        fid = n_l + 1 + f
        a, b = (2 * f) % n_l + 1, (2 * f + 1) % n_l + 1
        heard = [a] if a == b else [a, b]
        edges += [[fid, x] for x in heard]
        p = np.mean([pos[x] for x in heard], axis=0) + rng.uniform(-JITTER_M, JITTER_M, 3)
        p[1] = max(p[1], 10.0)
        uavs.append({"id": fid, "role": "follower", "position_m": [round(float(v), 3) for v in p],
                     "speed_mps": SPEED_MPS, "path_angle_deg": 0.0, "heading_deg": 0.0})
    if n_f > 1:
        for f in range(n_f):
            a, b = n_l + 1 + f, n_l + 1 + (f + 1) % n_f
            if [a, b] not in edges:
                edges += [[a, b], [b, a]] if n_f > 2 or f == 0 else []
    doc["uav"] = uavs
    doc["topology"] = {"edges": edges}
    return doc


def check(path):
    """fcswarm-scenario check PATH: (returncode, output)."""
    tool = os.path.join(os.path.dirname(C.batch_binary()), "fcswarm-scenario")
    r = subprocess.run([tool, "check", path], capture_output=True, text=True, timeout=120)
    return r.returncode, (r.stdout + r.stderr).strip()


def write(doc, path, n):
    C.write_scenario(doc, path, header=[f"fcswarm scenario generate {n}: {len(doc['uav'])} UAVs "
                                        f"(pattern of the canonical topology; tools/fcswarm/generate.py)"])
