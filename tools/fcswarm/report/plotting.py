"""The report's figures (Figs 5-15, the literal design, the planar residual).

Each takes the experiment's runs {key: result}, its numbers (measures) and the PNG path.
Time plots mark the fault onsets of the run's own scenario (plots.fault_onsets); the
figure of a claim draws the claim's threshold and puts the claim's quantity first.
"""

import numpy as np

from .. import plots as P
from .claims import fmt
from .measures import (DEG, ESTIMATE_CLAIM_M, FORMATION_CLAIM_M, LAWS, RELATIVE_CLAIM, SIGMA0,
                       SIGMA1, planar_causes, sigma0_key)
from .runs import column, dfte_errors, followers, leaders, saturation, window

plt = P.plt


def _thin(n, maxpts=4000):
    return max(1, int(np.ceil(n / maxpts)))


def _faults(ax, res, label=True):
    log = res["log"]
    P.mark_faults(ax, P.fault_onsets(log), float(log.truth.t[-1]), label=label)


def _threshold(ax, y, text):
    ax.axhline(y, color="black", ls="--", lw=1.2, gid="threshold", label=text)


def trajectories(runs, numbers, path):
    fig = plt.figure(figsize=(13, 6))
    for j, (key, title) in enumerate((("planar", "(a) planar: cycloid target"),
                                      ("cubic", "(b) cubic: spiral-climbing target"))):
        ax = fig.add_subplot(1, 2, j + 1, projection="3d")
        log = runs[key]["log"]
        tr = log.truth
        k = _thin(len(tr.t))
        ax.plot(tr.p0[::k, 0], tr.p0[::k, 2], tr.p0[::k, 1], "--", color="tab:purple", label="target")
        for role, color, lab in ((True, "black", "leaders"), (False, "tab:red", "followers")):
            for n, c in enumerate(np.nonzero(log.is_leader == role)[0]):
                ax.plot(tr.p[::k, c, 0], tr.p[::k, c, 2], tr.p[::k, c, 1], color=color, lw=0.7,
                        label=lab if n == 0 else None)
        for tt in np.linspace(0.2, 0.8, 4) * tr.t[-1]:
            i = int(np.argmin(np.abs(tr.t - tt)))
            L, F = leaders(log), followers(log)
            ax.scatter(tr.p[i, L, 0], tr.p[i, L, 2], tr.p[i, L, 1], color="black", marker="h", s=14)
            ax.scatter(tr.p[i, F, 0], tr.p[i, F, 2], tr.p[i, F, 1], color="tab:red", marker="^", s=14)
            ax.scatter(*tr.p0[i, [0, 2, 1]], color="tab:purple", marker="*", s=60)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_zlabel("altitude y [m]")
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8)
    P._save(fig, path)


def relative_errors(runs, numbers, path):
    res = runs["cubic"]
    s, log = res["series"], res["log"]
    t = log.truth.t
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, key, lab in ((axs[0], "err_p", "Err_p = ||p - p0 - h|| / ||h||"),
                         (axs[1], "err_q", "Err_q = ||q - q0 - h'|| / ||h'||")):
        for n in range(s[key].shape[1]):
            ax.semilogy(t, s[key][:, n], lw=0.7, label=f"UAV {log.ids[leaders(log)][n]}")
        _threshold(ax, RELATIVE_CLAIM, f"claim: {100 * RELATIVE_CLAIM:g} %")
        _faults(ax, res)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(lab)
        ax.set_title(f"relative {'position' if key == 'err_p' else 'velocity'} error (leaders)")
    axs[0].legend(fontsize=7, ncol=2)
    P._save(fig, path)


def _inputs(fig, axs, res, title):
    """V, theta, psi (top) and commanded / applied T, alpha, phi with the limits (bottom)."""
    log = res["log"]
    lo, hi = (np.asarray(v, float) for v in P._limits(log))
    tr = log.truth
    t = tr.t
    k = _thin(len(t))
    for n in range(len(log.ids)):
        c = "black" if log.is_leader[n] else "tab:red"
        axs[0, 0].plot(t[::k], tr.V[::k, n], lw=0.6, color=c)
        axs[0, 1].plot(t[::k], tr.theta[::k, n] * DEG, lw=0.6, color=c)
        axs[0, 2].plot(t[::k], tr.psi[::k, n] * DEG, lw=0.6, color=c)
        for j, scale in enumerate((1.0, DEG, DEG)):
            axs[1, j].plot(t[::k], tr.mu_cmd[::k, n, j] * scale, lw=0.6, color=c)
            axs[1, j].plot(t[::k], tr.mu_applied[::k, n, j] * scale, lw=0.5, color=c, ls=":", alpha=0.7)
    for j, (ax, name, scale) in enumerate(zip(axs[1], ("T [N]", "alpha [deg]", "phi [deg]"), (1.0, DEG, DEG))):
        span = (hi[j] - lo[j]) * scale
        ax.axhspan(lo[j] * scale - span, lo[j] * scale, color="tab:blue", alpha=0.12, gid="limit_shade")
        ax.axhspan(hi[j] * scale, hi[j] * scale + span, color="tab:blue", alpha=0.12, gid="limit_shade")
        data = np.concatenate([tr.mu_cmd[..., j].ravel(), tr.mu_applied[..., j].ravel()]) * scale
        data = data[np.isfinite(data)]
        top, bot = max(hi[j] * scale, data.max()), min(lo[j] * scale, data.min())
        ax.set_ylim(bot - 0.05 * (top - bot), top + 0.05 * (top - bot))
        ax.set_ylabel(name)
    for ax, name in zip(axs[0], ("V [m/s]", "theta [deg]", "psi [deg] (unwrapped)")):
        ax.set_ylabel(name)
    for ax in axs.flat:
        ax.set_xlabel("t [s]")
        _faults(ax, res, label=ax is axs[0, 0])
    if axs[0, 0].get_legend_handles_labels()[0]:
        axs[0, 0].legend(fontsize=7)
    fig.suptitle(title + " — black: leaders, red: followers; inputs solid commanded, dotted applied; "
                 "shaded: outside the limits")


def states_inputs(runs, numbers, path):
    fig, axs = plt.subplots(2, 3, figsize=(15, 7.5))
    _inputs(fig, axs, runs["cubic"], "cubic: V, theta, psi and T, alpha, phi")
    P._save(fig, path)


def fteso(runs, numbers, path):
    res = runs["cubic"]
    s, t = res["series"], res["log"].truth.t
    fig, ax = plt.subplots(figsize=(10, 4))
    k = _thin(len(t))
    for n in range(s["fteso"].shape[1]):
        ax.semilogy(t[::k], s["fteso"][::k, n], lw=0.6)
    _faults(ax, res)
    ax.legend(fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("||d - d^|| [m/s^2]")
    ax.set_title("FTESO error, every UAV (d = q' from the plant's truth - u_ach)")
    P._save(fig, path)


def gains(runs, numbers, path):
    res = runs["cubic"]
    log, t = res["log"], res["log"].truth.t
    te = log.telemetry
    fig, axs = plt.subplots(1, 2, figsize=(12, 4))
    k = _thin(len(t))
    for n in range(len(log.ids)):
        axs[0].plot(t[::k], np.nanmax(te.l1[::k, n], axis=-1), lw=0.7)
        axs[1].plot(t[::k], np.nanmax(te.l2[::k, n], axis=-1), lw=0.7)
    _threshold(axs[0], numbers["l1_clamp"], f"clamp l1_max = {numbers['l1_clamp']:g} (E21)")
    axs[0].set_ylabel("l1 (max over channels)")
    axs[1].set_ylabel("l2 = (29) of l1 (max over channels)")
    for ax in axs:
        ax.set_xlabel("t [s]")
        _faults(ax, res)
        ax.legend(fontsize=8)
    fig.suptitle("AESTW adaptive gains, every UAV (E21 law: dead zone, leakage, clamp)")
    P._save(fig, path)


def _estimate_errors(items, path, title):
    """The leaders' DFTE position and velocity estimate errors of each (run, label)."""
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for res, label in items:
        t = res["log"].truth.t
        k = _thin(len(t))
        for ax, e in zip(axs, dfte_errors(res)):
            ax.semilogy(t[::k], np.nanmax(e, axis=1)[::k], lw=0.8, label=label)
    _threshold(axs[0], ESTIMATE_CLAIM_M, f"{ESTIMATE_CLAIM_M:g} m (convergence time)")
    for ax, lab in ((axs[0], "max leader ||p~ - p0 - h|| [m]"), (axs[1], "max leader ||q~ - q0 - h'|| [m/s]")):
        _faults(ax, items[0][0], label=False)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
    fig.suptitle(title + "; dash-dot: fault onsets")
    P._save(fig, path)


def dfte_sigma0(runs, numbers, path):
    _estimate_errors([(runs[sigma0_key("cubic", s0)], f"sigma0 = {s0:g}") for s0 in SIGMA0], path,
                     "DFTE (16) estimate errors vs sigma0 (cubic, extensions off)")


def sigma1(runs, numbers, path):
    fig, axs = plt.subplots(2, 1, figsize=(11, 7))
    for s1 in SIGMA1:
        res = runs[f"cubic_sigma1_{s1:g}"]
        if res["log"] is None:
            continue
        log = res["log"]
        t = log.truth.t
        s1x = log.telemetry.s[:, column(log, 1), 0]
        axs[0].plot(t, s1x, lw=0.6, label=f"sigma1 = {s1:g}")
        z = window(t, 0.75 * t[-1], 0.75 * t[-1] + 10.0)
        axs[1].plot(t[z], s1x[z], lw=0.8, label=f"sigma1 = {s1:g}")
    _faults(axs[0], runs["cubic_sigma1_0.8"], label=False)
    for ax in axs:
        ax.set_xlabel("t [s]")
        ax.set_ylabel("s_1x [m/s]")
        ax.legend(fontsize=8, ncol=5)
    axs[0].set_title("whole run (dash-dot: fault onsets)")
    axs[1].set_title("zoom on the start of the last quarter, where the claim's amplitude is measured")
    fig.suptitle("UAV 1's x-channel sliding variable vs sigma1 (sigma2 = 2 sigma1 - 1, eps = 4/sigma1)")
    P._save(fig, path)


def saturation80(runs, numbers, path):
    """The whole run: states, inputs with the limits, and how many UAVs are saturated per
    channel at each instant (the claim: only at the beginning)."""
    res = runs["cubic_sat80"]
    log = res["log"]
    fig = plt.figure(figsize=(15, 10))
    gs = fig.add_gridspec(3, 3, height_ratios=[1, 1, 0.8])
    axs = np.array([[fig.add_subplot(gs[r, c]) for c in range(3)] for r in range(2)])
    _inputs(fig, axs, res, "cubic with limits at 80 %, the whole run")
    mask, _, _ = saturation(log)
    t = log.truth.t
    ax = fig.add_subplot(gs[2, :])
    for j, name in enumerate(("T", "alpha", "phi")):
        tt, vv = P._envelope(t, mask[:, :, j].sum(axis=1).astype(float))
        ax.plot(tt, vv, lw=0.8, drawstyle="steps-post", label=name)
    ax.axvspan(0, 5.0, color="grey", alpha=0.15, label="claim: saturation only in 0-5 s")
    _faults(ax, res, label=False)
    ax.set_xlim(0, t[-1])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("UAVs saturated")
    ax.legend(fontsize=8, ncol=4)
    ax.set_title(f"saturated UAVs per channel; last saturated instant {fmt(numbers['last'], 's')}")
    P._save(fig, path)


def dfte_vs_smc(runs, numbers, path):
    _estimate_errors([(runs["cubic_sigma0_0.5"], "DFTE (sigma0 = 0.5)"),
                      (runs["cubic_sigma0_0"], "sliding-mode estimator [40-42] (sigma0 = 0)")], path,
                     "DFTE vs the sliding-mode estimator (cubic)")


def switching_laws(runs, numbers, path):
    """First (the claim's quantity): the chattering of u_sw of every UAV per law; then
    UAV 1's u_sw,x over 5 s, and its s_1x over the run."""
    fig = plt.figure(figsize=(11, 9))
    gs = fig.add_gridspec(3, 1, height_ratios=[1.2, 1, 1])
    a0, a1, a2 = (fig.add_subplot(gs[i]) for i in range(3))
    vals = [numbers[f"usw_chat_{law}"] for law in LAWS]
    a0.bar([law.upper() for law in LAWS], vals, color=["tab:blue", "tab:orange", "tab:green"], gid="claim_bars")
    for i, v in enumerate(vals):
        a0.annotate(f"{v:.3g}", (i, v), ha="center", va="bottom", fontsize=9)
    a0.set_ylabel("mean |delta u_sw| per step [m/s^2]")
    a0.set_title("the claim: chattering of u_sw, all UAVs and channels, second half of the run")
    for law in LAWS:
        res = runs[f"cubic_{law}"]
        log = res["log"]
        t = log.truth.t
        c = column(log, 1)
        z = window(t, 0.75 * t[-1], 0.75 * t[-1] + 1.0)
        a1.plot(t[z], log.telemetry.u_sw[z, c, 0], lw=0.8, label=law.upper())
        a2.plot(t, log.telemetry.s[:, c, 0], lw=0.6, label=law.upper())
    _faults(a2, runs["cubic_aestw"], label=False)
    a1.set_ylabel("u_sw,1x [m/s^2]")
    a1.set_title("UAV 1, x channel: u_sw over 1 s at the start of the last quarter")
    a2.set_ylabel("s_1x [m/s]")
    a2.set_title("UAV 1, x channel: s over the run (dash-dot: fault onsets)")
    for ax in (a1, a2):
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=8)
    P._save(fig, path)


def literal(runs, numbers, path):
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, d in zip(axs, ("cubic", "planar")):
        for key, lab in ((d, "default (repairs)"), (d + "_literal", "literal (E20)")):
            res = runs[key]
            if res["log"] is None:
                continue
            t = res["log"].truth.t
            ax.semilogy(t, np.nanmax(res["series"]["leader_formation"], axis=1), lw=0.8, label=lab)
        _threshold(ax, FORMATION_CLAIM_M, f"{FORMATION_CLAIM_M:g} m")
        _faults(ax, runs[d], label=False)
        ax.set_title(d)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("max leader formation error [m]")
        ax.legend(fontsize=8)
    P._save(fig, path)


def planar_residual(runs, numbers, path):
    """One quantity, one unit, per panel: the residual, then its three causes."""
    res = runs["planar"]
    r50, r25 = runs[sigma0_key("planar", 0.5)], runs[sigma0_key("planar", 0.25)]
    t = res["log"].truth.t
    c = planar_causes(res)
    fig, axs = plt.subplots(5, 1, figsize=(11, 13), sharex=True)
    axs[0].plot(t, np.nanmax(res["series"]["leader_formation"], axis=1), lw=0.8, label="default (X1 + X2 + X3)")
    for r, lab in ((r50, "(16), extensions off, sigma0 = 0.5 (paper)"), (r25, "(16), extensions off, sigma0 = 0.25")):
        axs[0].plot(r["log"].truth.t, np.nanmax(r["series"]["leader_formation"], axis=1), lw=0.8, label=lab)
    _threshold(axs[0], numbers["bound_m"], f"bound of the claim {numbers['bound_m']:g} m")
    axs[0].set_yscale("log")
    axs[0].set_ylabel("formation error, max leader [m]")
    axs[1].plot(t, c["lag"], lw=0.8, label="default (X2)")
    for r, lab in ((r50, "(16), sigma0 = 0.5"), (r25, "(16), sigma0 = 0.25")):
        axs[1].plot(r["log"].truth.t, planar_causes(r)["lag"], lw=0.8, label=lab)
    axs[1].set_ylabel("(1) lag ||q~ - q0 - h'|| [m/s]")
    axs[2].plot(t, c["acc"], lw=0.8, color="tab:purple", label="target |a0|")
    axs[2].set_ylabel("(1) target |a0| [m/s^2]")
    axs[3].plot(t, c["at_min"].sum(axis=1), lw=0.8, drawstyle="steps-post", label="leaders at T_min")
    axs[3].set_ylabel("(2) leaders at T_min [UAVs]")
    axs[4].plot(t, np.nanmin(c["air_des"], axis=1), lw=0.8, label="min over leaders of desired airspeed")
    axs[4].axhline(c["v_stall"], color="tab:red", ls="--", label=f"stall speed at alpha = {c['alpha_max_deg']:g} deg")
    axs[4].set_ylabel("(3) desired airspeed [m/s]")
    axs[4].set_xlabel("t [s]")
    axs[1].set_title("(1) the DFTE's velocity estimate lags the accelerating target", fontsize=9)
    axs[3].set_title("(2) thrust at its lower limit: a fixed-wing slows down by drag only", fontsize=9)
    axs[4].set_title("(3) the formation asks for less than the stall speed", fontsize=9)
    for ax in axs:
        _faults(ax, res, label=ax is axs[0])
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    fig.suptitle("planar scenario: the residual and its three causes")
    P._save(fig, path)


def montecarlo(runs, numbers, path):
    """UAV 1's error envelope over the runs, and the histogram of the claim's quantity (the
    leaders' error, max over the last quarter) against the 5 m of the claim."""
    t, E = numbers["envelope"]
    fig, axs = plt.subplots(1, 2, figsize=(13, 4.8))
    if t is not None:
        for row in E[: min(len(E), 60)]:
            axs[0].semilogy(t, row, color="grey", lw=0.3, alpha=0.5)
        axs[0].semilogy(t, np.nanmax(E, axis=0), color="tab:red", lw=1.2, label="max over runs")
        axs[0].semilogy(t, np.nanpercentile(E, 95, axis=0), color="tab:orange", lw=1.0, label="95th percentile")
        axs[0].semilogy(t, np.nanmedian(E, axis=0), color="black", lw=1.2, label="median")
        axs[0].semilogy(t, np.nanmin(E, axis=0), color="tab:blue", lw=1.0, label="min")
        axs[0].axvspan(0.75 * t[-1], t[-1], color="grey", alpha=0.12, label="last quarter (the claim's window)")
        _threshold(axs[0], FORMATION_CLAIM_M, f"{FORMATION_CLAIM_M:g} m")
        axs[0].set_title(f"UAV 1's formation error over {len(E)} Monte Carlo runs (random fault onsets)")
        axs[0].legend(fontsize=7)
    axs[0].set_xlabel("t [s]")
    axs[0].set_ylabel("UAV 1 ||p - p0 - h|| [m]")
    fin = np.array([np.nan if v is None else v for v in numbers["last_quarter_m"]], float)
    ok = np.isfinite(fin)
    if ok.any():
        axs[1].hist(fin[ok], bins=40, color="tab:gray")
    axs[1].axvline(FORMATION_CLAIM_M, color="black", ls="--", lw=1.2, gid="threshold",
                   label=f"{FORMATION_CLAIM_M:g} m: {numbers['under5']} of {numbers['runs']} runs under it")
    axs[1].set_xlabel("leaders' formation error, max over the last quarter of the run [m]")
    axs[1].set_ylabel("runs")
    axs[1].set_title("per run: the leaders' largest error over the last quarter")
    axs[1].legend(fontsize=8)
    P._save(fig, path)
