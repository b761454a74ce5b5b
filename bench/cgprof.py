"""Callgrind helpers of the batch benchmarks: a profiled run, its inclusive cost per
function, and the cost of named parts (functions whose names start with a key, chosen so
that no two of a part's keys nest)."""

import re
import subprocess


def profile(cmd, cg_path, timeout=3600):
    """Runs cmd under callgrind; returns (total instructions, {function: inclusive})."""
    r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg_path}", *map(str, cmd)],
                       capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise SystemExit(f"callgrind run of {' '.join(map(str, cmd))} failed: {r.stderr[-400:]}")
    total = int(re.search(r"refs:\s+([\d,]+)", r.stderr).group(1).replace(",", ""))
    return total, inclusive(cg_path)


def inclusive(cg_path):
    ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(cg_path)],
                         capture_output=True, text=True, timeout=600).stdout
    incl = {}
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+\S*?:(.*?)(?: \[.*\])?$", line)
        if m:
            incl[m.group(2)] = max(incl.get(m.group(2), 0), int(m.group(1).replace(",", "")))
    return incl


def matches(name, key):
    return key.match(name) is not None if hasattr(key, "match") else name.startswith(key)


def parts(incl, spec):
    """{part: summed inclusive cost} for spec = {part: [keys]}."""
    return {part: sum(v for name, v in incl.items() if any(matches(name, k) for k in keys))
            for part, keys in spec.items()}


# What a batch step spends, by inclusive cost (the keys of a part do not nest).
STEP_PARTS = {
    "controller (fc_controller_step)": ["fc_controller_step"],
    "signing (fc_auth_sign)": ["fc_auth_sign"],
    "verification (fc_node_verify_neighbour)": ["fc_node_verify_neighbour"],
    "rest of fc_node_compute (pack, messages)": [],  # fc_node_compute - the two above it
    "neighbour store and network model (fc_node_put_neighbour)": ["fc_node_put_neighbour"],
    "plant (Plant::step_uav, end_step, sensors, truth, target)": [
        "fcswarm::Plant::begin_step(", "fcswarm::Plant::step_uav(", "fcswarm::Plant::end_step(",
        "fcswarm::SwarmStep::sensors(", "fcswarm::SwarmStep::truth(", "fcswarm::SwarmStep::target("],
    "log copy (EventLogWriter::record)": ["fcswarm::EventLogWriter::record("],
    "log encode + write (writer thread)": ["fcswarm::EventLogWriter::drain("],
    "summary (RunSummary::add)": ["fcswarm::RunSummary::add("],
}


def step_parts(incl):
    p = parts(incl, STEP_PARTS)
    compute = parts(incl, {"c": ["fc_node_compute"]})["c"]
    p["rest of fc_node_compute (pack, messages)"] = (compute - p["controller (fc_controller_step)"]
                                                     - p["signing (fc_auth_sign)"])
    return p


FIRMWARE = ("controller (fc_controller_step)", "signing (fc_auth_sign)", "verification (fc_node_verify_neighbour)",
            "rest of fc_node_compute (pack, messages)")


def thread_totals(cmd, cg_path, timeout=3600):
    """Runs cmd under callgrind --separate-threads=yes; returns the instructions of each
    thread, in the order the threads started (main first)."""
    import glob
    r = subprocess.run(["valgrind", "--tool=callgrind", "--separate-threads=yes", f"--callgrind-out-file={cg_path}",
                        *map(str, cmd)], capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise SystemExit(f"callgrind run of {' '.join(map(str, cmd))} failed: {r.stderr[-400:]}")
    totals = []
    for f in sorted(glob.glob(f"{cg_path}-[0-9]*")):
        with open(f) as fh:
            m = re.search(r"^totals:\s+(\d+)", fh.read(), re.M)
        totals.append(int(m.group(1)) if m else 0)
    return totals
