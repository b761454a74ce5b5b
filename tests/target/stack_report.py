#!/usr/bin/env python3
"""The stack gate: worst-case stack of fc_controller_step with all its callees, per core.

Frames come from GCC's -fstack-usage (.su, every one must be "static": no alloca, no VLA),
the call graph from -fcallgraph-info (.ci, VCG), both written next to each object of
build/arm/<core>/firmware/. The library's external callees (newlib's libm, memcpy,
memset) are binaries without that information: their stack was measured on the emulated
target by painting (tests/target/libm_probe.c over arguments reaching every path; the
"fcvec: stack-callee NAME BYTES" lines of the image's log) and is added at the call site.
The bound is the deepest path of frame sizes through the call graph (a tail call is
counted as a call, so the bound is conservative); recursion or an indirect call fails the
gate, as does a callee with no figure. The painted depth of fc_controller_step measured
during the replay (the image's "stack-step" lines) must not exceed the bound.

usage: stack_report.py --budgets FILE [--self-test-budget N] CORE=DIR:LOG ...
"""
import argparse
import glob
import os
import re
import sys

from budgets import read_budgets  # the script's own folder is on sys.path

ROOT = "fc_controller_step"




def parse_su(directory):
    frames = {}  # (file stem, function) -> (bytes, qualifier)
    for path in glob.glob(os.path.join(directory, "*.su")):
        stem = os.path.splitext(os.path.basename(path))[0]
        with open(path) as f:
            for line in f:
                loc, size, qual = line.rstrip("\n").split("\t")
                name = loc.rsplit(":", 1)[1]
                frames[(stem, name)] = (int(size), qual)
    return frames


NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"( shape : ellipse)? \}')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def function_name(title):
    """GCC titles a file-local (static) function "path/file.c:name" in the .ci graph but
    names it "name" in the .su frames: one name for both."""
    return title.rsplit(":", 1)[-1]


def parse_ci(directory):
    defined = {}  # stem -> set of functions defined there
    edges = {}  # (stem, function) -> [callee names]
    for path in glob.glob(os.path.join(directory, "*.ci")):
        stem = os.path.splitext(os.path.basename(path))[0]
        defined[stem] = set()
        with open(path) as f:
            for line in f:
                m = NODE.match(line)
                if m and not m.group(3):
                    defined[stem].add(function_name(m.group(1)))
                    edges.setdefault((stem, function_name(m.group(1))), [])
                    continue
                m = EDGE.match(line)
                if m:
                    edges.setdefault((stem, function_name(m.group(1))), []).append(
                        function_name(m.group(2)))
    return defined, edges


def read_log(path):
    callee, painted = {}, {}
    with open(path) as f:
        for line in f:
            m = re.match(r"fcvec: stack-callee (\S+) (\d+)", line)
            if m:
                callee[m.group(1)] = int(m.group(2))
            m = re.match(r"fcvec: stack-step role=(\S+) painted=(\d+) bytes", line)
            if m:
                painted[m.group(1)] = int(m.group(2))
    return callee, painted


def analyse(core, directory, log):
    frames = parse_su(directory)
    defined, edges = parse_ci(directory)
    callee_stack, painted = read_log(log)
    errors = []
    for key, (size, qual) in frames.items():
        if qual != "static":
            errors.append(f"{key[0]}.c:{key[1]}: stack usage is {qual} ({size} bytes)")

    def resolve(stem, name):
        if name in defined.get(stem, ()):
            return (stem, name)
        owners = [s for s, names in defined.items() if name in names]
        return (owners[0], name) if owners else None

    memo, on_path = {}, set()

    def worst(node):
        """(bytes, path) of the deepest chain from node (a resolved (stem, name))."""
        if node in memo:
            return memo[node]
        if node in on_path:
            errors.append(f"recursion through {node[1]}")
            return (0, [])
        on_path.add(node)
        frame = frames.get(node, (None, ""))[0]
        if frame is None:
            errors.append(f"no -fstack-usage figure for {node[0]}.c:{node[1]}")
            frame = 0
        best = (0, [])
        for callee in edges.get(node, []):
            if callee == "__indirect_call" or callee.startswith("__indirect"):
                errors.append(f"indirect call in {node[1]}: no static bound")
                continue
            target = resolve(node[0], callee)
            if target is None:
                if callee not in callee_stack:
                    errors.append(f"external {callee} (called by {node[1]}) has no measured stack")
                    continue
                cand = (callee_stack[callee], [f"{callee} {callee_stack[callee]} (painted on the target)"])
            else:
                cand = worst(target)
            if cand[0] > best[0]:
                best = cand
        on_path.discard(node)
        memo[node] = (frame + best[0], [f"{node[1]} {frame}"] + best[1])
        return memo[node]

    root = resolve("controller", ROOT)
    if root is None:
        errors.append(f"{ROOT} not found in {directory}")
        return None, errors, painted, callee_stack
    return worst(root), errors, painted, callee_stack


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--budgets", required=True)
    ap.add_argument("--self-test-budget", type=int, default=None,
                    help="use this budget instead (the self-test: must fail)")
    ap.add_argument("cores", nargs="+", help="CORE=DIR:LOG")
    args = ap.parse_args()
    budgets = read_budgets(args.budgets)
    status = 0
    for spec in args.cores:
        core, rest = spec.split("=", 1)
        directory, log = rest.split(":", 1)
        result, errors, painted, callee_stack = analyse(core, directory, log)
        for e in errors:
            print(f"firmware-arm-stack: FAIL: {core}: {e}", file=sys.stderr)
        if errors or result is None:
            status = 1
            continue
        bound, path = result
        key = f"stack.{core}"
        budget = args.self_test_budget if args.self_test_budget is not None else budgets[key]
        worst_painted = max(painted.values()) if painted else None
        print(f"firmware-arm-stack: {core}: worst-case stack of {ROOT} = {bound} bytes "
              f"(budget {budget}; -fstack-usage frames over the -fcallgraph-info graph + libm "
              f"painted on the target)")
        print(f"firmware-arm-stack: {core}: deepest path: " + " -> ".join(path))
        if worst_painted is not None:
            print(f"firmware-arm-stack: {core}: painted during the replay: "
                  + ", ".join(f"{r} {b}" for r, b in sorted(painted.items()))
                  + f" bytes (<= the static bound)")
            if worst_painted > bound:
                print(f"firmware-arm-stack: FAIL: {core}: painted {worst_painted} bytes > static "
                      f"bound {bound}: the analysis misses a frame", file=sys.stderr)
                status = 1
        if bound > budget:
            print(f"firmware-arm-stack: FAIL: {core}: {bound} bytes > budget {budget} "
                  f"({args.budgets})", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
