"""A hostile peer on a live run's LCM groups (sitl/common/PROTOCOL.md "Hostile input").

    python tests/e2e/hostile_peer.py --bus URL --layout LAYOUT.json [--count N] [--rate R]
        [--classes malformed|forged|CLASS,...] [--seed S] [--report OUT.json] [--auth]

LAYOUT.json is what `fcswarm-plant SCENARIO --bus URL --print-layout` prints (every
group of the run, its port and who joins it). Against a `fcswarm run --out DIR`: URL is
the "bus" of DIR/logs/launch.json (or the run's --bus) and SCENARIO is DIR/scenario.toml. The peer waits until the run is in its
lockstep (a truth record on the control group), listens for a moment to capture real
traffic, then sends N datagrams at R per second (0: as fast as it can), cycling through
the classes, and writes a JSON report: datagrams sent per class, and per receiving
process (plant, logger, node<i>) how many rejections the datagrams it received must
cause (`expected_rejected`). It stops early, and says so, when the run's processes are
gone (no socket of the host is bound to the control port any more).

Malformed classes (the receivers must reject and count each of them without any
authentication): raw (random bytes, not an LCM frame: LCM itself drops them, nobody
counts them), random (random payload on a channel of the run), fingerprint (a valid
message of another type), truncated, trailing, mutated (a captured real message with
random bytes changed, the fingerprint among them), huge (array counts and string
lengths 0x40000000, 0x7ffffff0, 0x7fffffff, -1), nonfinite (NaN/Inf in commands, sensors,
target, neighbour messages, configurations), far_step (step 2^31-1 in sensors, target,
commands, neighbour messages), bad_id (ids that are not in the run or not the channel's),
channel (unknown channels on the control group: the logger's).

Forged classes (well-formed, plausible: only authentication can reject them), sent in
answer to the run's own traffic: forged_neighbour (each real neighbour message answered
at once by a copy claiming the same sender and step with p~ offset by +30 m, its tag
kept), ahead_neighbour (the same for the sender's NEXT step, so that it arrives before the
real one: a receiver keeps the first message of a step), untagged_neighbour (the same
with an all-zero tag), wrong_key_neighbour (the same
signed correctly, but with a key derived from another master secret), replay (each
neighbour message sent again 5 steps later: still in the receiver's store, bit for bit),
replay_old (sent again 100 steps later: outside the store and the replay window),
forged_command (each real command, which a UAV's telemetry carries, answered by one for
the same UAV and step with thrust x 1.5); forged_shutdown (one shutdown on every inbound group: ends the run).

--auth: the run authenticates its neighbour link (fcswarm-node --key-file): the
neighbour-channel datagrams only authentication can refuse (the forged neighbour classes,
replays, far_step neighbour messages) are expected in `expected_auth` per receiving node
(its telemetry's auth_* counters plus the resends its exit line reports), not in
`expected_rejected` (the checked-decode layer's counts).
"""

import argparse
import json
import math
import os
import random
import re
import socket
import struct
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))

from fcswarm import keys, lcmgen, runkey  # noqa: E402

LCM_MAGIC_SHORT = 0x4C433032  # "LC02": an unfragmented LCM message
MAX_PAYLOAD = 65000
MALFORMED = ("raw", "random", "fingerprint", "truncated", "trailing", "mutated", "huge",
             "nonfinite", "far_step", "bad_id", "channel")
NEIGHBOUR_FORGED = ("forged_neighbour", "ahead_neighbour", "untagged_neighbour", "wrong_key_neighbour", "replay",
                    "replay_old")
# the SITL's own channels (the run key's, sitl/common/fc_runkey.h): well-formed forgeries
# without a trailer or with another run's, and same-run replays (valid trailer, same step)
CONTROL_FORGED = ("forged_command", "other_run_command", "forged_sensors", "other_run_sensors",
                  "replay_control", "replay_hello")
FORGED = NEIGHBOUR_FORGED + CONTROL_FORGED
REPLAY_OLD_STEPS = 100  # > FC_NODE_HISTORY and FC_AUTH_WINDOW (64): neither stored nor in the window
SHUTDOWNS = ("forged_shutdown", "other_run_shutdown")
ALL = MALFORMED + FORGED + SHUTDOWNS
CONTROL_CHANNELS = ("FCS_HELLO", "FCS_READY", "FCS_CMD", "FCS_TEL", "FCS_TRUTH", "FCS_RUN_INFO",
                    "FCS_SHUTDOWN")
# the plant takes each step's command from the UAV's telemetry (one datagram per step)
PLANT_CHANNELS = ("FCS_HELLO", "FCS_READY", "FCS_TEL")
CHANNEL_TYPE = {"FCS_HELLO": "hello_t", "FCS_READY": "ready_t", "FCS_CMD": "command_t",
                "FCS_TEL": "telemetry_t", "FCS_TRUTH": "truth_t", "FCS_RUN_INFO": "run_info_t",
                "FCS_SHUTDOWN": "shutdown_t", "FCS_CONFIG_": "node_config_t",
                "FCS_SENSORS_": "sensors_t", "FCS_TARGET_": "target_t", "FCS_NBR_": "neighbour_t"}
HUGE = (0x40000000, 0x7FFFFFF0, 0x7FFFFFFF, -1)
FAR_STEP = 2**31 - 1


def frame(seq, channel, payload):
    return struct.pack(">II", LCM_MAGIC_SHORT, seq & 0xFFFFFFFF) + channel.encode() + b"\0" + payload


def unframe(data):
    """(channel, payload) of an unfragmented LCM datagram, or None."""
    if len(data) < 9 or struct.unpack_from(">I", data)[0] != LCM_MAGIC_SHORT:
        return None
    end = data.find(b"\0", 8)
    if end < 0:
        return None
    return data[8:end].decode(errors="replace"), bytes(data[end + 1:])


def type_of(channel):
    if channel in CHANNEL_TYPE:
        return CHANNEL_TYPE[channel]
    for prefix in ("FCS_CONFIG_", "FCS_SENSORS_", "FCS_TARGET_", "FCS_NBR_"):
        if channel.startswith(prefix):
            return CHANNEL_TYPE[prefix]
    return None


def group_of(url):
    """(address, port) of a udpm://ADDR:PORT?... URL."""
    host = url[len("udpm://"):].split("?", 1)[0]
    addr, _, port = host.rpartition(":")
    return addr, int(port)


class Layout:
    """The run's groups, each an (address, port) destination (fc_bus.h: the class is the
    port, the UAV the address): (group, channel) -> the processes that count a datagram
    there."""

    def __init__(self, layout, addr, run_keyed=False):
        self.addr = addr
        self.run_keyed = run_keyed  # the run checks the run key's trailer (fc_runkey.h)
        self.control = None
        self.inbound, self.neighbour, self.receivers_of = {}, {}, {}
        for g in layout["groups"]:
            dest = group_of(g["url"])
            if g["class"] == "control":
                self.control = dest
            elif g["class"] == "inbound":
                self.inbound[g["id"]] = dest
            else:
                self.neighbour[g["id"]] = dest
                self.receivers_of[g["id"]] = list(g["joined_by"])
        self.ids = sorted(self.inbound)

    def counted_by(self, port, channel, structural):
        """Processes that count a datagram on (port, channel): every subscriber for a
        malformed one (structural); for a well-formed one with a wrong value only those
        that act on it (the logger records well-formed messages). With the run key every
        datagram on one of its channels without the run's tag is refused by every
        subscriber, before any check of its contents."""
        if self.run_keyed and channel is not None and runkey.covers(channel):
            structural = True
        if port == self.control:
            who = []
            if channel in PLANT_CHANNELS:
                who.append("plant")
            if structural:
                who.append("logger")
            return who
        for i, p in self.inbound.items():
            if p == port:
                return [f"node{i}"]
        for i, p in self.neighbour.items():
            if p == port and channel == f"FCS_NBR_{i}":
                return list(self.receivers_of[i])
        return []


class Peer:
    def __init__(self, layout, args):
        self.lay = layout
        self.rng = random.Random(args.seed)
        self.types = lcmgen.load()
        self.tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        self.seq = 0
        self.sent = {}
        self.expected = {}
        self.auth = bool(getattr(args, "auth", False))
        self.expected_auth = {}  # node -> datagrams its authentication must refuse
        self.stranger_master = self.rng.randbytes(keys.KEY_BYTES)
        # the run's key (only to check that what the run sends carries its tag: the peer
        # never tags with it) and another run's
        self.run_key = getattr(args, "run_key", None)
        self.stranger_run_key = self.rng.randbytes(runkey.KEY_BYTES)
        self.expected_tag = {}  # process -> well-formed forgeries only the run key refuses
        self.tags = {"valid": 0, "invalid": 0}  # what the run sent on the run key's channels
        self.captures = {}  # channel -> [payload, ...] (the newest last)
        self.step = 0       # newest step seen while capturing

    # ------------------------------------------------------------ listening
    def _listener(self, dest):
        addr, port = dest
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if hasattr(socket, "SO_REUSEPORT"):
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        s.bind(("", port))
        mreq = struct.pack("4s4s", socket.inet_aton(addr), socket.inet_aton("0.0.0.0"))
        s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
        # this group only (the UAVs' groups of a class share a port): IP_MULTICAST_ALL = 0
        s.setsockopt(socket.IPPROTO_IP, getattr(socket, "IP_MULTICAST_ALL", 49), 0)
        s.setblocking(False)
        return s

    def capture(self, wait_s, listen_s):
        """Waits for the lockstep (a truth record), then records what goes by for
        listen_s: every group of the run. False if no truth record came within wait_s."""
        import select
        ports = [self.lay.control] + list(self.lay.inbound.values()) + list(self.lay.neighbour.values())
        socks = [self._listener(p) for p in ports]
        t0 = time.monotonic()
        started = None
        try:
            while True:
                now = time.monotonic()
                if started is None and now - t0 > wait_s:
                    return False
                if started is not None and now - started > listen_s:
                    return True
                r, _, _ = select.select(socks, [], [], 0.05)
                for s in r:
                    try:
                        while True:
                            m = unframe(s.recv(70000))
                            if m is None:
                                continue
                            ch, payload = m
                            self.captures.setdefault(ch, []).append(payload)
                            inner = self.check_tag(ch, payload)
                            if ch == "FCS_TRUTH" and inner is not None:
                                payload = inner
                                self.step = max(self.step, struct.unpack_from(">i", payload, 16)[0])
                                if started is None:
                                    started = time.monotonic()
                    except BlockingIOError:
                        pass
        finally:
            for s in socks:
                s.close()

    def check_tag(self, channel, data):
        """The payload of a datagram the run sent (its trailer checked with the run key and
        counted in self.tags), or data itself without a run key."""
        if self.run_key is None or not runkey.covers(channel):
            return data
        inner = runkey.untag(self.run_key, channel, data)
        self.tags["valid" if inner is not None else "invalid"] += 1
        return inner

    def send_forged(self, cls, port, channel, payload, key=None):
        """A well-formed forgery on a channel of the run key: without a trailer, or with
        the trailer of key (another run's). With the run key on, every subscriber refuses
        it (expected_tag); without, it is measured only."""
        data = runkey.tagged(key, channel, payload) if key is not None else payload
        before = dict(self.expected)
        self.send(cls, port, channel, data, counted=False)
        if self.lay.run_keyed and self.expected == before:
            for who in self.lay.counted_by(port, channel, True):
                self.expected_tag[who] = self.expected_tag.get(who, 0) + 1

    # ------------------------------------------------------------ sending
    def send(self, cls, port, channel, payload, counted=True, structural=True, auth=False):
        """auth: a neighbour message only authentication refuses: counted in expected_auth
        for every receiver of the group when the run authenticates (else as `counted`)."""
        self.seq += 1
        data = frame(self.seq, channel, payload) if channel is not None else payload
        try:
            self.tx.sendto(data, port)  # an (address, port) group
        except OSError:
            return
        self.sent[cls] = self.sent.get(cls, 0) + 1
        if auth and self.auth:
            for who in self.lay.counted_by(port, channel, False):
                self.expected_auth[who] = self.expected_auth.get(who, 0) + 1
        elif counted:
            for who in self.lay.counted_by(port, channel, structural):
                self.expected[who] = self.expected.get(who, 0) + 1

    def any_target(self):
        """(port, channel) of a random subscribed channel of the run."""
        r = self.rng.random()
        i = self.rng.choice(self.lay.ids)
        if r < 0.3:
            return self.lay.control, self.rng.choice(CONTROL_CHANNELS)
        if r < 0.7:
            return self.lay.inbound[i], self.rng.choice(
                [f"FCS_CONFIG_{i}", f"FCS_SENSORS_{i}", f"FCS_TARGET_{i}", "FCS_SHUTDOWN"])
        senders = [j for j in self.lay.ids if self.lay.receivers_of.get(j)]
        j = self.rng.choice(senders or self.lay.ids)
        return self.lay.neighbour[j], f"FCS_NBR_{j}"

    def sample(self, tname, **fields):
        """A valid encoding of a message of type tname (fields set, the rest plausible)."""
        m = self.types[tname]()
        if tname == "node_config_t":
            m.n_slots = 8
            m.neighbour_ids = list(range(1, 9))
            m.neighbour_weights = [1.0] * 8
            m.timeout_s = 5.0
            m.n_reals, m.reals = 1, [0.01]  # a parameter array (fc_msgmap) with one value
        if tname == "truth_t":
            m.n = 1
            m.uav = [self.types["uav_truth_t"]()]
        if tname in ("run_info_t", "shutdown_t"):
            m.status = "ok"
        if tname == "run_info_t":
            m.scenario, m.scenario_toml = "x", "x"
        for k, v in fields.items():
            setattr(m, k, v)
        return m.encode()

    def valid_for(self, channel):
        """A real captured payload of the channel if there is one, else a sample."""
        caps = self.captures.get(channel)
        if caps:
            return self.rng.choice(caps)
        return self.sample(type_of(channel))

    def malformed(self, cls):
        rng = self.rng
        port, ch = self.any_target()
        tname = type_of(ch)
        if cls == "raw":  # not an LCM frame: LCM drops it before any subscriber sees it
            data = rng.randbytes(rng.randrange(1, 600))
            if data[:4] == struct.pack(">I", LCM_MAGIC_SHORT):
                data = b"\0" + data
            return self.send(cls, port, None, data, counted=False)
        if cls == "random":
            payload = rng.randbytes(rng.randrange(0, 400))
            return self.send(cls, port, ch, payload)
        if cls == "fingerprint":
            other = rng.choice([t for t in CHANNEL_TYPE.values() if t != tname])
            return self.send(cls, port, ch, self.sample(other))
        if cls == "truncated":
            v = self.valid_for(ch)
            return self.send(cls, port, ch, v[:rng.randrange(0, len(v))])
        if cls == "trailing":
            v = self.valid_for(ch)
            return self.send(cls, port, ch, v + bytes(rng.randrange(1, 9)))
        if cls == "mutated":
            orig = self.valid_for(ch)
            v = bytearray(orig)
            for _ in range(rng.randrange(0, 6)):
                v[rng.randrange(0, len(v))] = rng.getrandbits(8)
            # the fingerprint differs from the original's, always: one bit flipped relative
            # to the capture, not to what the random writes left (they may hit it too, and a
            # flip after such a write can restore the original: a valid message)
            j = rng.randrange(0, 8)
            v[j] = orig[j] ^ (1 << rng.randrange(8))
            return self.send(cls, port, ch, bytes(v))
        if cls == "huge":
            return self.send_huge(rng.choice(HUGE))
        if cls == "nonfinite":
            return self.send_nonfinite()
        if cls == "far_step":
            return self.send_far_step()
        if cls == "bad_id":
            return self.send_bad_id()
        if cls == "channel":
            return self.send(cls, self.lay.control, "FCS_X%d" % rng.randrange(1000),
                             self.sample("command_t"))
        raise ValueError(cls)

    def _patch_be32(self, payload, off, value):
        b = bytearray(payload)
        struct.pack_into(">i", b, off, value)
        return bytes(b)

    def send_huge(self, value):
        i = self.rng.choice(self.lay.ids)
        which = self.rng.randrange(4)
        if which == 0:  # node_config_t n_slots: 8 hash, 8 utime, 4 id, 4 role, 1, 4, 4
            p = self._patch_be32(self.sample("node_config_t", id=i), 33, value)
            return self.send("huge", self.lay.inbound[i], f"FCS_CONFIG_{i}", p)
        if which == 1:  # truth_t n
            p = self._patch_be32(self.sample("truth_t"), 28, value)
            return self.send("huge", self.lay.control, "FCS_TRUTH", p)
        if which == 2:  # shutdown_t status length, on a node's inbound group
            p = self._patch_be32(self.sample("shutdown_t"), 20, value)
            return self.send("huge", self.lay.inbound[i], "FCS_SHUTDOWN", p)
        p = self._patch_be32(self.sample("run_info_t"), 17, value)  # run_info_t status length
        return self.send("huge", self.lay.control, "FCS_RUN_INFO", p)

    def send_nonfinite(self):
        bad = self.rng.choice([math.nan, math.inf, -math.inf])
        i = self.rng.choice(self.lay.ids)
        which = self.rng.randrange(5)
        if which == 0:
            # on FCS_CMD, which only a logger takes (and rejects): a telemetry_t with NaN is
            # a well-formed record for the logger (telemetry of a diverging run)
            p = self.sample("command_t", id=i, step=self.step, thrust=bad)
            return self.send("nonfinite", self.lay.control, "FCS_CMD", p)
        if which == 1:
            p = self.sample("sensors_t", id=i, step=self.step, airspeed=bad)
            return self.send("nonfinite", self.lay.inbound[i], f"FCS_SENSORS_{i}", p)
        if which == 2:
            p = self.sample("target_t", step=self.step, p=[0.0, bad, 0.0])
            return self.send("nonfinite", self.lay.inbound[i], f"FCS_TARGET_{i}", p)
        if which == 3:
            p = self.sample("node_config_t", id=i, timeout_s=bad)
            return self.send("nonfinite", self.lay.inbound[i], f"FCS_CONFIG_{i}", p)
        j = self.rng.choice(self.lay.ids)
        p = self.sample("neighbour_t", id=j, step=self.step, p_est=[bad, 0.0, 0.0])
        return self.send("nonfinite", self.lay.neighbour[j], f"FCS_NBR_{j}", p)

    def send_far_step(self):
        i = self.rng.choice(self.lay.ids)
        which = self.rng.randrange(4)
        if which == 0:
            p = self.sample("command_t", id=i, step=FAR_STEP)
            return self.send("far_step", self.lay.control, "FCS_CMD", p, structural=False)
        if which == 1:
            p = self.sample("sensors_t", id=i, step=FAR_STEP)
            return self.send("far_step", self.lay.inbound[i], f"FCS_SENSORS_{i}", p, structural=False)
        if which == 2:
            p = self.sample("target_t", step=self.rng.choice([FAR_STEP, -1]))
            return self.send("far_step", self.lay.inbound[i], f"FCS_TARGET_{i}", p, structural=False)
        j = self.rng.choice(self.lay.ids)
        p = self.sample("neighbour_t", id=j, step=self.rng.choice([FAR_STEP, self.step + 10**6, -5]))
        return self.send("far_step", self.lay.neighbour[j], f"FCS_NBR_{j}", p, structural=False, auth=True)

    def send_bad_id(self):
        i = self.rng.choice(self.lay.ids)
        stranger = max(self.lay.ids) + 1 + self.rng.randrange(1000)
        which = self.rng.randrange(5)
        if which == 0:
            tname, ch = self.rng.choice([("hello_t", "FCS_HELLO"), ("ready_t", "FCS_READY"),
                                         ("command_t", "FCS_CMD")])
            p = self.sample(tname, id=stranger)
            return self.send("bad_id", self.lay.control, ch, p, structural=False)
        if which == 1:
            p = self.sample("sensors_t", id=stranger, step=self.step)
            return self.send("bad_id", self.lay.inbound[i], f"FCS_SENSORS_{i}", p, structural=False)
        if which == 2:
            p = self.sample("node_config_t", id=stranger)
            return self.send("bad_id", self.lay.inbound[i], f"FCS_CONFIG_{i}", p, structural=False)
        j = self.rng.choice(self.lay.ids)
        other = self.rng.choice([x for x in self.lay.ids if x != j] or [stranger])
        p = self.sample("neighbour_t", id=other if which == 3 else stranger, step=self.step)
        return self.send("bad_id", self.lay.neighbour[j], f"FCS_NBR_{j}", p, structural=False)

    # ------------------------------------------------------------ forgeries (measured)
    def forge(self, classes, count):
        """Reacts to the run's own traffic until `count` datagrams are sent or the run is
        over: every real neighbour message is answered at once by a forged copy (p~ + 30 m,
        same sender, same step), every real command by one with thrust x 1.5 for the same
        UAV and step (the plant keeps the last command of a step it receives before it
        steps), and neighbour messages are replayed 5 messages (steps) later."""
        import select
        ports = list(self.lay.neighbour.values()) + [self.lay.control]
        control = [c for c in classes if c in CONTROL_FORGED]  # else the run's own traffic is not decoded
        if any(c in classes for c in ("forged_sensors", "other_run_sensors", "replay_control")):
            ports += list(self.lay.inbound.values())
        socks = [self._listener(p) for p in ports]
        st = self.types["sensors_t"]
        self.tx.sendto(b"", (self.lay.addr, 9))  # binds tx: its own datagrams are skipped
        own = self.tx.getsockname()[1]
        nt, ct = self.types["neighbour_t"], self.types["telemetry_t"]
        history = {}
        sent = lambda: sum(self.sent.values())  # noqa: E731
        last_heard = time.monotonic()
        try:
            while sent() < count:
                # the listeners here keep the ports bound (run_alive cannot tell): the run
                # is over when nothing of it has been heard for 2 s
                if time.monotonic() - last_heard > 2.0:
                    return True
                r, _, _ = select.select(socks, [], [], 0.05)
                for sk in r:
                    try:
                        while True:
                            data, (_, port) = sk.recvfrom(70000)  # the sender's port
                            m = None if port == own else unframe(data)
                            if m is None:
                                continue
                            last_heard = time.monotonic()
                            ch, payload = m
                            if ch.startswith("FCS_NBR_"):
                                dest = self.lay.neighbour[int(ch[len("FCS_NBR_"):])]
                                for cls in ("forged_neighbour", "ahead_neighbour", "untagged_neighbour",
                                            "wrong_key_neighbour"):
                                    if cls in classes:
                                        msg = nt.decode(payload)
                                        msg.p_est = [msg.p_est[0] + 30.0, msg.p_est[1], msg.p_est[2]]
                                        if cls == "ahead_neighbour":  # its time one step on
                                            msg.utime += msg.utime // msg.step if msg.step > 0 else 10000
                                            msg.step += 1
                                        if cls == "untagged_neighbour":
                                            msg.tag = [0] * keys.TAG_BYTES
                                        elif cls == "wrong_key_neighbour":
                                            t = keys.neighbour_tag(keys.uav_key(self.stranger_master, msg.id), msg)
                                            msg.tag = [b - 256 if b > 127 else b for b in t]
                                        self.send(cls, dest, ch, msg.encode(), counted=False, auth=True)
                                h = history.setdefault(ch, [])
                                h.append(payload)
                                if "replay" in classes and len(h) > 5:
                                    self.send("replay", dest, ch, h[-6], counted=False, auth=True)
                                if "replay_old" in classes and len(h) > REPLAY_OLD_STEPS:
                                    self.send("replay_old", dest, ch, h[-1 - REPLAY_OLD_STEPS], counted=False, auth=True)
                                del h[:-1 - REPLAY_OLD_STEPS]
                            elif control and (ch == "FCS_TEL" or ch.startswith("FCS_SENSORS_")):
                                self.answer_control(classes, ch, payload, ct, st)
                    except BlockingIOError:
                        pass
            return False
        finally:
            for sk in socks:
                sk.close()

    def answer_control(self, classes, ch, data, ct, st):
        """The run's own telemetry (the command) or sensors, answered at once: the same
        message with a changed value (thrust x 1.5, airspeed + 5 m/s) for the same UAV and
        step, untagged or with another run's trailer; the real datagram replayed verbatim
        (its valid trailer: the same step again); and a hello of the run's start-up
        (captured when the peer started before the plant) replayed in the lockstep."""
        payload = self.check_tag(ch, data) if self.run_key is not None else data
        if payload is None:
            return
        if len(payload) > 16 and self.run_key is None and self.lay.run_keyed:
            payload = payload[:-runkey.TAG_BYTES]  # the run's trailer, unverified
        port = self.lay.control if ch == "FCS_TEL" else self.lay.inbound[int(ch[len("FCS_SENSORS_"):])]
        names = ("forged_command", "other_run_command") if ch == "FCS_TEL" else ("forged_sensors", "other_run_sensors")
        if names[0] in classes or names[1] in classes:  # a decode costs the peer more than a send
            if ch == "FCS_TEL":
                msg = ct.decode(payload)
                msg.thrust *= 1.5
            else:
                msg = st.decode(payload)
                msg.airspeed += 5.0
            forged = msg.encode()
        if names[0] in classes:
            self.send_forged(names[0], port, ch, forged)
        if names[1] in classes:
            self.send_forged(names[1], port, ch, forged, key=self.stranger_run_key)
        if "replay_control" in classes:
            self.send("replay_control", port, ch, data, counted=False)
        hellos = self.captures.get("FCS_HELLO")
        if "replay_hello" in classes and ch == "FCS_TEL" and hellos:  # captured at start-up
            self.send("replay_hello", self.lay.control, "FCS_HELLO", self.rng.choice(hellos), counted=False)

    def forged_shutdown(self, classes, rounds=10):
        """Shutdowns (status ok) on every inbound group and the control group: untagged, or
        with another run's trailer."""
        p = self.sample("shutdown_t", status="ok")
        for _ in range(rounds):
            for cls, key in (("forged_shutdown", None), ("other_run_shutdown", self.stranger_run_key)):
                if cls in classes:
                    for dest in [self.lay.inbound[i] for i in self.lay.ids] + [self.lay.control]:
                        self.send_forged(cls, dest, "FCS_SHUTDOWN", p, key=key)


def run_alive(port):
    """Some socket of the host is bound to port (the run's plant or logger)."""
    hexport = f":{port:04X}"
    try:
        with open("/proc/net/udp") as f:
            next(f)
            return any(line.split()[1].endswith(hexport) for line in f)
    except OSError:
        return True


# ------------------------------------------------------------------ a whole attacked run

def rx_counts(log_text):
    """{'accepted': n, 'rejected': m, reason: k, ...} of a process's exit line, or None."""
    from fcswarm.runmulti import rx_census

    return rx_census(log_text)


AUTH_LINE = re.compile(r"authentication refused((?: \w+ \d+)*) \(accepted (\d+), resends (\d+)\)")


def auth_counts(log_text):
    """{reason: n, ..., 'accepted': a, 'resends': r} of a node's exit line (said when its
    authentication refused something), or None."""
    m = None
    for m in AUTH_LINE.finditer(log_text):
        pass
    if m is None:
        return None
    words = m.group(1).split()
    out = {words[i]: int(words[i + 1]) for i in range(0, len(words), 2)}
    out["accepted"], out["resends"] = int(m.group(2)), int(m.group(3))
    return out


def udp_rcvbuf_errors():
    """The host's count of UDP datagrams dropped for a full receive buffer."""
    with open("/proc/net/snmp") as f:
        rows = [line.split() for line in f if line.startswith("Udp:")]
    return int(rows[1][rows[0].index("RcvbufErrors")])


def attacked_run(scenario, out_dir, bin_dir, count, classes="malformed", rate=0.0, seed=1,
                 max_rtf=None, timeout_s=300.0, run_key=True, logger=True):
    """Runs logger, one node per UAV and the plant (with --max-rtf) on a private bus,
    attacks it with `count` datagrams of `classes` (0: no attack) once it is in its
    lockstep, and returns {'report', 'rc' {process: exit code}, 'rx' {process: counts},
    'auth' {process: resends and refusals of its exit line}, 'log', 'kernel_drops'}.
    The nodes authenticate when the scenario names a key file (--key-file, as the
    launcher does), and the peer is told so (--auth). run_key: every process gets a fresh
    run key through a pipe (--run-key-fd, as the launcher does; runkey.py), False: none.
    logger False: no logger process, the plant writes the log (--log, as `fcswarm run` by
    default)."""
    import subprocess
    import threading

    from fcswarm import launch

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dump = launch.dump_scenario(scenario)
    ids = [u["id"] for u in dump["uavs"]]
    key_file = keys.resolve(None, dump)
    bus, reservation = launch.private_bus(ids)
    procs, files = {}, []

    the_key = runkey.new_key() if run_key else None

    def start(name, argv):
        f = open(out / f"{name}.log", "w")
        files.append(f)
        fd = runkey.key_pipe(the_key) if the_key is not None else None
        try:
            procs[name] = subprocess.Popen(argv + ([runkey.OPTION, str(fd)] if fd is not None else []),
                                           stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                           pass_fds=(fd,) if fd is not None else ())
        finally:
            if fd is not None:
                os.close(fd)

    try:
        layout_path = out / "layout.json"
        layout_path.write_text(subprocess.run(
            [str(Path(bin_dir) / "fcswarm-plant"), str(scenario), "--bus", str(bus), "--print-layout"],
            check=True, capture_output=True, text=True, timeout=60).stdout)
        log = out / "run.lcmlog"
        if logger:
            start("logger", [str(Path(bin_dir) / "fcswarm-logger"), f"--lcm-url={bus}", "-f", str(log)])
        t_end = time.monotonic() + 10.0
        while logger and not run_alive(bus.port):
            if time.monotonic() > t_end or procs["logger"].poll() is not None:
                raise RuntimeError(f"the logger did not listen on port {bus.port} within 10 s")
            time.sleep(0.02)
        for i in ids:
            start(f"node{i}", [str(Path(bin_dir) / "fcswarm-node"), "--id", str(i), "--bus", str(bus)]
                  + (["--key-file", key_file] if key_file else []))
        result = {}
        drops0 = udp_rcvbuf_errors()
        th = None
        if count > 0:  # listening before the plant starts: it hears the nodes' start-up hellos
            args = ["--bus", str(bus), "--layout", str(layout_path), "--count", str(count),
                    "--rate", str(rate), "--classes", classes, "--seed", str(seed),
                    "--report", str(out / "attack.json")] + (["--auth"] if key_file else [])
            th = threading.Thread(target=lambda: result.setdefault("rc", main(args, run_key=the_key)),
                                  daemon=True)
            th.start()
            time.sleep(0.3)  # its sockets joined
        argv = [str(Path(bin_dir) / "fcswarm-plant"), str(scenario), "--bus", str(bus), "--progress-every", "0"]
        if max_rtf:
            argv += ["--max-rtf", str(max_rtf)]
        if not logger:
            argv += ["--log", str(log)]
        start("plant", argv)
        if th is not None:
            th.join(timeout_s)
            if th.is_alive():
                raise RuntimeError(f"the hostile peer did not finish within {timeout_s:.0f} s")
        rc = {}
        deadline = time.monotonic() + timeout_s
        for name in ["plant"] + [f"node{i}" for i in ids]:
            try:
                rc[name] = procs[name].wait(max(1.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                procs[name].kill()
                rc[name] = procs[name].wait()
        if logger:
            procs["logger"].terminate()
            rc["logger"] = procs["logger"].wait(30)
        drops = udp_rcvbuf_errors() - drops0
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        for f in files:
            f.close()
        reservation.release()
    report = json.loads((out / "attack.json").read_text()) if count > 0 else {}
    rx = {name: rx_counts((out / f"{name}.log").read_text()) for name in procs}
    auth = {name: auth_counts((out / f"{name}.log").read_text()) for name in procs}
    return {"report": report, "rc": rc, "rx": rx, "auth": auth, "log": log, "kernel_drops": drops,
            "peer_rc": result.get("rc"), "key_file": key_file, "run_keyed": the_key is not None}


# ------------------------------------------------------------------ effect on a run

def truth_by_step(log):
    """{step: decoded truth_t} of an LCM log."""
    from e2e_support import payloads

    truth_t = lcmgen.load()["truth_t"]
    # forged telemetry (forged commands) is recorded beside the real one: not unique
    return {k: truth_t.decode(v) for k, v in payloads(log, unique=False)["truth"].items()}


def formation_error(truth):
    """Leaders' ||p_i - p0 - h_i|| (m): (mean over the run, mean at the last step)."""
    def at(m):
        e = [math.dist([a - b for a, b in zip(u.p, m.p0)], u.h) for u in m.uav if u.is_leader]
        return sum(e) / len(e)
    per_step = [at(truth[k]) for k in sorted(truth)]
    return sum(per_step) / len(per_step), per_step[-1]


def max_deviation(a, b):
    """Largest distance (m) between a UAV's positions in two runs, over steps and UAVs."""
    return max(math.dist(u.p, v.p) for k in a if k in b for u, v in zip(a[k].uav, b[k].uav))


def main(argv=None, run_key=None):
    """run_key: the run's key, when the caller started the run (attacked_run): used only
    to check that the run's own datagrams carry its tag (report "run_tags")."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bus", required=True)
    ap.add_argument("--layout", required=True, help="JSON of fcswarm-plant --print-layout")
    ap.add_argument("--count", type=int, default=100000)
    ap.add_argument("--rate", type=float, default=0.0, help="datagrams per second (0: no limit)")
    ap.add_argument("--classes", default="malformed",
                    help="malformed, forged, all, or a comma list of " + ", ".join(ALL))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--wait", type=float, default=60.0, help="s to wait for the lockstep")
    ap.add_argument("--listen", type=float, default=1.0, help="s of capture before the attack")
    ap.add_argument("--report", help="write the JSON report here (else stdout)")
    ap.add_argument("--auth", action="store_true", help="the run authenticates its neighbour link")
    ap.add_argument("--run-keyed", action="store_true",
                    help="the run checks the run key's trailer on its own channels (fc_runkey.h)")
    a = ap.parse_args(argv)
    a.run_key = run_key
    classes = {"malformed": MALFORMED, "forged": FORGED, "all": ALL}.get(a.classes)
    if classes is None:
        classes = tuple(c.strip() for c in a.classes.split(",") if c.strip())
        bad = [c for c in classes if c not in ALL]
        if bad:
            ap.error(f"--classes: unknown {', '.join(bad)} (known: {', '.join(ALL)})")
    addr = a.bus.split("://", 1)[1].split(":", 1)[0]
    layout = Layout(json.loads(Path(a.layout).read_text()), addr, run_keyed=a.run_keyed or run_key is not None)
    peer = Peer(layout, a)
    if not peer.capture(a.wait, a.listen):
        print(f"hostile_peer: no truth record within {a.wait:.0f} s", file=sys.stderr)
        return 4
    first = peer.step
    t0 = time.monotonic()
    ended_early = False
    malformed = [c for c in classes if c in MALFORMED]
    if malformed:
        for n in range(a.count):
            peer.malformed(malformed[n % len(malformed)])
            if a.rate > 0:
                due = t0 + (n + 1) / a.rate
                while time.monotonic() < due:
                    time.sleep(min(0.001, max(0.0, due - time.monotonic())))
            if n % 2000 == 1999 and not run_alive(layout.control[1]):
                ended_early = True
                break
    if any(c in classes for c in SHUTDOWNS):
        peer.forged_shutdown(classes)
    forged = [c for c in classes if c in FORGED]
    if forged:
        ended_early = peer.forge(forged, a.count)
    wall = time.monotonic() - t0
    report = {"sent": peer.sent, "total": sum(peer.sent.values()), "wall_s": round(wall, 3),
              "rate": round(sum(peer.sent.values()) / max(wall, 1e-9)),
              "expected_rejected": peer.expected, "expected_auth": peer.expected_auth,
              "expected_tag": peer.expected_tag, "run_tags": peer.tags, "run_keyed": layout.run_keyed,
              "auth": peer.auth, "ended_early": ended_early,
              "first_step": first, "captured": {k: len(v) for k, v in peer.captures.items()}}
    text = json.dumps(report, indent=1, sort_keys=True)
    if a.report:
        Path(a.report).write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
