"""The network degradation experiment of `fcswarm report` (issue 9, section 2): the leaders'
formation error (max and RMS over the last quarter) and the convergence time against the
radio's loss and latency ([network] loss_prob, delay_s), cubic and planar, with and without
the delay compensation D1 (controller.comms.predict_neighbours); the canonical impaired
scenarios (cubic_lossy: 20 % loss, 0.05 s + 0.02 s jitter, an outage and a crash;
cubic_crash: a 5 s crash on a perfect radio) against the 2x and 20 s targets.

Cost: 2 scenarios x 2 predictions x 9 radio settings + 4 canonical runs = 40 batch runs of
200 s. They run `jobs` at a time in processes (the batch and the analysis both in
parallel), each logging every LOG_EVERY-th step (0.1 s: the errors are smooth at that
scale, and the decoded log is ten times smaller); the numbers are fcswarm analyze's
metrics (analysis.compute_metrics) of those logs, so the max is over 0.1 s samples and the
times have 0.1 s resolution.
"""

import concurrent.futures as cf
import os
import tempfile
import time

import numpy as np

from .. import campaign as C
from .claims import Claim, Experiment, Row
from .measures import FORMATION_CLAIM_M
from .runs import variant

LOSS = (0.0, 0.1, 0.2, 0.3, 0.5)        # network.loss_prob, at delay 0
DELAY = (0.0, 0.05, 0.1, 0.2, 0.5)      # network.delay_s [s], at loss 0
SCENARIOS = ("cubic", "planar")
PREDICT = (True, False)
LOG_EVERY = 10
TARGET_RATIO = 2.0       # 20 % loss + 0.05 s keeps the cubic error <= 2x the loss-free one
RECOVERY_TARGET_S = 20.0  # a UAV crashed 5 s is back under 5 m within 20 s of its restart
PREDICT_KEY = "controller.comms.predict_neighbours"


def _tag(predict):
    return "pred" if predict else "nopred"


def grid_points():
    """The radio settings of each scenario: the loss axis (delay 0) and the delay axis
    (loss 0), sharing the perfect radio."""
    return [(loss, 0.0) for loss in LOSS] + [(0.0, d) for d in DELAY if d > 0.0]


def grid_key(base, predict, loss, delay):
    return f"{base}_{_tag(predict)}_loss{loss:g}_delay{delay:g}"


def grid_runs():
    """[(key, base, [(param, value)])] of the degradation grid."""
    return [(grid_key(b, p, loss, d), b,
              [(PREDICT_KEY, p), ("network.loss_prob", loss), ("network.delay_s", d)])
             for b in SCENARIOS for p in PREDICT for loss, d in grid_points()]


def canonical_runs():
    return [("cubic_lossy_pred", "cubic_lossy", [(PREDICT_KEY, True)]),
            ("cubic_lossy_nopred", "cubic_lossy", [(PREDICT_KEY, False)]),
            ("cubic_crash_pred", "cubic_crash", [(PREDICT_KEY, True)]),
            ("cubic_crash_nopred", "cubic_crash", [(PREDICT_KEY, False)])]


def run_task(scenario_text, log_every=LOG_EVERY):
    """One run: fcswarm-batch logging every log_every-th step, analysed. Returns
    {"rc", "status", "message", "metrics" (or None), "t", "form_max" (the leaders' max
    formation error per sample), "crash" ({uav: (t, error)} of the crashed UAVs)}."""
    from ..analysis import compute_metrics, error_series
    from ..lcmlog import read_log
    with tempfile.TemporaryDirectory(prefix="fcswarm-degradation-") as d:
        path, logp = os.path.join(d, "scenario.toml"), os.path.join(d, "run.lcmlog")
        with open(path, "w", encoding="utf-8") as f:
            f.write(scenario_text)
        rc, tail = C.run_batch(path, logp, log_every=log_every)
        out = {"rc": rc, "status": {0: "ok", 3: "diverged"}.get(rc, f"error (exit {rc})"),
               "message": " ".join(tail) if rc else "", "metrics": None, "t": None,
               "form_max": None, "crash": {}}
        if not (os.path.exists(logp) and os.path.getsize(logp) > 0):
            return out
        log = read_log(logp)
        s = error_series(log)
        out["metrics"] = compute_metrics(log, series=s)
        form = s["leader_formation"]
        out["t"] = log.truth.t.tolist()
        out["form_max"] = np.nanmax(form, axis=1).tolist() if form.shape[1] else None
        leaders = list(s["roles"].leaders)
        ids = [int(i) for i in log.ids]
        for c in out["metrics"]["network"]["crash_recovery"]:
            col = ids.index(c["uav"]) if c["uav"] in ids else None
            if col is not None and col in leaders:
                out["crash"][c["uav"]] = form[:, leaders.index(col)].tolist()
        return out


def _fit_events(doc, duration):
    """The report's shorter duration (tests), with the scenario's outages and crashes at
    the same fractions of the run (a crash must restart before the end)."""
    if not duration:
        return doc
    scale = float(duration) / float(doc["run"]["duration_s"])
    C.set_duration(doc, duration)
    for kind, keys in (("outage", ("from_s", "to_s")), ("crash", ("at_s", "restart_s"))):
        for ev in doc.get("network", {}).get(kind, []):
            for k in keys:
                ev[k] = float(ev[k]) * scale
    return doc


def run_all(R, specs):
    """Every (key, base, changes) of specs, R.jobs at a time in processes; {key: result}."""
    texts = {}
    for key, base, changes in specs:
        doc = _fit_events(variant(base, changes, key), R.duration)
        texts[key] = C.scenario_text(doc, header=[f"fcswarm report network run {key}: {base}.toml with "
                                                  + ", ".join(f"{p} = {v}" for p, v in changes)])
    jobs = max(1, R.jobs or os.cpu_count() or 1)
    out = {}
    with cf.ProcessPoolExecutor(max_workers=jobs) as ex:
        futs = {ex.submit(run_task, text): key for key, text in texts.items()}
        for fut in cf.as_completed(futs):
            key = futs[fut]
            out[key] = fut.result()
            R.say(f"report: network run {key}: {out[key]['status']} {out[key]['message']}".rstrip())
    return out


def _last(m, name):
    if m is None:
        return None
    w = m["windows"]
    v = w[list(w)[-1]][name]
    return None if v is None else float(v)


def _crash(m):
    cr = (m or {}).get("network", {}).get("crash_recovery") or [{}]
    return cr[0]


def measure(runs, R):
    t0 = time.monotonic()
    res = run_all(R, grid_runs() + canonical_runs())
    n = {"_results": res, "loss_list": ", ".join(f"{100 * x:g} %" for x in LOSS),
         "delay_list": ", ".join(f"{x:g} s" for x in DELAY), "target_ratio": TARGET_RATIO,
         "recovery_target_s": RECOVERY_TARGET_S, "threshold_m": FORMATION_CLAIM_M}
    for key, r in res.items():
        m = r["metrics"]
        n[f"{key}_status"] = r["status"]
        n[f"{key}_max"] = _last(m, "leader_formation_err_max_m")
        n[f"{key}_rms"] = _last(m, "leader_formation_err_rms_m")
        n[f"{key}_conv"] = None if m is None else m["convergence_time_s"]
    for p in PREDICT:
        key = f"cubic_crash_{_tag(p)}"
        c = _crash(res[key]["metrics"])
        n[f"{key}_recovery"] = c.get("first_below_after_restart_s")
        n[f"{key}_settled"] = c.get("stays_below_after_restart_s")
        c = _crash(res[f"cubic_lossy_{_tag(p)}"]["metrics"])
        n[f"cubic_lossy_{_tag(p)}_recovery"] = c.get("first_below_after_restart_s")
        n[f"cubic_lossy_{_tag(p)}_settled"] = c.get("stays_below_after_restart_s")
    free = n[f"{grid_key('cubic', True, 0.0, 0.0)}_max"]
    n["cubic_free_max"] = free
    n["cubic_lossy_bound"] = None if free is None else TARGET_RATIO * free
    n["wall_s"] = time.monotonic() - t0
    n["runs"] = len(res)
    return n


def _ratio_holds(n):
    return n["cubic_lossy_pred_max"] <= TARGET_RATIO * n["cubic_free_max"]


def _cell(key):
    return f"{{{key}_max|m}} / {{{key}_rms|m}}, {{{key}_conv|s}}"


def rows(n):
    out = []
    for b in SCENARIOS:
        for loss, d in grid_points():
            kp, kn = grid_key(b, True, loss, d), grid_key(b, False, loss, d)
            out.append(Row(f"{b}: loss {100 * loss:g} %, delay {d:g} s — max / RMS over the last quarter, "
                           "convergence; with D1; without", f"{_cell(kp)}; {_cell(kn)}"))
    out.append(Row("cubic_lossy (20 %, 0.05 s + 0.02 s jitter, outage, crash) — with D1; without",
                   f"{_cell('cubic_lossy_pred')}; {_cell('cubic_lossy_nopred')}",
                   f"<= {TARGET_RATIO:g}x the loss-free cubic"))
    out.append(Row("cubic_crash: UAV 5 under 5 m after its restart (first / for good) — with D1; without",
                   "{cubic_crash_pred_recovery|s} / {cubic_crash_pred_settled|s}; "
                   "{cubic_crash_nopred_recovery|s} / {cubic_crash_nopred_settled|s}",
                   f"within {RECOVERY_TARGET_S:g} s"))
    out.append(Row("cubic_lossy: UAV 5 under 5 m after its restart (first / for good) — with D1; without",
                   "{cubic_lossy_pred_recovery|s} / {cubic_lossy_pred_settled|s}; "
                   "{cubic_lossy_nopred_recovery|s} / {cubic_lossy_nopred_settled|s}"))
    out.append(Row("wall time of the experiment ({runs} runs, this machine)", "{wall_s|s}"))
    return out


def plot(runs, n, path):
    from .. import plots as P
    plt = P.plt
    res = n["_results"]
    fig, axs = plt.subplots(2, 3, figsize=(16, 8.5))
    styles = {("cubic", True): ("C0", "-"), ("cubic", False): ("C0", "--"),
              ("planar", True): ("C1", "-"), ("planar", False): ("C1", "--")}
    for (b, p), (color, ls) in styles.items():
        lab = f"{b}, {'with' if p else 'without'} D1"
        for col, (xs, point, unit, scale) in enumerate(((LOSS, lambda x: (x, 0.0), "loss [%]", 100.0),
                                                        (DELAY, lambda x: (0.0, x), "delay [s]", 1.0))):
            keys = [grid_key(b, p, *point(x)) for x in xs]
            for row, what in enumerate(("max", "rms")):
                y = [np.nan if n.get(f"{k}_{what}") is None else n[f"{k}_{what}"] for k in keys]
                ax = axs[row, col]
                ax.semilogy([scale * x for x in xs], y, color=color, ls=ls, marker="o", label=lab)
                ax.set_xlabel(unit)
                ax.set_ylabel(f"formation error, {what.upper()} [m]")
    for ax in axs[:, :2].ravel():
        ax.axhline(n["cubic_lossy_bound"] or np.nan, color="black", ls=":", lw=1,
                   label=f"{TARGET_RATIO:g}x the loss-free cubic")
    for key, color in (("cubic_crash_pred", "C2"), ("cubic_crash_nopred", "C3"),
                       ("cubic_lossy_pred", "C4"), ("cubic_lossy_nopred", "C5")):
        r = res.get(key)
        if r and r["crash"]:
            uav, err = next(iter(r["crash"].items()))
            axs[0, 2].semilogy(r["t"], err, color=color, lw=0.8, label=f"{key}: UAV {uav}")
        if r and r["form_max"]:
            axs[1, 2].semilogy(r["t"], r["form_max"], color=color, lw=0.8, label=key)
    axs[0, 2].axhline(FORMATION_CLAIM_M, color="black", ls="--", lw=1, label="5 m")
    axs[0, 2].set_xlim(95, 140)
    axs[0, 2].set_ylabel("crashed UAV's formation error [m]")
    axs[1, 2].set_ylabel("leaders' max formation error [m]")
    for ax in axs[:, 2]:
        ax.set_xlabel("t [s]")
    for ax in axs.ravel():
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle("Degradation under a lossy, late radio: the leaders' formation error over the last quarter "
                 "(loss at delay 0, delay at loss 0; solid: D1 prediction on, dashed: off)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


NETWORK = Experiment(
    "network", "Degradation under loss and delay, crash recovery (issue 9)", "network_degradation.png",
    [], measure, plot, rows,
    [Claim("network.lossy_2x", "20 % loss with 0.05 s delay (cubic_lossy) keeps the cubic formation error within "
                               f"{TARGET_RATIO:g}x the loss-free one",
           _ratio_holds,
           "cubic_lossy {cubic_lossy_pred_max|m} against the loss-free {cubic_free_max|m} (bound "
           "{cubic_lossy_bound|m}); without D1 {cubic_lossy_nopred_max|m}"),
     Claim("network.crash_recovery", f"a UAV whose flight computer crashed for 5 s is back under 5 m formation error "
                                     f"within {RECOVERY_TARGET_S:g} s of its restart (cubic_crash)",
           lambda n: n["cubic_crash_pred_settled"] <= RECOVERY_TARGET_S,
           "under 5 m {cubic_crash_pred_recovery|s} after the restart, for good after "
           "{cubic_crash_pred_settled|s}; in cubic_lossy {cubic_lossy_pred_settled|s}"),
     Claim("network.prediction", "the delay compensation D1 lowers the cubic formation error at every latency",
           lambda n: all(n[f"{grid_key('cubic', True, 0.0, d)}_max"] < n[f"{grid_key('cubic', False, 0.0, d)}_max"]
                         for d in DELAY),
           ", ".join(f"{d:g} s: {{{grid_key('cubic', True, 0.0, d)}_max|m}} vs "
                     f"{{{grid_key('cubic', False, 0.0, d)}_max|m}}" for d in DELAY))],
    ["fcswarm sweep network.loss_prob " + " ".join(f"{x:g}" for x in LOSS) + " --scenario sitl/scenarios/cubic.toml",
     "fcswarm sweep network.delay_s " + " ".join(f"{x:g}" for x in DELAY) + " --scenario sitl/scenarios/cubic.toml",
     "fcswarm batch sitl/scenarios/cubic_lossy.toml --out out/cubic_lossy",
     "fcswarm batch sitl/scenarios/cubic_crash.toml --out out/cubic_crash"],
    [f"Runs log every {LOG_EVERY}th step (0.1 s); the errors and times are measured on those samples. "
     "The loss axis is at delay 0, the delay axis at loss 0; loss and delay together are cubic_lossy."])
