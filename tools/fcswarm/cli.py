"""The fcswarm command: `fcswarm analyze LOG --out DIR`, and the subcommands to come."""

import argparse
import sys

# Subcommands another engineer wires up; the issue that tracks each one.
PENDING = {
    "run": ("run one scenario in the multi-process SITL", "3"),
    "batch": ("run one scenario in the in-process batch mode", "3"),
    "sweep": ("sweep a parameter", "4"),
    "montecarlo": ("Monte Carlo campaign (sec 4.4)", "4"),
    "report": ("build the report", "4"),
}


def _analyze(args):
    from .analysis import analyze
    from .lcmlog import LogError

    fteso = {"auto": None, "achieved": 0, "commanded": 1}[args.fteso_input]
    try:
        m = analyze(args.log, args.out, threshold=args.threshold, fteso_input=fteso,
                    plots=not args.no_plots)
    except LogError as e:
        print(f"fcswarm analyze: error: {e}", file=sys.stderr)
        return 1
    w = m["windows"]
    last = list(w)[-1]
    conv = m["convergence_time_s"]
    fmt = lambda x: "n/a" if x is None else f"{x:.4g}"
    print(f"{args.log}: {m['scenario'] or '?'} status={m['status']} steps={m['steps']} "
          f"convergence={'never' if conv is None else f'{conv:g} s'}; window {last}: "
          f"formation max {fmt(w[last]['leader_formation_err_max_m'])} m, "
          f"hull max {fmt(w[last]['follower_hull_dist_max_m'])} m -> {args.out}/metrics.json")
    return 0


def _pending(name):
    def run(args):
        print(f"fcswarm {name}: not implemented yet (see issue {PENDING[name][1]})", file=sys.stderr)
        return 2
    return run


def parser():
    p = argparse.ArgumentParser(prog="fcswarm", description=__doc__)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)
    a = sub.add_parser("analyze", help="metrics.json and plots of one run's LCM log")
    a.add_argument("log", metavar="LOG", help="LCM event log of a run")
    a.add_argument("--out", required=True, metavar="DIR", help="output directory")
    a.add_argument("--threshold", type=float, default=5.0, metavar="M",
                   help="formation error threshold of the convergence time (default 5 m)")
    a.add_argument("--fteso-input", choices=("auto", "achieved", "commanded"), default="auto",
                   help="u in d = q' - u of the FTESO error (auto: from run_info)")
    a.add_argument("--no-plots", action="store_true", help="write metrics.json only")
    a.set_defaults(func=_analyze)
    for name, (help_, _) in PENDING.items():
        s = sub.add_parser(name, help=f"{help_} (not implemented yet)")
        s.add_argument("args", nargs=argparse.REMAINDER)
        s.set_defaults(func=_pending(name))
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
