#!/usr/bin/env python3
"""The size gate: text/data/bss of libfcswarm.a (arm-none-eabi-size, all objects) and
sizeof(fc_controller) at FC_MAX_NEIGHBOURS (from tests/target/sizeof_probe.c, read back with
nm -S), per core, each under its budget in tests/target/budgets.txt. Also prints, for
information, what the module and the newlib libm functions it calls occupy once linked
(input sections kept by --gc-sections in the test image's map file).

usage: size_report.py --size SIZE --nm NM --budgets FILE [--self-test-budget N]
                      CORE=BUILD_DIR[:MAP] ...
"""
import argparse
import re
import subprocess
import sys

from budgets import read_budgets  # the script's own folder is on sys.path




def lib_size(size_tool, lib):
    out = subprocess.run([size_tool, "-t", lib], check=True, capture_output=True, text=True).stdout
    text, data, bss = out.strip().splitlines()[-1].split()[:3]
    return int(text), int(data), int(bss)


def sizeofs(nm_tool, probe):
    out = subprocess.run([nm_tool, "-S", probe], check=True, capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3].startswith("fcv_sizeof_"):
            sizes[parts[3][len("fcv_sizeof_"):]] = int(parts[1], 16)
    return sizes


SECTION = re.compile(r"^ (\.\S+|COMMON)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
NAME_ONLY = re.compile(r"^ (\.\S+|COMMON)$")
ADDR_ONLY = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")


def linked(map_path):
    """{'module'|'libm': [flash, ram]} from the kept input sections of a GNU ld map."""
    totals = {"module": [0, 0], "libm": [0, 0]}
    in_map, pending = False, None
    with open(map_path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("Linker script and memory map"):
                in_map = True
                continue
            if not in_map:
                continue
            m = SECTION.match(line)
            if m:
                name, size, owner = m.group(1), int(m.group(3), 16), m.group(4)
            else:
                n = NAME_ONLY.match(line)
                if n:
                    pending = n.group(1)
                    continue
                a = ADDR_ONLY.match(line)
                if not (a and pending):
                    pending = None
                    continue
                name, size, owner = pending, int(a.group(2), 16), a.group(3)
            pending = None
            who = "module" if "libfcswarm.a(" in owner else "libm" if "/libm.a(" in owner else None
            if who is None or size == 0:
                continue
            if name.startswith((".text", ".rodata")):
                totals[who][0] += size
            elif name.startswith(".data"):
                totals[who][0] += size
                totals[who][1] += size
            elif name.startswith((".bss", "COMMON")):
                totals[who][1] += size
    return totals


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", required=True)
    ap.add_argument("--nm", required=True)
    ap.add_argument("--budgets", required=True)
    ap.add_argument("--self-test-budget", type=int, default=None,
                    help="use this budget for every figure (the self-test: must fail)")
    ap.add_argument("cores", nargs="+")
    args = ap.parse_args()
    budgets = read_budgets(args.budgets)
    status = 0

    def check(key, value):
        nonlocal status
        budget = args.self_test_budget if args.self_test_budget is not None else budgets[key]
        if value > budget:
            print(f"firmware-arm-size: FAIL: {key} = {value} > budget {budget} ({args.budgets})",
                  file=sys.stderr)
            status = 1
        return budget

    for spec in args.cores:
        core, rest = spec.split("=", 1)
        build, _, map_path = rest.partition(":")
        text, data, bss = lib_size(args.size, f"{build}/libfcswarm.a")
        bt, bd, bb = (check(f"{core}.{k}", v) for k, v in (("text", text), ("data", data), ("bss", bss)))
        s = sizeofs(args.nm, f"{build}/sizeof_probe.o")
        bs = check(f"sizeof.fc_controller.{core}", s["fc_controller"])
        print(f"firmware-arm-size: {core}: libfcswarm.a text {text} (budget {bt}), data {data} "
              f"(budget {bd}), bss {bss} (budget {bb}) bytes")
        print(f"firmware-arm-size: {core}: sizeof(fc_controller) = {s['fc_controller']} bytes "
              f"(budget {bs}; FC_MAX_NEIGHBOURS = 8), fc_controller_params {s['fc_controller_params']}, "
              f"fc_telemetry {s['fc_telemetry']}, fc_neighbour_msg {s['fc_neighbour_msg']}, "
              f"fc_sensors {s['fc_sensors']}")
        if map_path:
            t = linked(map_path)
            print(f"firmware-arm-size: {core}: linked in the test image (--gc-sections): module "
                  f"{t['module'][0]} bytes flash / {t['module'][1]} RAM, newlib libm it calls "
                  f"{t['libm'][0]} flash / {t['libm'][1]} RAM (not gated)")
    return status


if __name__ == "__main__":
    sys.exit(main())
