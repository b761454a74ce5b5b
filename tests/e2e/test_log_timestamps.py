"""A multi-process log carries simulated time as its event timestamps, as the batch log
does (fcswarm-logger takes them from the messages' utime), so lcm-logplayer replays it at
the simulation's speed: the event timestamp of every truth and telemetry record of a
multi-process run equals the batch's, and a 3 s run spans 3 s of log."""

from e2e_support import fcswarm, write_scenario

DURATION = 3.0


def _stamps(path):
    """{('truth', step) | ('telemetry', id, step): event timestamp} of a log."""
    import struct

    from fcswarm import lcmgen
    from fcswarm.lcmlog import iter_events
    types = lcmgen.load()
    fp_truth = types["truth_t"]._get_packed_fingerprint()
    fp_tel = types["telemetry_t"]._get_packed_fingerprint()
    out = {}
    for _, ts, _, data in iter_events(path):
        if data[:8] == fp_truth:
            key = ("truth", struct.unpack_from(">i", data, 16)[0])
        elif data[:8] == fp_tel:
            key = ("telemetry",) + struct.unpack_from(">ii", data, 16)
        else:
            continue
        assert key not in out, f"{path}: {key} twice"
        out[key] = ts
    return out


def test_multi_process_event_timestamps_are_the_batchs(tmp_path, binaries):
    scenario = write_scenario(tmp_path / "cubic_3s.toml", DURATION)
    logs = {}
    for mode in ("batch", "run"):
        r = fcswarm(mode, scenario, "--out", tmp_path / mode, "--quiet", timeout=180)
        assert r.returncode == 0, f"fcswarm {mode}: exit {r.returncode}\n{r.stderr}"
        logs[mode] = _stamps(tmp_path / mode / "run.lcmlog")
    batch, multi = logs["batch"], logs["run"]
    assert len(batch) == 300 * 13 and set(multi) == set(batch)
    differ = [k for k in batch if multi[k] != batch[k]]
    assert not differ, f"{len(differ)} records with other timestamps, e.g. {differ[:3]}: " \
                       f"{[(batch[k], multi[k]) for k in differ[:3]]}"
    truth = sorted(v for k, v in multi.items() if k[0] == "truth")
    assert (truth[-1] - truth[0]) / 1e6 == DURATION - 0.01  # one step of dt per record
