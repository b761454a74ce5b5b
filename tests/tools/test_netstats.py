"""netstats: the "network" entry of metrics.json (per-link ages, crash recovery) on a
synthetic run whose answers are known, and the launcher's --kernel-loss argument."""

import pytest

from fcswarm import analysis, kernelloss, ui
from fcswarm.lcmlog import read_log
from synthetic import STEPS, SyntheticRun


class NetworkRun(SyntheticRun):
    """The synthetic run (leaders' formation error 10 m before t = 1 s, 1 m after) with a
    [network] section (UAV 2 crashed 0.5-0.8 s) and UAV 1 using neighbour 2's messages
    at ages 6 (even steps) and 5 (odd steps)."""

    def run_info(self, phase, status):
        ri = super().run_info(phase, status)
        ri.scenario_toml += ("[network]\nloss_prob = 0.2\ndelay_s = 0.05\n"
                             "[[network.crash]]\nuav = 2\nat_s = 0.5\nrestart_s = 0.8\n")
        return ri

    def telemetry(self, k, n):
        tm = super().telemetry(k, n)
        if tm.id == 1:
            tm.n_neighbours = 1
            tm.neighbour_ids = [2] + [0] * 7
            tm.neighbour_age = [6 if k % 2 == 0 else 5] + [0] * 7
        return tm


@pytest.fixture(scope="module")
def net_metrics(tmp_path_factory):
    r = NetworkRun()
    r.write(tmp_path_factory.mktemp("log") / "run.lcmlog")
    return analysis.compute_metrics(read_log(r.path))["network"]


def test_model_is_read_from_the_recorded_scenario(net_metrics):
    assert net_metrics["model"] == {"loss_prob": 0.2, "delay_s": 0.05}


def test_crash_recovery_is_the_time_from_restart_to_under_the_threshold(net_metrics):
    (c,) = net_metrics["crash_recovery"]
    assert c["uav"] == 2 and c["error"] == "formation"
    # the error falls from 10 m to 1 m at t = 1.0 s: 0.2 s after the restart at 0.8 s
    assert c["first_below_after_restart_s"] == pytest.approx(0.2, abs=1e-9)
    assert c["stays_below_after_restart_s"] == pytest.approx(0.2, abs=1e-9)
    assert c["max_error_after_restart_m"] == pytest.approx(10.0)


def test_link_ages(net_metrics):
    link = net_metrics["links"]["1<-2"]
    assert link["steps"] == STEPS and link["used"] == STEPS and link["fraction_without"] == 0.0
    assert link["age_hist"] == {"5": STEPS // 2, "6": STEPS // 2}
    assert link["age_mean_steps"] == 5.5 and link["age_max_steps"] == 6
    # message used at step k: k - 6 (even k), k - 5 (odd k): every even k >= 2 repeats
    # the message of the step before
    assert link["steps_reusing_an_older_message"] == STEPS // 2 - 1
    # UAVs without neighbours in their telemetry have no links
    assert not any(key.startswith("2<-") for key in net_metrics["links"])


def test_kernel_loss_probability():
    assert kernelloss.parse_probability("5%") == pytest.approx(0.05)
    assert kernelloss.parse_probability("0.2") == 0.2
    for bad in ("1", "150%", "-0.1", "lots"):
        with pytest.raises(kernelloss.KernelLossError, match="--kernel-loss"):
            kernelloss.parse_probability(bad)


def test_event_lines():
    assert ui.parse_kv("event crash uav=5 step=10000 t=100") == \
        ("event", {"what": "crash", "uav": "5", "step": "10000", "t": "100"})
