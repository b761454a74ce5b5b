"""The log authentication chain (issue 10; lcmtypes/log_tag_t.lcm, tools/fcswarm/logauth.py):
a log fcswarm-batch wrote with the canonical test key verifies, its tags equal the chain
computed here from the raw file bytes with hashlib.blake2s (independently of the writer's
C BLAKE2s and of logauth.py), and one forged, modified, removed, reordered or appended
record, a cut, a wrong key or stripped tags make `fcswarm analyze` refuse the log, naming
the file and the byte offset."""

import hashlib
import os
import re
import struct
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CUBIC = REPO / "sitl" / "scenarios" / "cubic.toml"
TEST_KEY = REPO / "sitl" / "scenarios" / "test-only.key"
HEADER = struct.Struct(">IqqII")
STEPS = 150


def scenario(path, key=True, duration_s=STEPS * 0.01):
    text = CUBIC.read_text()
    text = re.sub(r"^duration_s\s*=\s*[^#\n]*", f"duration_s = {duration_s!r}", text, count=1, flags=re.M)
    if key:
        text = re.sub(r'^key_file\s*=\s*"[^"]*"', f'key_file = "{TEST_KEY.as_posix()}"', text, flags=re.M)
    else:
        text = re.sub(r'^key_file\s*=.*$', "", text, flags=re.M)
    path.write_text(text)
    return path


def batch(sitl_bins, scn, log):
    r = subprocess.run([str(sitl_bins / "fcswarm-batch"), str(scn), "--log", str(log)],
                       capture_output=True, text=True, timeout=300, env={k: v for k, v in os.environ.items() if k != "FCSWARM_KEY_FILE"})
    assert r.returncode == 0, r.stderr
    return log


@pytest.fixture(scope="module")
def signed(sitl_bins, tmp_path_factory):
    d = tmp_path_factory.mktemp("signed")
    return batch(sitl_bins, scenario(d / "s.toml"), d / "run.lcmlog")


@pytest.fixture(scope="module")
def unsigned(sitl_bins, tmp_path_factory):
    d = tmp_path_factory.mktemp("unsigned")
    return batch(sitl_bins, scenario(d / "s.toml", key=False), d / "run.lcmlog")


def events(data):
    """[(offset, number, timestamp, channel, data offset, data length)] of a raw log."""
    out, at = [], 0
    while at < len(data):
        sync, num, ts, cl, dl = HEADER.unpack_from(data, at)
        assert sync == 0xEDA1DA01
        ch = data[at + 28:at + 28 + cl].decode()
        out.append((at, num, ts, ch, at + 28 + cl, dl))
        at += 28 + cl + dl
    assert at == len(data)
    return out


def frame(num, ts, channel, payload):
    ch = channel.encode()
    return HEADER.pack(0xEDA1DA01, num, ts, len(ch), len(payload)) + ch + payload


def master_of(path):
    line = [x for x in Path(path).read_text().splitlines() if x.startswith("master")][0]
    return bytes.fromhex(line.split("=")[1].strip())


def start_toml(data, evs):
    """scenario_toml of the first (START) run_info record, from its bytes: the string
    fields of run_info_t after utime and phase are status, scenario; scenario_toml is the
    last field."""
    from fcswarm import lcmgen
    cls = lcmgen.load()["run_info_t"]
    off, _, _, ch, at, n = evs[0]
    assert ch == "FCS_RUN_INFO"
    return cls.decode(data[at:at + n]).scenario_toml


def analyze(log, tmp_path, **kw):
    from fcswarm.analysis import analyze as run
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run(log, tmp_path / "an", plots=False, **kw)


def refused(log, tmp_path, **kw):
    from fcswarm.lcmlog import LogError
    with pytest.raises(LogError) as e:
        analyze(log, tmp_path, **kw)
    assert str(log) in str(e.value)
    return str(e.value)


def offsets_in(msg):
    return [int(x) for x in re.findall(r"byte (\d+)", msg)]


def write(tmp_path, data):
    p = tmp_path / "run.lcmlog"
    p.write_bytes(data)
    return p


# ------------------------------------------------------------------ the chain itself

def test_tags_equal_an_independent_blake2s_chain(signed):
    """Every tag record holds BLAKE2s-128(K, c_{k-1} || L_0 .. L_7), L_j the tree-mode leaf j
    (fanout 8, depth 2, node offset j, inner length 32) over the 64-byte stripes j, j + 8,
    ... of the file's bytes since the previous tag record up to its tag field, K =
    BLAKE2s-256(master, "fcswarm log v2" || BLAKE2s-256(scenario_toml)): computed here
    from the raw bytes, stripe by stripe (not with logauth.py's Leaves)."""
    data = signed.read_bytes()
    evs = events(data)
    toml = start_toml(data, evs).encode()
    key = hashlib.blake2s(b"fcswarm log v2" + hashlib.blake2s(toml).digest(), key=master_of(TEST_KEY)).digest()

    def leaves(b):
        stripes = [b[i:i + 64] for i in range(0, len(b), 64)]
        return b"".join(hashlib.blake2s(b"".join(stripes[j::8]), key=key, fanout=8, depth=2, node_offset=j,
                                        inner_size=32).digest() for j in range(8))

    prev, start, tags = bytes(16), 0, []
    for i, (off, num, ts, ch, at, n) in enumerate(evs):
        assert num == i  # numbered from 0, tag records included
        if ch != "FCS_LOG_TAG":
            continue
        assert n == 48  # fingerprint, seq, step, events, bytes, tag[16]
        seq, step, n_events, n_bytes = struct.unpack_from(">qiiq", data, at + 8)
        end = at + n - 16
        c = hashlib.blake2s(prev + leaves(data[start:end]), key=key, digest_size=16).digest()
        assert data[end:at + n] == c, f"tag record {seq} at byte {off}"
        assert (seq, n_bytes) == (len(tags), end - start)
        tags.append((step, n_events))
        prev, start = c, at + n
    assert start == len(data)  # the log ends with a tag record
    # one per step after its truth record, the first also covers the START records, the
    # last (step -1) the END records
    assert [s for s, _ in tags] == list(range(STEPS)) + [-1]
    assert tags[-1][1] == 2  # run_info END, shutdown
    assert tags[1][1] == 2 * 12 + 1  # telemetry and command of 12 UAVs, truth


def as_v1(data):
    """The log with every tag recomputed as fcswarm 2604a9a wrote it (v1: K with domain
    "fcswarm log v1", c_k = BLAKE2s-128(K, c_{k-1} || the covered bytes))."""
    out = bytearray(data)
    evs = events(data)
    toml = start_toml(data, evs).encode()
    key = hashlib.blake2s(b"fcswarm log v1" + hashlib.blake2s(toml).digest(), key=master_of(TEST_KEY)).digest()
    prev, start = bytes(16), 0
    for off, num, ts, ch, at, n in evs:
        if ch == "FCS_LOG_TAG":
            end = at + n - 16
            prev = hashlib.blake2s(prev + bytes(out[start:end]), key=key, digest_size=16).digest()
            out[end:at + n] = prev
            start = at + n
    return bytes(out)


def test_a_v1_log_still_verifies_and_is_still_checked(signed, tmp_path):
    """Logs written before the eight-leaf chain keep verifying (the version is taken from
    the first tag), and a record changed in one of them is still refused at its step."""
    data = as_v1(signed.read_bytes())
    assert data != signed.read_bytes()
    m = analyze(write(tmp_path, data), tmp_path)
    a = m["log_authentication"]
    assert a["verified"] and a["chain_version"] == 1 and a["tags_verified"] == STEPS + 1
    evs = events(data)
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_TRUTH"][7]
    bad = bytearray(data)
    bad[at + n - 3] ^= 0x40  # a bit of truth record 7
    msg = refused(write(tmp_path, bytes(bad)), tmp_path)
    assert "does not verify" in msg and "step 7" in msg


def test_the_clean_log_verifies(signed, tmp_path):
    m = analyze(signed, tmp_path)
    a = m["log_authentication"]
    assert a["chain_version"] == 2
    assert a["verified"] and a["tag_records"] == a["tags_verified"] == STEPS + 1
    assert a["key_file"] == str(TEST_KEY) and not a["problems"]
    assert m["steps"] == STEPS and m["status"] == "ok"


def test_no_key_material_in_the_log_or_the_metrics(signed, tmp_path):
    from fcswarm.keys import uav_key
    from fcswarm.logauth import log_key
    m = analyze(signed, tmp_path)
    data = signed.read_bytes()
    metrics = (tmp_path / "an" / "metrics.json").read_bytes()
    master = master_of(TEST_KEY)
    secrets = [master, master.hex().encode(), master.hex().upper().encode(),
               log_key(master, start_toml(data, events(data)))] + [uav_key(master, i) for i in m["uav_ids"]]
    for s in secrets:
        assert s not in data and s not in metrics
        assert s.hex().encode() not in data and s.hex().encode() not in metrics


# ------------------------------------------------------------------ what it catches

def test_a_forged_truth_record_inserted_is_refused_at_its_offset(signed, tmp_path):
    """A truth record for step 100 with every position moved by 10 km, inserted where the
    real one was (the real one removed: no duplicate step for the census to see), with the
    real one's event number: only the tags can tell."""
    data = signed.read_bytes()
    evs = events(data)
    (off, num, ts, ch, at, n), = [e for e in evs if e[3] == "FCS_TRUTH" and
                                  struct.unpack_from(">i", data, e[4] + 16)[0] == 100]
    from fcswarm import lcmgen
    truth_t = lcmgen.load()["truth_t"]
    m = truth_t.decode(data[at:at + n])
    for u in m.uav:
        u.p = [x + 10_000.0 for x in u.p]
    forged = data[:off] + frame(num, ts, ch, m.encode()) + data[at + n:]
    log = write(tmp_path, forged)
    msg = refused(log, tmp_path)
    # the step's records are named: from the first after the tag record of step 99 to the tag of 100
    first = [e for e in evs if e[0] < off and e[3] == "FCS_LOG_TAG"][-1]
    assert first[4] + first[5] in offsets_in(msg), msg
    assert "tag does not verify" in msg and "--allow-unverified" in msg
    # with --allow-unverified the forgery is analysed, and the metrics say it was not verified
    out = analyze(log, tmp_path, allow_unverified=True)
    assert not out["log_authentication"]["verified"]
    assert out["log_authentication"]["problems"][0]["offset"] == first[4] + first[5]


def test_an_inserted_record_is_placed_by_its_event_number(signed, tmp_path):
    data = signed.read_bytes()
    evs = events(data)
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_TRUTH"][60]
    extra = frame(num + 1, ts, ch, data[at:at + n])  # a copy, numbered as if it belonged
    log = write(tmp_path, data[:at + n] + extra + data[at + n:])
    msg = refused(log, tmp_path)
    assert at + n in offsets_in(msg), msg


def test_a_modified_byte_is_refused(signed, tmp_path):
    data = bytearray(signed.read_bytes())
    evs = events(bytes(data))
    tel = [e for e in evs if e[3] == "FCS_TEL"]
    off, num, ts, ch, at, n = tel[len(tel) // 2]
    data[at + 40] ^= 0x01  # a bit of a float of a telemetry record: still a valid record
    log = write(tmp_path, bytes(data))
    msg = refused(log, tmp_path)
    seg = [e for e in evs if e[0] < off and e[3] == "FCS_LOG_TAG"][-1]
    assert offsets_in(msg)[0] == seg[4] + seg[5], msg


def test_a_removed_record_is_refused_at_its_offset(signed, tmp_path):
    data = signed.read_bytes()
    evs = events(data)
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_CMD"][500]
    log = write(tmp_path, data[:off] + data[at + n:])
    msg = refused(log, tmp_path)
    assert off in offsets_in(msg), msg
    assert "removed" in msg


def test_two_records_swapped_are_refused(signed, tmp_path):
    data = signed.read_bytes()
    evs = events(data)
    i = [k for k, e in enumerate(evs) if e[3] == "FCS_TEL"][300]
    a, b = evs[i], evs[i + 1]
    ra, rb = data[a[0]:a[4] + a[5]], data[b[0]:b[4] + b[5]]
    log = write(tmp_path, data[:a[0]] + rb + ra + data[b[4] + b[5]:])
    msg = refused(log, tmp_path)
    assert a[0] in offsets_in(msg), msg


def test_a_log_cut_mid_record_reports_the_cut_and_ignores_the_untagged_tail(signed, tmp_path):
    data = signed.read_bytes()
    evs = events(data)
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_TRUTH"][90]
    log = write(tmp_path, data[:at + n // 2])
    msg = refused(log, tmp_path)
    assert off in offsets_in(msg) and "truncated" in msg, msg
    out = analyze(log, tmp_path, partial=True)
    kinds = {p["kind"]: p["offset"] for p in out["log_problems"]}
    assert kinds["truncated"] == off
    tag89 = [e for e in evs if e[0] < off and e[3] == "FCS_LOG_TAG"][-1]
    assert kinds["unverified"] == tag89[4] + tag89[5]  # the first record after the last tag
    assert out["steps"] == 90 and out["status"] == "incomplete"  # steps 0..89: tagged
    assert out["log_authentication"]["verified"]


def test_a_record_appended_after_the_last_tag_is_ignored(signed, tmp_path):
    data = signed.read_bytes()
    evs = events(data)
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_TRUTH"][-1]
    log = write(tmp_path, data + frame(len(evs), ts, ch, data[at:at + n]))
    msg = refused(log, tmp_path)
    assert len(data) in offsets_in(msg) and "not covered by a tag" in msg, msg
    assert analyze(log, tmp_path, partial=True)["steps"] == STEPS


def test_a_wrong_key_file_is_refused(signed, tmp_path):
    other = tmp_path / "other.key"
    other.write_text("format = fcswarm-key-1\nmaster = " + "ab" * 32 + "\n")
    msg = refused(signed, tmp_path, key_file=str(other))
    assert "tag does not verify" in msg and "byte 0" in msg, msg


def test_stripped_tags_are_refused_when_the_run_has_a_key(signed, tmp_path):
    data = signed.read_bytes()
    kept, k = [], 0
    for off, num, ts, ch, at, n in events(data):
        if ch != "FCS_LOG_TAG":
            kept.append(frame(k, ts, ch, data[at:at + n]))
            k += 1
    msg = refused(write(tmp_path, b"".join(kept)), tmp_path)
    assert "no tag record" in msg, msg


def test_tags_without_a_key_are_refused(signed, tmp_path):
    data = signed.read_bytes()
    toml = start_toml(data, events(data))
    assert str(TEST_KEY) in toml
    # the log copied away from its key: the scenario names a key file that is not there
    moved = data.replace(str(TEST_KEY).encode(), b"/nonexistent/" + b"k" * (len(str(TEST_KEY)) - 13))
    msg = refused(write(tmp_path, moved), tmp_path)
    assert "no key file" in msg and "not found" in msg, msg


def test_a_run_without_a_key_file_has_no_tags_and_says_so(unsigned, tmp_path):
    data = unsigned.read_bytes()
    assert not [e for e in events(data) if e[3] == "FCS_LOG_TAG"]
    r = subprocess.run([sys.executable, "-m", "fcswarm", "analyze", str(unsigned), "--out", str(tmp_path / "a"),
                        "--no-plots", "--quiet"], capture_output=True, text=True, timeout=300,
                       env={**os.environ, "PYTHONPATH": str(REPO / "tools")})
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("log not authenticated") == 1, r.stdout


def test_the_cli_refuses_with_a_non_zero_exit_naming_file_and_offset(signed, tmp_path):
    data = bytearray(signed.read_bytes())
    off, num, ts, ch, at, n = [e for e in events(bytes(data)) if e[3] == "FCS_TRUTH"][10]
    data[at + n - 1] ^= 0x80
    log = write(tmp_path, bytes(data))
    argv = [sys.executable, "-m", "fcswarm", "analyze", str(log), "--out", str(tmp_path / "a"), "--no-plots",
            "--quiet"]
    envv = {**os.environ, "PYTHONPATH": str(REPO / "tools")}
    r = subprocess.run(argv, capture_output=True, text=True, timeout=300, env=envv)
    assert r.returncode == 1 and str(log) in r.stderr and re.search(r"byte \d+", r.stderr), r.stderr
    r = subprocess.run(argv + ["--allow-unverified"], capture_output=True, text=True, timeout=300, env=envv)
    assert r.returncode == 0 and "log NOT verified" in r.stdout, r.stderr


def test_the_launchers_census_reports_the_forgery(signed, tmp_path):
    from fcswarm import logcheck
    data = bytearray(signed.read_bytes())
    evs = events(bytes(data))
    off, num, ts, ch, at, n = [e for e in evs if e[3] == "FCS_TRUTH"][40]
    data[at + 40] ^= 0x10
    log = write(tmp_path, bytes(data))
    status = {}
    truth, tel, warns = logcheck.log_census(log, status=status)
    assert status["authentication"] == "failed"
    seg = [e for e in evs if e[0] < off and e[3] == "FCS_LOG_TAG"][-1]
    assert any(f"byte {seg[4] + seg[5]}" in w for w in warns), warns
    status = {}
    truth, tel, warns = logcheck.log_census(signed, status=status)
    assert status["authentication"] == "verified" and not warns and len(truth) == STEPS


def test_info_says_whether_the_log_verified(signed, unsigned, tmp_path):
    from fcswarm.logtools import info
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lines, _ = info(signed)
        assert f"authentication: {STEPS + 1} tag records, {STEPS + 1} verified with {TEST_KEY}" in lines
        data = bytearray(signed.read_bytes())
        off, num, ts, ch, at, n = [e for e in events(bytes(data)) if e[3] == "FCS_TEL"][7]
        data[at + 30] ^= 0x04
        lines, _ = info(write(tmp_path, bytes(data)))
        assert any(x.startswith("authentication:") and "NOT verified" in x for x in lines), lines
        lines, _ = info(unsigned)
        assert "authentication: 0 tag records (not authenticated)" in lines
