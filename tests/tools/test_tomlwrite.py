"""Campaigns write scenario variants that tomllib reads back as they were written."""

import glob
import math
import os
import tomllib

import pytest

from fcswarm import campaign as C

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _round_trip(tmp_path, doc, header=None):
    path = str(tmp_path / "variant.toml")
    C.write_scenario(doc, path, header=header)
    with open(path, "rb") as f:
        return f.read().decode("utf-8"), tomllib.loads(open(path, encoding="utf-8").read())


def test_round_trip_of_nested_tables_arrays_and_scalars(tmp_path):
    doc = {
        "run": {"name": "x y", "duration_s": 200.0, "seed": 7, "flag": True},
        "limits": {"alpha_max_deg": 12.0, "tiny": 1e-300, "neg": -0.1, "big": 1.5e300},
        "target": {"x": {"sin_amp_m": 1500.0, "phase_deg": -30.0}, "y": {"rate_mps": 1.0}},
        "uav": [
            {"id": 1, "role": "leader", "position_m": [-151.0, 11.0, 1747.0],
             "formation": {"radius_m": 500.0, "phase_deg": 45.0},
             "faults": {"actuator": [{"onset_s": 60.0, "eta_min": 0.7}, {"onset_s": 61.5}]}},
            {"id": 9, "role": "follower", "position_m": [1, 2, 3]},
        ],
        "topology": {"edges": [[1, 0], [2, 1, 0.5]]},
        'odd key "q"': "line\nbreak \u00e9",
        "empty": {},
        "empty_list": [],
    }
    text, back = _round_trip(tmp_path, doc, header=["made by a test"])
    assert text.startswith("# made by a test\n")
    assert back == doc


def test_a_key_outside_the_bmp_and_a_del_round_trip(tmp_path):
    # The old writer wrote the key as JSON surrogate escapes (\ud83d\ude80) and the DEL
    # (U+007F) raw: tomllib refuses both.
    doc = {"run": {"name": "del\x7fhere", "\U0001F680 rocket": 1, "ctl\x01": "\U0001F680"}}
    _, back = _round_trip(tmp_path, doc)
    assert back == doc


def test_floats_keep_every_bit(tmp_path):
    vals = [0.1, 1 / 3, 2.0 ** -1074, 123456789.123456789, -0.0, 5e-324, 1e22]
    _, back = _round_trip(tmp_path, {"v": vals})
    back = back["v"]
    assert [math.copysign(1, a) == math.copysign(1, b) and a == b for a, b in zip(vals, back)] == [True] * len(vals)
    assert all(isinstance(b, float) for b in back)


def test_unsupported_values_are_refused(tmp_path):
    with pytest.raises(TypeError):
        C.write_scenario({"x": object()}, str(tmp_path / "a.toml"))
    with pytest.raises(TypeError):
        C.write_scenario({1: 2}, str(tmp_path / "b.toml"))


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(ROOT, "sitl", "scenarios", "*.toml"))))
def test_canonical_scenarios_round_trip(path, tmp_path):
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    assert _round_trip(tmp_path, doc)[1] == doc
