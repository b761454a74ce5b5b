"""The results README: its header says the options it was made with; every table cell and
verdict sentence is a rendered section (claims.section)."""


def command_line(options):
    """The `fcswarm report` command of these options."""
    parts = ["fcswarm report", f"--out {options['out']}", f"--work {options['work']}"]
    if options.get("duration"):
        parts.append(f"--duration {options['duration']:g}")
    parts.append(f"--mc-runs {options['mc_runs']}")
    if options.get("jobs"):
        parts.append(f"--jobs {options['jobs']}")
    if options.get("only"):
        parts.append("--only " + ",".join(options["only"]))
    if options.get("html"):
        parts.append("--html")
    return " ".join(parts)


def _options_text(options):
    dur = (f"every run shortened to {options['duration']:g} s (not the paper's setting)"
           if options.get("duration") else "each scenario's own duration")
    mc = f"{options['mc_runs']} Monte Carlo runs" if options["mc_runs"] else "no Monte Carlo campaign"
    which = ("experiments " + ", ".join(options["only"])) if options.get("only") else "every experiment"
    return f"{which}; {dur}; {mc}"


def _verdict_word(v):
    return {"held": "**held**", "not held": "**not held**"}.get(v, "n/a")


def write_markdown(sections, path, options):
    lines = ["# Results: the experiments of the paper, regenerated",
             "",
             f"Made by `{command_line(options)}` ({_options_text(options)}): batch mode, the canonical "
             "scenarios of `sitl/scenarios/`, default configuration unless stated. Every number below is "
             "computed by `tools/fcswarm` from the runs' LCM logs; the paper's claim stands beside it, and "
             "every claim's verdict and evidence numbers are in `verdicts.json`. The runs' scenario files and "
             f"logs are kept in the report's work directory (`{options['work']}/runs/`)."
             + (f" Wall time of this report: {options['wall_s']:.0f} s." if options.get("wall_s") else ""),
             ""]
    held = [v for s in sections for v in s["verdicts"]]
    lines.append(f"Claims checked: {len(held)}; held: {sum(1 for v in held if v['verdict'] == 'held')}, "
                 f"not held: {sum(1 for v in held if v['verdict'] == 'not held')}.")
    lines += ["", "## Where this implementation disagrees with the paper", ""]
    for s in sections:
        for v in s["verdicts"]:
            if v["verdict"] == "not held":
                lines.append(f"- {s['title'].split(' — ')[0]}: *{v['claim']}* — not held: {v['evidence']}.")
    lines += ["", "The repairs of the default configuration (E4, E17, E21, D1) and why each is needed "
              "are in `docs/interpretations.md`; the section on the literal design below shows what "
              "each one fixes.", ""]
    closing = [c for s in sections for c in s.get("closing", [])]
    if closing:
        lines += ["## Closing note: beyond the paper (issue 13)", "",
                  "The default adds three extensions to the repairs (X1: the lift-coefficient offset in the "
                  "allocation's model; X2: the DFTE's acceleration estimate; X3: the lower layer's position "
                  "gain l3 = 1.2 for the recovery after an infeasible stretch; derivations in "
                  "`docs/interpretations.md`); Fig. 5, Fig. 15 and the literal section set the paper's design, "
                  "the repairs alone and the default side by side.", ""]
        lines += [f"- {c}" for c in closing] + [""]
    for s in sections:
        lines += [f"## {s['title']}", "", f"![{s['id']}]({s['figure']})", "", "Commands:", ""]
        lines += [f"    {c}" for c in s["commands"]]
        lines += ["", "| quantity | measured | paper |", "|---|---|---|"]
        lines += [f"| {q} | {m} | {p} |" for q, m, p in s["rows"]]
        lines += ["", "| claim | verdict | evidence |", "|---|---|---|"]
        lines += [f"| {v['claim']} | {_verdict_word(v['verdict'])} | {v['evidence']} |" for v in s["verdicts"]]
        for n in s.get("notes", []):
            lines += ["", n]
        lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
