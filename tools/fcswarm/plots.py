"""Figures of one run (matplotlib, Agg backend): 3-D trajectories and errors vs time."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

_MAX_POINTS = 4000  # per line: plots of 20,000-step runs stay light
HULL_FLOOR_M = 1e-3  # a follower inside the hull (distance 0) is drawn at this floor


def _every(n):
    return max(1, int(np.ceil(n / _MAX_POINTS)))


def trajectory_png(log, path):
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
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def errors_png(series, path, threshold=None):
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
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
