"""`fcswarm run` and `fcswarm batch`: launch one scenario, show its progress, keep its logs.

run (multi-process SITL):
    1. `fcswarm-scenario check FILE` (a refused file: its message, exit 2, nothing started),
       `fcswarm-scenario dump FILE` (UAV ids, dt, duration);
    2. an LCM bus private to the run (`udpm://239.255.X.Y:PORT?ttl=0`, random group, random
       base port whose derived ports PORT..PORT+FC_BUS_SPAN-1 are free and reserved for
       this run), or the user's --bus;
    3. lcm-logger on the base URL (the control group) -> DIR/run.lcmlog, then one
       fcswarm-node per UAV, then fcswarm-plant;
    4. progress from the plant's `progress step=K t=T rtf=R` lines; the end when the
       plant exits (its `done status=...` line and exit code), the nodes follow it out,
       the logger is stopped last with SIGINT (so it flushes).
batch: fcswarm-batch FILE --log DIR/run.lcmlog, same display, same outputs.

DIR receives run.lcmlog, scenario.toml (the copy that was run), logs/<process>.log (stdout
and stderr of each process) and logs/launch.json (bus, commands, pids, exit codes).

Exit codes: 0 ok; 2 refused scenario; the plant's (or batch's) code when it fails
(3 diverged, 4 timeout, ...); a failing node's code (128 + N when killed by signal N);
130 interrupted (SIGINT, SIGTERM, SIGHUP); 124 the launcher's --timeout; 1 other errors
(missing binary, no free bus, logger not listening).
"""

import fcntl
import json
import os
import queue
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import parse_qsl, urlencode

from . import kernelloss, procs
from .procs import Child, Children, describe_exit, exit_status

REPO = Path(__file__).resolve().parents[2]
DEFAULT_BIN_DIR = REPO / "build" / "host" / "sitl"

EXIT_OK, EXIT_ERROR, EXIT_SCENARIO, EXIT_TIMEOUT, EXIT_INTERRUPTED = 0, 1, 2, 124, 130
PORT_LOW = 10000         # private base ports: above the registered range LCM's 7667 is in,
PORT_BLOCK = 100         # ... reserved in blocks of 100 ports
LOGGER_RCVBUF = 8 << 20
# The logger must be scheduled promptly: lcm-logger keeps at most ~30 received messages waiting
# for its main thread (LCM's default subscription queue) and drops the rest, and any logger
# loses datagrams when its kernel receive buffer overflows. It is started with the best
# scheduling the user may give (SCHED_RR 1, else nice -10); when it got neither, the plant and
# nodes run at nice SIM_NICE so that the logger goes first.
SIM_NICE = 5  # lcm-logger's receive buffer wish (the kernel caps it at rmem_max)


# What the plant's (batch's) exit codes mean (sitl/common/PROTOCOL.md).
CODE_MEANING = {1: "error", 2: "scenario refused", 3: "plant diverged", 4: "timeout",
                130: "interrupted"}


class LaunchError(Exception):
    """Something the launcher cannot work around; the message says what."""


class ScenarioRefused(Exception):
    """fcswarm-scenario check refused the file; str() is its message (file:key: ...)."""


# ------------------------------------------------------------------ tools

def bin_dir():
    """Where the SITL binaries are: $FCSWARM_BIN_DIR, else <repo>/build/host/sitl."""
    env = os.environ.get("FCSWARM_BIN_DIR")
    return Path(env) if env else DEFAULT_BIN_DIR


def tool(name):
    path = bin_dir() / name
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise LaunchError(f"{path}: not found (build it: `make sitl`, or set FCSWARM_BIN_DIR)")
    return str(path)


def lcm_logger():
    """The logger of the control group: $FCSWARM_LCM_LOGGER, else fcswarm-logger of the
    SITL binaries, else the lcm wheel's lcm-logger, else lcm-logger on PATH.

    fcswarm-logger (sitl/plantd/logger.c) takes lcm-logger's options and never drops a
    message it received (unbounded LCM subscription queue); lcm-logger keeps LCM's default
    queue of 30 messages and silently drops the rest whenever it is not scheduled within a
    few ms (sitl/common/PROTOCOL.md). The wheel's console script .venv/bin/lcm-logger is a
    Python wrapper around the real program (lcm/../bin/lcm-logger), which is started
    directly, so that the launcher's pid is the logger's and its sockets can be seen."""
    env = os.environ.get("FCSWARM_LCM_LOGGER")
    if env:
        candidates = [env]
    else:
        candidates = [str(bin_dir() / "fcswarm-logger")]
        try:
            import lcm
            candidates.append(os.path.join(getattr(lcm, "LCM_BIN_DIR", os.path.join(
                os.path.dirname(lcm.__file__), "..", "bin")), "lcm-logger"))
        except ImportError:
            pass
        candidates += [str(Path(sys.executable).parent / "lcm-logger"), shutil.which("lcm-logger")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.normpath(c)
    raise LaunchError("no logger found: neither fcswarm-logger in "
                      f"{bin_dir()} nor lcm-logger (it comes with the lcm wheel: `make deps`); "
                      "or set FCSWARM_LCM_LOGGER")


def check_scenario(path):
    """The summary line of `fcswarm-scenario check`; ScenarioRefused with its message."""
    exe = tool("fcswarm-scenario")
    try:
        r = subprocess.run([exe, "check", str(path)], capture_output=True, text=True,
                           timeout=60, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise LaunchError(f"fcswarm-scenario check {path}: no answer within 60 s") from None
    if r.returncode == 0:
        return r.stdout.strip()
    msg = (r.stderr.strip() or r.stdout.strip())
    if r.returncode == 1:
        raise ScenarioRefused(msg or f"{path}: refused (no message)")
    raise LaunchError(f"fcswarm-scenario check {path}: {describe_exit(r.returncode)}"
                      + (f": {msg}" if msg else ""))


def dump_scenario(path):
    """The JSON of `fcswarm-scenario dump` as a dict."""
    exe = tool("fcswarm-scenario")
    try:
        r = subprocess.run([exe, "dump", str(path)], capture_output=True, text=True,
                           timeout=60, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise LaunchError(f"fcswarm-scenario dump {path}: no answer within 60 s") from None
    if r.returncode == 1:
        raise ScenarioRefused(r.stderr.strip())
    if r.returncode != 0:
        raise LaunchError(f"fcswarm-scenario dump {path}: {describe_exit(r.returncode)}: "
                          f"{r.stderr.strip()}")
    try:
        return json.loads(r.stdout)
    except ValueError as e:
        raise LaunchError(f"fcswarm-scenario dump {path}: not JSON: {e}") from None


# ------------------------------------------------------------------ the bus

_BUS_LAYOUT = {}


def bus_layout():
    """The bus layout of sitl/common/fc_bus.h: {"span": FC_BUS_SPAN (a run holds the ports
    PORT .. PORT + span - 1), "inbound_port" / "neighbour_port": FC_BUS_INBOUND_PORT /
    FC_BUS_NEIGHBOUR_PORT (every UAV's inbound / neighbour group is on PORT + that, the UAV
    told apart by the group address), "max_id": FC_BUS_MAX_ID}, as the build wrote it next
    to the binaries (sitl/runtime.mk: fc_bus_layout.json)."""
    path = bin_dir() / "fc_bus_layout.json"
    if str(path) not in _BUS_LAYOUT:
        try:
            layout = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise LaunchError(f"{path}: {e} (build it: `make sitl-runtime`)") from None
        keys = ("span", "inbound_port", "neighbour_port", "max_id")
        if not all(isinstance(layout.get(k), int) for k in keys):
            raise LaunchError(f"{path}: expected integers {', '.join(keys)}, got {layout} "
                              "(rebuild: `make sitl-runtime`)")
        _BUS_LAYOUT[str(path)] = layout
    return _BUS_LAYOUT[str(path)]


class Bus:
    """An udpm URL `udpm://GROUP:PORT?opts`: the control group is the URL itself; the
    per-UAV groups are on ports PORT + inbound_port and PORT + neighbour_port (bus_layout()),
    the UAV told apart by the group's address (fc_bus.h)."""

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
        layout = bus_layout()
        return [self.port + layout["inbound_port"], self.port + layout["neighbour_port"]]

    def with_options(self, **opts):
        o = dict(self.options)
        o.update({k: str(v) for k, v in opts.items()})
        return f"udpm://{self.group}:{self.port}" + (f"?{urlencode(o)}" if o else "")

    def __str__(self):
        return self.url


def _ephemeral_range():
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            lo, hi = (int(x) for x in f.read().split())
            return lo, hi
    except (OSError, ValueError):
        return 32768, 60999


def _port_free(port):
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


def reserve_ports(span, rng=random, attempts=300):
    """A random base port whose span ports are free and reserved (PortReservation)."""
    eph_lo, eph_hi = _ephemeral_range()
    # candidate bases: multiples of PORT_BLOCK, the whole span outside the ephemeral range
    bases = [b for b in range(PORT_LOW, 65536 - span, PORT_BLOCK)
             if b + span - 1 < eph_lo or b > eph_hi]
    if not bases:
        raise LaunchError(f"no room for {span} consecutive ports outside the ephemeral "
                          f"range {eph_lo}-{eph_hi}; give --bus")
    d = _lock_dir()
    for _ in range(attempts):
        base = rng.choice(bases)
        fds = []
        ok = True
        for block in range(base // PORT_BLOCK, (base + span - 1) // PORT_BLOCK + 1):
            fd = os.open(d / f"block-{block}.lock", os.O_RDWR | os.O_CREAT, 0o600)
            fds.append(fd)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                ok = False
                break
        if ok and all(_port_free(p) for p in range(base, base + span)):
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


def wait_bound(child, ports, timeout):
    """Waits until child has a UDP socket bound to one of ports. True when it has; None
    when that cannot be seen (no /proc); False on timeout or when the child ended."""
    deadline = time.monotonic() + timeout
    while True:
        if not child.running():
            return False
        bound = procs.udp_ports_of(child.pid)
        if bound is None:
            return None
        if bound & set(ports):
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.02)


# ------------------------------------------------------------------ the log

def log_census(path):
    """(truth steps, telemetry (id, step) pairs, warnings) recorded in an LCM log, from the
    first pass of the log reader (no bulk decoding): truncated, malformed and inconsistent
    records are not counted, and each is a warning naming its byte offset. None when the
    generated LCM types are not available."""
    import warnings

    from . import lcmgen
    from .lcmlog import LogError, census
    try:
        lcmgen.load()
    except lcmgen.TypesNotGenerated:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the census' problems are returned instead
            c = census(path)
    except LogError as e:
        return set(), set(), [str(e)]
    keys = list(c.telemetry_keys)
    tel = set(zip(keys[0::2], keys[1::2]))
    return set(c.truth_steps), tel, [f"{path}: {p.kind} record: {p}" for p in c.problems]


# ------------------------------------------------------------------ progress

def parse_kv(line):
    """('progress' | 'done' | 'event', {key: value}) of a plant/batch status line, else
    None. An event line reads `event WHAT uav=ID step=K t=T` (WHAT: crash, restart,
    rejoin); its kv has what=WHAT."""
    head, _, rest = line.strip().partition(" ")
    if head not in ("progress", "done", "event"):
        return None
    if head == "event":
        what, _, rest = rest.partition(" ")
        kv = {"what": what}
        for item in rest.split():
            k, sep, v = item.partition("=")
            if sep:
                kv[k] = v
        return head, kv
    kv = {}
    for item in rest.split():
        k, sep, v = item.partition("=")
        if sep:
            kv[k] = v
    return head, kv


def _num(kv, key):
    try:
        return float(kv[key])
    except (KeyError, ValueError):
        return None


class Progress:
    """What the plant (or batch) last reported, and its display: a single updating line
    on a TTY, a plain line every 10 % of the run otherwise, nothing with quiet."""

    def __init__(self, name, duration, stream=None, quiet=False):
        self.name, self.duration = name, duration
        self.stream = stream or sys.stdout
        self.tty = self.stream.isatty() and os.environ.get("TERM") != "dumb"
        self.quiet = quiet
        self.t = self.rtf = self.step = None
        self.done = None          # the kv of the `done` line
        self.started = time.monotonic()
        self._shown_t = None
        self._next_mark = 0.1
        self._line_open = False
        self._drawn_at = 0.0

    def feed(self, line):  # reader thread
        r = parse_kv(line)
        if r is None:
            return
        head, kv = r
        if head == "progress":
            self.t, self.rtf, self.step = _num(kv, "t"), _num(kv, "rtf"), _num(kv, "step")
        else:
            self.done = kv
            t = _num(kv, "t")
            if t is not None:
                self.t = t

    def text(self):
        wall = time.monotonic() - self.started
        if self.t is None:
            return f"{self.name}: starting ({wall:.0f} s)"
        frac = self.t / self.duration if self.duration else 0.0
        s = f"{self.name}: t = {self.t:7.2f} / {self.duration:g} s ({100 * frac:3.0f} %)"
        if self.rtf:
            s += f", real-time factor {self.rtf:.2f}"
            if 0 < frac < 1:
                left = (self.duration - self.t) / self.rtf
                s += f", ~{left:.0f} s to go" if left >= 10 else f", ~{left:.1f} s to go"
        return s

    def show(self):  # main thread
        if self.quiet:
            return
        now = time.monotonic()
        if self.tty:
            if self.t != self._shown_t or now - self._drawn_at >= 1.0:
                self.stream.write("\r\x1b[2K" + self.text())
                self.stream.flush()
                self._line_open = True
                self._drawn_at = now
        elif self.t is not None and self.duration and self.t / self.duration >= self._next_mark - 1e-9:
            self.stream.write(self.text() + "\n")
            self.stream.flush()
            while self._next_mark <= self.t / self.duration + 1e-9:
                self._next_mark += 0.1
        self._shown_t = self.t

    def clear(self):
        """Ends the updating line (before any other message)."""
        if self._line_open:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()
            self._line_open = False


# ------------------------------------------------------------------ signals

class Signals:
    """SIGINT, SIGTERM, SIGHUP counted, not raised, while a run is supervised."""

    CAUGHT = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

    def __init__(self):
        self.count = 0
        self.last = None
        self._old = {}

    def _handler(self, signum, frame):
        self.count += 1
        self.last = signal.Signals(signum).name

    def __enter__(self):
        for s in self.CAUGHT:
            try:
                self._old[s] = signal.signal(s, self._handler)
            except (ValueError, OSError):  # not the main thread
                pass
        return self

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)
        return False


# ------------------------------------------------------------------ the runs

def parse_ids(spec, ids):
    """--nodes: 'all', 'none', or a list like '1-6,9' of ids of the scenario."""
    if spec in (None, "all"):
        return list(ids)
    if spec == "none":
        return []
    chosen = set()
    for part in spec.split(","):
        a, sep, b = part.strip().partition("-")
        try:
            lo, hi = int(a), int(b) if sep else int(a)
        except ValueError:
            raise LaunchError(f"--nodes {spec}: expected e.g. 1-6,9, 'all' or 'none'") from None
        chosen.update(range(lo, hi + 1))
    unknown = sorted(chosen - set(ids))
    if unknown:
        raise LaunchError(f"--nodes {spec}: no UAV {unknown} in the scenario (ids {list(ids)})")
    return [i for i in ids if i in chosen]


def prepare_out_dir(out, force):
    """--out DIR: created if missing; an existing non-empty DIR is refused (nothing in it
    is replaced, as lcm-logger does) unless force, which removes its contents first, so
    that no file of an older run (a metrics.json, figures) is left beside the new log.
    Never clears / , the home directory, or the working directory and its parents."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise LaunchError(f"--out {out}: exists and is not a directory")
    entries = sorted(p.name for p in out.iterdir()) if out.is_dir() else []
    if entries and not force:
        shown = ", ".join(entries[:5]) + (f", ... ({len(entries)} entries)" if len(entries) > 5 else "")
        raise LaunchError(f"--out {out}: not empty ({shown}); give --force to replace its contents, "
                          "or another directory")
    if entries:
        real = out.resolve()
        protected = {Path("/").resolve(), Path.home().resolve(), *Path.cwd().resolve().parents,
                     Path.cwd().resolve()}
        if real in protected:
            raise LaunchError(f"--out {out}: --force will not clear {real}")
        for name in entries:
            p = out / name
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()
    out.mkdir(parents=True, exist_ok=True)


class Launch:
    """One `fcswarm run` or `fcswarm batch`."""

    def __init__(self, args, mode):
        self.args, self.mode = args, mode
        self.prog = f"fcswarm {mode}"
        self.quiet = getattr(args, "quiet", False)
        self.progress = None
        self.kids = None
        self.sig = None
        self.manifest = {}
        self.log_path = Path(args.out) / "run.lcmlog"
        self.netns = None                  # --kernel-loss: the run's KernelLoss
        self.plant_events = queue.Queue()  # event lines of the plant (its reader thread)
        self.events = []                   # what happened to node processes, for launch.json

    # -------------------------------------------------------------- messages
    def say(self, msg, err=True):
        if self.progress:
            self.progress.clear()
        print(f"{self.prog}: {msg}", file=sys.stderr if err else sys.stdout, flush=True)

    def info(self, msg):
        if not self.quiet:
            self.say(msg, err=False)

    def report_failure(self, child, what=None):
        if what is None:
            what = describe_exit(child.poll())
            meaning = CODE_MEANING.get(child.returncode) if child.name in ("plant", "batch") else None
            status = (self.progress.done or {}).get("status") if self.progress else None
            if meaning or status:
                what += f" ({meaning or ''}{'; ' if meaning and status else ''}"
                what += f"status={status})" if status else ")"
        when = ""
        if self.progress and self.progress.t is not None:
            when = f" at t = {self.progress.t:g} s"
        uav = f"UAV {child.uav}, " if getattr(child, "uav", None) is not None else ""
        self.say(f"{child.name} ({uav}pid {child.pid}) failed: {what}{when}")
        lines = child.tail(60)
        last_progress = [ln for ln in lines if ln.startswith("progress ")][-1:]
        lines = [ln for ln in lines if not ln.startswith("progress ")]
        lines = (last_progress + lines if last_progress and len(lines) < 12 else lines)[-12:]
        if lines:
            self.say(f"last lines of {child.log_path}:")
            for ln in lines:
                print(f"    {ln}", file=sys.stderr)
        else:
            self.say(f"{child.log_path} is empty")
        sys.stderr.flush()

    # -------------------------------------------------------------- set-up
    def prepare(self):
        """Checks the scenario and prepares DIR. Returns the scenario dump."""
        a = self.args
        self.scenario = Path(a.scenario)
        if not self.scenario.is_file():
            raise ScenarioRefused(f"{a.scenario}: no such file")
        summary = check_scenario(self.scenario)
        if self.mode == "run":
            self.exe = {"plant": tool("fcswarm-plant"), "node": tool("fcswarm-node")}
            if self.logger_wanted():
                self.exe["logger"] = lcm_logger()
        else:
            self.exe = {"batch": tool("fcswarm-batch")}
        info = dump_scenario(self.scenario)
        self.summary = summary[3:] if summary.startswith("ok ") else summary
        self.info_ = info
        self.out = Path(a.out)
        scenario_bytes = self.scenario.read_bytes()  # before --force clears a DIR holding it
        prepare_out_dir(self.out, getattr(a, "force", False))
        self.logs = self.out / "logs"
        self.logs.mkdir(parents=True, exist_ok=True)
        self.log_path = self.out / "run.lcmlog"
        self.copy = self.out / "scenario.toml"
        self.copy.write_bytes(scenario_bytes)
        return info

    def logger_wanted(self):
        """A logger process on the control group only when asked (--logger): by default the
        plant writes the log (its records and their simulated-time timestamps are the
        logger's) and no process of the control group but the plant receives its traffic.
        Not with --kernel-loss (a logger would record re-sent datagrams twice)."""
        a = self.args
        if not getattr(a, "logger", False) or a.no_plant:
            return False
        if getattr(a, "kernel_loss", None) is not None:
            raise LaunchError("--logger with --kernel-loss: the plant writes the log of a run "
                              "with kernel loss (a logger would record re-sent datagrams twice)")
        return True

    def timeout_s(self, info):
        if self.args.timeout is not None:
            return float(self.args.timeout)
        return 60.0 + 20.0 * float(info.get("duration_s") or 0.0)

    def progress_every(self, info):
        dt = float(info.get("dt_s") or 0.01)
        return max(1, int(round(0.5 / dt)))

    def write_manifest(self, **extra):
        self.manifest.update(extra)
        self.manifest["processes"] = [
            {"name": c.name, "pid": c.pid, "argv": c.argv, "log": c.log_path,
             "returncode": c.returncode} for c in self.kids.all] if self.kids else []
        tmp = self.logs / "launch.json.tmp"
        with open(tmp, "w") as f:
            json.dump(self.manifest, f, indent=2)
        os.replace(tmp, self.logs / "launch.json")

    # -------------------------------------------------------------- main
    def __call__(self):
        try:
            with Signals() as self.sig:
                try:
                    info = self.prepare()
                except ScenarioRefused as e:
                    print(str(e), file=sys.stderr)
                    print(f"{self.prog}: {self.args.scenario}: scenario refused; nothing started",
                          file=sys.stderr)
                    return EXIT_SCENARIO
                if self.sig.count:
                    return self._interrupted()
                self.progress = Progress(info.get("name") or self.scenario.stem,
                                         float(info.get("duration_s") or 0.0),
                                         quiet=self.quiet)
                self.kids = Children(say=lambda m: self.say(m))
                self.kids.hurry = lambda: self.sig.count >= 2
                try:
                    with self.kids:
                        return self.run_multi(info) if self.mode == "run" else self.run_batch(info)
                finally:
                    if self.netns is not None:  # after every child has been stopped
                        self.netns.remove()
                    if self.kids.all:
                        self.write_manifest()
                    self.progress.clear()
        except (LaunchError, OSError, kernelloss.KernelLossError) as e:
            if self.progress:
                self.progress.clear()
            print(f"{self.prog}: error: {e}", file=sys.stderr)
            return EXIT_ERROR
        except KeyboardInterrupt:  # only outside the supervised part
            return EXIT_INTERRUPTED

    def _interrupted(self):
        self.say(f"interrupted ({self.sig.last}); stopped every process"
                 + (f"; the log is kept: {self.log_path}" if self.log_path.exists() else ""))
        return EXIT_INTERRUPTED

    def _watch(self, main, others, deadline, nodes=None):
        """Supervises until main ends. Returns None when it did, else what ended the run
        first: "interrupt", "timeout", or the child of others that failed (a non-zero exit,
        or any exit of the logger). With nodes (the list of node children, changed in
        place), the plant's events are acted on and dead nodes may be restarted
        (_node_events, _node_died)."""
        while True:
            self.progress.show()
            if main.poll() is not None:
                return None
            if self.sig.count:
                return "interrupt"
            if nodes is not None:
                self._node_events(nodes)
            for c in list(others) + list(nodes or []):
                rc = c.poll()
                if rc is None or getattr(c, "expected_end", False):
                    continue
                if rc != 0 or c.name == "logger":
                    if c in (nodes or []) and self._node_died(nodes, c):
                        continue
                    return c
            if time.monotonic() >= deadline:
                return "timeout"
            time.sleep(0.05)

    # -------------------------------------------------------------- node crashes
    MAX_RESTARTS = 3  # unscheduled restarts of one UAV's process ([bus] on_timeout = "hold")

    def _event(self, what, uav, **kv):
        e = {"what": what, "uav": uav, "wall_s": round(time.monotonic() - self.progress.started, 3), **kv}
        self.events.append(e)
        self.manifest["events"] = self.events
        return e

    def _in_netns(self, argv):
        return (self.netns.argv_prefix() if self.netns is not None else []) + argv

    def _start_node(self, uav, generation):
        suffix = f".{generation}" if generation else ""
        node = Child(f"node {uav}" + (f" (restart {generation})" if generation else ""),
                     self._in_netns([self.exe["node"], "--id", str(uav)] + self.node_args),
                     self.logs / f"node-{uav}{suffix}.log", nice=self.sim_nice)
        node.uav, node.generation = uav, generation
        return self.kids.start(node)

    def _replace_node(self, nodes, old):
        new = self._start_node(old.uav, old.generation + 1)
        nodes[nodes.index(old)] = new
        return new

    def _node_events(self, nodes):
        """The plant's `event crash|restart` lines ([[network.crash]]): SIGKILL the UAV's
        node process at the crash, start a new one at the restart (it joins through
        hello -> config -> ready, sitl/common/PROTOCOL.md)."""
        while True:
            try:
                kv = self.plant_events.get_nowait()
            except queue.Empty:
                return
            try:
                uav = int(kv.get("uav"))
            except (TypeError, ValueError):
                continue
            mine = [n for n in nodes if n.uav == uav]
            what = kv.get("what")
            if what == "crash" and mine:
                n = mine[0]
                n.expected_end = True
                n.signal(signal.SIGKILL)
                n.wait(5.0)
                self._event("crash", uav, step=int(kv.get("step", -1)), t=kv.get("t"), pid=n.pid,
                            action="SIGKILL")
                self.info(f"UAV {uav}: crash at t = {kv.get('t')} s ([[network.crash]]): killed "
                          f"{n.name} (pid {n.pid})")
            elif what == "restart" and mine:
                new = self._replace_node(nodes, mine[0])
                self._event("restart", uav, step=int(kv.get("step", -1)), t=kv.get("t"), pid=new.pid)
                self.info(f"UAV {uav}: restart at t = {kv.get('t')} s: started {new.name} "
                          f"(pid {new.pid})")
            elif what == "rejoin":
                self._event("rejoin", uav, step=int(kv.get("step", -1)), t=kv.get("t"))

    def _node_died(self, nodes, n):
        """A node process ended on its own during the run. With on_timeout = "hold" (the
        plant holds its command meanwhile) it is started again, at most MAX_RESTARTS
        times, and the run goes on: True. Else False (the run is lost)."""
        if self.on_timeout != "hold" or n.generation >= self.MAX_RESTARTS:
            return False
        n.expected_end = True
        t = self.progress.t
        new = self._replace_node(nodes, n)
        self._event("died", n.uav, how=describe_exit(n.returncode), t=t, restarted_pid=new.pid)
        self.say(f"{n.name} (UAV {n.uav}, pid {n.pid}) {describe_exit(n.returncode)}"
                 + (f" at t = {t:g} s" if t is not None else "")
                 + f"; on_timeout = hold: started {new.name} (pid {new.pid}), which rejoins")
        return True

    def _plant_line(self, line):  # the plant's reader thread
        self.progress.feed(line)
        r = parse_kv(line)
        if r is not None and r[0] == "event":
            self.plant_events.put(r[1])

    def _stop_all(self, order):
        """Stops group after group; before the logger, lets the log settle (the plant's last
        records, e.g. its END run_info, are on their way)."""
        for group in order:
            group = [c for c in group if c is not None]
            if any(c.name == "logger" for c in group) and not self.sig.count >= 2:
                self._settle_log(limit=1.5)
            self.kids.stop(group)

    def _settle_log(self, limit=3.0, quiet_for=0.3):
        """Waits (up to limit s) until run.lcmlog has stopped growing for quiet_for s."""
        deadline = time.monotonic() + limit
        last, since = -1, time.monotonic()
        while time.monotonic() < deadline:
            try:
                size = self.log_path.stat().st_size
            except OSError:
                size = -1
            now = time.monotonic()
            if size != last:
                last, since = size, now
            elif now - since >= quiet_for:
                return True
            time.sleep(0.05)
        self.say(f"note: {self.log_path} still grew after {limit:g} s of waiting for the last "
                 "records; stopping the logger")
        return False

    def _ended(self, how, deadline_s, main, groups):
        """The run was ended by how (from _watch): stop everything, say why, the exit code."""
        self._stop_all(groups)
        if how == "interrupt":
            return self._interrupted()
        if how == "timeout":
            t = self.progress.t
            self.say(f"timeout: the {main.name} did not finish within {deadline_s:g} s"
                     + (f" (reached t = {t:g} of {self.progress.duration:g} s)" if t is not None else "")
                     + "; stopped every process")
            return EXIT_TIMEOUT
        child = how
        self.report_failure(child, None if child.returncode != 0 else
                            "exited (code 0) before the run ended")
        self.say("stopped every other process"
                 + (f"; the log is kept: {self.log_path}" if self.log_path.exists() else ""))
        return exit_status(child.returncode) or EXIT_ERROR

    def _finish_line(self, main):
        d = self.progress.done or {}
        t, wall = _num(d, "t"), _num(d, "wall")
        if wall is None:
            wall = (main.ended_at or time.monotonic()) - main.started_at
        rtf = f", real-time factor {t / wall:.2f}" if t is not None and wall else ""
        steps = d.get("steps", "?")
        self.info(f"{d.get('status', 'ok')}: {steps} steps, t = {t if t is not None else '?'} s "
                  f"in {wall:.2f} s{rtf} -> {self.log_path}")

    # -------------------------------------------------------------- multi-process
    def run_multi(self, info):
        a = self.args
        ids = [int(u["id"]) for u in info["uavs"]]
        local = parse_ids(a.nodes, ids)
        reservation = None
        if a.bus:
            bus = Bus(a.bus)
            if bus.last_port(ids) > 65535:
                raise LaunchError(f"--bus {a.bus}: the derived ports reach {bus.last_port(ids)}")
            if not _port_free(bus.port):
                self.say(f"note: port {bus.port} is already bound on this host: another "
                         "process (or run) is on this bus")
        elif a.no_plant:
            raise LaunchError("--no-plant needs the plant host's --bus URL")
        else:
            bus, reservation = private_bus(ids)
        try:
            return self._run_multi(info, bus, ids, local)
        finally:
            if reservation:
                reservation.release()

    def _run_multi(self, info, bus, ids, local):
        a = self.args
        deadline_s = self.timeout_s(info)
        self.manifest = {"mode": "run", "bus": str(bus), "scenario": str(self.copy),
                         "source": str(self.scenario), "timeout_s": deadline_s}
        what = ([] if a.no_plant else ["plant"] if not self.logger_wanted() else
                [f"logger ({os.path.basename(self.exe['logger'])})", "plant"])
        self.info(f"{self.summary}")
        self.info(f"bus {bus}; {len(local)} node process(es)"
                  + (f" of {len(ids)}" if len(local) != len(ids) else "")
                  + (", " + ", ".join(what) if what else "") + f"; logs in {self.logs}")
        start = time.monotonic()
        deadline = start + deadline_s
        logger = plant = None
        nodes = []
        kernel = getattr(a, "kernel_loss", None)
        if kernel is not None:
            if a.no_plant or a.bus:
                raise LaunchError("--kernel-loss runs the whole swarm in a network namespace of "
                                  "its own: not with --no-plant or --bus")
            self.netns = kernelloss.KernelLoss(kernelloss.parse_probability(kernel), self.logs).create()
            self.manifest["kernel_loss"] = self.netns.describe()
            self.info(f"kernel loss {100 * self.netns.p:g} % on lo of network namespace "
                      f"{self.netns.name} (eBPF drop filter, tc clsact ingress); the plant "
                      "writes the log")

        # the plant writes the log itself (and recovers lost datagrams) unless --logger
        plant_writes_log = not self.logger_wanted()
        if not a.no_plant and not plant_writes_log:
            logger_url = (str(bus) if "recv_buf_size" in bus.options
                          else bus.with_options(recv_buf_size=LOGGER_RCVBUF))
            logger = self.kids.start(Child(
                "logger", [self.exe["logger"], f"--lcm-url={logger_url}", "--force",
                           str(self.log_path)], self.logs / "logger.log", nice="high", stage=2))
            ok = wait_bound(logger, [bus.port], 10.0)
            if ok is False:
                if not logger.running():
                    self.report_failure(logger)
                    return exit_status(logger.returncode) or EXIT_ERROR
                raise LaunchError(f"waited 10 s for the logger to listen on port {bus.port} "
                                  f"(the control group {bus.url}); see {logger.log_path}")
            if ok is None:
                time.sleep(0.5)  # no /proc: give it a moment
            sim_nice = 0 if procs.is_prioritised(logger.pid) else SIM_NICE
        else:
            sim_nice = 0
        env_nice = os.environ.get("FCSWARM_SIM_NICE")
        if env_nice:
            sim_nice = int(env_nice)

        node_args = ["--bus", str(bus)]
        if a.node_timeout is not None:
            node_args += ["--timeout", f"{a.node_timeout:g}"]
        self.node_args, self.sim_nice = node_args, sim_nice
        self.on_timeout = (info.get("bus") or {}).get("on_timeout", "stop")
        for i in local:
            if self.sig.count:
                break
            nodes.append(self._start_node(i, 0))
        # each node is listening (one of its ports bound) before the plant starts
        wait_until = time.monotonic() + 10.0
        for n, i in zip(nodes, local):
            if self.sig.count:
                break
            ok = wait_bound(n, [bus.port] + bus.uav_ports(i),
                            max(0.0, wait_until - time.monotonic()))
            if ok is False:
                if not n.running():
                    self._stop_all([nodes, [logger]])
                    self.report_failure(n)
                    return exit_status(n.returncode) or EXIT_ERROR
                self.say(f"warning: waited 10 s for {n.name} to bind its LCM ports; starting on")
                break
        if self.sig.count:
            self._stop_all([nodes, [logger]])
            return self._interrupted()

        if a.no_plant:
            return self._watch_nodes_only(nodes, deadline, deadline_s)

        plant_log = ["--log", str(self.log_path)] if plant_writes_log else []
        if getattr(a, "realtime", None) is not None:
            if getattr(a, "max_rtf", None) is not None:
                raise LaunchError("--max-rtf with --realtime: --realtime RATE sets the rate")
            plant_log += ["--realtime", "--max-rtf", f"{a.realtime:g}"]
        elif getattr(a, "max_rtf", None) is not None:
            plant_log += ["--max-rtf", f"{a.max_rtf:g}"]
        plant = self.kids.start(Child(
            "plant", self._in_netns([self.exe["plant"], str(self.copy), "--bus", str(bus),
                                     "--progress-every", str(self.progress_every(info))] + plant_log),
            self.logs / "plant.log", on_line=self._plant_line, nice=sim_nice, stage=0))
        self.progress.started = time.monotonic()
        self.write_manifest()

        how = self._watch(plant, [c for c in [logger] if c is not None], deadline, nodes=nodes)
        if how is not None:
            return self._ended(how, deadline_s, plant, [[plant], nodes, [logger]])
        plant.close()  # its reader has copied the last lines (the done line)
        self._node_events(nodes)
        self.progress.show()
        self.progress.clear()
        prc = plant.returncode

        # the nodes follow the plant out (it shuts the run down)
        grace = 10.0 if prc == 0 else 3.0
        wait_end = time.monotonic() + grace
        failed = None
        while time.monotonic() < wait_end and any(n.running() for n in nodes):
            if self.sig.count:
                break
            time.sleep(0.05)
        for n in nodes:
            if n.poll() is not None and n.returncode != 0 and failed is None:
                failed = n
        lingering = [n for n in nodes if n.running()]
        if lingering and prc == 0 and not self.sig.count:
            self.say(f"waited {grace:g} s for {', '.join(n.name for n in lingering)} to exit "
                     "after the plant ended; stopping them")
        self.kids.stop(lingering)
        if logger is not None:
            self._settle_log()
            self.kids.stop([logger])
        if self.sig.count:
            return self._interrupted()
        if logger is not None and logger.returncode not in (0, -signal.SIGINT, 130):
            self.say(f"warning: lcm-logger {describe_exit(logger.returncode)}; "
                     f"see {logger.log_path}")
        if prc != 0:
            self.report_failure(plant)
            return exit_status(prc)
        if failed is not None:
            self.report_failure(failed)
            return exit_status(failed.returncode)
        if lingering:
            return EXIT_ERROR
        if not self.log_path.exists() or self.log_path.stat().st_size == 0:
            self.say(f"{self.log_path}: the logger recorded nothing; see "
                     f"{logger.log_path if logger is not None else self.logs / 'plant.log'}")
            return EXIT_ERROR
        if getattr(self.args, "realtime", None) is None:  # in real time a record may be lost
            self._check_log(len(ids))
        self._finish_line(plant)
        return EXIT_OK

    def _check_log(self, n_uavs):
        """Warns when the log lacks truth or telemetry records of steps the plant took."""
        try:
            steps = int((self.progress.done or {}).get("steps"))
        except (TypeError, ValueError):
            return
        census = log_census(self.log_path)
        if census is None:
            return
        truth, tel, warns = census
        missing_truth = len(set(range(steps)) - truth)
        # a crashed UAV ([[network.crash]]) sends no telemetry from its crash to its restart
        down = {}
        for e in self.events:
            if e["what"] in ("crash", "restart"):
                down.setdefault(e["uav"], []).append((e["what"], int(e["step"])))
        silent = 0
        for marks in down.values():
            start = None
            for what, step in marks:
                if what == "crash":
                    start = step
                elif start is not None:
                    silent, start = silent + step - start, None
            if start is not None:
                silent += steps - start
        missing_tel = max(0, steps * n_uavs - silent - len(tel))
        self.manifest["log_check"] = {"steps": steps, "truth_records": len(truth),
                                      "telemetry_records": len(tel),
                                      "missing_truth": missing_truth,
                                      "missing_telemetry": missing_tel, "warnings": warns}
        for w in warns:
            self.say(f"warning: {w}")
        if missing_truth or missing_tel:
            self.say(f"warning: {self.log_path} lacks {missing_truth} of {steps} truth and "
                     f"{missing_tel} of {steps * n_uavs} telemetry records: lcm-logger dropped "
                     "them (it was not scheduled in time; see tools/README.md)")

    def _watch_nodes_only(self, nodes, deadline, deadline_s):
        self.write_manifest()
        self.info(f"waiting for the plant on {self.manifest['bus']} ...")
        while any(n.running() for n in nodes):
            if self.sig.count:
                self._stop_all([nodes])
                return self._interrupted()
            for n in nodes:
                if n.poll() not in (None, 0):
                    self._stop_all([nodes])
                    self.report_failure(n)
                    return exit_status(n.returncode)
            if time.monotonic() >= deadline:
                self._stop_all([nodes])
                self.say(f"timeout: the nodes did not finish within {deadline_s:g} s")
                return EXIT_TIMEOUT
            time.sleep(0.05)
        for n in nodes:
            if n.returncode != 0:
                self.report_failure(n)
                return exit_status(n.returncode)
        self.info(f"ok: {len(nodes)} node(s) ended with the run")
        return EXIT_OK

    # -------------------------------------------------------------- batch
    def run_batch(self, info):
        deadline_s = self.timeout_s(info)
        self.manifest = {"mode": "batch", "scenario": str(self.copy),
                         "source": str(self.scenario), "timeout_s": deadline_s}
        self.info(self.summary)
        batch = self.kids.start(Child(
            "batch", [self.exe["batch"], str(self.copy), "--log", str(self.log_path),
                      "--progress-every", str(self.progress_every(info))],
            self.logs / "batch.log", on_line=self.progress.feed))
        self.progress.started = time.monotonic()
        self.write_manifest()
        how = self._watch(batch, [], time.monotonic() + deadline_s)
        if how is not None:
            return self._ended(how, deadline_s, batch, [[batch]])
        batch.close()
        self.progress.show()
        self.progress.clear()
        if batch.returncode != 0:
            self.report_failure(batch)
            return exit_status(batch.returncode)
        self._finish_line(batch)
        return EXIT_OK


def run(args):
    return Launch(args, "run")()


def batch(args):
    return Launch(args, "batch")()


__all__ = ["Bus", "LaunchError", "ScenarioRefused", "batch", "check_scenario", "dump_scenario",
           "private_bus", "reserve_ports", "run"]
