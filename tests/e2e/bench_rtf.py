"""Real-time factor of the multi-process SITL (`fcswarm run`) and of the batch
(`fcswarm batch`): the 12-UAV 200 s cubic run, then generated swarms of other sizes.

    python tests/e2e/bench_rtf.py sitl/scenarios/cubic.toml --out build/host/bench/rtf \
        [--modes run,batch] [--uavs 24,48,100] [--uavs-duration 20]

Prints, per run: the simulated time, the wall time of the simulation as the plant (batch)
reports it in its `done ... wall=` line, their ratio (the real-time factor, RTF), the wall
time of the whole command (start-up and shutdown included), and the CPU time (user +
system) of all its processes per simulated step. --uavs: swarms of these sizes from
`fcswarm scenario generate N` (the canonical pattern), --uavs-duration s each, run
multi-process (one process per UAV, lockstep, the plant writing the log). A benchmark:
prints figures, asserts nothing beyond the runs succeeding. The machine's load average is
printed beside them: the RTF of a lockstep on 2 cores is the wall clock, which other
work on the machine stretches.
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path


def done_line(log):
    m = None
    for m in re.finditer(r"^done (.*)$", Path(log).read_text(errors="replace"), re.M):
        pass
    if not m:
        return {}
    return dict(kv.split("=", 1) for kv in m.group(1).split() if "=" in kv)


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_one(mode, scenario, out):
    t0, c0 = time.monotonic(), children_cpu()
    r = subprocess.run([sys.executable, "-m", "fcswarm", mode, str(scenario), "--out", str(out),
                        "--force", "--quiet"], stdin=subprocess.DEVNULL)
    total, cpu = time.monotonic() - t0, children_cpu() - c0
    if r.returncode != 0:
        raise SystemExit(f"bench-rtf: fcswarm {mode} {scenario} failed with exit code {r.returncode}")
    d = done_line(out / "logs" / ("plant.log" if mode == "run" else "batch.log"))
    t, wall = float(d.get("t", "nan")), float(d.get("wall", "nan"))
    steps = int(d.get("steps", "0"))
    return steps, t, wall, total, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--modes", default="run,batch")
    ap.add_argument("--uavs", default="", help="comma-separated sizes of generated swarms (multi-process)")
    ap.add_argument("--uavs-duration", type=float, default=20.0)
    a = ap.parse_args()
    out_root = Path(a.out)
    rows = []
    name = Path(a.scenario).name
    for mode in a.modes.split(","):
        label = ("multi-process" if mode == "run" else "batch") + f" {name}"
        rows.append((label, os.getloadavg()[0]) + run_one(mode, a.scenario, out_root / mode))
    for n in (int(x) for x in a.uavs.split(",") if x.strip()):
        sc = out_root / f"g{n}.toml"
        r = subprocess.run([sys.executable, "-m", "fcswarm", "scenario", "generate", str(n), "--out", str(sc),
                            "--duration", f"{a.uavs_duration:g}"], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"bench-rtf: generate {n}: {r.stderr.strip()}")
        rows.append((f"multi-process N={n}", os.getloadavg()[0]) + run_one("run", sc, out_root / f"run{n}"))
    print(f"bench-rtf: on {os.cpu_count()} CPUs, 100 Hz lockstep")
    print(f"  {'run':<28}{'load':>6}{'steps':>8}{'sim t (s)':>11}{'wall (s)':>10}{'RTF':>8}"
          f"{'command (s)':>13}{'CPU/step (us)':>15}")
    for label, load, steps, t, wall, total, cpu in rows:
        per = cpu / steps * 1e6 if steps else float("nan")
        print(f"  {label:<28}{load:>6.1f}{steps:>8}{t:>11.1f}{wall:>10.2f}{t / wall:>8.2f}{total:>13.2f}{per:>15.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
