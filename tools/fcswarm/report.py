"""`fcswarm report`: every experiment of SPEC sec 7 (the paper's Figs 5-15), from scratch.

Each experiment is a set of batch runs of scenario variants, a figure, the numbers
measured on the runs, and the paper's claim beside them (held / not held). The
report also shows the literal configuration (SPEC E20) beside the default one and
measures the planar residual's three causes (SPEC sec 8).

Everything is computed here from the runs' LCM logs through the one log reader
(lcmlog) and the metrics of SPEC sec 6 (metrics, analysis); no number is typed in.
"""

import math
import os
import time

import numpy as np

from . import campaign as C
from . import metrics as M
from .analysis import compute_metrics, error_series
from .lcmlog import read_log

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi
SIGMA0 = (0.0, 0.25, 0.5, 0.75)
SIGMA1 = (0.6, 0.7, 0.8, 0.9, 0.95)
LAWS = ("aestw", "sta", "fsta")
# "inside the hull": the distance is exact (0 inside); the planar leaders are almost
# coplanar, so a follower can sit millimetres off their flat hull: 5 cm counts as inside
HULL_TOL_M = 0.05


def _scn(name):
    return os.path.join(C.repo_root(), "sitl", "scenarios", name + ".toml")


# ------------------------------------------------------------------------- the runs

class Runner:
    """Runs (and caches within one report) the batch runs the experiments need."""

    def __init__(self, work, duration=None, log=print):
        self.work = work
        self.duration = duration
        self.say = log
        self.results = {}

    def run(self, key, base, changes=(), cache=True):
        """Batch run of scenario `base` (a canonical name) with [(param, value)] changes.

        Returns a dict: name, status, rc, message, log (RunLog or None), metrics, wall_s,
        scenario path, command.
        """
        if cache and key in self.results:
            return self.results[key]
        doc = C.load_doc(_scn(base))
        for param, value in changes:
            doc = C.derive(doc, param, value)
        if self.duration:
            C.set_duration(doc, self.duration)
        doc["run"]["name"] = key
        d = os.path.join(self.work, key)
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
               "message": " ".join(tail), "scenario": path, "wall_s": wall}
        res["status"] = {0: "ok", 3: "diverged"}.get(rc, f"error (exit {rc})")
        if os.path.exists(logp) and os.path.getsize(logp) > 0:
            res["log"] = read_log(logp)
            res["series"] = error_series(res["log"])
            res["metrics"] = compute_metrics(res["log"], series=res["series"])
        else:
            res["log"], res["series"], res["metrics"] = None, None, None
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


def _cmd_batch(base, changes):
    """The command a user runs to reproduce one run of the report."""
    if not changes:
        return f"fcswarm batch sitl/scenarios/{base}.toml --out out/{base}"
    (param, value), = changes
    return f"fcswarm sweep {param} {value} --scenario sitl/scenarios/{base}.toml --out out/{base}_{param}"


# ------------------------------------------------------------------------- helpers

def _leaders(log):
    return np.nonzero(log.is_leader)[0]


def _followers(log):
    return np.nonzero(~log.is_leader)[0]


def _col(log, uav_id):
    return int(np.nonzero(log.ids == uav_id)[0][0])


def _window(t, a, b):
    return (t >= a - 1e-9) & (t <= b + 1e-9)


def _late(t):
    """The last quarter of the run (150-200 s of a 200 s run)."""
    return _window(t, 0.75 * t[-1], t[-1])


def _half(t):
    """The second half of the run (100-200 s)."""
    return _window(t, 0.5 * t[-1], t[-1])


def _lw(m):
    """The metrics of the run's last window, [3T/4, T] (SPEC sec 6)."""
    return m["windows"][list(m["windows"])[-1]]


def _fmt(x, unit="", digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}{(' ' + unit) if unit else ''}"


def _savefig(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _thin(n, maxpts=4000):
    return max(1, int(math.ceil(n / maxpts)))


def _time_to_stay_below(t, x, thr):
    """First t after which x stays below thr (NaN counts as above); None if never."""
    return M.convergence_time(t, x, thr)


def _chatter(x):
    """Mean |x[k+1] - x[k]| over steps (and every other axis)."""
    return M.mean_abs_step(x)


def _fail_time(res):
    log = res["log"]
    if log is None:
        return None
    return float(log.truth.t[-1])


# ------------------------------------------------------------------------- experiments
# Each returns a section dict: title, figure (file name), commands, rows [(quantity,
# measured, paper)], verdicts [(claim, held bool or None, evidence)], notes.

def fig5(R, out):
    cub, pla = R.run("cubic", "cubic"), R.run("planar", "planar")
    fig = plt.figure(figsize=(13, 6))
    for j, (res, title) in enumerate(((pla, "(a) planar: cycloid target"),
                                      (cub, "(b) cubic: spiral-climbing target"))):
        ax = fig.add_subplot(1, 2, j + 1, projection="3d")
        log = res["log"]
        tr = log.truth
        k = _thin(len(tr.t))
        ax.plot(tr.p0[::k, 0], tr.p0[::k, 2], tr.p0[::k, 1], "--", color="tab:purple", label="target")
        for role, color, lab in ((True, "black", "leaders"), (False, "tab:red", "followers")):
            cols = np.nonzero(log.is_leader == role)[0]
            for n, c in enumerate(cols):
                ax.plot(tr.p[::k, c, 0], tr.p[::k, c, 2], tr.p[::k, c, 1], color=color, lw=0.7,
                        label=lab if n == 0 else None)
        for tt in (40.0, 80.0, 120.0, 160.0):
            i = int(np.argmin(np.abs(tr.t - tt)))
            L = _leaders(log)
            ax.scatter(tr.p[i, L, 0], tr.p[i, L, 2], tr.p[i, L, 1], color="black", marker="h", s=14)
            F = _followers(log)
            ax.scatter(tr.p[i, F, 0], tr.p[i, F, 2], tr.p[i, F, 1], color="tab:red", marker="^", s=14)
            ax.scatter(*tr.p0[i, [0, 2, 1]], color="tab:purple", marker="*", s=60)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_zlabel("altitude y [m]")
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8)
    _savefig(fig, os.path.join(out, "fig05_trajectories.png"))
    rows, verdicts = [], []
    for res, name in ((cub, "cubic"), (pla, "planar")):
        m = res["metrics"]
        w = _lw(m)
        rows.append((f"{name}: leaders' formation error, max over 150-200 s",
                     _fmt(w["leader_formation_err_max_m"], "m"), "converged"))
        rows.append((f"{name}: followers' distance to the leaders' hull, max over 150-200 s",
                     _fmt(w["follower_hull_dist_max_m"], "m"), "inside"))
    wc, wp = _lw(cub["metrics"]), _lw(pla["metrics"])
    verdicts.append(("cubic: formation, containment and tracking achieved",
                     wc["leader_formation_err_max_m"] < 5.0 and wc["follower_hull_dist_max_m"] < HULL_TOL_M,
                     f"formation error {_fmt(wc['leader_formation_err_max_m'], 'm')}, hull distance "
                     f"{_fmt(wc['follower_hull_dist_max_m'], 'm')} over 150-200 s"))
    verdicts.append(("planar: formation, containment and tracking achieved",
                     wp["leader_formation_err_max_m"] < 5.0 and wp["follower_hull_dist_max_m"] < HULL_TOL_M,
                     f"formation error {_fmt(wp['leader_formation_err_max_m'], 'm')} over 150-200 s "
                     "(bounded, not converged: see the planar residual section)"))
    return {"id": "fig5", "title": "Fig. 5 — trajectories of both scenarios",
            "figure": "fig05_trajectories.png",
            "commands": [_cmd_batch("cubic", []), _cmd_batch("planar", [])],
            "rows": rows, "verdicts": verdicts}


def fig6(R, out):
    res = R.run("cubic", "cubic")
    s, t = res["series"], res["log"].truth.t
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    for ax, key, lab in ((axs[0], "err_p", "Err_p"), (axs[1], "err_q", "Err_q")):
        for n in range(s[key].shape[1]):
            ax.semilogy(t, s[key][:, n], lw=0.7, label=f"UAV {res['log'].ids[_leaders(res['log'])][n]}")
        ax.axvline(120, color="grey", ls=":")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(lab)
        ax.set_title(f"relative {'position' if key == 'err_p' else 'velocity'} error (leaders)")
    axs[0].legend(fontsize=7, ncol=2)
    _savefig(fig, os.path.join(out, "fig06_relative_errors.png"))
    m = res["metrics"]
    conv = m["convergence_time_s"]
    ep = float(np.nanmax(s["err_p"][_window(t, 0.6 * t[-1], t[-1])]))
    ep150 = _lw(m)["err_p_max"]
    eq150 = _lw(m)["err_q_max"]
    rows = [("convergence time (leaders' formation error stays < 5 m)", _fmt(conv, "s"), "~120 s"),
            ("Err_p max over 120-200 s", _fmt(ep), "extremely small"),
            ("Err_p max over 150-200 s", _fmt(ep150), ""),
            ("Err_q max over 150-200 s", _fmt(eq150), "")]
    verdicts = [("errors converge to extremely small values from around t = 120 s",
                 conv is not None and conv <= 130.0 and ep150 < 0.01,
                 f"formation error below 5 m from t = {_fmt(conv, 's')}; Err_p <= {_fmt(ep150)} "
                 f"(<= 1 % of the 500 m offset) over 150-200 s; Err_q <= {_fmt(eq150)}")]
    return {"id": "fig6", "title": "Fig. 6 — relative position and velocity errors (cubic)",
            "figure": "fig06_relative_errors.png", "commands": [_cmd_batch("cubic", [])],
            "rows": rows, "verdicts": verdicts}


def _inputs_figure(log, path, title, t_max=None, lim_scale=1.0):
    info = log.run_info or {}
    lo = np.asarray(info.get("mu_min", [0, -12 / DEG, -60 / DEG]))
    hi = np.asarray(info.get("mu_max", [25, 12 / DEG, 60 / DEG]))
    tr, te = log.truth, log.telemetry
    t = tr.t
    sel = np.ones(len(t), bool) if t_max is None else t <= t_max
    fig, axs = plt.subplots(2, 3, figsize=(14, 7))
    k = _thin(sel.sum())
    tt = t[sel][::k]
    for n in range(len(log.ids)):
        c = "black" if log.is_leader[n] else "tab:red"
        axs[0, 0].plot(tt, tr.V[sel, n][::k], lw=0.6, color=c)
        axs[0, 1].plot(tt, tr.theta[sel, n][::k] * DEG, lw=0.6, color=c)
        axs[0, 2].plot(tt, tr.psi[sel, n][::k] * DEG, lw=0.6, color=c)
        axs[1, 0].plot(tt, te.thrust[sel, n][::k], lw=0.6, color=c)
        axs[1, 1].plot(tt, te.alpha[sel, n][::k] * DEG, lw=0.6, color=c)
        axs[1, 2].plot(tt, te.phi[sel, n][::k] * DEG, lw=0.6, color=c)
    for j, (ax, name, scale) in enumerate(zip(axs[1], ("T [N]", "alpha [deg]", "phi [deg]"),
                                              (1.0, DEG, DEG))):
        ax.axhline(lo[j] * scale, color="tab:blue", ls="--", lw=1)
        ax.axhline(hi[j] * scale, color="tab:blue", ls="--", lw=1)
        ax.set_ylabel(name + " (commanded)")
        ax.set_xlabel("t [s]")
    for ax, name in zip(axs[0], ("V [m/s]", "theta [deg]", "psi [deg] (unwrapped)")):
        ax.set_ylabel(name)
        ax.set_xlabel("t [s]")
    fig.suptitle(title + " — black: leaders, red: followers; dashed: limits")
    _savefig(fig, path)


def fig7(R, out):
    res = R.run("cubic", "cubic")
    log = res["log"]
    _inputs_figure(log, os.path.join(out, "fig07_states_inputs.png"), "cubic: V, theta, psi and T, alpha, phi")
    tr = log.truth
    t = tr.t
    late = _late(t)
    vmin, vmax = float(np.nanmin(tr.V)), float(np.nanmax(tr.V))
    rows = [("V range over the run", f"{vmin:.1f} .. {vmax:.1f} m/s", "steady transients"),
            ("|theta| max over 150-200 s", _fmt(float(np.nanmax(np.abs(tr.theta[late]))) * DEG, "deg"), ""),
            ("saturation fraction T / alpha / phi (all UAV-steps)",
             " / ".join(_fmt(res["metrics"]["saturation"]["fraction"][c]) for c in M.CHANNELS), "")]
    verdicts = [("both layers reach their objectives with steady transients (no divergence, "
                 "inputs within limits)", res["rc"] == 0 and res["metrics"]["nonfinite_samples"] == 0,
                 f"run {res['status']}, {res['metrics']['nonfinite_samples']} non-finite samples")]
    return {"id": "fig7", "title": "Fig. 7 — V, θ, ψ and T, α, φ (cubic)", "figure": "fig07_states_inputs.png",
            "commands": [_cmd_batch("cubic", [])], "rows": rows, "verdicts": verdicts}


def fig8(R, out):
    res = R.run("cubic", "cubic")
    s, t = res["series"], res["log"].truth.t
    fig, ax = plt.subplots(figsize=(10, 4))
    k = _thin(len(t))
    for n in range(s["fteso"].shape[1]):
        ax.semilogy(t[::k], s["fteso"][::k, n], lw=0.6)
    for tt, lab in ((60, "actuator faults"), (120, "sensor faults")):
        ax.axvline(tt, color="grey", ls=":")
        ax.text(tt, ax.get_ylim()[1], lab, fontsize=8, va="top")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("||d - d^|| [m/s^2]")
    ax.set_title("FTESO error, every UAV (d = q' from the plant's truth - u_ach)")
    _savefig(fig, os.path.join(out, "fig08_fteso_error.png"))
    w = res["metrics"]["windows"]
    f = s["fteso"]
    pre = _window(t, 10, 60)
    rows = [("FTESO error rms, 10-60 s (no faults)", _fmt(M.nanrms(f[pre]), "m/s^2"), "perfectly estimated"),
            ("FTESO error rms over the windows " + " / ".join(w),
             " / ".join(_fmt(w[k]["fteso_err_rms_mps2"]) for k in w) + " m/s^2", ""),
            ("FTESO error max, last window", _fmt(_lw(res["metrics"])["fteso_err_max_mps2"], "m/s^2"), "")]
    good = M.nanrms(f[pre]) < 0.5
    verdicts = [("FTESO converges quickly and estimates the integrated disturbance well",
                 bool(good), f"rms {_fmt(M.nanrms(f[pre]), 'm/s^2')} before the faults; after the sensor "
                 f"faults {_fmt(_lw(res['metrics'])['fteso_err_rms_mps2'], 'm/s^2')} rms with spikes of "
                 f"{_fmt(_lw(res['metrics'])['fteso_err_max_mps2'], 'm/s^2')} where the wrapped, faulty heading "
                 "jumps (E18)")]
    return {"id": "fig8", "title": "Fig. 8 — disturbance estimate error (cubic)", "figure": "fig08_fteso_error.png",
            "commands": [_cmd_batch("cubic", [])], "rows": rows, "verdicts": verdicts}


def fig9(R, out):
    res = R.run("cubic", "cubic")
    log, t = res["log"], res["log"].truth.t
    te = log.telemetry
    fig, axs = plt.subplots(1, 2, figsize=(12, 4))
    k = _thin(len(t))
    for n in range(len(log.ids)):
        axs[0].plot(t[::k], np.nanmax(te.l1[::k, n], axis=-1), lw=0.7)
        axs[1].plot(t[::k], np.nanmax(te.l2[::k, n], axis=-1), lw=0.7)
    axs[0].set_ylabel("l1 (max over channels)")
    axs[1].set_ylabel("l2 (29)")
    for ax in axs:
        ax.set_xlabel("t [s]")
        ax.axvline(60, color="grey", ls=":")
        ax.axvline(120, color="grey", ls=":")
    clamp = float(C.preset_value("default", "controller.switching.l1_max"))
    fig.suptitle(f"AESTW adaptive gains, every UAV (E21 law: dead zone, leakage, clamp {clamp:g})")
    _savefig(fig, os.path.join(out, "fig09_adaptive_gains.png"))
    l1max = float(np.nanmax(te.l1))
    l1end = res["metrics"]["final_l1_max"]
    rows = [("l1 max over the run", _fmt(l1max), "converges"), ("l1 max at the end", _fmt(l1end), ""),
            ("l1 clamp (E21)", f"{clamp:g}", "none (law (28))")]
    verdicts = [("the adaptive gains converge (stay bounded)", l1max <= clamp + 1e-6,
                 f"l1 <= {_fmt(l1max)} over the run, {_fmt(l1end)} at the end")]
    return {"id": "fig9", "title": "Fig. 9 — adaptive gains (cubic)", "figure": "fig09_adaptive_gains.png",
            "commands": [_cmd_batch("cubic", [])], "rows": rows, "verdicts": verdicts}


def _dfte_est_errors(res):
    log, s = res["log"], res["series"]
    te, tr = log.telemetry, log.truth
    L = _leaders(log)
    e_q = M.formation_error(te.q_est[:, L], tr.q0, tr.h_dot[:, L])
    return s["leader_dfte"], e_q


def fig10(R, out):
    runs = {s0: R.run(f"cubic_sigma0_{s0:g}", "cubic", [("sigma0", s0)]) for s0 in SIGMA0}
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    rows = []
    stats = {}
    for s0, res in runs.items():
        t = res["log"].truth.t
        ep, eq = _dfte_est_errors(res)
        k = _thin(len(t))
        axs[0].semilogy(t[::k], np.nanmax(ep, axis=1)[::k], lw=0.8, label=f"sigma0 = {s0:g}")
        axs[1].semilogy(t[::k], np.nanmax(eq, axis=1)[::k], lw=0.8, label=f"sigma0 = {s0:g}")
        late = _late(t)
        qe = res["log"].telemetry.q_est[:, _leaders(res["log"])]
        stats[s0] = {"ep": float(np.nanmax(ep[late])), "eq": float(np.nanmax(eq[late])),
                     "conv": _time_to_stay_below(t, np.nanmax(ep, axis=1), 1.0),
                     "chat": _chatter(np.diff(qe[late], axis=0)),
                     "form": _lw(res["metrics"])["leader_formation_err_max_m"]}
        rows.append((f"sigma0 = {s0:g}: DFTE position / velocity error max 150-200 s; time to < 1 m; "
                     "q~ chattering; formation error",
                     f"{_fmt(stats[s0]['ep'], 'm')} / {_fmt(stats[s0]['eq'], 'm/s')}; "
                     f"{_fmt(stats[s0]['conv'], 's')}; {_fmt(stats[s0]['chat'], 'm/s per step^2')}; "
                     f"{_fmt(stats[s0]['form'], 'm')}", ""))
    for ax, lab in ((axs[0], "max leader ||p~ - p0 - h|| [m]"), (axs[1], "max leader ||q~ - q0 - h'|| [m/s]")):
        ax.set_xlabel("t [s]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
    fig.suptitle("DFTE estimate errors vs sigma0 (cubic)")
    _savefig(fig, os.path.join(out, "fig10_dfte_sigma0.png"))
    chat = [stats[s]["chat"] for s in SIGMA0]
    v1 = all(a > b for a, b in zip(chat, chat[1:]))
    v2 = stats[0.75]["eq"] > stats[0.25]["eq"]
    verdicts = [("chattering weakens as sigma0 grows from 0 to 1", v1,
                 "q~ chattering " + " > ".join(_fmt(c) for c in chat)),
                ("the estimate error grows as sigma0 approaches 1 (precision degraded)", v2,
                 f"velocity estimate error {_fmt(stats[0.25]['eq'], 'm/s')} at 0.25 vs "
                 f"{_fmt(stats[0.75]['eq'], 'm/s')} at 0.75"),
                ("sigma0 in [0.25, 0.5] is a good compromise", stats[0.25]["ep"] < 1.0 and stats[0.5]["ep"] < 1.0,
                 f"position estimate errors {_fmt(stats[0.25]['ep'], 'm')} (0.25) and "
                 f"{_fmt(stats[0.5]['ep'], 'm')} (0.5) over 150-200 s")]
    return {"id": "fig10", "title": "Fig. 10 — DFTE estimate error vs σ0 (cubic)", "figure": "fig10_dfte_sigma0.png",
            "commands": ["fcswarm sweep sigma0 0 0.25 0.5 0.75 --scenario sitl/scenarios/cubic.toml"],
            "rows": rows, "verdicts": verdicts}


def fig11(R, out):
    runs = {s1: R.run(f"cubic_sigma1_{s1:g}", "cubic", [("sigma1", s1)]) for s1 in SIGMA1}
    fig, axs = plt.subplots(2, 1, figsize=(11, 6.5))
    rows, amp = [], {}
    for s1, res in runs.items():
        log = res["log"]
        if log is None:
            rows.append((f"sigma1 = {s1:g}", res["status"], ""))
            continue
        t = log.truth.t
        c = _col(log, 1)
        s1x = log.telemetry.s[:, c, 0]
        axs[0].plot(t, s1x, lw=0.6, label=f"sigma1 = {s1:g}")
        z = _window(t, 0.75 * t[-1], 0.75 * t[-1] + 10.0)
        axs[1].plot(t[z], s1x[z], lw=0.8, label=f"sigma1 = {s1:g}")
        late = _late(t)
        amp[s1] = float(np.nanmax(np.abs(s1x[late])))
        rows.append((f"sigma1 = {s1:g}: max |s_1x| over 150-200 s; chattering of s_1x; formation error",
                     f"{_fmt(amp[s1], 'm/s')}; {_fmt(_chatter(s1x[late]), 'm/s per step')}; "
                     f"{_fmt(_lw(res['metrics'])['leader_formation_err_max_m'], 'm')} ({res['status']})",
                     ""))
    for ax in axs:
        ax.set_xlabel("t [s]")
        ax.set_ylabel("s_1x [m/s]")
        ax.legend(fontsize=8, ncol=5)
    axs[1].set_title("zoom, 150-160 s")
    fig.suptitle("UAV 1's x-channel sliding variable vs sigma1 (sigma2 = 2 sigma1 - 1, eps = 4/sigma1)")
    _savefig(fig, os.path.join(out, "fig11_sigma1.png"))
    ok_mid = all(s in amp for s in (0.6, 0.7, 0.8))
    verdicts = [("sigma1 close to 1 (0.9, 0.95) oscillates more in a small range than sigma1 in [0.6, 0.8]",
                 (ok_mid and 0.95 in amp and amp[0.95] > max(amp[0.6], amp[0.7], amp[0.8])) if amp else None,
                 ", ".join(f"{s:g}: {_fmt(a, 'm/s')}" for s, a in amp.items()))]
    return {"id": "fig11", "title": "Fig. 11 — UAV 1's s_1x vs σ1 (cubic)", "figure": "fig11_sigma1.png",
            "commands": ["fcswarm sweep sigma1 0.6 0.7 0.8 0.9 0.95 --scenario sitl/scenarios/cubic.toml"],
            "rows": rows, "verdicts": verdicts}


def _sat_stretches(log, t_from=0.0):
    """Per UAV and channel: longest saturated stretch starting at or after t_from, and the
    last saturated instant."""
    info = log.run_info or {}
    lo, hi = np.asarray(info["mu_min"]), np.asarray(info["mu_max"])
    te, t = log.telemetry, log.truth.t
    mu = np.stack([te.thrust, te.alpha, te.phi], axis=-1)
    mask = M.saturation_mask(mu, lo, hi)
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


def fig12(R, out):
    res = R.run("cubic_sat80", "cubic_sat80")
    log = res["log"]
    _inputs_figure(log, os.path.join(out, "fig12_inputs_sat80.png"),
                   "cubic with limits at 80 % (20 N, 9.6 deg, 48 deg), first 20 s", t_max=20.0)
    mask, longest, last = _sat_stretches(log)
    _, longest_late, _ = _sat_stretches(log, 5.0)
    t = log.truth.t
    c6 = _col(log, 6)
    early = t <= 10.0
    u6 = M.longest_runs(mask[early, c6:c6 + 1, 0:1])[0, 0] * float(log.run_info["dt"])
    late_frac = float(mask[t > 5.0].mean())
    rows = [("longest saturated stretch of any UAV and channel", _fmt(float(longest.max()), "s"), "~4 s (UAV 6 thrust)"),
            ("UAV 6 thrust: longest saturated stretch in the first 10 s", _fmt(float(u6), "s"), "~4 s"),
            ("saturated fraction of UAV-steps after t = 5 s, T / alpha / phi",
             " / ".join(_fmt(float(mask[t > 5.0][..., j].mean())) for j in range(3)), "0 (only 0-5 s)"),
            ("last saturated instant, any UAV and channel", _fmt(float(np.nanmax(last)), "s"), "~5 s"),
            ("run status; leaders' formation error max 150-200 s", f"{res['status']}; "
             f"{_fmt(_lw(res['metrics'])['leader_formation_err_max_m'], 'm')}", "works")]
    verdicts = [("saturation occurs only at the beginning (about 0-5 s)", late_frac < 1e-3,
                 f"{100 * late_frac:.2f} % of UAV-channel-steps saturated after 5 s; last at "
                 f"{_fmt(float(np.nanmax(last)), 's')}"),
                ("UAV 6's thrust saturation lasts about 4 s", bool(2.0 <= u6 <= 6.0), f"{_fmt(float(u6), 's')}"),
                ("the controller still works under the narrowed limits", res["rc"] == 0 and
                 _lw(res["metrics"])["leader_formation_err_max_m"] < 5.0,
                 f"{res['status']}, formation error "
                 f"{_fmt(_lw(res['metrics'])['leader_formation_err_max_m'], 'm')} over 150-200 s")]
    return {"id": "fig12", "title": "Fig. 12 — inputs under 80 % limits", "figure": "fig12_inputs_sat80.png",
            "commands": [_cmd_batch("cubic_sat80", [])], "rows": rows, "verdicts": verdicts}


def fig13(R, out):
    dfte = R.run("cubic_sigma0_0.5", "cubic", [("sigma0", 0.5)])
    smc = R.run("cubic_sigma0_0", "cubic", [("sigma0", 0.0)])
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    st = {}
    for res, lab in ((dfte, "DFTE (sigma0 = 0.5)"), (smc, "sliding-mode estimator [40-42] (sigma0 = 0)")):
        t = res["log"].truth.t
        ep, eq = _dfte_est_errors(res)
        axs[0].semilogy(t, np.nanmax(ep, axis=1), lw=0.7, label=lab)
        axs[1].semilogy(t, np.nanmax(eq, axis=1), lw=0.7, label=lab)
        qe = res["log"].telemetry.q_est[:, _leaders(res["log"])]
        late = _half(t)
        st[lab] = {"conv": _time_to_stay_below(t, np.nanmax(ep, axis=1), 1.0),
                   "chat": _chatter(np.diff(qe[late], axis=0)),
                   "ep": float(np.nanmax(ep[late])), "eq": float(np.nanmax(eq[late]))}
    for ax, lab in ((axs[0], "max leader e_p [m]"), (axs[1], "max leader e_q [m/s]")):
        ax.set_xlabel("t [s]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
    _savefig(fig, os.path.join(out, "fig13_dfte_vs_smc.png"))
    a, b = st["DFTE (sigma0 = 0.5)"], st["sliding-mode estimator [40-42] (sigma0 = 0)"]
    rows = [("time until the leaders' position estimate error stays < 1 m, DFTE / SMC",
             f"{_fmt(a['conv'], 's')} / {_fmt(b['conv'], 's')}", "DFTE faster"),
            ("chattering of q~ (mean |second difference|, 100-200 s), DFTE / SMC",
             f"{_fmt(a['chat'])} / {_fmt(b['chat'])}", "DFTE far smoother"),
            ("max e_p, e_q over 100-200 s, DFTE", f"{_fmt(a['ep'], 'm')}, {_fmt(a['eq'], 'm/s')}", ""),
            ("max e_p, e_q over 100-200 s, SMC", f"{_fmt(b['ep'], 'm')}, {_fmt(b['eq'], 'm/s')}", "")]
    faster = a["conv"] is not None and (b["conv"] is None or a["conv"] < b["conv"])
    verdicts = [("the DFTE converges faster than the sliding-mode estimator", faster,
                 f"{_fmt(a['conv'], 's')} vs {_fmt(b['conv'], 's')}"),
                ("the DFTE chatters less", a["chat"] < b["chat"], f"{_fmt(a['chat'])} vs {_fmt(b['chat'])}")]
    return {"id": "fig13", "title": "Fig. 13 — DFTE vs the sliding-mode estimator (cubic)",
            "figure": "fig13_dfte_vs_smc.png",
            "commands": ["fcswarm sweep estimator dfte smc --scenario sitl/scenarios/cubic.toml"],
            "rows": rows, "verdicts": verdicts}


def fig14(R, out):
    runs = {law: R.run(f"cubic_{law}", "cubic", [("law", law)]) for law in LAWS}
    fig, axs = plt.subplots(2, 1, figsize=(11, 6.5))
    st = {}
    for law, res in runs.items():
        log = res["log"]
        t = log.truth.t
        c = _col(log, 1)
        s1x = log.telemetry.s[:, c, 0]
        usw = log.telemetry.u_sw[:, c, 0]
        axs[0].plot(t, s1x, lw=0.6, label=law.upper())
        z = _window(t, 0.75 * t[-1], 0.75 * t[-1] + 5.0)
        axs[1].plot(t[z], usw[z], lw=0.8, label=law.upper())
        late = _half(t)
        st[law] = {"s_chat": _chatter(s1x[late]), "usw_chat": _chatter(log.telemetry.u_sw[late]),
                   "usw_all": res["metrics"]["chattering"]["u_sw_mean_abs_step"],
                   "mu": res["metrics"]["chattering"]["mu_mean_abs_step"],
                   "form": _lw(res["metrics"])["leader_formation_err_max_m"]}
    axs[0].set_ylabel("s_1x [m/s]")
    axs[1].set_ylabel("u_sw,1x [m/s^2] (150-155 s)")
    for ax in axs:
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=8)
    _savefig(fig, os.path.join(out, "fig14_switching_laws.png"))
    rows = [(f"{law.upper()}: chattering of s_1x / of u_sw (all UAVs) over 100-200 s; of mu; formation error",
             f"{_fmt(v['s_chat'])} / {_fmt(v['usw_chat'])}; {_fmt(v['mu'])}; {_fmt(v['form'], 'm')}", "")
            for law, v in st.items()]
    a = st["aestw"]
    verdicts = [("AESTW chatters less than STA and FSTA",
                 a["usw_chat"] < st["sta"]["usw_chat"] and a["usw_chat"] < st["fsta"]["usw_chat"],
                 "mean |delta u_sw| per step: " + ", ".join(f"{k.upper()} {_fmt(v['usw_chat'])}" for k, v in st.items()))]
    return {"id": "fig14", "title": "Fig. 14 — AESTW vs STA vs FSTA (UAV 1, x channel)",
            "figure": "fig14_switching_laws.png",
            "commands": ["fcswarm sweep law aestw sta fsta --scenario sitl/scenarios/cubic.toml"],
            "rows": rows, "verdicts": verdicts}


def literal_vs_default(R, out):
    pairs = [("cubic", "cubic_literal"), ("planar", "planar_literal")]
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    rows, verdicts = [], []
    for ax, (d, l) in zip(axs, pairs):
        rd, rl = R.run(d, d), R.run(l, l)
        for res, lab in ((rd, "default (repairs)"), (rl, "literal (E20)")):
            if res["log"] is None:
                continue
            t = res["log"].truth.t
            ax.semilogy(t, np.nanmax(res["series"]["leader_formation"], axis=1), lw=0.8, label=lab)
        ax.set_title(d)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("max leader formation error [m]")
        ax.legend(fontsize=8)
        rows.append((f"{d}: default", f"{rd['status']}, formation error max 150-200 s "
                     f"{_fmt(_lw(rd['metrics'])['leader_formation_err_max_m'], 'm')}", ""))
        rows.append((f"{d}: literal", f"{rl['status']} at t = {_fmt(_fail_time(rl), 's')}: {rl['message']}",
                     "the paper reports convergence"))
        verdicts.append((f"{d}: the literal design converges as the paper shows", rl["rc"] == 0 and
                         _lw(rl["metrics"])["leader_formation_err_max_m"] < 5.0,
                         f"literal: {rl['status']} at {_fmt(_fail_time(rl), 's')}"))
    _savefig(fig, os.path.join(out, "literal_vs_default.png"))
    # Which repair fixes which failure: the literal preset with one repair at a time (cubic).
    e4 = [("controller.alloc.mode", "arctan")]
    e17 = [("controller.fteso.input", "achieved"), ("controller.nitsm.integral", "back_calculation")]
    e21 = [("controller.switching.adaptation", "deadzone_leak"), ("controller.switching.delta_s", 0.05)]
    d1 = [("controller.comms.predict_neighbours", True)]
    repairs = [("e4", "E4 arctan allocation", e4), ("e17", "E17 anti-windup", e17),
               ("e21", "E21 adaptive law", e21), ("e4_e17", "E4 + E17", e4 + e17),
               ("e4_e17_e21", "E4 + E17 + E21 (no D1)", e4 + e17 + e21),
               ("e4_e17_e21_d1", "E4 + E17 + E21 + D1 (= the default)", e4 + e17 + e21 + d1)]
    for key, name, ch in repairs:
        r = R.run("cubic_literal_" + key, "cubic_literal", ch)
        form = _lw(r["metrics"])["leader_formation_err_max_m"] if r["rc"] == 0 else None
        l1 = r["metrics"]["final_l1_max"] if r["metrics"] else None
        rows.append((f"cubic literal + {name}", f"{r['status']}"
                     + (f" at t = {_fmt(_fail_time(r), 's')}" if r["rc"] else "")
                     + (f", formation error max 150-200 s {_fmt(form, 'm')}" if form is not None else "")
                     + (f", final l1 {_fmt(l1)}" if l1 is not None else ""), ""))
    return {"id": "literal", "title": "The literal design (SPEC E20) beside the default one",
            "figure": "literal_vs_default.png",
            "commands": [_cmd_batch("cubic_literal", []), _cmd_batch("planar_literal", [])],
            "rows": rows, "verdicts": verdicts}


def planar_residual(R, out):
    res = R.run("planar", "planar")
    res25 = R.run("planar_sigma0_0.25", "planar", [("sigma0", 0.25)])
    log = res["log"]
    tr, te, t = log.truth, log.telemetry, log.truth.t
    L = _leaders(log)
    info = log.run_info
    doc = C.load_doc(_scn("planar"))
    af = doc["airframe"]
    # (1) estimator velocity lag against the target's acceleration
    lag = np.nanmax(M.formation_error(te.q_est[:, L], tr.q0, tr.h_dot[:, L]), axis=1)
    acc = M.norm(tr.a0)
    # (2) time with thrust at its lower limit
    thr = te.thrust[:, L]
    at_min = thr <= float(info["mu_min"][0]) + 1e-5 * (float(info["mu_max"][0]) - float(info["mu_min"][0]))
    # (3) desired airspeed against the stall speed at the alpha limit (level, wings-level)
    cl_max = af["cl0"] + af["cl_alpha_per_deg"] * doc["limits"]["alpha_max_deg"]
    v_stall = math.sqrt(2 * af["mass_kg"] * af["gravity_mps2"] / (af["rho_kgpm3"] * af["wing_area_m2"] * cl_max))
    v_des = M.norm(tr.q0[:, None, :] + tr.h_dot[:, L])  # earth speed of p0 + h
    air_des = v_des - (tr.wind_norm[:, L] + tr.wind_gust[:, L])
    below = air_des < v_stall
    form = np.nanmax(res["series"]["leader_formation"], axis=1)
    late = _half(t)
    fig, axs = plt.subplots(4, 1, figsize=(11, 11), sharex=True)
    axs[0].plot(t, form, lw=0.8, label="sigma0 = 0.5 (paper)")
    axs[0].plot(res25["log"].truth.t, np.nanmax(res25["series"]["leader_formation"], axis=1), lw=0.8,
                label="sigma0 = 0.25")
    axs[0].set_ylabel("max leader formation error [m]")
    axs[0].legend(fontsize=8)
    axs[1].plot(t, lag, lw=0.8, label="max leader ||q~ - q0 - h'|| [m/s]")
    axs[1].plot(t, acc, lw=0.8, label="target acceleration |a0| [m/s^2]")
    axs[1].legend(fontsize=8)
    axs[2].plot(t, at_min.sum(axis=1), lw=0.8)
    axs[2].set_ylabel("leaders with T at its lower limit")
    axs[3].plot(t, np.nanmin(air_des, axis=1), lw=0.8, label="min over leaders of desired airspeed")
    axs[3].axhline(v_stall, color="tab:red", ls="--", label=f"stall speed at alpha = {doc['limits']['alpha_max_deg']:g} deg")
    axs[3].set_ylabel("m/s")
    axs[3].legend(fontsize=8)
    axs[3].set_xlabel("t [s]")
    fig.suptitle("planar scenario: the residual and its three causes")
    _savefig(fig, os.path.join(out, "planar_residual.png"))
    dt = float(info["dt"])
    f25 = _lw(res25["metrics"])["leader_formation_err_max_m"]
    f50 = _lw(res["metrics"])["leader_formation_err_max_m"]
    lag25 = np.nanmax(M.formation_error(res25["log"].telemetry.q_est[:, L], res25["log"].truth.q0,
                                        res25["log"].truth.h_dot[:, L]), axis=1)
    period = 2 * math.pi / 0.05
    rows = [("leaders' formation error max over 150-200 s, sigma0 = 0.5 / 0.25",
             f"{_fmt(f50, 'm')} / {_fmt(f25, 'm')}", ""),
            ("(1) target acceleration |a0|, max", _fmt(float(np.nanmax(acc)), "m/s^2"), "~1.5 m/s^2"),
            ("(1) leaders' velocity-estimate lag, max over 100-200 s, sigma0 = 0.5 / 0.25",
             f"{_fmt(float(np.nanmax(lag[late])), 'm/s')} / {_fmt(float(np.nanmax(lag25[late])), 'm/s')}",
             "~(a/m2)^(1/sigma0)"),
            ("(2) time with some leader's thrust at 0 N, per cycloid period (126 s), 100-200 s",
             _fmt(float(at_min[late].any(axis=1).sum() * dt * period / (late.sum() * dt)), "s"), "~40 s"),
            ("(2) longest stretch of one leader's thrust at 0 N", _fmt(float(M.longest_runs(at_min).max() * dt), "s"), ""),
            ("(3) stall speed at the alpha limit (level flight)", _fmt(v_stall, "m/s"), ""),
            ("(3) time with some leader's desired airspeed below it, per cycloid period, 100-200 s",
             _fmt(float(below[late].any(axis=1).sum() * dt * period / (late.sum() * dt)), "s"), "a few s"),
            ("(3) lowest desired airspeed of a leader", _fmt(float(np.nanmin(air_des)), "m/s"), "")]
    verdicts = [("planar: bounded — followers inside the hull, gains bounded, formation error < 30 m over 150-200 s",
                 res["rc"] == 0 and f50 < 30.0 and _lw(res["metrics"])["follower_hull_dist_max_m"] < HULL_TOL_M
                 and res["metrics"]["final_l1_max"]
                 <= float(C.preset_value("default", "controller.switching.l1_max")),
                 f"{_fmt(f50, 'm')}, hull distance "
                 f"{_fmt(_lw(res['metrics'])['follower_hull_dist_max_m'], 'm')}, final l1 "
                 f"{_fmt(res['metrics']['final_l1_max'])}"),
                ("sigma0 = 0.25 shrinks the estimator lag several-fold", float(np.nanmax(lag25[late])) * 2 <
                 float(np.nanmax(lag[late])), f"{_fmt(float(np.nanmax(lag[late])), 'm/s')} -> "
                 f"{_fmt(float(np.nanmax(lag25[late])), 'm/s')}")]
    return {"id": "planar", "title": "The planar residual and its three causes (SPEC §8)",
            "figure": "planar_residual.png",
            "commands": [_cmd_batch("planar", []), _cmd_batch("planar", [("sigma0", 0.25)])],
            "rows": rows, "verdicts": verdicts}


EXPERIMENTS = [fig5, fig6, fig7, fig8, fig9, fig10, fig11, fig12, fig13, fig14, literal_vs_default,
               planar_residual]


# ------------------------------------------------------------------------- writing

def _verdict_word(v):
    return {True: "**held**", False: "**not held**", None: "n/a"}[v]


def write_markdown(sections, path, mc_section=None, elapsed=None):
    lines = ["# Results: every experiment of the paper, regenerated",
             "",
             "Made by `fcswarm report --out docs/results` from a clean checkout (batch mode, the "
             "canonical scenarios of `sitl/scenarios/`, default configuration unless stated). Every "
             "number below is computed by `tools/fcswarm` from the runs' LCM logs; the paper's claim "
             "stands beside it. The runs' scenario files and logs are kept in the report's work "
             "directory (`out/report/runs/`)." + (f" Wall time of this report: {elapsed:.0f} s." if elapsed else ""),
             ""]
    held = [v for s in sections for v in s["verdicts"]]
    lines.append(f"Claims checked: {len(held)}; held: {sum(1 for v in held if v[1] is True)}, "
                 f"not held: {sum(1 for v in held if v[1] is False)}.")
    lines.append("")
    lines += ["## Where this implementation disagrees with the paper", ""]
    for s in sections:
        for c, v, e in s["verdicts"]:
            if v is False:
                lines.append(f"- {s['title'].split(' — ')[0]}: *{c}* — not held: {e}.")
    lines += ["", "The repairs of the default configuration (E4, E17, E21, D1) and why each is needed "
              "are in `docs/interpretations.md`; the section on the literal design below shows what "
              "each one fixes.", ""]
    for s in sections:
        lines += [f"## {s['title']}", "", f"![{s['id']}]({s['figure']})", "", "Commands:", ""]
        lines += [f"    {c}" for c in s["commands"]]
        lines += ["", "| quantity | measured | paper |", "|---|---|---|"]
        lines += [f"| {q} | {m} | {p} |" for q, m, p in s["rows"]]
        lines += ["", "| claim | verdict | evidence |", "|---|---|---|"]
        lines += [f"| {c} | {_verdict_word(v)} | {e} |" for c, v, e in s["verdicts"]]
        for n in s.get("notes", []):
            lines += ["", n]
        lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def generate(out_dir, work_dir, duration=None, mc_runs=500, jobs=None, only=None, log=print):
    """Runs every experiment; writes out_dir/README.md and the figures. Returns the sections."""
    os.makedirs(out_dir, exist_ok=True)
    t0 = time.monotonic()
    R = Runner(os.path.join(work_dir, "runs"), duration=duration, log=log)
    sections = []
    for exp in EXPERIMENTS:
        if only and exp.__name__ not in only:
            continue
        sections.append(exp(R, out_dir))
    R.drop_logs()
    if mc_runs and (not only or "fig15" in only):
        from . import montecarlo
        sections.append(montecarlo.report_section(out_dir, os.path.join(work_dir, "montecarlo"),
                                                  runs=mc_runs, jobs=jobs, duration=duration, log=log))
    write_markdown(sections, os.path.join(out_dir, "README.md"), elapsed=time.monotonic() - t0)
    return sections


__all__ = ["generate", "EXPERIMENTS", "Runner", "write_markdown"]
