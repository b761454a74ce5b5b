"""Batch-mode speed: the 12-UAV 200 s cubic run with its full log.

    python bench/bench_batch.py --bin build/host/sitl --scenario sitl/scenarios/cubic.toml --out DIR

Prints (a benchmark: figures, no assertions beyond the runs succeeding):
- the wall time of the simulation (the batch's own `done ... wall=` line; best of
  --repeat runs, the machine is shared) and the real-time factor, with the log written
  by the writer thread (default) and from the simulation thread (--log-sync), and the
  log's size; both logs must be byte-identical;
- instructions per UAV-step from callgrind over a --callgrind-s run (counts, not
  seconds: repeatable on a busy machine), split into plant, firmware and log encoding
  and writing by inclusive cost.
"""

import argparse
import hashlib
import re
import shutil
import subprocess
import sys
from pathlib import Path


def done_fields(text):
    m = None
    for m in re.finditer(r"^done (.*)$", text, re.M):
        pass
    if not m:
        raise SystemExit("bench_batch: no done line in the batch output")
    return dict(kv.split("=", 1) for kv in m.group(1).split() if "=" in kv)


def run_batch(batch, scenario, log, extra):
    r = subprocess.run([batch, scenario, "--log", str(log), "--progress-every", "0", *extra],
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise SystemExit(f"bench_batch: {batch} exited {r.returncode}: {r.stderr.strip()}")
    f = done_fields(r.stdout)
    return float(f["wall"]), float(f["t"])


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# Inclusive callgrind cost per part: functions whose name starts with one of these
# (chosen so that no two nest: Plant::sensors runs inside SwarmStep::sensors).
PARTS = {
    "plant": ["fcswarm::Plant::step(", "fcswarm::SwarmStep::sensors(", "fcswarm::SwarmStep::truth(",
              "fcswarm::SwarmStep::target("],
    "firmware": ["fc_node_compute"],
    "log": [re.compile(r"fcswarm_\w+_t_encode$"), "fcswarm::EventLogWriter::frame(",
            "fcswarm::EventLogWriter::drain("],
}


def matches(name, key):
    return key.match(name) is not None if hasattr(key, "match") else name.startswith(key)


def callgrind(batch, scenario, out, seconds, n_uavs):
    cg = out / "callgrind.out"
    r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", batch, scenario,
                        "--log", str(out / "cg.lcmlog"), "--duration", str(seconds), "--progress-every", "0"],
                       capture_output=True, text=True, timeout=1800)
    if r.returncode != 0:
        raise SystemExit(f"bench_batch: callgrind run failed: {r.stderr[-400:]}")
    total = int(re.search(r"refs:\s+([\d,]+)", r.stderr).group(1).replace(",", ""))
    ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(cg)],
                         capture_output=True, text=True, timeout=300).stdout
    incl = {}
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+\S*?:(.*?)(?: \[.*\])?$", line)
        if m:
            incl[m.group(2)] = max(incl.get(m.group(2), 0), int(m.group(1).replace(",", "")))
    parts = {}
    for part, keys in PARTS.items():
        parts[part] = sum(v for name, v in incl.items() if any(matches(name, k) for k in keys))
    uav_steps = n_uavs * round(seconds / 0.01)
    return total, parts, uav_steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--scenario", default="sitl/scenarios/cubic.toml")
    ap.add_argument("--out", required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--callgrind-s", type=float, default=20.0)
    ap.add_argument("--uavs", type=int, default=12)
    a = ap.parse_args()
    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    batch = str(Path(a.bin) / "fcswarm-batch")

    rows = {}
    for label, extra in (("writer thread", []), ("--log-sync", ["--log-sync"])):
        log = out / f"{label.strip('-').replace(' ', '_')}.lcmlog"
        walls = []
        for _ in range(a.repeat):
            wall, t = run_batch(batch, a.scenario, log, extra)
            walls.append(wall)
        rows[label] = (min(walls), t, log)
    hashes = {sha(log) for _, _, log in rows.values()}
    if len(hashes) != 1:
        raise SystemExit("bench_batch: the two logs differ")
    size = rows["writer thread"][2].stat().st_size
    print(f"bench-batch: {a.scenario}, full log ({size / 1e6:.1f} MB, identical with and without the writer thread)")
    for label, (wall, t, _) in rows.items():
        print(f"bench-batch:   log by {label:14s} wall {wall:.3f} s (best of {a.repeat})  real-time factor {t / wall:.0f}x")
    sync_wall, thr_wall = rows["--log-sync"][0], rows["writer thread"][0]
    print(f"bench-batch:   the writer thread saves {100 * (1 - thr_wall / sync_wall):.0f} % of the wall time")

    if shutil.which("valgrind"):
        total, parts, uav_steps = callgrind(batch, a.scenario, out, a.callgrind_s, a.uavs)
        split = ", ".join(f"{k} {v / uav_steps:,.0f}" for k, v in parts.items())
        rest = total - sum(parts.values())
        print(f"bench-batch: callgrind over {a.callgrind_s:g} s: {total / uav_steps:,.0f} instructions per UAV-step "
              f"({split}, other {rest / uav_steps:,.0f})")
    else:
        print("bench-batch: valgrind not found, no instruction counts", file=sys.stderr)


if __name__ == "__main__":
    main()
