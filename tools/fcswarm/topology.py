"""Communication topology: Laplacian of eq (14), Assumptions 2 and 3, Lemma 1.

Edges are (receiver, sender, weight) triples: "receiver hears sender", a_rs = weight
(row = receiver, in-degree Laplacian). Node 0 is the target.
"""

from collections import namedtuple

import numpy as np

Blocks = namedtuple("Blocks", "L0l Lll Llf Lff")
Blocks.__doc__ = """Blocks of eq (14): L0l (N_l, 1), Lll (N_l, N_l), Llf (N_f, N_l), Lff (N_f, N_f)."""


def canonical_edges():
    """The canonical 12-UAV topology of SPEC sec 3 (all weights 1)."""
    edges = [(1, 0, 1.0), (5, 0, 1.0)]
    ring = lambda nodes: [(a, b) for i, a in enumerate(nodes) for b in
                          (nodes[i - 1], nodes[(i + 1) % len(nodes)])]
    edges += [(r, s, 1.0) for r, s in ring(list(range(1, 9)))]
    edges += [(9, 1, 1.0), (9, 2, 1.0), (10, 3, 1.0), (10, 4, 1.0),
              (11, 5, 1.0), (11, 6, 1.0), (12, 7, 1.0), (12, 8, 1.0)]
    edges += [(r, s, 1.0) for r, s in ring([9, 10, 11, 12])]
    return edges


def laplacian(edges, nodes):
    """L = D - A over nodes (a sequence of node ids, the order of rows/columns)."""
    index = {n: i for i, n in enumerate(nodes)}
    L = np.zeros((len(nodes), len(nodes)))
    for r, s, w in edges:
        if r not in index or s not in index:
            raise ValueError(f"edge ({r} hears {s}) names a node outside {list(nodes)}")
        if r == s:
            raise ValueError(f"self-loop at node {r}")
        L[index[r], index[s]] -= w
        L[index[r], index[r]] += w
    return L


def split_laplacian(L, n_leaders):
    """Blocks of eq (14) of L ordered [target, leaders..., followers...]."""
    nl = 1 + n_leaders
    return Blocks(L[1:nl, :1], L[1:nl, 1:nl], L[nl:, 1:nl], L[nl:, nl:])


def _reachable(adj, roots):
    """Nodes reachable from roots along adj[s] -> receivers."""
    seen, stack = set(roots), list(roots)
    while stack:
        for r in adj.get(stack.pop(), ()):
            if r not in seen:
                seen.add(r)
                stack.append(r)
    return seen


def check_assumptions(edges, leaders, followers):
    """Problems with Assumptions 2 and 3 and the block structure of eq (14).

    Returns a list of messages, empty when the topology is admissible.
    """
    leaders, followers = list(leaders), list(followers)
    L_set, F_set = set(leaders), set(followers)
    problems = []
    known = {0} | L_set | F_set
    weights = {}
    for r, s, w in edges:
        if r not in known or s not in known:
            problems.append(f"edge {r} <- {s}: unknown node")
            continue
        if not np.isfinite(w) or w <= 0:
            problems.append(f"edge {r} <- {s}: weight {w} is not > 0")
        weights[(r, s)] = weights.get((r, s), 0.0) + w
    for (r, s) in weights:
        if r == 0:
            problems.append(f"the target (node 0) hears {s}: it hears nobody (eq (14) row 0)")
        elif r in L_set and s in F_set:
            problems.append(f"leader {r} hears follower {s}: leaders hear no followers (eq (14))")
        elif r in F_set and s == 0:
            problems.append(f"follower {r} hears the target: only leaders may (eq (14))")
        elif r == s:
            problems.append(f"node {r} hears itself")
    for layer, name in ((L_set, "leader"), (F_set, "follower")):
        for (r, s), w in weights.items():
            if r in layer and s in layer and abs(weights.get((s, r), 0.0) - w) > 1e-12 * abs(w):
                problems.append(f"Assumption 3: {name} layer edge {r} <- {s} is not "
                                f"bidirectional with equal weight")
    adj = {}
    for (r, s) in weights:
        adj.setdefault(s, []).append(r)
    # Assumption 2: a spanning tree of {target} + leaders rooted at the target.
    lead_adj = {s: [r for r in rs if r in L_set] for s, rs in adj.items() if s == 0 or s in L_set}
    missed = sorted(L_set - _reachable(lead_adj, [0]))
    if missed:
        problems.append(f"Assumption 2: leaders {missed} are not reached from the target "
                        "(no directed spanning tree rooted at node 0)")
    # Assumption 3: every follower reached from some leader.
    missed = sorted(F_set - _reachable(adj, leaders))
    if missed:
        problems.append(f"Assumption 3: followers {missed} have no directed path from a leader")
    return problems


def check_lemma1(blocks, tol=1e-9):
    """Problems with Lemma 1: -Lll^-1 L0l and -Lff^-1 Llf entrywise >= 0, rows sum to 1.

    Returns a list of messages, empty when it holds.
    """
    problems = []
    for name, A, B in (("-Lll^-1 L0l", blocks.Lll, blocks.L0l),
                       ("-Lff^-1 Llf", blocks.Lff, blocks.Llf)):
        if A.size == 0:
            continue
        if np.linalg.cond(A) > 1e12:
            problems.append(f"Lemma 1: {name}: the matrix is singular")
            continue
        M = -np.linalg.solve(A, B)
        if (M < -tol).any():
            problems.append(f"Lemma 1: {name} has negative entries (min {M.min():.3g})")
        sums = M.sum(axis=1)
        if (abs(sums - 1) > tol).any():
            problems.append(f"Lemma 1: rows of {name} sum to {np.round(sums, 6).tolist()}, not 1")
    return problems


def containment_weights(blocks):
    """W = -Lff^-1 Llf (N_f, N_l): p_C = (W kron I3) p~_L."""
    return -np.linalg.solve(blocks.Lff, blocks.Llf)
