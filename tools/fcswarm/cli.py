"""The fcswarm command: run and batch (launch one scenario), analyze (metrics.json and plots
of a run's log), summary (a few lines of a metrics.json), sweep (one parameter over several
values), montecarlo (the robustness campaign of sec 4.4) and report (every experiment)."""

import argparse
import os
import sys

# Subcommands not implemented yet, and the issue that tracks each one.
PENDING = {}


def _analyze(args):
    from .analysis import analyze
    from .lcmlog import LogError

    fteso = {"auto": None, "achieved": 0, "commanded": 1}[args.fteso_input]
    try:
        m = analyze(args.log, args.out, threshold=args.threshold, fteso_input=fteso,
                    plots=not args.no_plots, pdf=args.pdf)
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
          f"hull max {fmt(w[last]['follower_hull_dist_max_m'])} m, "
          f"formation rms {fmt(w[last]['leader_formation_err_rms_m'])} m")
    for c in m.get("network", {}).get("crash_recovery", []):
        print(f"  crash of UAV {c['uav']} ({c['at_s']:g}-{c['restart_s']:g} s): {c.get('error', '?')} "
              f"error under {c['threshold_m']:g} m {fmt(c.get('first_below_after_restart_s'))} s "
              f"after the restart (stays under after {fmt(c.get('stays_below_after_restart_s'))} s)")
    print(f"  wrote {len(m['files'])} files to {args.out}: " + ", ".join(m["files"]))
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
    s.add_argument("--plant-log", action="store_true",
                   help="no logger: the plant writes the log itself and recovers lost lockstep "
                        "datagrams (implied by --kernel-loss; e.g. across lossy hosts)")
    s.add_argument("--realtime", nargs="?", type=float, const=1.0, default=None, metavar="RATE",
                   help="no lockstep: the plant runs at RATE x wall-clock rate (default 1) and applies the newest "
                        "command it has (late and missing ones are counted), each node computes "
                        "when its sensors arrive with whatever neighbour messages have arrived")
    s.add_argument("--kernel-loss", metavar="P", default=None,
                   help="run the swarm in a network namespace of its own whose loopback drops "
                        "every datagram with probability P (e.g. 0.05 or 5%%; an eBPF tc filter; "
                        "needs root and clang); the plant writes the log")


def _pending(name):
    def run(args):
        print(f"fcswarm {name}: not implemented yet (see issue {PENDING[name][1]})", file=sys.stderr)
        return 2
    return run


def _campaign_error(cmd, e):
    print(f"fcswarm {cmd}: error: {e}", file=sys.stderr)
    return 2


def _check_scenario(cmd, path):
    """Refuses a bad scenario before any run starts (the loader's file:key: message)."""
    from . import launch
    try:
        launch.check_scenario(path)
    except Exception as e:  # launch raises its own error type with the loader's message
        print(f"fcswarm {cmd}: {e}", file=sys.stderr)
        return False
    return True


def _sweep(args):
    from . import sweep
    if not _check_scenario("sweep", args.scenario):
        return 2
    out = args.out or os.path.join("out", "sweep_" + args.param.replace(".", "_"))
    try:
        results = sweep.run_sweep(args.param, args.values, args.scenario, out, jobs=args.jobs,
                                  duration=args.duration)
    except (KeyError, ValueError, TypeError) as e:
        return _campaign_error("sweep", e)
    print("\n".join(sweep.table_lines(results, args.param)))
    print(f"-> {out}/sweep_{args.param.replace('.', '_')}.png, {out}/sweep.json")
    return 0 if all(r["rc"] in (0, 3) for r in results) else 1


def _montecarlo(args):
    from . import montecarlo as MC
    if not _check_scenario("montecarlo", args.scenario):
        return 2
    if args.runs < 1:
        return _campaign_error("montecarlo", "--runs must be >= 1")
    out = args.out or os.path.join("out", "montecarlo")
    results = MC.run_campaign(args.scenario, out, runs=args.runs, jobs=args.jobs,
                              base_seed=args.seed, duration=args.duration, keep_logs=args.keep_logs)
    MC.figure(out, results, os.path.join(out, "montecarlo.png"))
    st = MC.stats(results)
    fmt = lambda x: "n/a" if x is None else f"{x:.4g} m"
    print(f"montecarlo: {st['completed']} of {st['runs']} runs completed, {st['diverged']} diverged; "
          f"leaders' formation error over the last quarter: median {fmt(st['median_m'])}, "
          f"95th percentile {fmt(st['p95_m'])}, max {fmt(st['max_m'])}; {st['under5']} runs under 5 m")
    for w in st["worst"]:
        print(f"  worst: run {w['run']} seed {w['seed']}: {w['status']}, "
              f"{fmt(w.get('last_quarter_leader_formation_err_max_m'))} {w.get('message', '')}".rstrip())
    print(f"-> {out}/runs.csv, {out}/montecarlo.png")
    return 0


def _report(args):
    from . import report
    only = set(args.only.split(",")) if args.only else None
    report.generate(args.out, args.work, duration=args.duration, mc_runs=args.mc_runs, jobs=args.jobs,
                    only=only)
    print(f"-> {args.out}/README.md")
    return 0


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
    a.add_argument("--pdf", action="store_true", help="a PDF of every figure too")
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
    w = sub.add_parser("sweep", help="one batch run per value of a parameter, and the comparison figure")
    w.add_argument("param", metavar="PARAM", help="sigma0, sigma1, estimator, law, limit_scale, preset, "
                                                  "seed, or a dotted scenario key (controller.nitsm.l4)")
    w.add_argument("values", nargs="+", metavar="VALUE")
    w.add_argument("--scenario", required=True, metavar="S", help="base scenario file")
    w.add_argument("--out", metavar="DIR", help="output directory (default out/sweep_PARAM)")
    w.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel runs (default: all cores)")
    w.add_argument("--duration", type=float, default=None, metavar="S", help="override the scenario's duration")
    w.set_defaults(func=_sweep)
    mc = sub.add_parser("montecarlo", help="Monte Carlo campaign of sec 4.4 (resumable)")
    mc.add_argument("--scenario", required=True, metavar="S", help="base scenario file")
    mc.add_argument("--runs", type=int, default=500, metavar="N")
    mc.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel runs (default: all cores)")
    mc.add_argument("--seed", type=int, default=2024, metavar="SEED", help="campaign seed (each run's seed is derived and recorded)")
    mc.add_argument("--out", metavar="DIR", help="campaign directory (default out/montecarlo); finished runs are kept")
    mc.add_argument("--duration", type=float, default=None, metavar="S", help="override the scenario's duration")
    mc.add_argument("--keep-logs", action="store_true", help="keep every run's (10 Hz) LCM log")
    mc.set_defaults(func=_montecarlo)
    rp = sub.add_parser("report", help="regenerate every experiment of SPEC sec 7 and the results README")
    rp.add_argument("--out", default=os.path.join("docs", "results"), metavar="DIR")
    rp.add_argument("--work", default=os.path.join("out", "report"), metavar="DIR", help="runs and logs")
    rp.add_argument("--mc-runs", type=int, default=500, metavar="N", help="Monte Carlo runs (0: skip)")
    rp.add_argument("--jobs", type=int, default=None, metavar="N")
    rp.add_argument("--duration", type=float, default=None, metavar="S", help="shorter runs (for tests)")
    rp.add_argument("--only", default=None, metavar="IDS", help="comma-separated experiment ids, e.g. fig5,fig6")
    rp.set_defaults(func=_report)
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
