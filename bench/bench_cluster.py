"""Monte Carlo throughput on a Dask cluster of real processes on this machine, with 1 and
2 workers, beside the local campaign (threads, --jobs 2).

    python bench/bench_cluster.py --runs 40 --duration 200 --out DIR

Prints the wall time and runs per second of each. A benchmark: figures only.
"""

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tools"))
from fcswarm import montecarlo as MC  # noqa: E402
from fcswarm.cluster import ProcessCluster  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--duration", type=float, default=200.0)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    scn = str(REPO / "sitl" / "scenarios" / "cubic.toml")
    rows = []
    t0 = time.monotonic()
    MC.run_campaign(scn, str(out / "local"), runs=a.runs, jobs=2, duration=a.duration)
    rows.append(("local, 2 threads", time.monotonic() - t0))
    for n in (1, 2):
        with ProcessCluster(str(out), n, env={"PYTHONPATH": str(REPO / "tools")}) as c:
            t0 = time.monotonic()
            MC.run_campaign(scn, str(out / f"dask{n}"), runs=a.runs, duration=a.duration, scheduler=c.address)
            rows.append((f"Dask, {n} worker{'s' if n > 1 else ''}", time.monotonic() - t0))
    print(f"bench-cluster: {a.runs} Monte Carlo runs of cubic ({a.duration:g} s each), {os.cpu_count()} cores")
    for label, wall in rows:
        print(f"bench-cluster:   {label:18s} {wall:7.1f} s wall, {a.runs / wall:5.2f} runs/s")


if __name__ == "__main__":
    main()
