"""The fcswarm command: run and batch (launch one scenario), analyze (metrics.json and plots
of a run's log), summary (a few lines of a metrics.json), and the subcommands to come."""

import argparse
import sys

# Subcommands another engineer wires up; the issue that tracks each one.
PENDING = {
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


def _run(args):
    from . import launch
    return launch.run(args)


def _batch(args):
    from . import launch
    return launch.batch(args)


def summary_lines(m):
    """The short summary of a metrics.json dict (what `make demo` prints)."""
    fmt = lambda x, unit="": "n/a" if x is None else f"{x:.4g}{unit}"
    w = m.get("windows") or {}
    last = list(w)[-1] if w else None
    lw = w.get(last, {}) if last else {}
    sat = m.get("saturation") or {}
    frac = sat.get("fraction") or {}
    conv = m.get("convergence_time_s")
    return [
        f"scenario {m.get('scenario') or '?'}: {m.get('duration_s', '?')} s at dt {m.get('dt_s', '?')} s, "
        f"seed {m.get('seed', '?')}, status {m.get('status', '?')}",
        f"  convergence time (leaders' formation error < threshold): "
        + ("never" if conv is None else f"{conv:g} s"),
        f"  leaders' formation error, max over [{last}] s: "
        f"{fmt(lw.get('leader_formation_err_max_m'), ' m')}",
        f"  followers' distance to the leaders' hull, max over [{last}] s: "
        f"{fmt(lw.get('follower_hull_dist_max_m'), ' m')}",
        f"  final adaptive gain l1, max: {fmt(m.get('final_l1_max'))}",
        "  saturation, fraction of UAV-steps: "
        + ", ".join(f"{k} {fmt(frac.get(k))}" for k in ("T", "alpha", "phi"))
        + f"; longest stretch {fmt(sat.get('longest_s'), ' s')}",
    ]


def _summary(args):
    import json
    try:
        with open(args.metrics) as f:
            m = json.load(f)
    except (OSError, ValueError) as e:
        print(f"fcswarm summary: error: {args.metrics}: {e}", file=sys.stderr)
        return 1
    print(f"{args.metrics}:")
    for line in summary_lines(m):
        print(line)
    return 0


def _launch_args(s, batch=False):
    s.add_argument("scenario", metavar="SCENARIO", help="scenario file (TOML)")
    s.add_argument("--out", required=True, metavar="DIR",
                   help="output directory: run.lcmlog, scenario.toml, logs/")
    s.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="wall-clock limit of the run (default 60 s + 20 x the scenario's "
                        "duration); exit 124 when reached")
    s.add_argument("--quiet", action="store_true", help="no progress, errors only")
    if batch:
        return
    s.add_argument("--bus", metavar="URL", default=None,
                   help="LCM base URL, e.g. udpm://239.255.76.67:7667?ttl=1 across a LAN "
                        "(default: a private udpm://239.255.X.Y:PORT?ttl=0 of this run)")
    s.add_argument("--nodes", metavar="IDS", default="all",
                   help="UAV processes to start on this host: all (default), none, or e.g. 1-6,9")
    s.add_argument("--no-plant", action="store_true",
                   help="start no plant and no logger (nodes only, for a plant on another "
                        "host; needs --bus)")
    s.add_argument("--node-timeout", type=float, default=None, metavar="S",
                   help="passed to each fcswarm-node as --timeout")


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
    r = sub.add_parser("run", help="run one scenario in the multi-process SITL (plant, one "
                                   "node per UAV, a logger)")
    _launch_args(r)
    r.set_defaults(func=_run)
    b = sub.add_parser("batch", help="run one scenario in the in-process batch mode")
    _launch_args(b, batch=True)
    b.set_defaults(func=_batch)
    m = sub.add_parser("summary", help="a short summary of a metrics.json")
    m.add_argument("metrics", metavar="METRICS_JSON", help="metrics.json of fcswarm analyze")
    m.set_defaults(func=_summary)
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
