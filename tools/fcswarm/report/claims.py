"""The paper's claims as data: each is (text, measure, predicate) — its words, the numbers
an experiment measured (evidence, a template over them) and the test that decides it.
verdicts.json, the results README and the HTML report are all rendered from these, so a
sentence cannot say another number than its table.

Templates: `{name}` is numbers[name] (floats with 3 significant digits), `{name|unit}`
the same with a unit; a missing or non-finite number is written "n/a".
"""

import json
import math
import re
from dataclasses import dataclass, field
from typing import Callable

_FIELD = re.compile(r"\{([A-Za-z_][\w.]*)(?:\|([^}]*))?\}")


def fmt(x, unit="", digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, bool) or isinstance(x, str):
        text = str(x)
    elif isinstance(x, int):
        text = str(x)
    else:
        text = f"{float(x):.{digits}g}"
    return text + (f" {unit}" if unit else "")


def names(template):
    """The numbers a template uses, in order."""
    return [m.group(1) for m in _FIELD.finditer(template)]


def render(template, numbers):
    """The template with every {name|unit} replaced by its number; KeyError names a
    number the experiment did not measure."""
    def one(m):
        if m.group(1) not in numbers:
            raise KeyError(f"template {template!r}: no number {m.group(1)!r} measured")
        return fmt(numbers[m.group(1)], m.group(2) or "")
    return _FIELD.sub(one, template)


@dataclass(frozen=True)
class Claim:
    id: str                 # stable across reports: what --check compares
    text: str               # the paper's claim, in words
    holds: Callable         # numbers -> bool (None: cannot be decided)
    evidence: str           # template over the numbers the verdict rests on


@dataclass(frozen=True)
class Row:
    quantity: str           # template
    measured: str           # template
    paper: str = ""


@dataclass
class Experiment:
    id: str                 # what `fcswarm report --only` takes
    title: str
    figure: str             # file name in the output directory
    runs: list              # [(key, base scenario, [(param, value)])]
    measure: Callable       # (runs {key: result}, Runner) -> numbers {name: value}
    plot: Callable          # (runs, numbers, path) -> None
    rows: Callable          # numbers -> [Row]
    claims: list            # [Claim]
    commands: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    closing: list = field(default_factory=list)  # templates of the report's closing note


def _decide(claim, numbers):
    try:
        v = claim.holds(numbers)
    except (TypeError, KeyError, ValueError):  # a number missing (a run failed): undecided
        return None
    return None if v is None else bool(v)


def verdict(claim, numbers, section=""):
    """{id, section, claim, verdict: "held" | "not held" | "n/a", evidence, numbers}."""
    v = _decide(claim, numbers)
    return {"id": claim.id, "section": section, "claim": claim.text,
            "verdict": {True: "held", False: "not held", None: "n/a"}[v],
            "evidence": render(claim.evidence, numbers),
            "numbers": {n: _plain(numbers[n]) for n in names(claim.evidence)}}


def section(exp, numbers):
    """The rendered section of an experiment: its rows and verdicts."""
    return {"id": exp.id, "title": render(exp.title, numbers), "figure": exp.figure,
            "commands": [render(c, numbers) for c in exp.commands],
            "rows": [(render(r.quantity, numbers), render(r.measured, numbers), r.paper)
                     for r in exp.rows(numbers)],
            "verdicts": [verdict(c, numbers, exp.id) for c in exp.claims],
            "notes": [render(n, numbers) for n in exp.notes],
            "closing": [render(n, numbers) for n in exp.closing]}


def _plain(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if hasattr(x, "item"):  # numpy scalar
        return _plain(x.item())
    return x


def write_verdicts(path, sections, options):
    """verdicts.json: the options the report was made with and every claim's verdict."""
    doc = {"options": options, "claims": [v for s in sections for v in s["verdicts"]]}
    with open(path, "w") as f:
        json.dump(doc, f, indent=2, allow_nan=False)
        f.write("\n")
    return doc


def read_verdicts(path):
    """The claims of a verdicts.json, {id: verdict dict}; ValueError names the file."""
    try:
        with open(path) as f:
            doc = json.load(f)
        return {c["id"]: c for c in doc["claims"]}
    except (ValueError, KeyError, TypeError) as e:
        raise ValueError(f"{path}: not a verdicts.json of fcswarm report ({e})") from None


def no_longer_held(previous, current):
    """The claims held in `previous` ({id: verdict}) whose verdict in `current` (a list of
    verdict dicts) is no longer "held". Claims not re-evaluated are not compared."""
    return [c for c in current if previous.get(c["id"], {}).get("verdict") == "held"
            and c["verdict"] != "held"]
