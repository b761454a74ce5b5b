#!/usr/bin/env python3
"""Instructions per fc_controller_step, per role, on the emulated Cortex-M4 (and M7) and on
the host; and an estimate of the M4 CPU share at 100 Hz and 168 MHz.

Target: the images' logs (QEMU -icount shift=0: one guest instruction per ns of virtual
time, SysTick at 25 MHz, so 40 instructions per tick; each step of the replay timed, in the
step-by-step pass over the recorded windows). Host: valgrind --tool=callgrind on the host
replay, collecting only inside fc_controller_step (libm included) and dumping after every
call, so every step has its own count (x86-64 instructions, glibc libm).

These are instruction counts, not cycles.

usage: bench_report.py --target-log LOG [--m7-log LOG] --host-replay BIN
                       --vector IN REF --work DIR
"""
import argparse
import glob
import os
import re
import shutil
import statistics
import subprocess
import sys

ROLES = ["leader_target", "leader", "follower"]
ROLE_TEXT = {"leader_target": "leader with target access", "leader": "leader",
             "follower": "follower"}
F_CPU = 168e6
RATE = 100.0
CPI = (1.0, 1.5, 2.0)  # best / typical / pessimistic cycles per instruction (see below)


def target_counts(path):
    counts = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"fcvec: insns role=(\S+) steps=(\d+) median=(\d+) worst=(\d+) min=(\d+)", line)
            if m:
                counts[m.group(1)] = dict(steps=int(m.group(2)), median=int(m.group(3)),
                                          worst=int(m.group(4)), min=int(m.group(5)))
    if not counts:
        sys.exit(f"bench-firmware-arm: no instruction counts in {path}")
    return counts


def host_counts(replay, vin, vref, work):
    if shutil.which("valgrind") is None:
        print("bench-firmware-arm: valgrind not found: no host figures", file=sys.stderr)
        return None, []
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, FCV_STEP_ONLY="1")
    run = subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={work}/cg.out",
         "--toggle-collect=fc_controller_step", "--dump-after=fc_controller_step",
         "--dump-instr=no", "--compress-strings=no", replay, vin, vref],
        env=env, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit("bench-firmware-arm: host replay under callgrind failed:\n" + run.stdout + run.stderr)
    m = re.search(r"UAVs \(([^)]*)\)", run.stdout)
    order = [part.split()[1] for part in m.group(1).split(", ")]
    per_step = []
    files = glob.glob(f"{work}/cg.out.*")
    files.sort(key=lambda p: int(p.rsplit(".", 1)[1]))
    for path in files:
        with open(path) as f:
            for line in f:
                if line.startswith("totals:"):
                    per_step.append(int(line.split()[1]))
                    break
    shutil.rmtree(work, ignore_errors=True)
    counts = {}
    for r, role in enumerate(order):
        xs = sorted(per_step[r::len(order)])
        if xs:
            counts[role] = dict(steps=len(xs), median=int(statistics.median_low(xs)), worst=xs[-1],
                                min=xs[0])
    return counts, order


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--target-log", required=True)
    ap.add_argument("--m7-log")
    ap.add_argument("--host-replay", required=True)
    ap.add_argument("--vector", nargs=2, required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    m4 = target_counts(args.target_log)
    m7 = target_counts(args.m7_log) if args.m7_log else None
    host, _ = host_counts(args.host_replay, args.vector[0], args.vector[1], args.work)

    print("bench-firmware-arm: instructions per fc_controller_step (instruction counts, NOT cycles), "
          "over the recorded canonical-cubic windows (start-up, both fault onsets), libm included")
    head = f"{'role':<27} {'Cortex-M4 median/worst':>23}"
    if m7:
        head += f" {'Cortex-M7 median/worst':>23}"
    if host:
        head += f" {'host x86-64 median/worst':>25}"
    print("bench-firmware-arm: " + head)
    for role in ROLES:
        if role not in m4:
            continue
        row = f"{ROLE_TEXT[role]:<27} {m4[role]['median']:>11} / {m4[role]['worst']:<9}"
        if m7:
            row += f" {m7[role]['median']:>11} / {m7[role]['worst']:<9}"
        if host and role in host:
            row += f" {host[role]['median']:>12} / {host[role]['worst']:<10}"
        print("bench-firmware-arm: " + row)
    print(f"bench-firmware-arm: M4/M7: QEMU mps2 -icount shift=0, SysTick ticks x 40 (+-40 "
          f"instructions), {m4[ROLES[0]]['steps']} steps per role; M7: the FPv5-D16 build with "
          f"newlib's v7e-m+dp libm. Host: callgrind Ir inside fc_controller_step, glibc libm.")
    worst = max(v["worst"] for v in m4.values())
    budget = F_CPU / RATE
    shares = [worst * c / budget * 100.0 for c in CPI]
    print(f"bench-firmware-arm: M4 CPU share at {RATE:.0f} Hz, {F_CPU / 1e6:.0f} MHz, one controller "
          f"per MCU, worst step {worst} instructions: {shares[1]:.2f} % "
          f"(range {shares[0]:.2f}-{shares[2]:.2f} % for {CPI[0]:.1f}-{CPI[2]:.1f} cycles per "
          f"instruction)")
    print("bench-firmware-arm: assumptions: cycles = instructions x CPI; CPI 1.0 = every "
          "instruction single-cycle (code and data in zero-wait-state RAM/CCM); 1.5 typical for "
          "FPU-heavy Thumb-2 from flash behind an STM32F4-class ART accelerator (loads/stores 2 "
          "cycles, taken branches 2-4, VDIV/VSQRT 14); 2.0 pessimistic (cache misses, 5 flash wait "
          "states). Interrupt load, the caller's I/O and the neighbour bus are not included.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
