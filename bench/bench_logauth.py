"""The cost of the log authentication chain (issue 10; sitl/common/run_io.hpp LogChain,
lcmtypes/log_tag_t.lcm) and of verifying it.

    python bench/bench_logauth.py --scenario sitl/scenarios/cubic.toml --work DIR [--seconds 1]

Writer: fcswarm-batch --log-sync (the writer's work in the simulation thread, so that one
callgrind profile holds it) of the scenario cut to --seconds, with its key file; the
inclusive instruction count of EventLogWriter::emit_tag (encoding the tag record, absorbing
the bytes since the previous one, finalising) per tag record, per covered byte, and as a
share of the whole run's instructions. (The bytes a flush absorbs after the last tag of a
chunk are not in emit_tag: at most one step's records per MB of log.) In the normal
(threaded) batch and the plant this work is the writer thread's, beside the simulation.
Verifier: wall time of the census with logauth's check (what `fcswarm analyze` reads first) of
the log of a 10 s run against the census alone, with the load average beside it (a noisy figure).
A benchmark: prints figures, asserts nothing beyond the runs succeeding.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tools"))
sys.path.insert(0, str(REPO / "tests" / "e2e"))


def scenario(base, seconds, path):
    from e2e_support import write_scenario
    return write_scenario(path, seconds, base)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default=str(REPO / "sitl" / "scenarios" / "cubic.toml"))
    ap.add_argument("--work", required=True)
    ap.add_argument("--seconds", type=float, default=1.0)
    a = ap.parse_args()
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    bindir = Path(os.environ.get("FCSWARM_BIN_DIR") or REPO / "build" / "host" / "sitl")
    batch = str(bindir / "fcswarm-batch")
    scn = scenario(a.scenario, a.seconds, work / "short.toml")
    log = work / "cg.lcmlog"
    out = work / "callgrind.out"
    if shutil.which("valgrind") and shutil.which("callgrind_annotate"):
        r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", batch, str(scn),
                            "--log", str(log), "--log-sync"], capture_output=True, text=True, timeout=3600)
        if r.returncode != 0:
            sys.exit(f"fcswarm-batch under callgrind failed ({r.returncode}): {r.stderr[-2000:]}")
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", str(out)], capture_output=True,
                             text=True).stdout
        total = int(re.search(r"([\d,]+)\s+\(100.0%\)\s+PROGRAM TOTALS", ann).group(1).replace(",", ""))
        m = re.search(r"([\d,]+)\s+\([\d.]+%\)\s+\S*EventLogWriter::emit_tag", ann)
        tag = int(m.group(1).replace(",", "")) if m else 0
        data = log.read_bytes()
        n_tags = data.count(b"FCS_LOG_TAG")
        size = len(data)
        print(f"writer (callgrind, {scn.name}: {a.seconds:g} s, fcswarm-batch --log-sync): {n_tags} tag records, "
              f"{size} log bytes ({size / max(n_tags, 1):.0f} per tag)")
        print(f"  emit_tag: {tag / max(n_tags, 1):.0f} instructions per tag record (step), "
              f"{tag / max(size, 1):.1f} per log byte; {100.0 * tag / total:.1f} % of the run's {total} "
              f"instructions ({total / max(n_tags - 1, 1):.0f} per step)")
    else:
        print("writer: valgrind not installed, no instruction counts")

    from fcswarm.lcmlog import census
    from fcswarm.logauth import verifier_for
    long_scn = scenario(a.scenario, 10.0, work / "ten.toml")
    long_log = work / "ten.lcmlog"
    subprocess.run([batch, str(long_scn), "--log", str(long_log)], check=True, capture_output=True, timeout=3600)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        census(long_log)
        t1 = time.perf_counter()
        v = verifier_for(long_log)[0]
        c = census(long_log, verifier=v)
        t2 = time.perf_counter()
    assert v.tags == v.verified > 0 and not c.problems, c.problems
    size = long_log.stat().st_size
    print(f"verifier (10 s run, {size / 1e6:.1f} MB, {v.tags} tags): census {t1 - t0:.2f} s, census with the "
          f"chain checked {t2 - t1:.2f} s (load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
