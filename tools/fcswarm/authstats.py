"""The neighbour-link authentication of a run, from its telemetry (telemetry_t auth_*,
issue 10): whether it was on and what the nodes refused, by reason: the checked decode's
refusals of neighbour datagrams before authentication (RX_REASONS: wrong fingerprint,
non-finite, truncated, trailing bytes, bad length, wrong sender; counted with or without a
key, by a node process only) and authentication's (keys.REJECT_REASONS).

The counters are totals since the start of a node process (fc_node.h); a restarted process
starts again from 0, so a UAV's total is its last value plus the value before every drop.
"""

import numpy as np

from .keys import REJECT_REASONS

# fc_node_count_rx's reasons (sitl/common/fc_node.h), telemetry fields auth_<name>
RX_REASONS = ("wrong_fingerprint", "nonfinite", "truncated", "trailing", "bad_length", "wrong_sender")
REASONS = RX_REASONS + REJECT_REASONS


def _total(x):
    """Total of a cumulative counter series (NaN: no telemetry) that restarts from 0."""
    v = x[~np.isnan(x)]
    if v.size == 0:
        return 0
    drops = np.nonzero(v[1:] < v[:-1])[0]
    return int(v[-1] + v[drops].sum())


def auth_metrics(log):
    """{"on": bool, "refused": {reason: n}, "refused_total": n, "refused_before_auth": n,
    "per_uav": {id: {reason: n}}}, reasons REASONS (a reason the log's build did not record
    reads 0)."""
    te = log.telemetry
    ids = [int(i) for i in log.ids]
    on = getattr(te, "auth_on", None)
    if on is None:  # a log of a build without the fields
        return {"on": False, "refused": {r: 0 for r in REASONS}, "refused_total": 0,
                "refused_before_auth": 0, "per_uav": {}}
    on_any = bool(np.nanmax(on) > 0) if np.any(~np.isnan(on)) else False
    per_uav = {}
    for n, i in enumerate(ids):
        per_uav[str(i)] = {r: (_total(np.asarray(te["auth_" + r][:, n], dtype=float))
                               if "auth_" + r in te else 0) for r in REASONS}
    refused = {r: sum(u[r] for u in per_uav.values()) for r in REASONS}
    return {"on": on_any, "refused": refused, "refused_total": sum(refused.values()),
            "refused_before_auth": sum(refused[r] for r in RX_REASONS), "per_uav": per_uav}


def describe(m):
    """One line for `fcswarm analyze`: authentication on or off, and every neighbour message
    the nodes refused, by reason."""
    refused = m.get("refused", {})
    by_reason = ", ".join(f"{r} {n}" for r, n in refused.items() if n)
    if not m["on"]:
        line = "authentication off (no key file): neighbour messages were neither signed nor verified"
        return line + (f"; {m['refused_total']} neighbour datagram(s) refused by the checked decode: "
                       f"{by_reason}" if m["refused_total"] else "")
    if not m["refused_total"]:
        return "authentication on: no neighbour message refused"
    return f"authentication on: {m['refused_total']} neighbour message(s) refused: {by_reason}"
