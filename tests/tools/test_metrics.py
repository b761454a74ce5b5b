"""Metrics of SPEC sec 6 on synthetic arrays with known answers."""

import math

import numpy as np
import pytest

from fcswarm import metrics as M


def test_convergence_time_of_a_known_signal():
    t = np.arange(0, 10, 0.01)
    err = 20 * np.exp(-t)                        # below 5 m from t = ln 4 on
    assert M.convergence_time(t, err, 5.0) == pytest.approx(t[t > math.log(4)][0])
    spike = err.copy()
    spike[600] = 6.0                             # a later excursion resets it
    assert M.convergence_time(t, spike, 5.0) == pytest.approx(t[601])
    nan = err.copy()
    nan[700] = np.nan                            # a non-finite sample is not "below"
    assert M.convergence_time(t, nan, 5.0) == pytest.approx(t[701])
    assert M.convergence_time(t, err + 5.0, 5.0) is None   # never
    last = err.copy()
    last[-1] = 50.0
    assert M.convergence_time(t, last, 5.0) is None        # fails at the end
    assert M.convergence_time(t, 0 * t, 5.0) == 0.0        # below throughout


def test_saturation_stretches_and_fractions():
    K, dt = 100, 0.01
    T = np.full((K, 2), 10.0)
    T[10:15, 0] = 25.0           # 5 steps
    T[20:40, 0] = 25.0 - 1e-6    # 20 steps, at the limit within tolerance
    T[50:53, 0] = 0.0            # 3 steps at the lower limit
    T[90:, 1] = 0.0              # 10 steps to the end
    T[60, 1] = 24.9              # not at the limit
    cmd = np.stack([T, np.zeros((K, 2)), np.full((K, 2), math.radians(60))], axis=-1)
    mask = M.saturation_mask(cmd, [0, -0.2, -math.radians(60)], [25, 0.2, math.radians(60)])
    assert M.longest_runs(mask[:, :, 0]).tolist() == [20, 10]
    s = M.saturation_stats(mask, dt)
    np.testing.assert_allclose(s["longest_s"], [[0.2, 0, 1.0], [0.1, 0, 1.0]])
    np.testing.assert_allclose(s["fraction"][:, 0], [0.28, 0.10])
    np.testing.assert_allclose(s["fraction_by_channel"], [0.19, 0.0, 1.0])
    assert s["longest_s_max"] == pytest.approx(1.0)


def test_longest_runs_edge_cases():
    assert M.longest_runs(np.zeros((5, 3), bool)).tolist() == [0, 0, 0]
    assert M.longest_runs(np.ones((5, 1), bool)).tolist() == [5]
    m = np.array([1, 0, 1, 1, 0, 1, 1, 1], bool)
    assert M.longest_runs(m[:, None]).tolist() == [3]
    assert M.longest_runs(np.zeros((0, 2), bool)).tolist() == [0, 0]


@pytest.mark.parametrize("duration, names", [
    (200, ["0-200", "100-200", "150-200"]),
    (60, ["0-60", "30-60", "45-60"]),
    (10, ["0-10", "5-10", "8-10"]),
    (4, ["0-4", "2-4", "3-4"]),
    (1, ["0-1", "0.5-1", "0.75-1"]),
])
def test_window_names(duration, names):
    w = M.windows(duration)
    assert [n for n, _, _ in w] == names
    assert [(a, b) for _, a, b in w] == [(0, duration), (duration / 2, duration),
                                        (0.75 * duration, duration)]


def test_window_mask_is_inclusive():
    t = np.arange(0, 200.001, 0.01)
    m = M.window_mask(t, 100.0, 200.0, 0.01)
    assert m.sum() == 10001 and t[m][0] == pytest.approx(100.0)


def test_errors_of_a_formation():
    K = 5
    p0 = np.tile([100.0, 50.0, 0.0], (K, 1))
    q0 = np.tile([10.0, 0.0, 0.0], (K, 1))
    h = np.tile([[30.0, 0, 40.0], [0, 0, -50.0]], (K, 1, 1))   # |h| = 50
    hd = np.tile([[0.0, 0, 2.0], [2.0, 0, 0]], (K, 1, 1))       # |h'| = 2
    p = p0[:, None] + h + [3.0, 4.0, 0.0]
    q = q0[:, None] + hd + [0.0, 0.1, 0.0]
    np.testing.assert_allclose(M.formation_error(p, p0, h), 5.0)
    err_p, err_q = M.relative_errors(p, q, p0, q0, h, hd)
    np.testing.assert_allclose(err_p, 0.1)
    np.testing.assert_allclose(err_q, 0.05)
    zero = M.relative_errors(p, q, p0, q0, 0 * h, hd)[0]
    assert np.isnan(zero).all()


def test_follower_dfte_error_uses_the_containment_centre():
    W = np.array([[0.5, 0.5, 0.0], [0.0, 0.25, 0.75]])
    pL = np.array([[[0.0, 0, 0], [2.0, 0, 0], [0, 4.0, 0]]])
    pC = M.containment_centre(pL, W)
    np.testing.assert_allclose(pC, [[[1, 0, 0], [0.5, 3, 0]]])
    pF = pC + [[[0, 0, 1.0], [0, 2.0, 0]]]
    np.testing.assert_allclose(M.follower_dfte_error(pF, pL, W), [[1.0, 2.0]])


def test_fteso_error_and_chattering():
    qdot = np.array([[[1.0, 2.0, 3.0]]])
    u = np.array([[[0.5, 0.5, 0.5]]])
    d_hat = np.array([[[0.5, 1.5 - 0.3, 2.5 + 0.4]]])
    np.testing.assert_allclose(M.fteso_error(qdot, u, d_hat), [[0.5]])
    x = np.zeros((11, 2, 3))
    x[::2, 0, 0] = 1.0                                  # +-1 square wave on 1 of 6 channels
    assert M.mean_abs_step(x) == pytest.approx(1 / 6)
    x[3, 1, 1] = np.nan                                 # non-finite differences ignored
    assert M.mean_abs_step(x) == pytest.approx(10 / (60 - 2))
    assert math.isnan(M.mean_abs_step(np.zeros((1, 3))))


def test_aggregates_ignore_nonfinite():
    assert M.nanmax([1.0, np.nan, 3.0, np.inf]) == 3.0
    assert M.nanrms([3.0, np.nan, 4.0]) == pytest.approx(math.sqrt(12.5))
    assert math.isnan(M.nanmax([]))
