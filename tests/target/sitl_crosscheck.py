#!/usr/bin/env python3
"""The test vector is a real SITL run: the commands that gen_vector recorded in-process
(REFERENCE.bin.cmds) must equal, bit for bit, those of the SITL's own single-process run of
the same scenario file (fcswarm-batch: fc_node and SwarmStep, the code of the multi-process
run), read from its LCM log (channel FCS_CMD, fcswarm.command_t), at every step the log
holds (--log-every) within the recorded windows.

usage: sitl_crosscheck.py CMDS LCMLOG [--min-samples N]
"""
import argparse
import struct
import sys

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")
# command_t after its 8-byte fingerprint: utime, id, step, thrust, alpha, phi, status, saturated
COMMAND = struct.Struct(">qiiIIIii")


def read_commands(path):
    cmds = {}
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos + HEADER.size <= len(data):
        sync, _num, _ts, clen, dlen = HEADER.unpack_from(data, pos)
        if sync != SYNC:
            sys.exit(f"sitl-crosscheck: {path}: bad sync at byte {pos}")
        pos += HEADER.size
        channel = data[pos:pos + clen].decode()
        payload = data[pos + clen:pos + clen + dlen]
        pos += clen + dlen
        if channel == "FCS_CMD" and len(payload) >= 8 + COMMAND.size:
            _ut, uid, step, t, a, p, status, sat = COMMAND.unpack_from(payload, 8)
            cmds[(step, uid)] = (t, a, p, status, sat)
    return cmds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cmds")
    ap.add_argument("log")
    ap.add_argument("--min-samples", type=int, default=100)
    args = ap.parse_args()
    sitl = read_commands(args.log)
    compared = mismatches = 0
    first = None
    with open(args.cmds) as f:
        for line in f:
            step, uid, t, a, p, status, sat = line.split()
            key = (int(step), int(uid))
            if key not in sitl:
                continue
            compared += 1
            mine = (int(t, 16), int(a, 16), int(p, 16), int(status), int(sat))
            if mine != sitl[key]:
                mismatches += 1
                first = first or (key, mine, sitl[key])
    if mismatches:
        key, mine, theirs = first
        print(f"sitl-crosscheck: FAIL: {mismatches} of {compared} commands differ from the SITL's; "
              f"first: step {key[0]} UAV {key[1]}: vector {mine}, fcswarm-batch {theirs}",
              file=sys.stderr)
        return 1
    if compared < args.min_samples:
        print(f"sitl-crosscheck: FAIL: only {compared} common (step, UAV) samples "
              f"(< {args.min_samples})", file=sys.stderr)
        return 1
    print(f"sitl-crosscheck: ok: the vector's commands equal the SITL's (fcswarm-batch) bit for bit "
          f"at all {compared} (step, UAV) samples its log holds in the recorded windows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
