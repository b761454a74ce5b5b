"""The Monte Carlo campaign's cost and its floor (issue 11: 500 runs x 200 s of cubic).

    python bench/bench_montecarlo.py --bin build/host/sitl --out DIR [--runs R]

Prints (a benchmark: figures, no assertions beyond the runs succeeding):
- per UAV-step, the marginal instructions of a summary-only batch run (callgrind, the
  difference between a 20 s and a 10 s run, so start-up is not counted), split by part
  (controller, signing, verification, network model, plant, summary, ...), and the
  start-up of one run (scenario parse, key derivation, set-up) in instructions;
- this machine's instructions per CPU-second: the callgrind count of a 200 s run over
  the user + system CPU time of the same run natively (CPU time, not wall, so the load
  of the other engineers changes it little; the load average is printed beside it);
- the Python side of a run (draw, scenario and params files, summary parsing and the
  npz of UAV 1's series) in CPU milliseconds;
- the floors of a 500-run campaign on 2 cores: the firmware's instructions alone, the
  whole batch, and batch + Python, each / (2 x instructions per second);
- with --runs R > 0, the wall time of an R-run campaign (fcswarm montecarlo) and the
  500-run wall it extrapolates to at the same load.
"""

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import cgprof  # noqa: E402

DT, UAVS, RUNS, CORES, SECONDS = 0.01, 12, 500, 2, 200.0


def load():
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def batch_cmd(batch, scenario, out, seconds):
    return [batch, scenario, "--summary", out / "s.json", "--series", out / "s.csv", "--log-every", "10",
            "--duration", f"{seconds:g}", "--progress-every", "0"]


def native_cpu(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, timeout=3600)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"bench_montecarlo: {cmd[0]} exited {r.returncode}: {r.stderr[-300:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def python_per_run(scenario, n=20):
    """CPU seconds per run of what the campaign's Python does around a batch run."""
    from fcswarm import campaign as C
    from fcswarm import montecarlo as MC
    from fcswarm.cluster import summary_chunk_task
    base = C.load_doc(scenario)
    C.set_duration(base, 2.0)  # the batch's share is measured apart; this output has the same shape per sample
    with tempfile.TemporaryDirectory() as d:
        texts, t_prep = [], 0.0
        for i, seed in enumerate(C.run_seeds(99, n)):
            t0 = time.process_time()
            doc, drawn = C.draw_montecarlo(base, seed)
            path = os.path.join(d, f"{i:04d}", "scenario.toml")
            C.write_scenario(doc, path, header=["bench"])
            C.write_json(os.path.join(d, f"{i:04d}", "params.json"), drawn)
            with open(path, encoding="utf-8") as f:
                texts.append(f.read())
            t_prep += time.process_time() - t0
        t0 = time.process_time()
        outs = summary_chunk_task(texts, 10)  # its own CPU: writing the list, parsing the results
        t_task = time.process_time() - t0
        t0 = time.process_time()
        for i, out in enumerate(outs):
            res = {"run": i}
            res.update(MC._record(out, os.path.join(d, f"{i:04d}")))
            C.write_json(os.path.join(d, f"{i:04d}", "summary.json"), MC._finite(res))
        t_fin = time.process_time() - t0
    return t_prep / n, t_task / n, t_fin / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--scenario", default="sitl/scenarios/cubic.toml")
    ap.add_argument("--out", required=True)
    ap.add_argument("--runs", type=int, default=0, help="also time a campaign of this many runs")
    a = ap.parse_args()
    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    batch = str(Path(a.bin) / "fcswarm-batch")
    if not shutil.which("valgrind"):
        raise SystemExit("bench_montecarlo: valgrind not found (the floors are instruction counts)")

    t10, i10 = cgprof.profile(batch_cmd(batch, a.scenario, out, 10), out / "cg10.out")
    t20, i20 = cgprof.profile(batch_cmd(batch, a.scenario, out, 20), out / "cg20.out")
    us = UAVS * round(10 / DT)
    marginal = (t20 - t10) / us
    startup = t10 - marginal * us
    p10, p20 = cgprof.step_parts(i10), cgprof.step_parts(i20)
    per = {k: (p20[k] - p10[k]) / us for k in p10}
    print(f"bench-montecarlo: summary-only batch run of {a.scenario} (--log-every 10), callgrind, marginal")
    for k, v in per.items():
        print(f"bench-montecarlo:   {k:58s} {v:9,.0f} instructions per UAV-step")
    other = marginal - sum(per.values())
    print(f"bench-montecarlo:   {'other (step loop, hand-over, sampling)':58s} {other:9,.0f}")
    print(f"bench-montecarlo:   {'total':58s} {marginal:9,.0f} instructions per UAV-step")
    print(f"bench-montecarlo:   start-up of one run (parse, keys, set-up, summary file): {startup / 1e6:,.1f} M instructions")

    steps = UAVS * round(SECONDS / DT)
    run_instr = marginal * steps + startup
    cpu = native_cpu(batch_cmd(batch, a.scenario, out, SECONDS))
    ips = run_instr / cpu
    print(f"bench-montecarlo: one {SECONDS:g} s run: {run_instr / 1e9:.2f} G instructions in {cpu:.2f} s of CPU "
          f"-> {ips / 1e9:.2f} G instructions per CPU-second ({load()})")

    prep, task, fin = python_per_run(a.scenario)
    py = prep + task + fin
    print(f"bench-montecarlo: Python per run: {1e3 * prep:.1f} ms draw + files, {1e3 * task:.1f} ms "
          f"list + results of --runs-from, {1e3 * fin:.1f} ms summary + npz (CPU)")

    fw = sum(per[k] for k in cgprof.FIRMWARE)
    floor_fw = fw * steps * RUNS / (CORES * ips)
    floor_batch = run_instr * RUNS / (CORES * ips)
    floor_all = (run_instr / ips + py) * RUNS / CORES
    print(f"bench-montecarlo: floors of {RUNS} runs x {SECONDS:g} s on {CORES} cores at {ips / 1e9:.2f} G instr/CPU-s:")
    print(f"bench-montecarlo:   firmware alone ({fw:,.0f} instr per UAV-step, of it controller "
          f"{per[cgprof.FIRMWARE[0]]:,.0f}): {floor_fw:.0f} s")
    print(f"bench-montecarlo:   the whole batch ({marginal:,.0f} per UAV-step + start-up): {floor_batch:.0f} s")
    print(f"bench-montecarlo:   batch + Python: {floor_all:.0f} s   (target 60 s)")

    if a.runs > 0:
        env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "tools"))
        l0 = os.getloadavg()[0]
        t0 = time.monotonic()
        r = subprocess.run([sys.executable, "-m", "fcswarm", "montecarlo", "--scenario", a.scenario, "--runs",
                            str(a.runs), "--out", str(out / "mc")], capture_output=True, text=True, env=env)
        wall = time.monotonic() - t0
        if r.returncode != 0:
            raise SystemExit(f"bench_montecarlo: montecarlo exited {r.returncode}: {r.stderr[-400:]}")
        print(f"bench-montecarlo: {a.runs} runs: {wall:.1f} s wall ({load()}, {l0:.1f} at the start) "
              f"-> {wall * RUNS / a.runs:.0f} s for {RUNS} at this load")


if __name__ == "__main__":
    main()
