"""`make fuzz-bus`: a long hostile-peer campaign against a live multi-process run.

    python tests/e2e/fuzz_bus.py [--count 1000000] [--rate 10000] [--duration 300] [--max-rtf 2] [--seed 7]
                                 [--keep DIR]

Runs the 12-UAV cubic (duration S, paced to at most R x real time so that it outlasts the
attack), sends COUNT datagrams of every malformed class (tests/e2e/hostile_peer.py) and
prints: datagrams sent (by class), crashes (processes that did not exit 0: must be 0),
rejections by reason over all receivers, each receiver's rejections against the number it
must count, and whether the truth records are bit-identical to the batch run. Exit 0 when
there was no crash, the truth is identical and every receiver counted what it received
(less at most the host's kernel drops); 1 otherwise.
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from e2e_support import BIN_DIR, payloads, write_scenario  # noqa: E402
from hostile_peer import attacked_run  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=1_000_000)
    ap.add_argument("--duration", type=float, default=300.0, help="simulated s of the run")
    ap.add_argument("--rate", type=float, default=10000.0, help="datagrams per second (0: no limit)")
    ap.add_argument("--max-rtf", type=float, default=2.0)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--bus-timeout", type=float, default=None, metavar="S",
                    help="the run's [bus] timeout_s (default: the cubic's 5 s)")
    ap.add_argument("--keep", metavar="DIR", help="keep the run's logs here (default: a temporary directory)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="fuzz-bus-") as tmp:
        tmp = Path(a.keep) if a.keep else Path(tmp)
        tmp.mkdir(parents=True, exist_ok=True)
        scn = write_scenario(tmp / "cubic.toml", a.duration)
        if a.bus_timeout is not None:
            text = scn.read_text()
            assert "timeout_s = 5.0" in text
            scn.write_text(text.replace("timeout_s = 5.0", f"timeout_s = {a.bus_timeout!r}", 1))
        r = attacked_run(scn, tmp / "run", BIN_DIR, a.count, classes="malformed", seed=a.seed, rate=a.rate,
                         max_rtf=a.max_rtf, timeout_s=a.duration / a.max_rtf + 600)
        ref = tmp / "batch.lcmlog"
        subprocess.run([str(BIN_DIR / "fcswarm-batch"), str(scn), "--log", str(ref)], check=True,
                       capture_output=True, timeout=1200)
        same = payloads(r["log"])["truth"] == payloads(ref)["truth"]
    rep = r["report"]
    crashes = {k: v for k, v in r["rc"].items() if v != 0}
    print(f"fuzz-bus: {rep.get('total', 0)} datagrams in {rep.get('wall_s')} s ({rep.get('rate')}/s), "
          f"seed {a.seed}{', RUN ENDED BEFORE THE ATTACK' if rep.get('ended_early') else ''}")
    print("  sent by class: " + ", ".join(f"{k} {v}" for k, v in sorted(rep.get("sent", {}).items())))
    print(f"  crashes: {len(crashes)}" + (f" {crashes}" if crashes else ""))
    reasons, ok = {}, not crashes and same and not rep.get("ended_early")
    for name, c in sorted(r["rx"].items()):
        c = c or {"rejected": 0}
        want = rep.get("expected_rejected", {}).get(name, 0)
        good = want - r["kernel_drops"] <= c["rejected"] <= want
        ok = ok and good
        print(f"  {name}: rejected {c['rejected']} of {want} it must count{'' if good else '  <-- MISMATCH'}")
        for k, v in c.items():
            if k not in ("accepted", "rejected"):
                reasons[k] = reasons.get(k, 0) + v
    print("  rejections by reason (all receivers): " + ", ".join(f"{k} {v}" for k, v in reasons.items()))
    # what only authentication refuses (plausible neighbour messages of a far step): each
    # node's exit line, refusals by reason and resends of stored messages
    auth_reasons = {}
    for name, want in sorted(rep.get("expected_auth", {}).items()):
        c = r["auth"].get(name) or {}
        got = sum(v for k, v in c.items() if k != "accepted")
        good = want - r["kernel_drops"] <= got <= want + r["kernel_drops"]
        ok = ok and good
        print(f"  {name}: authentication refused {got} of {want} it must{'' if good else '  <-- MISMATCH'}")
        for k, v in c.items():
            if k != "accepted":
                auth_reasons[k] = auth_reasons.get(k, 0) + v
    print(f"  authentication ({'on: ' + str(r['key_file']) if r['key_file'] else 'off'}), by reason: "
          + (", ".join(f"{k} {v}" for k, v in auth_reasons.items() if v) or "none"))
    print(f"  kernel receive-buffer drops on the host during the run: {r['kernel_drops']}")
    print(f"  truth records bit-identical to the batch run: {'yes' if same else 'NO'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
