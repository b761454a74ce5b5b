"""Batch cost against swarm size: N = 12, 100, 1000 UAVs from `fcswarm scenario generate`.

    python bench/bench_scale.py --bin build/host/sitl --out DIR

(Ids up to FC_BUS_MAX_ID = 65535 fit a scenario and the bus layout.) Per N: the wall time of a 60 s batch run with its in-process summary (no log) and the
wall time per UAV-step, then the marginal instructions per UAV-step from callgrind (the
difference between a 1 s and a 0.5 s run over the steps between them, so start-up is
not counted). A benchmark: prints figures, asserts nothing beyond the runs succeeding.
"""

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from fcswarm import generate as G  # noqa: E402

DT = 0.01


def batch(bin_dir, scenario, summary, duration, valgrind=None):
    cmd = [str(Path(bin_dir) / "fcswarm-batch"), str(scenario), "--summary", str(summary), "--log-every", "100",
           "--duration", str(duration), "--progress-every", "0"]
    if valgrind:
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={valgrind}"] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    if r.returncode != 0:
        raise SystemExit(f"bench_scale: {' '.join(cmd)} exited {r.returncode}: {r.stderr[-300:]}")
    if valgrind:
        return int(re.search(r"refs:\s+([\d,]+)", r.stderr).group(1).replace(",", ""))
    return float(re.search(r"wall=([\d.]+)", r.stdout).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--sizes", default="12,100,1000")
    ap.add_argument("--duration", type=float, default=60.0)
    a = ap.parse_args()
    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    rows = []
    for n in (int(x) for x in a.sizes.split(",")):
        path = out / f"g{n}.toml"
        G.write(G.generate(n, duration=a.duration), str(path), n)
        rc, msg = G.check(str(path))
        if rc != 0:
            raise SystemExit(f"bench_scale: {path}: {msg}")
        wall = batch(a.bin, path, out / f"g{n}.json", a.duration)
        s = json.loads((out / f"g{n}.json").read_text())
        steps = round(a.duration / DT)
        instr = None
        if shutil.which("valgrind"):
            i1 = batch(a.bin, path, out / "cg.json", 1.0, valgrind=out / "cg1.out")
            i0 = batch(a.bin, path, out / "cg.json", 0.5, valgrind=out / "cg0.out")
            instr = (i1 - i0) / (n * round(0.5 / DT))
        rows.append((n, wall, wall / (n * steps) * 1e6, instr, s["last_quarter_leader_formation_err_max_m"]))
    print(f"bench-scale: batch runs of {a.duration:g} s, generated swarms, summary only (no log)")
    for n, wall, us, instr, err in rows:
        it = f"{instr:,.0f} instructions per UAV-step (callgrind, marginal)" if instr is not None else ""
        print(f"bench-scale:   N = {n:5d}: wall {wall:7.2f} s, {us:6.2f} us per UAV-step, {it}; "
              f"leaders' error over the last quarter {err:.2f} m")


if __name__ == "__main__":
    main()
