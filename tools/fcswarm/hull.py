"""Exact Euclidean distance of points to the convex hull of a few 3-D points.

dist(p, conv{x_k}) = min ||sum_k beta_k x_k - p||  subject to  beta >= 0, sum beta = 1.

hull_projection / hull_distance solve that QP for one point with Wolfe's
minimum-norm-point algorithm (an exact active-set method: it ends on the face
whose affine hull holds the nearest point, solved by its KKT system).

hull_distances does the same for a whole run at once (vectorised over steps and
points), by the equivalent closed form: the nearest point lies in the relative
interior of a vertex, an edge [x_i, x_j], a triangle (x_i, x_j, x_k) of a facet,
or p lies in a tetrahedron (x_i, x_j, x_k, x_l) (Caratheodory). Every candidate
is a point of the hull, so the least of them is the distance; degenerate
triangles and tetrahedra (collinear/coplanar vertices) are skipped, which is
exact for flat hulls too.
"""

from itertools import combinations

import numpy as np

_MAX_TETRAHEDRA = 1000  # beyond this many vertex quadruples, solve the QP point by point


def _affine_minimiser(Y):
    """Weights mu (sum 1) of the point of least norm on the affine hull of the rows of Y."""
    n = len(Y)
    K = np.zeros((n + 1, n + 1))
    K[:n, :n] = Y @ Y.T
    K[:n, n] = K[n, :n] = 1.0
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
    return sol[:n]


def hull_projection(point, vertices, max_iter=500):
    """Nearest point y of conv(vertices) to point, and its weights beta (y = beta @ vertices).

    vertices: (N, 3); NaN anywhere gives NaN results.
    """
    p = np.asarray(point, float)
    X = np.asarray(vertices, float)
    if not (np.isfinite(p).all() and np.isfinite(X).all()) or len(X) == 0:
        return np.full(p.shape, np.nan), np.full(len(X), np.nan)
    Y = X - p
    norms = np.einsum("ij,ij->i", Y, Y)
    scale = max(norms.max(), 1e-300)
    S = [int(np.argmin(norms))]
    lam = np.array([1.0])
    x = Y[S[0]].copy()
    for _ in range(max_iter):
        g = Y @ x
        j = int(np.argmin(g))
        if x @ x - g[j] <= 1e-14 * scale or j in S:
            break
        S.append(j)
        lam = np.append(lam, 0.0)
        while True:  # minor cycle: move to the affine minimiser, dropping vertices
            mu = _affine_minimiser(Y[S])
            if (mu > 0).all():
                lam = mu
                break
            neg = (mu <= 0) & (lam - mu > 0)
            theta = np.min(lam[neg] / (lam[neg] - mu[neg])) if neg.any() else 0.0
            lam = lam + theta * (mu - lam)
            keep = lam > 1e-15
            if keep.all():  # guard: drop the vertex that reached zero
                keep[np.argmin(lam)] = False
            S = [s for s, k in zip(S, keep) if k]
            lam = lam[keep] / lam[keep].sum()
        x = lam @ Y[S]
    beta = np.zeros(len(X))
    beta[S] = lam
    return p + x, beta


def hull_distance(point, vertices):
    """Distance of point (3,) to conv(vertices) (N, 3); 0 inside."""
    y, _ = hull_projection(point, vertices)
    return float(np.linalg.norm(y - np.asarray(point, float)))


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _project(P, G):
    """(k, M, 3) . (k, T, 3, 3) -> (k, M, T, 3): P[k, m] . G[k, t, j]."""
    k, T = G.shape[:2]
    return np.matmul(P, G.reshape(k, T * 3, 3).transpose(0, 2, 1)).reshape(k, -1, T, 3)


def _chunk(P, X, pairs, tris, tets):
    """Distances (k, M) of points P (k, M, 3) to hulls of X (k, N, 3)."""
    c = X.mean(axis=1, keepdims=True)
    X = X - c
    P = P - c
    s = np.maximum(np.abs(X).max(axis=(1, 2)), 1e-300)[:, None]  # (k, 1) size of the hull
    Pm = P[:, :, None, :]  # (k, M, 1, 3)

    d2 = _dot(Pm - X[:, None], Pm - X[:, None]).min(axis=-1)  # vertices

    if len(pairs):  # edges
        a, ab = X[:, pairs[:, 0]], X[:, pairs[:, 1]] - X[:, pairs[:, 0]]
        ll = _dot(ab, ab)[:, None]
        w = Pm - a[:, None]
        t = np.clip(np.divide(_dot(w, ab[:, None]), ll, out=np.zeros(w.shape[:-1]),
                              where=ll > 0), 0.0, 1.0)
        r = w - t[..., None] * ab[:, None]
        d2 = np.minimum(d2, _dot(r, r).min(axis=-1))

    if len(tris):  # triangle interiors: p projects inside the triangle
        # w = p - a = beta ab + gamma ac + h n^ ; beta = w.(ac x n)/|n|^2, gamma = w.(n x ab)/|n|^2
        a = X[:, tris[:, 0]]
        ab, ac = X[:, tris[:, 1]] - a, X[:, tris[:, 2]] - a
        n = np.cross(ab, ac)
        nn = _dot(n, n)
        valid = np.sqrt(nn) > 1e-10 * s ** 2
        nn = np.where(valid, nn, 1.0)[..., None]
        G = np.stack([np.cross(ac, n) / nn, np.cross(n, ab) / nn, n / np.sqrt(nn)], axis=2)
        coef = _project(P, G) - _dot(a[:, :, None], G)[:, None]
        beta, gamma, h = coef[..., 0], coef[..., 1], coef[..., 2]
        inside = valid[:, None] & (beta >= 0) & (gamma >= 0) & (beta + gamma <= 1)
        d2 = np.minimum(d2, np.where(inside, h * h, np.inf).min(axis=-1))

    if len(tets):  # inside a tetrahedron: 0
        # w = p - a = l1 e1 + l2 e2 + l3 e3, l_i = w.g_i with g = (e2 x e3, e3 x e1, e1 x e2)/vol
        a = X[:, tets[:, 0]]
        e1, e2, e3 = (X[:, tets[:, i]] - a for i in (1, 2, 3))
        g1 = np.cross(e2, e3)
        vol = _dot(e1, g1)
        valid = np.abs(vol) > 1e-10 * s ** 3
        vol = np.where(valid, vol, 1.0)[..., None]
        G = np.stack([g1 / vol, np.cross(e3, e1) / vol, np.cross(e1, e2) / vol], axis=2)
        lam = _project(P, G) - _dot(a[:, :, None], G)[:, None]
        inside = valid[:, None] & (lam >= 0).all(axis=-1) & (lam.sum(axis=-1) <= 1)
        d2 = np.where(inside.any(axis=-1), 0.0, d2)
    return np.sqrt(d2)


def hull_distances(points, vertices, chunk=1024):
    """Distances of points to the hulls of vertices, step by step.

    points (K, M, 3), vertices (K, N, 3) -> (K, M); also points (M, 3) with
    vertices (N, 3) -> (M,). A step with a non-finite vertex or point gives NaN.
    """
    P = np.asarray(points, float)
    X = np.asarray(vertices, float)
    single = X.ndim == 2
    if single:
        P, X = P[None], X[None]
    if P.ndim != 3 or X.ndim != 3 or P.shape[0] != X.shape[0] or P.shape[2] != 3 or X.shape[2] != 3:
        raise ValueError(f"points {P.shape} and vertices {X.shape}: want (K, M, 3), (K, N, 3)")
    K, M, N = P.shape[0], P.shape[1], X.shape[1]
    out = np.full((K, M), np.nan)
    ok = np.isfinite(X).all(axis=(1, 2))[:, None] & np.isfinite(P).all(axis=2)
    if N == 0:
        return out[0] if single else out
    idx = lambda r: np.array(list(combinations(range(N), r)), dtype=np.intp).reshape(-1, r)
    if len(idx(4)) > _MAX_TETRAHEDRA:
        for k, m in zip(*np.nonzero(ok)):
            out[k, m] = hull_distance(P[k, m], X[k])
        return out[0] if single else out
    pairs, tris, tets = idx(2), idx(3), idx(4)
    Pz = np.where(ok[..., None], P, 0.0)
    Xz = np.where(np.isfinite(X), X, 0.0)
    for k0 in range(0, K, chunk):
        out[k0:k0 + chunk] = _chunk(Pz[k0:k0 + chunk], Xz[k0:k0 + chunk], pairs, tris, tets)
    out[~ok] = np.nan
    return out[0] if single else out
