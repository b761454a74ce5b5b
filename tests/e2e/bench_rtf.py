"""Real-time factor of one scenario (default: the 12-UAV, 200 s cubic run) in the
multi-process SITL (`fcswarm run`) and in batch mode (`fcswarm batch`).

    python tests/e2e/bench_rtf.py sitl/scenarios/cubic.toml --out build/host/bench/rtf

Prints, per mode: the simulated time, the wall time of the simulation as the plant (batch)
reports it in its `done ... wall=` line, their ratio (the real-time factor), and the wall time
of the whole command (start-up and shutdown included). A benchmark: prints figures, asserts
nothing beyond the runs succeeding.
"""

import argparse
import os
import re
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--modes", default="run,batch")
    a = ap.parse_args()
    rows = []
    for mode in a.modes.split(","):
        out = Path(a.out) / mode
        t0 = time.monotonic()
        r = subprocess.run([sys.executable, "-m", "fcswarm", mode, a.scenario, "--out", str(out),
                            "--force", "--quiet"], stdin=subprocess.DEVNULL)
        total = time.monotonic() - t0
        if r.returncode != 0:
            print(f"bench-rtf: fcswarm {mode} failed with exit code {r.returncode}", file=sys.stderr)
            return 1
        d = done_line(out / "logs" / ("plant.log" if mode == "run" else "batch.log"))
        t, wall = float(d.get("t", "nan")), float(d.get("wall", "nan"))
        rows.append((mode, d.get("steps", "?"), t, wall, t / wall, total))
    name = Path(a.scenario).name
    print(f"bench-rtf: {name} on {os.cpu_count()} CPUs")
    print(f"  {'mode':<16}{'steps':>8}{'sim t (s)':>11}{'wall (s)':>10}{'RTF':>8}{'command (s)':>13}")
    for mode, steps, t, wall, rtf, total in rows:
        label = "multi-process" if mode == "run" else "batch"
        print(f"  {label:<16}{steps:>8}{t:>11.1f}{wall:>10.2f}{rtf:>8.2f}{total:>13.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
