"""`make bench-analyze`: wall time and peak memory (RSS) of `fcswarm analyze` on the 200 s
cubic log (the demo's), made once with the batch binary. A benchmark: it prints, it never
asserts."""

import argparse
import os
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--work", required=True, help="directory of the log and the analyses")
    a = ap.parse_args()
    log = os.path.join(a.work, "log", "run.lcmlog")
    fc = [sys.executable, "-m", "fcswarm"]
    if not os.path.exists(log):
        r = subprocess.run(fc + ["batch", a.scenario, "--out", os.path.dirname(log), "--force",
                                 "--quiet"], stdin=subprocess.DEVNULL)
        if r.returncode != 0:
            print(f"bench-analyze: fcswarm batch {a.scenario} failed ({r.returncode})", file=sys.stderr)
            return 1
    size = os.path.getsize(log) / 1e6
    for label, extra in (("metrics only (--no-plots)", ["--no-plots"]), ("metrics and figures", [])):
        out = os.path.join(a.work, "analysis-" + ("metrics" if extra else "plots"))
        wall, peak_kb, rc = measured(fc + ["analyze", log, "--out", out, "--quiet"] + extra)
        if rc != 0:
            print(f"bench-analyze: fcswarm analyze failed ({rc})", file=sys.stderr)
            return 1
        print(f"bench analyze: {os.path.basename(a.scenario)} 200 s log ({size:.0f} MB), {label}: "
              f"{wall:.1f} s wall, peak RSS {peak_kb / 1024:.0f} MB")
    return 0


def measured(argv):
    """(wall s, peak RSS kB, exit code) of argv, run by a fresh Python process of its own,
    so that the peak (RUSAGE_CHILDREN) is argv's alone."""
    probe = ("import resource, subprocess, sys, time; t = time.monotonic(); "
             "rc = subprocess.run(sys.argv[1:], stdin=subprocess.DEVNULL, "
             "stdout=subprocess.DEVNULL).returncode; "
             "print(time.monotonic() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, rc)")
    r = subprocess.run([sys.executable, "-c", probe] + argv, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    wall, peak, rc = r.stdout.split()
    return float(wall), int(peak), int(rc)


if __name__ == "__main__":
    sys.exit(main())
