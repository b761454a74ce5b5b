"""The LCM bus of a run: its URL, the ports it holds, and a private bus per run.

The layout (how many ports a run holds, where the neighbour groups start, the largest UAV
id) is sitl/common/fc_bus.h's, read from the file the build writes next to the binaries
(sitl/runtime.mk: fc_bus_layout.json): this module has no layout constant of its own."""

import fcntl
import json
import os
import random
import socket
import tempfile
from pathlib import Path
from urllib.parse import parse_qsl, urlencode

from .sitlbin import LaunchError, bin_dir

PORT_LOW = 10000         # private base ports: above the registered range LCM's 7667 is in,
PORT_BLOCK = 100         # ... reserved in blocks of 100 ports
RESERVE_ATTEMPTS = 300   # random bases tried before giving up (the user can give --bus)

_BUS_LAYOUT = {}


def bus_layout():
    """The bus layout of sitl/common/fc_bus.h: {"span": FC_BUS_SPAN (a run holds the ports
    PORT .. PORT + span - 1), "nbr_offset": FC_BUS_NBR_OFFSET (UAV i's neighbour group is
    PORT + nbr_offset + i), "max_id": FC_BUS_MAX_ID}, as the build wrote it next to the
    binaries (sitl/runtime.mk: fc_bus_layout.json)."""
    path = bin_dir() / "fc_bus_layout.json"
    if str(path) not in _BUS_LAYOUT:
        try:
            layout = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise LaunchError(f"{path}: {e} (build it: `make sitl-runtime`)") from None
        if not all(isinstance(layout.get(k), int) for k in ("span", "nbr_offset", "max_id")):
            raise LaunchError(f"{path}: expected integers span, nbr_offset, max_id, got {layout}")
        _BUS_LAYOUT[str(path)] = layout
    return _BUS_LAYOUT[str(path)]


class Bus:
    """An udpm URL `udpm://GROUP:PORT?opts`: the control group is the URL itself; the
    per-UAV groups use ports PORT + id and PORT + nbr_offset + id (bus_layout())."""

    def __init__(self, url):
        if not url.startswith("udpm://"):
            raise LaunchError(f"--bus {url}: only udpm:// URLs are supported")
        rest = url[len("udpm://"):]
        hostport, _, query = rest.partition("?")
        group, sep, port = hostport.rpartition(":")
        try:
            socket.inet_aton(group)
            port = int(port)
        except (OSError, ValueError):
            raise LaunchError(f"--bus {url}: expected udpm://GROUP:PORT?ttl=T") from None
        if not sep or not 0 < port < 65536:
            raise LaunchError(f"--bus {url}: expected udpm://GROUP:PORT?ttl=T")
        first = int(group.split(".")[0])
        if not 224 <= first <= 239:
            raise LaunchError(f"--bus {url}: {group} is not a multicast group (224-239.x.x.x)")
        self.url, self.group, self.port = url, group, port
        self.options = dict(parse_qsl(query))

    def last_port(self, ids):
        """The last port a run on this bus holds (ids are checked by the plant)."""
        return self.port + bus_layout()["span"] - 1

    def uav_ports(self, i):
        """The inbound and the neighbour port of UAV i."""
        return [self.port + i, self.port + bus_layout()["nbr_offset"] + i]

    def with_options(self, **opts):
        o = dict(self.options)
        o.update({k: str(v) for k, v in opts.items()})
        return f"udpm://{self.group}:{self.port}" + (f"?{urlencode(o)}" if o else "")

    def __str__(self):
        return self.url


def ephemeral_range():
    """The kernel's ephemeral port range (where it picks ports for unbound sockets)."""
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            lo, hi = (int(x) for x in f.read().split())
            return lo, hi
    except (OSError, ValueError):
        return 32768, 60999


def port_free(port):
    """No socket (UDP) is bound to port: a bind without SO_REUSEADDR succeeds."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind(("0.0.0.0", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


class PortReservation:
    """Ports [base, base + span) held for this run by flock()ed files, one per block of
    PORT_BLOCK ports, in a per-user directory: two launchers on one machine never pick
    overlapping ranges; the locks go with the process (also when it is killed)."""

    def __init__(self, base, span, fds):
        self.base, self.span, self._fds = base, span, fds

    def release(self):
        for fd in self._fds:
            try:
                os.close(fd)
            except OSError:
                pass
        self._fds = []


def _lock_dir():
    root = os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    d = Path(root) / f"fcswarm-ports-{os.getuid()}"
    d.mkdir(mode=0o700, parents=True, exist_ok=True)
    return d


def _lock_blocks(lock_dir, base, span):
    """The open lock files of the blocks [base, base + span) touches and whether every
    one of them was locked (a block held by another launcher stops at its file)."""
    fds = []
    for block in range(base // PORT_BLOCK, (base + span - 1) // PORT_BLOCK + 1):
        fd = os.open(lock_dir / f"block-{block}.lock", os.O_RDWR | os.O_CREAT, 0o600)
        fds.append(fd)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return fds, False
    return fds, True


def reserve_ports(span, rng=random, attempts=RESERVE_ATTEMPTS):
    """A random base port whose span ports are free and reserved (PortReservation)."""
    eph_lo, eph_hi = ephemeral_range()
    # candidate bases: multiples of PORT_BLOCK, the whole span outside the ephemeral range
    bases = [b for b in range(PORT_LOW, 65536 - span, PORT_BLOCK)
             if b + span - 1 < eph_lo or b > eph_hi]
    if not bases:
        raise LaunchError(f"no room for {span} consecutive ports outside the ephemeral "
                          f"range {eph_lo}-{eph_hi}; give --bus")
    d = _lock_dir()
    for _ in range(attempts):
        base = rng.choice(bases)
        fds, ok = _lock_blocks(d, base, span)
        if ok and all(port_free(p) for p in range(base, base + span)):
            return PortReservation(base, span, fds)
        PortReservation(base, span, fds).release()
    raise LaunchError(f"no free range of {span} UDP ports found in {attempts} tries; give --bus")


def private_bus(ids, rng=None):
    """(Bus, PortReservation): a random group 239.255.X.Y, ttl=0 (this host only), the
    FC_BUS_SPAN ports from a random base reserved (ids: the run's UAVs, each of which
    the layout holds: the plant refuses ids above FC_BUS_MAX_ID)."""
    rng = rng or random.SystemRandom()
    res = reserve_ports(bus_layout()["span"], rng)
    while True:
        x, y = rng.randrange(0, 256), rng.randrange(1, 255)
        if (x, y) not in ((76, 67), (255, 250)):  # LCM's default group, SSDP
            break
    return Bus(f"udpm://239.255.{x}.{y}:{res.base}?ttl=0"), res
