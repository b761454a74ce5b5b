"""A synthetic fcswarm run with known metrics, written with lcm.EventLog.

12 UAVs on the canonical topology (SPEC sec 3); target p0 = [10 t, 50, 0].
Leaders 1..8 sit at p0 + h_i + e(t) (a square prism: corners 100 m from its
axis, y = +25 m for 1-4 and -25 m for 5-8), e = [10, 0, 0] m before t = 1 s and [1, 0, 0] m after.
Followers 9-11 sit inside the leaders' hull, follower 12 at p0 + [0, 40, 0],
15 m above it. Telemetry: p~ = p + [0, 0, 0.5]; d^ = (q' - u_ach) + [0.3, 0, 0.4];
l1 = 5 + t (+ 0.1 for UAV 12); UAV 3's thrust at its 25 N limit for steps
100..149 and 300..309; u_sw x of UAV 1 alternates +-1.
"""

import math

import lcm
import numpy as np

import fcswarm.lcmgen as lcmgen
from fcswarm.topology import canonical_edges

DT = 0.01
STEPS = 400  # t = 0 .. 3.99, duration 4 s
IDS = list(range(1, 13))
LEADERS = IDS[:8]
MU_MIN = [0.0, -math.radians(12), -math.radians(60)]
MU_MAX = [25.0, math.radians(12), math.radians(60)]


def offsets(t):
    """h_i and h'_i of the 8 leaders at time t: (8, 3) each."""
    ang = 0.02 * t + (np.arange(8) % 4) * math.pi / 2  # a square prism
    y = np.where(np.arange(8) < 4, 25.0, -25.0)
    h = np.stack([100 * np.cos(ang), y, 100 * np.sin(ang)], axis=1)
    hd = np.stack([-2 * np.sin(ang), 0 * y, 2 * np.cos(ang)], axis=1)
    return h, hd


class SyntheticRun:
    def __init__(self):
        self.types = lcmgen.load()
        self.path = None
        self.event_sizes = []

    # the state of UAV index n (0-based) at step k
    def state(self, k, n):
        t = k * DT
        p0 = np.array([10 * t, 50.0, 0.0])
        q0 = np.array([10.0, 0.0, 0.0])
        if n < 8:
            h, hd = offsets(t)
            e = np.array([10.0 if t < 1.0 else 1.0, 0.0, 0.0])
            return p0 + h[n] + e, q0 + hd[n] + np.array([0.0, 0.0, 0.2]), h[n], hd[n]
        inside = {8: [20.0, 0.0, 10.0], 9: [-30.0, 5.0, 0.0], 10: [0.0, -10.0, -40.0],
                  11: [0.0, 40.0, 0.0]}[n]
        return p0 + np.array(inside), q0.copy(), np.zeros(3), np.zeros(3)

    def run_info(self, phase, status):
        ri = self.types["run_info_t"]()
        ri.utime, ri.phase, ri.status = 0 if phase == 0 else int(STEPS * DT * 1e6), phase, status
        ri.scenario, ri.seed, ri.dt, ri.duration = "synthetic", 42, DT, STEPS * DT
        ri.n_uavs, ri.ids = 12, IDS
        ri.roles = [0] * 8 + [1] * 4
        edges = canonical_edges()
        ri.n_edges = len(edges)
        ri.edge_receiver = [e[0] for e in edges]
        ri.edge_sender = [e[1] for e in edges]
        ri.edge_weight = [e[2] for e in edges]
        ri.mu_min, ri.mu_max, ri.fteso_input = MU_MIN, MU_MAX, 0
        ri.scenario_toml = 'name = "synthetic"\nduration = 4.0\n'
        return ri

    def truth(self, k):
        T = self.types
        msg = T["truth_t"]()
        msg.utime, msg.step, msg.t = int(k * DT * 1e6), k, k * DT
        msg.p0, msg.q0, msg.a0 = [10 * k * DT, 50.0, 0.0], [10.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        for n, i in enumerate(IDS):
            p, q, h, hd = self.state(k, n)
            u = T["uav_truth_t"]()
            u.id, u.is_leader = i, n < 8
            u.p, u.q, u.h, u.h_dot = p.tolist(), q.tolist(), h.tolist(), hd.tolist()
            u.V = float(np.linalg.norm(q))
            u.qdot = [0.1 * i, -0.2, 0.05 * k]
            u.mu_applied = [10.0, 0.03, 0.0]
            u.eta_a, u.b_a, u.eta_m, u.b_m = [1.0] * 3, [0.0] * 3, [1.0] * 2, [0.0] * 2
            msg.uav.append(u)
        msg.n = len(msg.uav)
        return msg

    def telemetry(self, k, n):
        T = self.types
        i = IDS[n]
        p, q, h, _ = self.state(k, n)
        tm = T["telemetry_t"]()
        tm.utime, tm.id, tm.step = int(k * DT * 1e6), i, k
        tm.p_est = (p + [0.0, 0.0, 0.5]).tolist()
        tm.q_est = q.tolist()
        tm.h = h.tolist()
        u_ach = np.array([0.5, 1.0, -0.5])
        tm.u_ach, tm.u = u_ach.tolist(), (u_ach + 1.0).tolist()
        d = np.array([0.1 * i, -0.2, 0.05 * k]) - u_ach
        tm.d_hat = (d + [0.3, 0.0, 0.4]).tolist()
        tm.l1 = [5.0 + k * DT + (0.1 if i == 12 else 0.0)] * 3
        tm.l2 = [1.0] * 3
        tm.s = [0.01, -0.02, 0.0]
        tm.u_sw = [(1.0 if k % 2 else -1.0) if i == 1 else 0.0, 0.0, 0.0]
        sat = i == 3 and (100 <= k < 150 or 300 <= k < 310)
        tm.thrust, tm.alpha, tm.phi = (25.0 if sat else 10.0), 0.03, 0.0
        tm.saturated = 1 if sat else 0
        tm.step_used = tm.total_used = 2
        return tm

    def write_truth_only(self, path, steps=20):
        """A log of truth_t records alone (no run_info, no telemetry), at path; returns it."""
        log = lcm.EventLog(str(path), "w")
        for k in range(steps):
            log.write_event(k, "TRUTH", self.truth(k).encode())
        log.close()
        return path

    def write(self, path, steps=STEPS):
        self.path = str(path)
        log = lcm.EventLog(self.path, "w", overwrite=True)
        self.event_sizes = []

        def put(channel, msg):
            data = msg.encode()
            log.write_event(0, channel, data)
            self.event_sizes.append(28 + len(channel) + len(data))

        put("FCSWARM_RUN_INFO", self.run_info(0, "running"))
        for k in range(steps):
            put("FCSWARM_TRUTH", self.truth(k))
            for n in range(12):
                put(f"FCSWARM_TELEMETRY_{IDS[n]}", self.telemetry(k, n))
            if k < 3:
                cmd = self.types["command_t"]()
                cmd.id, cmd.step, cmd.thrust = 1, k, 10.0
                put("FCSWARM_COMMAND_1", cmd)
        put("FCSWARM_RUN_INFO", self.run_info(1, "ok"))
        log.close()
        return self.path
