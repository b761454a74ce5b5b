"""Batch-mode speed: the 12-UAV 200 s cubic run with its full log.

    python bench/bench_batch.py --bin build/host/sitl --scenario sitl/scenarios/cubic.toml --out DIR

Prints (a benchmark: figures, no assertions beyond the runs succeeding):
- the wall and CPU time of the simulation (the batch's own `done ... wall=` line and the
  process's user + system time; best wall of --repeat runs, the machine is shared: the
  load average is printed beside them) and the real-time factor, with the step split over
  2 threads (--threads 2) and not, and with the log written from the simulation thread
  (--log-sync); every log must be byte-identical;
- instructions per UAV-step from callgrind over a --callgrind-s run (counts, not
  seconds: repeatable on a busy machine), split by part by inclusive cost (bench/cgprof.py).
"""

import argparse
import hashlib
import os
import re
import resource
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cgprof  # noqa: E402


def done_fields(text):
    m = None
    for m in re.finditer(r"^done (.*)$", text, re.M):
        pass
    if not m:
        raise SystemExit("bench_batch: no done line in the batch output")
    return dict(kv.split("=", 1) for kv in m.group(1).split() if "=" in kv)


def run_batch(batch, scenario, log, extra):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run([batch, scenario, "--log", str(log), "--progress-every", "0", *extra],
                       capture_output=True, text=True, timeout=600)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"bench_batch: {batch} exited {r.returncode}: {r.stderr.strip()}")
    f = done_fields(r.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return float(f["wall"]), float(f["t"]), cpu


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load():
    return "load {:.1f}".format(os.getloadavg()[0])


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
    configs = (("2 threads + writer", ["--threads", "2"]), ("1 thread + writer", ["--threads", "1"]),
               ("1 thread, --log-sync", ["--threads", "1", "--log-sync"]))
    for label, extra in configs:
        log = out / f"{re.sub(r'[^a-z0-9]+', '_', label)}.lcmlog"
        best = None
        for _ in range(a.repeat):
            wall, t, cpu = run_batch(batch, a.scenario, log, extra)
            if best is None or wall < best[0]:
                best = (wall, t, cpu, load())
        rows[label] = best + (log,)
    if len({sha(row[-1]) for row in rows.values()}) != 1:
        raise SystemExit("bench_batch: the logs differ")
    size = next(iter(rows.values()))[-1].stat().st_size
    print(f"bench-batch: {a.scenario}, full log ({size / 1e6:.1f} MB, byte-identical in every configuration)")
    for label, (wall, t, cpu, ld, _) in rows.items():
        print(f"bench-batch:   {label:22s} wall {wall:.3f} s (best of {a.repeat}, {ld})  real-time factor "
              f"{t / wall:.0f}x  CPU {cpu:.2f} s")
    w2, w1 = rows["2 threads + writer"][0], rows["1 thread + writer"][0]
    print(f"bench-batch:   the second thread of the step: {w1 / w2:.2f}x the speed of one "
          f"(target real-time factor 600x)")

    if shutil.which("valgrind"):
        cmd = [batch, a.scenario, "--log", out / "cg.lcmlog", "--duration", f"{a.callgrind_s:g}",
               "--progress-every", "0"]
        total, incl = cgprof.profile(cmd, out / "callgrind.out")
        uav_steps = a.uavs * round(a.callgrind_s / 0.01)
        parts = cgprof.step_parts(incl)
        split = ", ".join(f"{k.split(' (')[0]} {v / uav_steps:,.0f}" for k, v in parts.items())
        rest = total - sum(parts.values())
        print(f"bench-batch: callgrind over {a.callgrind_s:g} s, 1 thread: {total / uav_steps:,.0f} instructions per "
              f"UAV-step, start-up included ({split}, other {rest / uav_steps:,.0f})")
        # the thread split in instructions (wall time cannot show it on a loaded machine):
        # each thread's count over the same run with --threads 2
        th = cgprof.thread_totals(cmd + ["--threads", "2"], out / "threads.out")
        names = ["main (part 0: its UAVs' controllers and plant states, the log copies)", "log writer",
                 "step part 1 (its UAVs)"] + [f"thread {j}" for j in range(3, len(th))]
        per = ", ".join(f"{nm} {t / uav_steps:,.0f}" for nm, t in zip(names, th))
        crit = max(th[0], th[2]) if len(th) >= 3 else max(th)
        one = total - (th[1] if len(th) >= 2 else 0)  # the simulation thread's share without the split
        print(f"bench-batch: callgrind --threads 2, instructions per UAV-step by thread: {per}; on two idle cores "
              f"the step's critical path is the longer of main and part 1: {crit / uav_steps:,.0f} against "
              f"{one / uav_steps:,.0f} on one thread ({one / crit:.2f}x)")
        # the floor: every instruction of the run (all threads) on two cores at the rate
        # this machine ran the 1-thread run (its callgrind count scaled to the run over
        # its user + system time)
        _, t1, cpu1 = rows["1 thread + writer"][:3]
        full_steps = a.uavs * round(t1 / 0.01)
        rate = sum(th) / uav_steps * full_steps / cpu1
        floor = t1 / (sum(th) / uav_steps * full_steps / (2 * rate))
        print(f"bench-batch: floor on 2 idle cores: {sum(th) / uav_steps:,.0f} instructions per UAV-step in all "
              f"threads at {rate / 1e9:.2f} G instructions per CPU-second = {floor:.0f}x real time (target 600x "
              f"needs <= {2 * rate * t1 / 600 / full_steps:,.0f})")
    else:
        print("bench-batch: valgrind not found, no instruction counts", file=sys.stderr)


if __name__ == "__main__":
    main()
