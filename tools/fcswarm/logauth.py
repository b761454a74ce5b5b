"""The authentication chain of an fcswarm LCM log (issue 10; lcmtypes/log_tag_t.lcm,
sitl/common/PROTOCOL.md "Log authentication"), checked here with Python's hashlib.blake2s,
independently of the writer's C implementation (sitl/common/run_io.hpp LogChain,
sitl/common/log_lanes.hpp LogLanes).

With the key file's master secret M and the scenario text S of the run_info_t START record,
the log key is K = BLAKE2s-256(key=M, b"fcswarm log v2" || BLAKE2s-256(S)) (never written
anywhere); with c_{-1} = 16 zero bytes, tag record k (channel FCS_LOG_TAG, log_tag_t) holds
c_k = BLAKE2s-128(key=K, c_{k-1} || L_0 || ... || L_7), where the covered bytes B_k are the
file's bytes from the end of tag record k - 1 (the start of the file for k = 0) up to its own
tag field, cut in 64-byte stripes, and L_j = BLAKE2s-256(key=K, fanout=8, depth=2,
node_offset=j, inner_size=32) over stripes j, j + 8, j + 16, ... of B_k (eight leaves, so
that the writer hashes them side by side). Every byte of the log but the tags is covered,
so a record modified, inserted, removed or reordered changes some c_k; the event numbers
(consecutive from 0 in a log that EventLogWriter wrote) place an inserted, removed or
reordered record at its byte offset. Records after the last tag record (a truncated tail,
or something appended) are reported and dropped.

Problems are lcmlog.Problem with kind "unauthenticated" (a tag that does not verify, an
event number out of sequence, a tag record whose fields do not match what it covers) or
"unverified" (the tail after the last tag record).
"""

import hashlib
import os
import struct

import numpy as np

DOMAIN = b"fcswarm log v2"
# Logs written before the eight leaves (fcswarm 2604a9a and earlier): K with this domain
# and c_k = BLAKE2s-128(key=K, c_{k-1} || B_k). The verifier takes the version whose first
# tag verifies, so those logs stay verifiable.
DOMAIN_V1 = b"fcswarm log v1"
CHANNEL = "FCS_LOG_TAG"
TAG_BYTES = 16
KEY_BYTES = 32
LANES = 8
STRIPE = 64
_SUPER = LANES * STRIPE
_READ = 4 << 20  # a multiple of _SUPER: every chunk of a link starts on a stripe boundary
_HEAD = struct.Struct(">qiiq")  # seq, step, events, bytes (after the 8-byte fingerprint)


def log_key(master, scenario_toml, domain=DOMAIN):
    """K of a run: master (32 bytes), scenario_toml (str or bytes, the START record's)."""
    if isinstance(scenario_toml, str):
        scenario_toml = scenario_toml.encode("utf-8")
    h = hashlib.blake2s(scenario_toml, digest_size=KEY_BYTES).digest()
    return hashlib.blake2s(domain + h, key=master, digest_size=KEY_BYTES).digest()


class _FlatV1:
    """c_k of a v1 log: one BLAKE2s over c_{k-1} || B_k."""

    def __init__(self, key, prev):
        self._h = hashlib.blake2s(prev, key=key, digest_size=TAG_BYTES)

    def update(self, data):
        self._h.update(data)

    def tag(self):
        return self._h.digest()


class Leaves:
    """L_0 .. L_7 of one link's covered bytes, fed in pieces (update) in file order."""

    def __init__(self, key):
        self._h = [hashlib.blake2s(key=key, digest_size=32, fanout=LANES, depth=2, node_offset=j,
                                   node_depth=0, inner_size=32) for j in range(LANES)]
        self._pos = 0

    def _stripes(self, mv):  # up to the next stripe boundaries, one stripe at a time
        i = 0
        while i < len(mv):
            off = self._pos % _SUPER
            k = min(STRIPE - off % STRIPE, len(mv) - i)
            self._h[off // STRIPE].update(mv[i:i + k])
            i += k
            self._pos += k

    def update(self, data):
        mv = memoryview(data).cast("B")
        head = min(len(mv), (-self._pos) % _SUPER)
        self._stripes(mv[:head])
        whole = (len(mv) - head) // _SUPER
        if whole:
            sb = np.frombuffer(mv[head:head + whole * _SUPER], dtype=np.uint8).reshape(whole, LANES, STRIPE)
            for j in range(LANES):
                self._h[j].update(np.ascontiguousarray(sb[:, j, :]))
            self._pos += whole * _SUPER
        self._stripes(mv[head + whole * _SUPER:])

    def digest(self):
        return b"".join(h.digest() for h in self._h)


class _LeavesV2(Leaves):
    def __init__(self, key, prev):
        super().__init__(key)
        self._key, self._prev = key, prev

    def tag(self):
        return close(self._key, self._prev, self)


def link(key, prev, covered):
    """c_k = BLAKE2s-128(key=K, c_{k-1} || L_0 .. L_7 of covered)."""
    leaves = Leaves(key)
    leaves.update(covered)
    return close(key, prev, leaves)


def close(key, prev, leaves):
    return hashlib.blake2s(prev + leaves.digest(), key=key, digest_size=TAG_BYTES).digest()


class Verifier:
    """Checks a log's chain as lcmlog.census reads it (census(..., verifier=...)): event()
    for every event, tag() for every log_tag_t record, finish() at the end. Reads the
    covered bytes from its own handle on the file (sequentially)."""

    def __init__(self, master):
        if len(master) != KEY_BYTES:
            raise ValueError("a master secret is 32 bytes")
        self._master = bytes(master)
        self.key = None
        self.version = None      # of the chain: 2, or 1 for a log written before v2
        self.problems = []       # (offset, kind, text)
        self.tags = 0            # tag records seen
        self.verified = 0        # of which verified
        self.tail_from = 0       # end of the last tag record: what follows is unverified
        self._prev = bytes(TAG_BYTES)
        self._pos = 0            # file offset the next link's bytes start at
        self._events = 0         # events since the last tag record
        self._seg_first = None   # offset of the segment's first event
        self._expect = 0         # the next event number
        self._f = None
        self._path = None
        self._last = 0           # offset of the previous event

    def _problem(self, offset, kind, text):
        self.problems.append((offset, kind, text))

    def start(self, path):
        self._path = os.fspath(path)
        self._f = open(self._path, "rb")

    def close(self):
        if self._f is not None:
            self._f.close()
            self._f = None
        self.key = None

    def event(self, offset, num):
        """Every whole event, in file order (tag records included)."""
        if self._seg_first is None:
            self._seg_first = offset
        if num != self._expect:
            what = (f"this record or the one before it (byte {self._last}) inserted, or records reordered"
                    if num < self._expect else f"{num - self._expect} record(s) removed before it, or "
                    "records reordered")
            self._problem(offset, "unauthenticated", f"event number {num} where {self._expect} was due: {what}")
        self._expect = num + 1
        self._last = offset
        self._events += 1

    def _covered(self, end, links):
        """c_k of the bytes from the link's start to end, for each of links ((class, key))."""
        hs = [cls(key, self._prev) for cls, key in links]
        self._f.seek(self._pos)
        left = end - self._pos
        while left > 0:
            chunk = self._f.read(min(left, _READ))
            if not chunk:
                break
            for h in hs:
                h.update(chunk)
            left -= len(chunk)
        return [h.tag() for h in hs]

    def tag(self, offset, data_at, data, run_info):
        """A log_tag_t record of the right size at offset (its data, fingerprint first, at
        data_at). run_info: the census' START record so far (for the log key)."""
        self.tags += 1
        n = len(data)
        end_field = data_at + n - TAG_BYTES
        seq, step, events, covered = _HEAD.unpack_from(data, 8)
        stored = bytes(data[n - TAG_BYTES:])
        first = self._seg_first if self._seg_first is not None else offset
        where = f"the records from byte {first} to byte {offset} (tag record {seq}, step {step})"
        if self.key is None:
            toml = run_info.get("scenario_toml") if run_info and run_info.get("phase") == 0 else None
            if toml is None:
                self._problem(offset, "unauthenticated",
                              "no run_info_t START record before the first tag record: the log key "
                              "cannot be derived, nothing verifies")
                self.key, self.version = b"\0" * KEY_BYTES, 2  # verifies nothing
            else:
                self.key = log_key(self._master, toml)
        if self.version is None:  # the first tag: v2, else v1 if that verifies
            v1_key = log_key(self._master, run_info["scenario_toml"], DOMAIN_V1)
            expect, v1 = self._covered(end_field, [(_LeavesV2, self.key), (_FlatV1, v1_key)])
            self.version = 2
            if expect != stored and v1 == stored:
                self.key, self.version, expect = v1_key, 1, v1
        else:
            expect, = self._covered(end_field, [(_LeavesV2 if self.version == 2 else _FlatV1, self.key)])
        ok = True
        if seq != self.tags - 1:
            self._problem(offset, "unauthenticated", f"tag record {seq} where {self.tags - 1} was due: "
                          "tag records removed, repeated or reordered")
            ok = False
        if events != self._events - 1 or covered != end_field - self._pos:
            self._problem(first, "unauthenticated",
                          f"{where}: the tag record covers {events} events and {covered} bytes, "
                          f"the file has {self._events - 1} and {end_field - self._pos}: records "
                          "inserted or removed")
            ok = False
        if expect != stored:
            self._problem(first, "unauthenticated",
                          f"{where}: the tag does not verify (a record modified, inserted, removed "
                          "or reordered, or another key)")
            ok = False
        self.verified += ok
        self._prev = stored  # the chain goes on from the stored value: later steps still verify
        self._pos = self.tail_from = data_at + n
        self._events = 0
        self._seg_first = None

    def finish(self, size):
        """After the last event; size: the file's size."""
        if self.tags == 0:  # nothing to drop: the whole log is unauthenticated
            self._problem(0, "unauthenticated", "no tag record in the log although the run has a key "
                          "file: not authenticated (tag records stripped, or written by a logger "
                          "that cannot sign, e.g. lcm-logger)")
            self.tail_from = size
            self.close()
            return
        if self._seg_first is not None or self.tail_from < size:
            at = self._seg_first if self._seg_first is not None else self.tail_from
            self._problem(at, "unverified",
                          f"{self._events} event(s) and {size - self.tail_from} byte(s) after the last "
                          f"tag record (byte {self.tail_from} on) are not covered by a tag: ignored")
        self.close()


def verifier_for(log_path, key_file=None):
    """(Verifier or None, key file path or None, what named it, the name the scenario gives
    or None) of a log: find_key_file with the log's scenario. Raises keys.KeyFileError for
    a key file that cannot be used."""
    from .keys import load_master
    toml, _ = scenario_of(log_path)
    kpath, source, named = find_key_file(log_path, key_file, toml)
    return (Verifier(load_master(kpath)) if kpath else None), kpath, source, named


def scenario_of(path):
    """(scenario_toml, run_info phase) of the log's first run_info_t record, or (None, None):
    what names the key file, read before the log is."""
    from . import lcmgen
    from .lcmlog import scan_events
    import warnings
    try:
        cls = lcmgen.load()["run_info_t"]
    except (lcmgen.TypesNotGenerated, KeyError):
        return None, None
    fp = cls._get_packed_fingerprint()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for i, (_, _, _, _, data, _) in enumerate(scan_events(path)):
            if bytes(data[:8]) == fp:
                try:
                    m = cls.decode(bytes(data))
                except Exception:
                    return None, None
                return m.scenario_toml, m.phase
            if i > 64:
                break
    return None, None


def named_key_file(scenario_toml):
    """The [network] key_file a scenario text names (as written), or None."""
    import tomllib
    try:
        doc = tomllib.loads(scenario_toml)
    except (tomllib.TOMLDecodeError, TypeError, ValueError, RecursionError):
        return None
    net = doc.get("network")
    v = net.get("key_file") if isinstance(net, dict) else None
    return v if isinstance(v, str) and v else None


def find_key_file(log_path, cli_key_file=None, scenario_toml=None):
    """(path or None, what named it, the name the scenario gives or None): --key-file, else
    the launcher's manifest beside the log (logs/launch.json "key_file"), else the scenario's [network]
    key_file, absolute or relative to the log's directory. A named file that is not found
    gives (None, ..., name)."""
    import json
    named = named_key_file(scenario_toml) if scenario_toml else None
    if cli_key_file:
        return os.path.abspath(cli_key_file), "--key-file", named
    here = os.path.dirname(os.path.abspath(log_path))
    for manifest in (os.path.join(here, "logs", "launch.json"), os.path.join(here, "launch.json")):
        try:
            with open(manifest) as f:
                k = json.load(f).get("key_file")
        except (OSError, ValueError, AttributeError):
            continue
        if isinstance(k, str) and k and os.path.isfile(k):
            return os.path.abspath(k), os.path.relpath(manifest, here), named
    if named:
        p = named if os.path.isabs(named) else os.path.join(here, named)
        if os.path.isfile(p):
            return os.path.abspath(p), "the scenario's [network] key_file", named
    return None, None, named
