"""The network degradation experiment (report/degradation.py) and `fcswarm sweep network.*`:
the variants it runs are valid scenarios with the radio it says, the canonical impaired
ones keep their events inside a shortened run, and a bad radio value is refused by key."""

import pytest

from fcswarm import campaign as C
from fcswarm import sweep
from fcswarm.report import degradation as D
from fcswarm.report.runs import scenario_path, variant


def test_grid_covers_both_axes_of_both_scenarios_with_and_without_d1():
    runs = D.grid_runs()
    assert len(runs) == len(D.SCENARIOS) * len(D.PREDICT) * (len(D.LOSS) + len(D.DELAY) - 1)
    assert len({k for k, _, _ in runs}) == len(runs)  # keys are unique
    settings = {(b, dict(ch)[D.PREDICT_KEY], dict(ch)["network.loss_prob"], dict(ch)["network.delay_s"])
                for _, b, ch in runs}
    for b in D.SCENARIOS:
        for p in D.PREDICT:
            assert {(b, p, loss, 0.0) for loss in D.LOSS} <= settings
            assert {(b, p, 0.0, d) for d in D.DELAY} <= settings


@pytest.mark.parametrize("key,base,changes", [D.grid_runs()[7], D.grid_runs()[-1]] + D.canonical_runs()[:1])
def test_variants_are_accepted_by_the_scenario_loader(tmp_path, key, base, changes):
    doc = D._fit_events(variant(base, changes, key), None)
    path = tmp_path / "s.toml"
    C.write_scenario(doc, str(path))
    sweep._refuse_bad(str(path))  # raises ValueError naming the key if refused
    for param, value in changes:
        assert C.get_key(doc, param) == value


def test_a_shortened_run_keeps_the_crash_and_outage_at_the_same_fractions():
    doc = D._fit_events(variant("cubic_lossy", [], "x"), 20.0)
    assert doc["run"]["duration_s"] == 20.0
    (crash,) = doc["network"]["crash"]
    assert (crash["at_s"], crash["restart_s"]) == pytest.approx((10.0, 10.5))
    (out,) = doc["network"]["outage"]
    assert (out["from_s"], out["to_s"]) == pytest.approx((8.0, 9.0))


def test_a_bad_loss_probability_is_refused_naming_the_key(tmp_path):
    doc = C.derive(C.load_doc(scenario_path("cubic")), "network.loss_prob", 1.5)
    path = tmp_path / "bad.toml"
    C.write_scenario(doc, str(path))
    with pytest.raises(ValueError, match="network.loss_prob"):
        sweep._refuse_bad(str(path))
