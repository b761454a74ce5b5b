"""Figures of one run (matplotlib, Agg backend): 3-D trajectories, errors, states and
commands with their limits, FTESO error, adaptive gains, sliding variables and the
neighbour links (message age, dropped messages) vs time.

Every figure is a PNG, and a PDF next to it when pdf=True. Lines are decimated to at most
_MAX_POINTS points: the trajectory and the error plots take every k-th sample, the time
series of a single UAV keep each bucket's min and max (so that a one-step spike, e.g. a
missing neighbour message, stays visible).
"""

import math
import os
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

_MAX_POINTS = 4000  # per line: plots of 20,000-step runs stay light
HULL_FLOOR_M = 1e-3  # a follower inside the hull (distance 0) is drawn at this floor


def _every(n):
    return max(1, int(np.ceil(n / _MAX_POINTS)))


def _save(fig, path, pdf=False):
    """Writes fig to path (PNG) and, with pdf, to path with .pdf; returns the paths."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    out = [path]
    if pdf:
        out.append(os.path.splitext(path)[0] + ".pdf")
        fig.savefig(out[-1])
    plt.close(fig)
    return out


def trajectory_png(log, path, pdf=False):
    """Target, leaders and followers in 3-D; altitude (y) is the vertical axis."""
    tr = log.truth
    k = _every(len(tr.t))
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")

    def line(xyz, **kw):
        xyz = xyz[::k]
        return ax.plot(xyz[:, 0], xyz[:, 2], xyz[:, 1], **kw)

    line(tr.p0, color="tab:purple", lw=1.5, ls="--", label="target")
    ax.scatter(*tr.p0[-1, [0, 2, 1]], color="tab:purple", marker="*", s=120)
    for role, color, marker, label in ((True, "black", "h", "leaders"),
                                       (False, "tab:red", "^", "followers")):
        cols = np.nonzero(log.is_leader == role)[0]
        for j, c in enumerate(cols):
            line(tr.p[:, c], color=color, lw=0.8, alpha=0.8, label=label if j == 0 else None)
            end = tr.p[np.isfinite(tr.p[:, c]).all(-1), c]
            if len(end):
                ax.scatter(*end[-1, [0, 2, 1]], color=color, marker=marker, s=30)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_zlabel("altitude y [m]")
    info = log.run_info or {}
    ax.set_title(f"{info.get('scenario', '')} trajectories (t = {tr.t[0]:g} .. {tr.t[-1]:g} s)")
    ax.legend(loc="upper left")
    return _save(fig, path, pdf)


def errors_png(series, path, threshold=None, pdf=False):
    """Leaders' formation error and followers' hull distance vs time, log y."""
    t = series["t"]
    R = series["roles"]
    k = _every(len(t))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for j, c in enumerate(R.leaders):
        e = series["leader_formation"][::k, j]
        a1.semilogy(t[::k], np.where(e > 0, e, np.nan), lw=0.8, label=f"UAV {R.ids[c]}")
    if threshold:
        a1.axhline(threshold, color="gray", ls=":", lw=1, label=f"{threshold:g} m")
    a1.set_ylabel("formation error ||p - p0 - h|| [m]")
    a1.set_title("leaders: formation error")
    a1.legend(fontsize=7, ncol=3)
    for j, c in enumerate(R.followers):
        d = series["follower_hull"][::k, j]
        a2.semilogy(t[::k], np.maximum(d, HULL_FLOOR_M), lw=0.8, label=f"UAV {R.ids[c]}")
    a2.set_ylabel("distance to leaders' hull [m]")
    a2.set_title(f"followers: distance to the leaders' convex hull (0 drawn at {HULL_FLOOR_M:g} m)")
    a2.set_xlabel("t [s]")
    if len(R.followers):
        a2.legend(fontsize=7, ncol=4)
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    return _save(fig, path, pdf)


# --------------------------------------------------------------------------- helpers

def _envelope(t, y):
    """(t, y) decimated to <= _MAX_POINTS points: each bucket's min and max, in time order.

    y: (K,) float (NaN where absent). Short series are returned as they are.
    """
    y = np.asarray(y, float)
    K = len(t)
    b = int(np.ceil(2 * K / _MAX_POINTS))
    if b <= 1:
        return t, y
    nb = int(np.ceil(K / b))
    pad = nb * b - K
    yy = np.concatenate([y, np.full(pad, np.nan)]).reshape(nb, b)
    tt = np.concatenate([t, np.full(pad, t[-1])]).reshape(nb, b)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN buckets
        lo, hi = np.nanmin(yy, axis=1), np.nanmax(yy, axis=1)
    ilo = np.nanargmin(np.where(np.isnan(yy), np.inf, yy), axis=1)
    ihi = np.nanargmax(np.where(np.isnan(yy), -np.inf, yy), axis=1)
    first = ilo <= ihi  # keep the order in which the extremes occur
    r = np.arange(nb)
    t1 = np.where(first, tt[r, ilo], tt[r, ihi])
    t2 = np.where(first, tt[r, ihi], tt[r, ilo])
    y1 = np.where(first, lo, hi)
    y2 = np.where(first, hi, lo)
    return np.stack([t1, t2], 1).ravel(), np.stack([y1, y2], 1).ravel()


def _colors(n):
    cmap = plt.get_cmap("tab20" if n > 10 else "tab10")
    return [cmap(i % cmap.N) for i in range(n)]


def _uav_label(log, n):
    role = "L" if log.is_leader[n] else "F"
    return f"UAV {int(log.ids[n])} ({role})"


def _float(a):
    """An int64 field (-1 where absent) as float with NaN where absent."""
    a = np.asarray(a)
    return np.where(a < 0, np.nan, a.astype(float)) if a.dtype.kind in "iu" else a


def _limits(log):
    """(mu_min, mu_max) of run_info as arrays of 3, or None."""
    info = log.run_info
    if info is None:
        return None
    lo, hi = np.asarray(info["mu_min"], float), np.asarray(info["mu_max"], float)
    if lo.shape != (3,) or not (hi > lo).all():
        return None
    return lo, hi


def _per_uav_lines(ax, t, log, y, cols=None, logy=False, floor=None, legend=True):
    """One line per UAV of y (K, N); cols: the UAV columns y's columns are (default all)."""
    cols = np.arange(y.shape[1]) if cols is None else np.asarray(cols)
    colors = _colors(len(log.ids))
    for j, c in enumerate(cols):
        v = y[:, j]
        if floor is not None:
            v = np.where(np.isfinite(v), np.maximum(v, floor), np.nan)
        elif logy:
            v = np.where(v > 0, v, np.nan)
        tt, vv = _envelope(t, v)
        ax.plot(tt, vv, lw=0.7, color=colors[c], label=_uav_label(log, c))
    if logy or floor is not None:
        ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    if legend and len(cols):
        ax.legend(fontsize=6, ncol=4 if len(cols) > 6 else 2)


def _grid(n, width=4):
    cols = min(width, max(1, n))
    rows = max(1, int(math.ceil(n / cols)))
    return rows, cols


# --------------------------------------------------------------------------- figures

def relative_errors_png(log, series, path, pdf=False):
    """Err_p and Err_q of the leaders vs time (log y)."""
    t = series["t"]
    R = series["roles"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for ax, key, name in ((axes[0], "err_p", "Err_p = ||p - p0 - h|| / ||h||"),
                          (axes[1], "err_q", "Err_q = ||q - q0 - h'|| / ||h'||")):
        _per_uav_lines(ax, t, log, series[key], R.leaders, logy=True)
        ax.set_ylabel(name)
    axes[0].set_title("leaders: relative formation errors (sec 4.2)")
    axes[1].set_xlabel("t [s]")
    return _save(fig, path, pdf)


def states_png(log, path, pdf=False):
    """Airspeed V, flight-path angle theta and heading psi of every UAV (truth)."""
    tr = log.truth
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for ax, name, scale, label in ((axes[0], "V", 1.0, "V [m/s]"),
                                   (axes[1], "theta", 180 / math.pi, "theta [deg]"),
                                   (axes[2], "psi", 180 / math.pi, "psi [deg]")):
        _per_uav_lines(ax, tr.t, log, tr[name] * scale, legend=ax is axes[0])
        ax.set_ylabel(label)
    axes[0].set_title("states of every UAV (plant truth)")
    axes[2].set_xlabel("t [s]")
    return _save(fig, path, pdf)


def commands_png(log, path, pdf=False):
    """Commanded (saturated) T, alpha, phi of every UAV, with run_info's limits."""
    te = log.telemetry
    lim = _limits(log)
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j, (ax, name, scale, label) in enumerate(((axes[0], "thrust", 1.0, "T [N]"),
                                                  (axes[1], "alpha", 180 / math.pi, "alpha [deg]"),
                                                  (axes[2], "phi", 180 / math.pi, "phi [deg]"))):
        _per_uav_lines(ax, te.t, log, te[name] * scale, legend=ax is axes[0])
        if lim is not None:
            for v, word in ((lim[0][j], "min"), (lim[1][j], "max")):
                ax.axhline(v * scale, color="black", ls="--", lw=1)
                ax.annotate(f"{word} {v * scale:.3g}", (1.0, v * scale), xycoords=("axes fraction", "data"),
                            ha="right", va="bottom" if word == "min" else "top", fontsize=7)
        ax.set_ylabel(label)
    axes[0].set_title("commands of every UAV (telemetry)"
                      + ("; dashed: limits mu_min / mu_max" if lim is not None else "; no limits in the log"))
    axes[2].set_xlabel("t [s]")
    return _save(fig, path, pdf)


def fteso_png(log, series, path, pdf=False):
    """FTESO error ||d - d^|| of every UAV (log y)."""
    fig, ax = plt.subplots(figsize=(9, 5))
    _per_uav_lines(ax, series["t"], log, series["fteso"], logy=True)
    ax.set_ylabel("||d - d^|| [m/s^2]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"FTESO estimate error (d = q' - u, u {series['fteso_input']})")
    return _save(fig, path, pdf)


def _channels_png(log, rows, path, title, pdf=False):
    """rows: [(name, (K, N, 3) array, log y)], one row of three channel subplots each."""
    te = log.telemetry
    fig, axes = plt.subplots(len(rows), 3, figsize=(13, 3.2 * len(rows) + 0.6), sharex=True,
                             squeeze=False)
    for r, (name, a, logy) in enumerate(rows):
        for c in range(3):
            ax = axes[r, c]
            _per_uav_lines(ax, te.t, log, a[:, :, c], logy=logy, legend=r == 0 and c == 0)
            ax.set_title(f"{name}, channel {'xyz'[c]}", fontsize=9)
            if r == len(rows) - 1:
                ax.set_xlabel("t [s]")
    fig.suptitle(title)
    return _save(fig, path, pdf)


def gains_png(log, path, pdf=False):
    """Adaptive gains l1 and l2 of every UAV, per channel."""
    te = log.telemetry
    return _channels_png(log, [("l1", te.l1, False), ("l2", te.l2, False)], path,
                         "adaptive gains of the switching law", pdf)


def sliding_png(log, path, pdf=False):
    """NITSM sliding variables s of every UAV, per channel."""
    return _channels_png(log, [("s", log.telemetry.s, False)], path, "sliding variables s", pdf)


def neighbour_age_png(log, path, pdf=False):
    """Per UAV, the age in steps of the message used from each configured neighbour
    (0: none usable this step)."""
    te = log.telemetry
    N = len(log.ids)
    rows, cols = _grid(N)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.4 * rows + 0.6), sharex=True,
                             squeeze=False)
    have = "neighbour_age" in te
    for n in range(rows * cols):
        ax = axes.flat[n]
        if n >= N:
            ax.set_visible(False)
            continue
        ax.set_title(_uav_label(log, n), fontsize=8)
        ax.grid(True, alpha=0.3)
        if not have:
            continue
        nn = _float(te.n_neighbours[:, n])
        m = int(np.nanmax(nn)) if np.isfinite(nn).any() else 0
        ids = te.neighbour_ids[:, n]
        for j in range(min(m, ids.shape[1])):
            known = ids[ids[:, j] >= 0, j]
            who = f"from {int(known[-1])}" if len(known) else f"slot {j}"
            tt, vv = _envelope(te.t, _float(te.neighbour_age[:, n, j]))
            ax.plot(tt, vv, lw=0.8, drawstyle="steps-post", label=who)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if m:
            ax.legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("age [steps]")
    fig.suptitle("age of the neighbour message used (0: none usable)"
                 + ("" if have else " - not in this log"))
    return _save(fig, path, pdf)


DROP_KINDS = ("missing", "stale", "unknown", "nonfinite")


def neighbour_drops_png(log, path, pdf=False):
    """Per UAV, the cumulative counts of neighbour messages not used: missing, stale,
    unknown, non-finite (the firmware's total_* counters, i.e. the sum of step_*)."""
    te = log.telemetry
    N = len(log.ids)
    rows, cols = _grid(N)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.4 * rows + 0.6), sharex=True,
                             squeeze=False)
    colors = dict(zip(DROP_KINDS, ("tab:red", "tab:orange", "tab:purple", "tab:brown")))
    for n in range(rows * cols):
        ax = axes.flat[n]
        if n >= N:
            ax.set_visible(False)
            continue
        for kind in DROP_KINDS:
            tt, vv = _envelope(te.t, _float(te[f"total_{kind}"][:, n]))
            ax.plot(tt, vv, lw=0.9, color=colors[kind], drawstyle="steps-post", label=kind)
        ax.set_title(_uav_label(log, n), fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if n == 0:
            ax.legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("messages")
    fig.suptitle("neighbour messages not used, cumulative (step_missing / stale / unknown / nonfinite)")
    return _save(fig, path, pdf)


# name (without extension) -> what it shows; the order analyze writes and prints them in
FIGURES = {
    "trajectory": "3-D trajectories of the target, leaders and followers",
    "errors": "leaders' formation error, followers' distance to the leaders' hull",
    "relative_errors": "Err_p, Err_q of the leaders",
    "states": "V, theta, psi of every UAV",
    "commands": "T, alpha, phi of every UAV with the limits",
    "fteso": "FTESO error ||d - d^|| per UAV",
    "gains": "adaptive gains l1, l2 per UAV and channel",
    "sliding": "sliding variables s per UAV and channel",
    "neighbour_age": "age of the message used from each neighbour, per UAV",
    "neighbour_drops": "cumulative dropped neighbour messages per UAV",
}


def run_figures(log, series, out_dir, threshold=None, pdf=False):
    """Writes every figure of FIGURES into out_dir; returns the paths written."""
    def p(name):
        return os.path.join(out_dir, name + ".png")

    out = []
    out += trajectory_png(log, p("trajectory"), pdf)
    out += errors_png(series, p("errors"), threshold, pdf)
    out += relative_errors_png(log, series, p("relative_errors"), pdf)
    out += states_png(log, p("states"), pdf)
    out += commands_png(log, p("commands"), pdf)
    out += fteso_png(log, series, p("fteso"), pdf)
    out += gains_png(log, p("gains"), pdf)
    out += sliding_png(log, p("sliding"), pdf)
    out += neighbour_age_png(log, p("neighbour_age"), pdf)
    out += neighbour_drops_png(log, p("neighbour_drops"), pdf)
    return out
