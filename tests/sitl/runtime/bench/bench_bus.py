"""make bench-bus: datagrams received per step by each process class of a multi-process
run (plant, node, logger), with the per-class layout of sitl/common/PROTOCOL.md versus
one shared group (--single-group), and the wall time per step.

Counting: `buscount` joins every group of the run with its own sockets and counts the
datagrams sent to each: exactly what any one process joined to that group receives
(the kernel hands each joined socket a copy). A process class's figure is the sum over
the groups its processes join (from `fcswarm-plant --print-layout`): plant and logger
the control group, node i its inbound group and the neighbour groups of the UAVs in its
list; with one shared group every process receives everything. Counts include the
start-up (hellos, configs) and end, spread over the steps.
"""

import argparse
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time


def run_mode(args, single):
    port = 1024 * random.randint(20, 62)
    group = f"239.255.77.{random.randint(1, 250)}"
    url = f"udpm://{group}:{port}?ttl=0"
    extra = ["--single-group"] if single else []
    layout = json.loads(subprocess.run(
        [f"{args.bin}/fcswarm-plant", args.scenario, "--bus", url, "--print-layout"] + extra,
        check=True, capture_output=True, text=True).stdout)
    groups = layout["groups"]
    for g in groups:  # (GROUP:PORT): the class is the port, the UAV the address (fc_bus.h)
        g["key"] = g["url"][len("udpm://"):].split("?", 1)[0]
    ports = sorted({g["key"] for g in groups}, key=lambda k: (k != f"{group}:{port}", k))
    tmp = tempfile.mkdtemp(prefix="fcswarm-bench-bus-")
    counter = subprocess.Popen([args.buscount] + ports,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert counter.stderr.readline().strip() == "ready", "buscount did not start"
    logger = subprocess.Popen([args.logger, "-q", "-f", "-l", url, os.path.join(tmp, "run.lcmlog")],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.3)
    ids = [g["id"] for g in groups if g["class"] == "inbound"]
    nodes = [subprocess.Popen([f"{args.bin}/fcswarm-node", "--id", str(i), "--bus", url] + extra,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for i in ids]
    plant = subprocess.run([f"{args.bin}/fcswarm-plant", args.scenario, "--bus", url,
                            "--duration", str(args.duration), "--progress-every", "0"] + extra,
                           capture_output=True, text=True)
    for n in nodes:
        n.wait(timeout=30)
    time.sleep(0.3)
    logger.send_signal(signal.SIGINT)
    logger.wait(timeout=10)
    counter.send_signal(signal.SIGINT)
    out, _ = counter.communicate(timeout=10)
    if plant.returncode != 0:
        sys.exit(f"bench-bus: plant exit {plant.returncode}: {plant.stderr.strip()}")
    m = re.search(r"done status=(\S+) steps=(\d+) t=\S+ wall=([\d.]+)", plant.stdout)
    steps, wall = int(m.group(2)), float(m.group(3))
    count = {}
    for line in out.split("\n"):
        if line.strip():
            p, c, _b = line.split()
            count[p] = int(c)
    # what each process receives: the sum over the groups it joins
    joined = {}
    for g in groups:
        for who in g["joined_by"]:
            joined.setdefault(who, set()).add(g["key"])
    per = {who: sum(count[p] for p in ps) / steps for who, ps in joined.items()}
    nodes_per = [per.get(f"node{i}", count[ports[0]] / steps) for i in ids]
    if single:  # every process is on the one group
        shared = count[ports[0]] / steps
        plant_v = logger_v = shared
        nodes_per = [shared] * len(ids)
    else:
        plant_v, logger_v = per["plant"], per["logger"]
    total = plant_v + logger_v + sum(nodes_per)
    return {"steps": steps, "wall_s": wall, "plant": plant_v, "logger": logger_v, "nodes": nodes_per,
            "total": total, "n": len(ids), "groups": len(ports)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--buscount", required=True)
    ap.add_argument("--logger", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--duration", type=float, default=5.0)
    args = ap.parse_args()
    rows = [("per-class groups", run_mode(args, False)), ("one shared group", run_mode(args, True))]
    r0 = rows[0][1]
    print(f"bench-bus: {os.path.basename(args.scenario)}, {r0['n']} UAVs, {r0['steps']} steps "
          f"({args.duration:g} s simulated); datagrams received per step by each process")
    print(f"{'layout':18} {'groups':>6} {'plant':>7} {'node min/mean/max':>21} {'logger':>7} "
          f"{'all procs':>9} {'wall/step':>10}")
    for name, r in rows:
        nd = r["nodes"]
        print(f"{name:18} {r['groups']:6d} {r['plant']:7.1f} "
              f"{min(nd):7.2f}/{sum(nd) / len(nd):5.2f}/{max(nd):6.2f} {r['logger']:7.1f} "
              f"{r['total']:9.1f} {1e3 * r['wall_s'] / r['steps']:8.3f} ms")


if __name__ == "__main__":
    main()
