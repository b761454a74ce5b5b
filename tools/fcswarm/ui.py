"""What a run shows its user: the plant's (batch's) status lines read, the progress line,
the launcher's messages and failure reports, and the signals counted while it supervises."""

import os
import signal
import sys
import time

from .procs import describe_exit

# What the plant's (batch's) exit codes mean (sitl/common/PROTOCOL.md).
CODE_MEANING = {1: "error", 2: "scenario refused", 3: "plant diverged", 4: "timeout",
                130: "interrupted"}
PROGRESS_MARK = 0.1       # without a TTY: a line each tenth of the run
TTY_REDRAW_S = 1.0        # the TTY line is redrawn at least this often (the wall clock moves)
FAILURE_TAIL = 12         # lines of a failed process's log shown


def _key_values(words):
    """{key: value} of the `key=value` words (other words are ignored)."""
    kv = {}
    for item in words.split():
        k, sep, v = item.partition("=")
        if sep:
            kv[k] = v
    return kv


def parse_kv(line):
    """('progress' | 'done' | 'event', {key: value}) of a plant/batch status line, else
    None. An event line reads `event WHAT uav=ID step=K t=T` (WHAT: crash, restart,
    rejoin); its kv has what=WHAT."""
    head, _, rest = line.strip().partition(" ")
    if head not in ("progress", "done", "event"):
        return None
    if head == "event":
        what, _, rest = rest.partition(" ")
        return head, {"what": what, **_key_values(rest)}
    return head, _key_values(rest)


def number(kv, key):
    """kv[key] as a float, None when it is missing or not a number."""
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
        self._next_mark = PROGRESS_MARK
        self._line_open = False
        self._drawn_at = 0.0

    def feed(self, line):  # reader thread
        r = parse_kv(line)
        if r is None:
            return
        head, kv = r
        if head == "progress":
            self.t, self.rtf, self.step = number(kv, "t"), number(kv, "rtf"), number(kv, "step")
        else:
            self.done = kv
            t = number(kv, "t")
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
            if self.t != self._shown_t or now - self._drawn_at >= TTY_REDRAW_S:
                self.stream.write("\r\x1b[2K" + self.text())
                self.stream.flush()
                self._line_open = True
                self._drawn_at = now
        elif self.t is not None and self.duration and self.t / self.duration >= self._next_mark - 1e-9:
            self.stream.write(self.text() + "\n")
            self.stream.flush()
            while self._next_mark <= self.t / self.duration + 1e-9:
                self._next_mark += PROGRESS_MARK
        self._shown_t = self.t

    def clear(self):
        """Ends the updating line (before any other message)."""
        if self._line_open:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()
            self._line_open = False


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


def _failure_lines(child):
    """The last lines of a failed child's log worth showing: its last progress line (when
    few lines are left besides) and the lines that are not progress."""
    lines = child.tail(60)
    last_progress = [ln for ln in lines if ln.startswith("progress ")][-1:]
    lines = [ln for ln in lines if not ln.startswith("progress ")]
    short = last_progress and len(lines) < FAILURE_TAIL
    return (last_progress + lines if short else lines)[-FAILURE_TAIL:]


class Console:
    """The launcher's messages, `PROG: ...`, each after the progress line is ended."""

    def __init__(self, prog, quiet=False):
        self.prog, self.quiet = prog, quiet
        self.progress = None

    def say(self, msg, err=True):
        if self.progress:
            self.progress.clear()
        print(f"{self.prog}: {msg}", file=sys.stderr if err else sys.stdout, flush=True)

    def info(self, msg):
        if not self.quiet:
            self.say(msg, err=False)

    def _exit_text(self, child):
        """How child ended, with what the plant's (batch's) code and status mean."""
        what = describe_exit(child.poll())
        meaning = CODE_MEANING.get(child.returncode) if child.name in ("plant", "batch") else None
        status = (self.progress.done or {}).get("status") if self.progress else None
        if meaning or status:
            what += f" ({meaning or ''}{'; ' if meaning and status else ''}"
            what += f"status={status})" if status else ")"
        return what

    def report_failure(self, child, what=None):
        if what is None:
            what = self._exit_text(child)
        when = ""
        if self.progress and self.progress.t is not None:
            when = f" at t = {self.progress.t:g} s"
        uav = f"UAV {child.uav}, " if getattr(child, "uav", None) is not None else ""
        self.say(f"{child.name} ({uav}pid {child.pid}) failed: {what}{when}")
        lines = _failure_lines(child)
        if lines:
            self.say(f"last lines of {child.log_path}:")
            for ln in lines:
                print(f"    {ln}", file=sys.stderr)
        else:
            self.say(f"{child.log_path} is empty")
        sys.stderr.flush()
