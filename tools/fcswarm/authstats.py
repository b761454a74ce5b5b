"""The neighbour-link authentication of a run, from its telemetry (telemetry_t auth_*,
issue 10): whether it was on and what the nodes refused, by reason (keys.REJECT_REASONS).

The counters are totals since the start of a node process (fc_node.h); a restarted process
starts again from 0, so a UAV's total is its last value plus the value before every drop.
"""

import numpy as np

from .keys import REJECT_REASONS


def _total(x):
    """Total of a cumulative counter series (NaN: no telemetry) that restarts from 0."""
    v = x[~np.isnan(x)]
    if v.size == 0:
        return 0
    drops = np.nonzero(v[1:] < v[:-1])[0]
    return int(v[-1] + v[drops].sum())


def auth_metrics(log):
    """{"on": bool, "refused": {reason: n}, "refused_total": n, "per_uav": {id: {reason: n}}}."""
    te = log.telemetry
    ids = [int(i) for i in log.ids]
    on = getattr(te, "auth_on", None)
    if on is None:  # a log of a build without the fields
        return {"on": False, "refused": {r: 0 for r in REJECT_REASONS}, "refused_total": 0, "per_uav": {}}
    on_any = bool(np.nanmax(on) > 0) if np.any(~np.isnan(on)) else False
    per_uav = {}
    for n, i in enumerate(ids):
        per_uav[str(i)] = {r: _total(np.asarray(getattr(te, "auth_" + r)[:, n], dtype=float))
                           for r in REJECT_REASONS}
    refused = {r: sum(u[r] for u in per_uav.values()) for r in REJECT_REASONS}
    return {"on": on_any, "refused": refused, "refused_total": sum(refused.values()), "per_uav": per_uav}


def describe(m):
    """One line for `fcswarm analyze`."""
    if not m["on"]:
        return "authentication off (no key file): neighbour messages were neither signed nor verified"
    if not m["refused_total"]:
        return "authentication on: no neighbour message refused"
    return (f"authentication on: {m['refused_total']} neighbour message(s) refused: "
            + ", ".join(f"{r} {n}" for r, n in m["refused"].items() if n))
