"""Laplacian of eq (14), Assumptions 2 and 3, Lemma 1 on the canonical topology of SPEC sec 3."""

import numpy as np
import pytest

from fcswarm.metrics import (canonical_edges, check_assumptions, check_lemma1,
                             containment_weights, laplacian, split_laplacian)

LEADERS = list(range(1, 9))
FOLLOWERS = list(range(9, 13))
NODES = [0] + LEADERS + FOLLOWERS


def blocks(edges):
    return split_laplacian(laplacian(edges, NODES), len(LEADERS))


def test_laplacian_rows_sum_to_zero_and_block_structure():
    L = laplacian(canonical_edges(), NODES)
    np.testing.assert_allclose(L.sum(axis=1), 0.0)
    assert (L[0] == 0).all()                      # the target hears nobody
    assert (L[1:9, 9:] == 0).all()                # leaders hear no followers
    assert (L[9:, 0] == 0).all()                  # followers do not hear the target
    assert L[1, 1] == 3 and L[2, 2] == 2 and L[9, 9] == 4  # in-degrees
    b = blocks(canonical_edges())
    assert b.L0l.shape == (8, 1) and b.Lll.shape == (8, 8)
    assert b.Llf.shape == (4, 8) and b.Lff.shape == (4, 4)
    np.testing.assert_allclose(b.Lll, b.Lll.T)
    np.testing.assert_allclose(b.Lff, b.Lff.T)
    assert (np.linalg.eigvalsh(b.Lll) > 0).all() and (np.linalg.eigvalsh(b.Lff) > 0).all()


def test_canonical_topology_satisfies_assumptions_and_lemma1():
    assert check_assumptions(canonical_edges(), LEADERS, FOLLOWERS) == []
    b = blocks(canonical_edges())
    assert check_lemma1(b) == []
    W = containment_weights(b)
    assert (W >= 0).all()
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(-np.linalg.solve(b.Lll, b.L0l), 1.0, atol=1e-12)
    # symmetry of the canonical graph: follower 9 weighs leaders 1 and 2 most and equally
    assert W[0, 0] == pytest.approx(W[0, 1]) and W[0, 0] == W[0].max()


def without(edges, *drop):
    return [e for e in edges if (e[0], e[1]) not in drop]


@pytest.mark.parametrize("edges, message", [
    (without(canonical_edges(), (1, 0), (5, 0)), "Assumption 2"),
    (without(canonical_edges(), (9, 10)), "Assumption 3: follower layer edge 10 <- 9"),
    (without(canonical_edges(), (3, 4)), "Assumption 3: leader layer edge 4 <- 3"),
    (canonical_edges() + [(2, 9, 1.0)], "leader 2 hears follower 9"),
    (canonical_edges() + [(9, 0, 1.0)], "follower 9 hears the target"),
    (canonical_edges() + [(3, 0, -1.0)], "weight -1.0 is not > 0"),
])
def test_broken_topologies_are_named(edges, message):
    problems = check_assumptions(edges, LEADERS, FOLLOWERS)
    assert any(message in p for p in problems), problems


def test_followers_cut_off_from_the_leaders():
    edges = [e for e in canonical_edges() if not (e[0] >= 9 and e[1] <= 8)]
    problems = check_assumptions(edges, LEADERS, FOLLOWERS)
    assert any("followers [9, 10, 11, 12] have no directed path from a leader" in p
               for p in problems), problems
    assert any("singular" in p for p in check_lemma1(blocks(edges)))


def test_lemma1_fails_on_a_non_laplacian_block():
    b = blocks(canonical_edges())
    bad = b._replace(Llf=-b.Llf)  # entries of -Lff^-1 Llf turn negative
    problems = check_lemma1(bad)
    assert any("negative entries" in p for p in problems)
    assert any("sum to" in p for p in problems)
