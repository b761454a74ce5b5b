"""The batch runs of the report: scenario variants run once per report and cached, the
command a user types to reproduce each, and the time windows the claims are measured on."""

import math
import os
import time

import numpy as np

from .. import campaign as C
from .. import metrics as M
from ..analysis import compute_metrics, error_series
from ..lcmlog import read_log


def scenario_path(name):
    return os.path.join(C.repo_root(), "sitl", "scenarios", name + ".toml")


class Runner:
    """Runs (and caches within one report) the batch runs the experiments need, and holds
    the options of the report (duration, Monte Carlo runs and jobs, work directory)."""

    def __init__(self, work, duration=None, mc_runs=500, jobs=None, log=print):
        self.work = work
        self.duration = duration
        self.mc_runs = mc_runs
        self.jobs = jobs
        self.say = log
        self.results = {}

    def run(self, key, base, changes=(), cache=True):
        """Batch run of scenario `base` (a canonical name) with [(param, value)] changes.

        Returns a dict: name, status, rc, message, log (RunLog or None), series, metrics,
        wall_s, scenario path.
        """
        if cache and key in self.results:
            return self.results[key]
        doc = variant(base, changes, key, self.duration)
        d = os.path.join(self.work, "runs", key)
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, "scenario.toml")
        C.write_scenario(doc, path, header=[f"fcswarm report run {key}: {base}.toml with "
                                            + (", ".join(f"{p} = {v}" for p, v in changes)
                                               or "no change")])
        logp = os.path.join(d, "run.lcmlog")
        t0 = time.monotonic()
        rc, tail = C.run_batch(path, logp)
        wall = time.monotonic() - t0
        res = {"name": key, "base": base, "changes": list(changes), "rc": rc,
               "message": " ".join(tail), "scenario": path, "wall_s": wall,
               "status": {0: "ok", 3: "diverged"}.get(rc, f"error (exit {rc})")}
        res.update(loaded(logp))
        self.say(f"report: run {key}: {res['status']} in {wall:.1f} s "
                 f"{res['message'] if rc else ''}".rstrip())
        self.results[key] = res
        return res

    def drop_logs(self, keep=()):
        """Frees the decoded logs no later experiment needs."""
        for k, r in self.results.items():
            if k not in keep:
                r["log"] = None
                r["series"] = None


def variant(base, changes, name, duration=None):
    """The scenario document of canonical `base` with [(param, value)] changes, run name
    `name`, and the report's duration if it has one."""
    doc = C.load_doc(scenario_path(base))
    for param, value in changes:
        doc = C.derive(doc, param, value)
    if duration:
        C.set_duration(doc, duration)
    doc["run"]["name"] = name
    return doc


def loaded(log_path):
    """{"log", "series", "metrics"} of a run's log (all None without a log)."""
    if os.path.exists(log_path) and os.path.getsize(log_path) > 0:
        log = read_log(log_path)
        series = error_series(log)
        return {"log": log, "series": series, "metrics": compute_metrics(log, series=series)}
    return {"log": None, "series": None, "metrics": None}


def batch_command(base, changes=()):
    """The command a user runs to reproduce one run of the report: with several changes,
    one `fcswarm sweep` per change, each on the scenario the previous one wrote."""
    if not changes:
        return f"fcswarm batch sitl/scenarios/{base}.toml --out out/{base}"
    scenario, stem, out, cmds = f"sitl/scenarios/{base}.toml", base, f"out/{base}", []
    for param, value in changes:
        out = f"{out}_{param}"
        cmds.append(f"fcswarm sweep {param} {value} --scenario {scenario} --out {out}")
        scenario = f"{out}/{stem}_{param.replace('.', '_')}_{value}/scenario.toml"
        stem = "scenario"
    return " && ".join(cmds)


# ------------------------------------------------------------------------- helpers

def leaders(log):
    return np.nonzero(log.is_leader)[0]


def followers(log):
    return np.nonzero(~log.is_leader)[0]


def column(log, uav_id):
    return int(np.nonzero(log.ids == uav_id)[0][0])


def window(t, a, b):
    return (t >= a - 1e-9) & (t <= b + 1e-9)


def last_quarter(t):
    """The last quarter of the run (150-200 s of a 200 s run)."""
    return window(t, 0.75 * t[-1], t[-1])


def second_half(t):
    """The second half of the run (100-200 s)."""
    return window(t, 0.5 * t[-1], t[-1])


def last_window(m):
    """The metrics of the run's last window, [3T/4, T] (SPEC sec 6)."""
    return m["windows"][list(m["windows"])[-1]]


def end_time(res):
    """The last simulated instant of a run (where a diverged run stopped)."""
    return None if res["log"] is None else float(res["log"].truth.t[-1])


def chatter(x):
    """Mean |x[k+1] - x[k]| over steps (and every other axis)."""
    return M.mean_abs_step(x)


def dfte_errors(res):
    """The leaders' DFTE position and velocity estimate errors, (K, leaders) each."""
    log, s = res["log"], res["series"]
    te, tr = log.telemetry, log.truth
    L = leaders(log)
    return s["leader_dfte"], M.formation_error(te.q_est[:, L], tr.q0, tr.h_dot[:, L])


def saturation(log, t_from=0.0):
    """Per UAV and channel: the saturation mask (K, N, 3), the longest saturated stretch
    starting at or after t_from [s], and the last saturated instant (NaN: never)."""
    info = log.run_info or {}
    lo, hi = np.asarray(info["mu_min"]), np.asarray(info["mu_max"])
    te, t = log.telemetry, log.truth.t
    mask = M.saturation_mask(np.stack([te.thrust, te.alpha, te.phi], axis=-1), lo, hi)
    dt = float(info.get("dt", 0.01))
    sel = t >= t_from
    longest = M.longest_runs(mask[sel]) * dt if sel.any() else np.zeros(mask.shape[1:])
    last = np.full(mask.shape[1:], np.nan)
    for n in range(mask.shape[1]):
        for j in range(3):
            idx = np.nonzero(mask[:, n, j])[0]
            if len(idx):
                last[n, j] = t[idx[-1]]
    return mask, longest, last


def finite_or_none(x):
    x = None if x is None else float(x)
    return x if x is not None and math.isfinite(x) else None
