"""`fcswarm report`: every experiment of SPEC sec 7 (the paper's Figs 5-15), from scratch.

Each experiment (experiments.EXPERIMENTS, as data) is a set of batch runs of scenario
variants (runs), the numbers measured on them (measures), a figure (plotting) and the
paper's claims, each with the test it is held to (claims). The README, verdicts.json and
the HTML report are rendered from the same numbers (markdown, ..html), so no sentence
can say another number than its table; no number is typed in.
"""

import os
import sys
import time

from .claims import no_longer_held, read_verdicts, section, write_verdicts
from .experiments import EXPERIMENTS, IDS
from .markdown import command_line, write_markdown
from .runs import Runner


class ReportError(ValueError):
    pass


def check_only(only):
    """The experiment ids of --only (None: all); ReportError names any unknown id."""
    if only is None:
        return None
    ids = [x.strip() for x in only.split(",")] if isinstance(only, str) else list(only)
    bad = [x for x in ids if x not in IDS]
    if bad or not ids:
        raise ReportError(f"--only: unknown experiment {', '.join(bad) or '(none given)'}; "
                          f"valid: {', '.join(IDS)}")
    return ids


def generate(out_dir, work_dir, duration=None, mc_runs=500, jobs=None, only=None, html=False,
             experiments=None, log=print):
    """Runs the experiments; writes out_dir/README.md, verdicts.json and the figures (and
    report.html with html). Returns (sections, verdicts document)."""
    only = check_only(only)
    exps = [e for e in (experiments or EXPERIMENTS) if (only is None or e.id in only)
            and (e.id != "fig15" or mc_runs)]
    options = {"out": out_dir, "work": work_dir, "duration": duration, "mc_runs": mc_runs, "jobs": jobs,
               "only": only, "html": html}
    os.makedirs(out_dir, exist_ok=True)
    t0 = time.monotonic()
    R = Runner(work_dir, duration=duration, mc_runs=mc_runs, jobs=jobs, log=log)
    sections, interactive = [], {}
    for i, exp in enumerate(exps):
        runs = {key: R.run(key, base, changes) for key, base, changes in exp.runs}
        numbers = exp.measure(runs, R)
        exp.plot(runs, numbers, os.path.join(out_dir, exp.figure))
        sections.append(section(exp, numbers))
        if html:
            for key in ("cubic", "planar"):
                if key in runs and key not in interactive and runs[key]["log"] is not None:
                    interactive[key] = runs[key]
        later = {k for e in exps[i + 1:] for k, _, _ in e.runs} | set(interactive)
        R.drop_logs(keep=later)
    options["wall_s"] = round(time.monotonic() - t0)
    doc = write_verdicts(os.path.join(out_dir, "verdicts.json"), sections, options)
    write_markdown(sections, os.path.join(out_dir, "README.md"), options)
    if html:
        from ..html import report_html
        report_html(sections, interactive, os.path.join(out_dir, "report.html"), command_line(options))
    return sections, doc


def main(args):
    """`fcswarm report` with the parsed options; returns the exit code (2: bad option,
    1: --check and a claim held before is no longer held)."""
    try:
        only = check_only(args.only)
    except ReportError as e:
        print(f"fcswarm report: error: {e}", file=sys.stderr)
        return 2
    previous = None
    if args.check:
        path = os.path.join(args.out, "verdicts.json")
        try:
            previous = read_verdicts(path)
        except OSError as e:
            print(f"fcswarm report: error: --check: {path}: {e.strerror}", file=sys.stderr)
            return 2
        except ValueError as e:
            print(f"fcswarm report: error: --check: {e}", file=sys.stderr)
            return 2
    _, doc = generate(args.out, args.work, duration=args.duration, mc_runs=args.mc_runs, jobs=args.jobs,
                      only=only, html=args.html)
    print(f"-> {args.out}/README.md, {args.out}/verdicts.json" + (f", {args.out}/report.html" if args.html else ""))
    if previous is not None:
        lost = no_longer_held(previous, doc["claims"])
        for c in lost:
            print(f"fcswarm report: claim {c['id']} held before, now {c['verdict']}: {c['claim']} — "
                  f"{c['evidence']}", file=sys.stderr)
        if lost:
            return 1
        print(f"report --check: every claim held in the previous verdicts.json still holds")
    return 0


__all__ = ["EXPERIMENTS", "IDS", "ReportError", "Runner", "check_only", "generate", "main"]
