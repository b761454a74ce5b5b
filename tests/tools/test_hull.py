"""Exact distance to the leaders' convex hull: known answers, flat hulls, both solvers agree."""

import math

import numpy as np
import pytest

from fcswarm.metrics import hull_distance, hull_distances, hull_projection

CUBE = 10.0 * np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
OCTAHEDRON = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
KNOWN = [  # (point, vertices, distance)
    ([5, 5, 5], CUBE, 0.0),                       # inside
    ([10, 5, 5], CUBE, 0.0),                      # on a face
    ([5, 5, 13], CUBE, 3.0),                      # outside a face
    ([13, 14, 5], CUBE, 5.0),                     # outside an edge
    ([13, 14, 22], CUBE, math.sqrt(9 + 16 + 144)),  # outside a vertex
    ([-1e-7, 5, 5], CUBE, 1e-7),                  # just outside a face
    ([1, 1, 1], OCTAHEDRON, math.sqrt(3) * (1 - 1 / 3)),  # outside a face, not axis-aligned
    ([0.2, 0.1, -0.3], OCTAHEDRON, 0.0),
]
# Coplanar leaders (degenerate hull): a square in the plane y = 2.
SQUARE = np.array([[0, 2, 0], [4, 2, 0], [4, 2, 4], [0, 2, 4], [2, 2, 2]], float)
FLAT = [
    ([1, 2, 3], SQUARE, 0.0),             # in the plane, inside
    ([1, 5, 3], SQUARE, 3.0),             # above the interior
    ([6, 2, 2], SQUARE, 2.0),             # in the plane, beside an edge
    ([6, 3, 7], SQUARE, math.sqrt(4 + 1 + 9)),  # off a corner
    ([1, 2, 0], np.array([[0, 2, 0], [4, 2, 0], [2, 2, 0]], float), 0.0),  # collinear, on it
    ([1, 5, 4], np.array([[0, 2, 0], [4, 2, 0], [2, 2, 0]], float), 5.0),  # collinear, off it
    ([3, 4, 6], np.array([[3, 4, 2]] * 3, float), 4.0),  # one point, thrice
]


@pytest.mark.parametrize("point, vertices, dist", KNOWN + FLAT)
def test_known_distances(point, vertices, dist):
    assert hull_distance(point, vertices) == pytest.approx(dist, abs=1e-9)
    assert hull_distances(np.array([point], float), vertices)[0] == pytest.approx(dist, abs=1e-9)


def test_far_from_origin_is_still_exact():
    # Leaders 1.5 km from the origin, as in the canonical runs.
    shift = np.array([1500.0, 250.0, -1300.0])
    points = np.array([[5, 5, 5], [5, 5, 13], [13, 14, 5], [13, 14, 22]], float) + shift
    want = [0.0, 3.0, 5.0, math.sqrt(169)]
    np.testing.assert_allclose(hull_distances(points, CUBE + shift), want, atol=1e-6)
    np.testing.assert_allclose([hull_distance(p, CUBE + shift) for p in points], want, atol=1e-6)


def test_projection_is_optimal_and_weights_are_convex():
    rng = np.random.default_rng(7)
    for _ in range(200):
        X = rng.normal(size=(8, 3)) * 100
        p = rng.normal(size=3) * 150
        y, beta = hull_projection(p, X)
        assert (beta >= 0).all() and beta.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(beta @ X, y, atol=1e-9)
        # y is the nearest point iff (p - y).(x_k - y) <= 0 for every vertex
        assert ((X - y) @ (p - y)).max() <= 1e-6


def test_vectorised_agrees_with_the_qp():
    rng = np.random.default_rng(3)
    K = 300
    X = rng.normal(size=(K, 8, 3)) * 100 + 800
    X[:50, :, 1] = 60.0  # coplanar leaders in some steps
    P = rng.normal(size=(K, 4, 3)) * 120 + 800
    d = hull_distances(P, X)
    qp = np.array([[hull_distance(P[k, m], X[k]) for m in range(4)] for k in range(K)])
    np.testing.assert_allclose(d, qp, atol=1e-6)
    assert (d == 0).any() and (d > 0).any()


def test_nonfinite_gives_nan_for_that_step_only():
    X = np.stack([CUBE, CUBE])
    X[1, 2, 0] = np.nan
    P = np.array([[[5, 5, 13.0]], [[5, 5, 13.0]]])
    d = hull_distances(P, X)
    assert d[0, 0] == pytest.approx(3.0) and math.isnan(d[1, 0])
    assert math.isnan(hull_distance([np.inf, 0, 0], CUBE))
