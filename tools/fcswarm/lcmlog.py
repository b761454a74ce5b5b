"""The one reader of fcswarm LCM event logs.

An LCM log is a sequence of events, each a 28-byte big-endian header
    uint32 sync (0xEDA1DA01), int64 event number, int64 timestamp (us),
    int32 channel length, int32 data length
followed by the channel name and the message bytes. This module reads that
format itself (no lcm.EventLog), so that a log cut short by a crash is read up
to its last whole event (with a warning) and a damaged one is re-synchronised.

Messages are recognised by their LCM fingerprint, not by their channel name, and
decoded in bulk into numpy structured arrays whose layout is derived from the
generated Python classes (``__slots__``, ``__typenames__``, ``__dimensions__``).

    log = read_log("run.lcmlog")
    log.truth.p            # (K, N, 3) true positions, K steps, N UAVs (log.ids)
    log.telemetry.l1       # (K, N, 3) on the same step axis (NaN where absent)
    log.run_info           # dict of the run_info_t at the start (None if absent)
"""

import mmap
import os
import struct
import warnings
from collections import defaultdict

import numpy as np

from . import lcmgen

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")  # 28 bytes
_SYNC_BYTES = struct.pack(">I", SYNC)
_MAX_CHANNEL = 1 << 16

_PRIMITIVES = {
    "int8_t": ">i1", "int16_t": ">i2", "int32_t": ">i4", "int64_t": ">i8",
    "float": ">f4", "double": ">f8", "boolean": ">i1", "byte": ">u1",
}


class LogError(Exception):
    """A log that cannot be analysed; the message names the file."""


# --------------------------------------------------------------------------- events

def iter_events(path):
    """Yields (eventnum, timestamp_us, channel, data) of every whole event.

    Warns (and stops) at a truncated last event; warns and re-synchronises on
    garbage between events. Raises LogError if the file is missing, empty or not
    an LCM log.
    """
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise LogError(f"{path}: cannot open log: {e.strerror or e}") from None
    with f:
        size = os.fstat(f.fileno()).st_size
        if size == 0:
            raise LogError(f"{path}: empty file, not an LCM log")
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as buf:
            if buf[:4] != _SYNC_BYTES:
                raise LogError(f"{path}: not an LCM log (no sync word 0xEDA1DA01 at offset 0)")
            yield from _scan(path, buf, size)


def _scan(path, buf, size):
    pos = 0
    count = 0
    unpack = HEADER.unpack_from
    while pos < size:
        if size - pos < HEADER.size:
            _warn_truncated(path, pos, size, count)
            return
        sync, num, ts, clen, dlen = unpack(buf, pos)
        if sync != SYNC or clen > _MAX_CHANNEL:
            nxt = buf.find(_SYNC_BYTES, pos + 1)
            warnings.warn(f"{path}: damaged log: no event at byte {pos}; "
                          + (f"resuming at byte {nxt}" if nxt >= 0 else "nothing after it"),
                          stacklevel=3)
            if nxt < 0:
                return
            pos = nxt
            continue
        start = pos + HEADER.size
        end = start + clen + dlen
        if end > size:
            _warn_truncated(path, pos, size, count)
            return
        channel = buf[start:start + clen].decode("utf-8", "replace")
        yield num, ts, channel, buf[start + clen:end]
        count += 1
        pos = end


def _warn_truncated(path, pos, size, count):
    warnings.warn(f"{path}: truncated log: the event at byte {pos} is cut short "
                  f"({size - pos} bytes left); read the {count} whole events before it",
                  stacklevel=4)


# --------------------------------------------------------------------------- decoding

def _resolve(typename):
    if typename in _PRIMITIVES:
        return None
    return lcmgen.load()[typename.rsplit(".", 1)[-1]]


def record_dtype(cls, dims=None):
    """numpy dtype of an encoded message of class cls (after its 8-byte fingerprint).

    dims gives the values of the variable-length dimensions (e.g. {"n": 12}).
    Raises TypeError for layouts that are not fixed (strings, variable arrays in
    nested types).
    """
    dims = dims or {}
    fields = []
    for name, tn, shape in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__):
        if tn == "string":
            raise TypeError(f"{cls.__name__}.{name}: string, no fixed layout")
        sub = _resolve(tn)
        base = np.dtype(_PRIMITIVES[tn]) if sub is None else record_dtype(sub)
        resolved = []
        for d in shape or ():
            if isinstance(d, str):
                if d not in dims:
                    raise TypeError(f"{cls.__name__}.{name}: dimension {d} not given")
                d = dims[d]
            resolved.append(int(d))
        fields.append((name, base, tuple(resolved)) if resolved else (name, base))
    return np.dtype(fields)


def _variable_dims(cls):
    return sorted({d for shape in cls.__dimensions__ for d in (shape or ()) if isinstance(d, str)})


def decode_records(cls, payloads):
    """Decodes messages of one class into structured arrays, in bulk.

    payloads: list of encoded messages (fingerprint included). Returns a list of
    (indices, array) pairs, one per layout (messages of equal variable
    dimensions), where indices are positions in payloads.
    """
    var = _variable_dims(cls)
    by_len = defaultdict(list)
    for i, data in enumerate(payloads):
        by_len[len(data)].append(i)
    out = []
    for length, idx in by_len.items():
        first = cls.decode(bytes(payloads[idx[0]]))
        dims = {d: int(getattr(first, d)) for d in var}
        body = record_dtype(cls, dims)
        dtype = np.dtype([("_fingerprint", "V8")] + [(n, body.fields[n][0]) for n in body.names])
        if dtype.itemsize != length:
            raise LogError(f"{cls.__name__}: message of {length} bytes does not match its layout")
        arr = np.frombuffer(b"".join(payloads[i] for i in idx), dtype=dtype)
        good = np.ones(len(idx), bool)
        for d in var:
            good &= arr[d] == dims[d]
        idx = np.asarray(idx)
        out.append((idx[good], arr[good]))
        for j in idx[~good]:  # same length, other dimensions: decode alone
            for _, a in decode_records(cls, [payloads[j]]):
                out.append((np.array([j]), a))
    return out


def _message_dict(msg):
    out = {}
    for name in msg.__slots__:
        v = getattr(msg, name)
        out[name] = np.asarray(v) if isinstance(v, (list, tuple)) else v
    return out


# --------------------------------------------------------------------------- the log

class Series:
    """Per-UAV time series on a common step axis.

    step (K,), t (K,), ids (N,), present (K, N) bool, and one array per message
    field: (K, N, ...) float64 (NaN where absent) or int64 (-1 where absent).
    Fields are attributes and items: s.p, s["p"]; s.fields lists them.
    """

    def __init__(self, step, t, ids, present, fields):
        self.step, self.t, self.ids, self.present = step, t, ids, present
        self._fields = fields

    @property
    def fields(self):
        return list(self._fields)

    def __getattr__(self, name):
        try:
            return self.__dict__["_fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, name):
        return self._fields[name]

    def __contains__(self, name):
        return name in self._fields


class RunLog:
    """A decoded run: truth, telemetry, run_info; see read_log."""

    def __init__(self, path):
        self.path = path
        self.truth = None         # Series of uav_truth_t, plus p0, q0, a0 (K, 3)
        self.telemetry = None     # Series of telemetry_t, on the truth step axis
        self.run_info = None      # dict: run_info_t of the start (phase 0), else the first
        self.run_info_end = None  # dict: run_info_t of the end (phase 1), None if absent
        self.ids = np.zeros(0, np.int64)
        self.is_leader = np.zeros(0, bool)
        self.channels = {}        # channel -> (type name or None, event count)
        self.unknown_events = 0   # events whose fingerprint is no fcswarm type
        self.dropped_telemetry = 0  # telemetry of steps without truth
        self._payloads = {}       # type name -> list of payloads (log order)

    @property
    def status(self):
        """The final status: the end run_info's, else "incomplete"."""
        return self.run_info_end["status"] if self.run_info_end else "incomplete"

    def records(self, type_name):
        """All messages of a fixed-layout type (e.g. "command_t") as one structured
        array in log order (empty if none)."""
        cls = lcmgen.load()[type_name]
        payloads = self._payloads.get(type_name, [])
        if not payloads:
            return np.zeros(0, record_dtype(cls))
        parts = decode_records(cls, payloads)
        if len(parts) != 1:
            raise TypeError(f"{type_name}: messages of several layouts")
        return parts[0][1]


def read_log(path, require_truth=True):
    """Reads an fcswarm LCM log into a RunLog.

    UAV order (log.ids): run_info's ids if present, else the ids seen in truth,
    sorted. Steps: the truth steps, sorted (a repeated step keeps its last record).
    Raises LogError for a missing/unreadable file, a file that is not an LCM log,
    or (if require_truth) a log without truth_t records.
    """
    path = os.fspath(path)
    log = RunLog(path)
    try:
        fps = lcmgen.by_fingerprint()
    except lcmgen.TypesNotGenerated as e:
        raise LogError(f"{path}: cannot decode: {e}") from None
    payloads = defaultdict(list)
    channels = {}
    for _, _, channel, data in iter_events(path):
        cls = fps.get(bytes(data[:8]))
        name = cls.__name__ if cls else None
        if cls is None:
            log.unknown_events += 1
        else:
            payloads[name].append(bytes(data))
        typ, n = channels.get(channel, (name, 0))
        channels[channel] = (typ, n + 1)
    log.channels = channels
    log._payloads = dict(payloads)

    _read_run_info(log, payloads.get("run_info_t", []))
    truth = payloads.get("truth_t", [])
    if not truth:
        if require_truth:
            seen = ", ".join(f"{c} ({t or 'unknown type'}: {n})" for c, (t, n) in channels.items())
            hint = (f"; {log.unknown_events} events of unknown types (stale lcmtypes?)"
                    if log.unknown_events else "")
            raise LogError(f"{path}: no truth_t records (channels: {seen or 'none'}){hint}")
        return log
    _read_truth(log, truth)
    _read_telemetry(log, payloads.get("telemetry_t", []))
    return log


def _read_run_info(log, payloads):
    if not payloads:
        return
    cls = lcmgen.load()["run_info_t"]
    infos = [_message_dict(cls.decode(p)) for p in payloads]
    start = [i for i in infos if i["phase"] == cls.PHASE_START]
    end = [i for i in infos if i["phase"] == cls.PHASE_END]
    log.run_info = start[0] if start else infos[0]
    log.run_info_end = end[-1] if end else None


def _step_axis(steps):
    """Sorted unique steps, and for each record its row (or -1 for a record
    superseded by a later one of the same step)."""
    order = np.argsort(steps, kind="stable")
    axis, first_rev = np.unique(steps[order][::-1], return_index=True)
    keep = order[::-1][first_rev]  # last record of each step
    rows = np.full(len(steps), -1, np.int64)
    rows[keep] = np.arange(len(axis))
    return axis, rows


def _columns(ids, uav_ids):
    """Column of each id in uav_ids (-1 if not a known UAV)."""
    order = np.argsort(ids)
    pos = np.searchsorted(ids[order], uav_ids)
    pos = np.clip(pos, 0, len(ids) - 1)
    cols = order[pos]
    return np.where(ids[cols] == uav_ids, cols, -1) if len(ids) else np.full_like(uav_ids, -1)


def _alloc(dtype, shape):
    if dtype.kind == "f":
        return np.full(shape, np.nan)
    return np.full(shape, -1, np.int64)


def _read_truth(log, payloads):
    cls = lcmgen.load()["truth_t"]
    parts = decode_records(cls, payloads)
    steps = np.empty(len(payloads), np.int64)
    for idx, arr in parts:
        steps[idx] = arr["step"]
    axis, rows = _step_axis(steps)
    K = len(axis)

    if log.run_info is not None and len(log.run_info["ids"]):
        ids = np.asarray(log.run_info["ids"], np.int64)
    else:
        ids = np.unique(np.concatenate([arr["uav"]["id"].ravel() for _, arr in parts]))
        ids = ids.astype(np.int64)
    N = len(ids)
    uav_dtype = record_dtype(lcmgen.load()["uav_truth_t"])
    fields = {}
    for name in uav_dtype.names:
        if name == "id":
            continue
        sub = uav_dtype.fields[name][0]
        fields[name] = _alloc(sub.base, (K, N) + sub.shape)
    present = np.zeros((K, N), bool)
    t = np.full(K, np.nan)
    target = {n: np.full((K, 3), np.nan) for n in ("p0", "q0", "a0")}
    for idx, arr in parts:
        r = rows[idx]
        ok = r >= 0
        arr, r = arr[ok], r[ok]
        t[r] = arr["t"]
        for n in target:
            target[n][r] = arr[n]
        if arr["uav"].shape[1] == 0:
            continue
        cols = _columns(ids, arr["uav"]["id"].astype(np.int64))  # (M, n)
        rr = np.broadcast_to(r[:, None], cols.shape)
        sel = cols >= 0
        recs = arr["uav"][sel]
        for name in fields:
            fields[name][rr[sel], cols[sel]] = recs[name]
        present[rr[sel], cols[sel]] = True
    fields.update(target)
    log.ids = ids
    is_leader = fields.pop("is_leader")
    if log.run_info is not None and len(log.run_info["roles"]) == N:
        log.is_leader = np.asarray(log.run_info["roles"]) == lcmgen.load()["run_info_t"].ROLE_LEADER
    else:
        log.is_leader = (is_leader == 1).any(axis=0)
    fields["is_leader"] = is_leader
    log.truth = Series(axis, t, ids, present, fields)


def _read_telemetry(log, payloads):
    cls = lcmgen.load()["telemetry_t"]
    truth = log.truth
    K, N = truth.present.shape
    dtype = record_dtype(cls)
    fields = {n: _alloc(dtype.fields[n][0].base, (K, N) + dtype.fields[n][0].shape)
              for n in dtype.names if n not in ("id", "step")}
    present = np.zeros((K, N), bool)
    dropped = 0
    for _, arr in (decode_records(cls, payloads) if payloads else []):
        steps = arr["step"].astype(np.int64)
        r = np.searchsorted(truth.step, steps)
        r = np.clip(r, 0, K - 1)
        c = _columns(log.ids, arr["id"].astype(np.int64))
        ok = (truth.step[r] == steps) & (c >= 0)
        dropped += int((~ok).sum())
        for name in fields:
            fields[name][r[ok], c[ok]] = arr[name][ok]
        present[r[ok], c[ok]] = True
    log.dropped_telemetry = dropped
    log.telemetry = Series(truth.step, truth.t, log.ids, present, fields)
