"""What the radio did, from a run's log: the scenario's [network] section (recorded in
run_info's scenario text), per directed link the age of the neighbour messages the
controller used (its telemetry's neighbour_age: k - step of the message, 0 = none used
that step), and for every [[network.crash]] how long the UAV took to get back into
formation after its restart. The "network" entry of metrics.json (analysis.compute_metrics).
"""

import tomllib

import numpy as np

from . import metrics as M


def scenario_network(log):
    """The [network] table of the scenario the run recorded ({} if none or unreadable)."""
    text = (log.run_info or {}).get("scenario_toml") or ""
    try:
        return tomllib.loads(text).get("network", {}) if text else {}
    except tomllib.TOMLDecodeError:
        return {}


LINK_COUNTERS = ("received", "lost", "late", "reordered")


def counter_total(c):
    """The total of a cumulative counter sampled over a run (K,), which restarts from 0 when
    its node restarts: the first value plus every increase, a drop being a restart (its
    new value all counted). Samples where it is absent are NaN and skipped."""
    c = np.asarray(c, float)
    c = c[np.isfinite(c)]
    if not c.size:
        return 0
    d = np.diff(c)
    return int(c[0] + np.sum(np.where(d >= 0, d, c[1:])))


def link_stats(log):
    """{"R<-S": {...}} per directed link the controller of R listens on: steps R computed,
    steps it used a message of S, the fraction without one (lost, late beyond
    max_neighbour_age, or not yet arrived), the age distribution (steps) of the used ones,
    how often the used message was older than the one of the step before
    (a reordered or repeated message: the newer one was lost or is still on its way), and
    the node's own per-link counters (telemetry_t link_*: messages received, lost, late
    and reordered, each message counted once; with the loss fraction lost / (received +
    lost)), when the log has them."""
    te = log.telemetry
    out = {}
    if te is None or "neighbour_age" not in te:
        return out
    ids = [int(i) for i in log.ids]
    for n, rid in enumerate(ids):
        rows = np.nonzero(te.present[:, n])[0]
        if not len(rows):
            continue
        count = int(te.n_neighbours[rows[0], n])
        for j in range(count):
            sid = int(te.neighbour_ids[rows[0], n, j])
            age = te.neighbour_age[rows, n, j].astype(np.int64)
            used = age > 0
            sent_step = log.truth.step[rows] - age  # step of the message used
            stale_repeat = int(np.sum(used[1:] & used[:-1] & (sent_step[1:] <= sent_step[:-1])))
            hist = np.bincount(age[used]) if used.any() else np.zeros(1, np.int64)
            out[f"{rid}<-{sid}"] = {
                "steps": int(len(rows)),
                "used": int(used.sum()),
                "fraction_without": float(1.0 - used.mean()),
                "age_mean_steps": float(age[used].mean()) if used.any() else None,
                "age_max_steps": int(age[used].max()) if used.any() else None,
                "age_hist": {str(a): int(c) for a, c in enumerate(hist) if c},
                "steps_reusing_an_older_message": stale_repeat,
            }
            if "link_received" in te:
                counts = {c: counter_total(te[f"link_{c}"][rows, n, j]) for c in LINK_COUNTERS}
                sent = counts["received"] + counts["lost"]
                counts["loss_fraction"] = counts["lost"] / sent if sent else None
                out[f"{rid}<-{sid}"].update(counts)
    return out


def crash_recovery(log, series, net, threshold):
    """Per [[network.crash]]: after restart_s, the first time the UAV's error (a leader:
    formation error; a follower: distance to the leaders' hull) is below threshold, and
    the time from which it stays below to the end of the run."""
    tr = log.truth
    R = series["roles"]
    ids = [int(i) for i in log.ids]
    out = []
    for c in net.get("crash", []):
        uav, restart = int(c.get("uav", -1)), float(c.get("restart_s", float("nan")))
        entry = {"uav": uav, "at_s": c.get("at_s"), "restart_s": restart, "threshold_m": threshold}
        if uav not in ids:
            out.append(entry)
            continue
        col = ids.index(uav)
        if col in list(R.leaders):
            err, entry["error"] = series["leader_formation"][:, list(R.leaders).index(col)], "formation"
        else:
            err, entry["error"] = series["follower_hull"][:, list(R.followers).index(col)], "hull distance"
        after = tr.t >= restart - 1e-9
        t, e = tr.t[after], err[after]
        below = np.isfinite(e) & (e < threshold)
        entry["first_below_after_restart_s"] = float(t[np.argmax(below)] - restart) if below.any() else None
        settled = M.convergence_time(t, e, threshold)
        entry["stays_below_after_restart_s"] = None if settled is None else float(settled - restart)
        entry["max_error_after_restart_m"] = M.nanmax(e)
        out.append(entry)
    return out


def network_metrics(log, series, threshold=5.0):
    net = scenario_network(log)
    return {
        "model": {k: v for k, v in net.items() if not isinstance(v, list)},
        "outages": net.get("outage", []),
        "crash_recovery": crash_recovery(log, series, net, threshold),
        "links": link_stats(log),
    }
