"""Did the log of a multi-process run keep what the plant did? The records it holds
counted against the steps the plant took, less the telemetry of crashed UAVs."""


def log_census(path, key_file=None, status=None):
    """(truth steps, telemetry (id, step) pairs, warnings) recorded in an LCM log, from the
    first pass of the log reader (no bulk decoding): truncated, malformed and inconsistent
    records are not counted, and each is a warning naming its byte offset. The log's
    authentication chain is verified (logauth.py) with key_file, else the key file of the
    run (launch.json beside the log, or the scenario's): a record that does not verify is a
    warning with its offset, the records after the last tag record are not counted. status
    (a dict, if given) gets "authentication": "verified", "failed", "unverified" (no key)
    or "off". None when the generated LCM types are not available."""
    import warnings

    from . import lcmgen, logauth
    from .keys import KeyFileError
    from .lcmlog import LogError, census
    try:
        lcmgen.load()
    except lcmgen.TypesNotGenerated:
        return None
    status = {} if status is None else status
    extra = []
    try:
        try:
            verifier, _, _, named = logauth.verifier_for(path, key_file)
        except KeyFileError as e:
            verifier, named = None, None
            extra.append(f"{path}: the log is not verified: {e}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the census' problems are returned instead
            c = census(path, verifier=verifier)
    except LogError as e:
        status["authentication"] = "failed"
        return set(), set(), [str(e)]
    if verifier is None and (c.tag_records or named):
        extra.append(f"{path}: the log is not verified: no key file"
                     + (f" ({named!r}, named by its scenario, not found)" if named else ""))
    bad = any(p.kind == "unauthenticated" for p in c.problems)
    status["authentication"] = ("failed" if bad else "verified" if verifier is not None
                                else "unverified" if (c.tag_records or named) else "off")
    keys = list(c.telemetry_keys)
    tel = set(zip(keys[0::2], keys[1::2]))
    return set(c.truth_steps), tel, extra + [f"{path}: {p.kind} record: {p}" for p in c.problems]


def silent_steps(events, steps):
    """UAV-steps without telemetry by design: a crashed UAV ([[network.crash]]) sends none
    from its crash to its restart (or to the end of the run's steps)."""
    down = {}
    for e in events:
        if e["what"] in ("crash", "restart"):
            down.setdefault(e["uav"], []).append((e["what"], int(e["step"])))
    silent = 0
    for marks in down.values():
        start = None
        for what, step in marks:
            if what == "crash":
                start = step
            elif start is not None:
                silent, start = silent + step - start, None
        if start is not None:
            silent += steps - start
    return silent


def check_log(path, steps, n_uavs, events):
    """The counts of what the log at path holds and lacks (launch.json's `log_check`), or
    None when the log cannot be read (no generated types)."""
    status = {}
    census = log_census(path, status=status)
    if census is None:
        return None
    truth, tel, warns = census
    missing_tel = max(0, steps * n_uavs - silent_steps(events, steps) - len(tel))
    return {"steps": steps, "truth_records": len(truth), "telemetry_records": len(tel),
            "missing_truth": len(set(range(steps)) - truth), "missing_telemetry": missing_tel,
            "authentication": status.get("authentication"), "warnings": warns}
