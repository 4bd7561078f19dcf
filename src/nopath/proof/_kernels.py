"""Compiled kernels of the prover's cover check (pure array code, no I/O)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def meets_surface(ell, X, lo, hi, tol):
    """(n,) bool: cells whose values ``ell`` (n, k) straddle zero (within ``tol``) and whose
    vertices ``X`` (n, k, d) are not all beyond one face of the box ``[lo, hi]``."""
    n, k = ell.shape
    d = X.shape[2]
    out = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        emin, emax = ell[i, 0], ell[i, 0]
        for v in range(1, k):
            emin = min(emin, ell[i, v])
            emax = max(emax, ell[i, v])
        if emin > tol or emax < -tol:
            continue
        outside = False
        for j in range(d):
            below, above = True, True
            for v in range(k):
                below = below and X[i, v, j] < lo[j]
                above = above and X[i, v, j] > hi[j]
            if below or above:
                outside = True
                break
        out[i] = not outside
    return out


@njit(cache=True)
def expand(Yi, ell, X, mid, lo, hi, tol):
    """Children of the cells (halving) that meet the surface inside the box.

    ``Yi`` (n, k, d) int64 vertices in level units, ``ell`` (n, k), ``X`` (n, k, d); ``mid``
    (c, k, 2) the parent vertices whose midpoint is each child vertex. Returns the parent row
    and child number per kept child, and the children's ``Yi`` (doubled units), ``ell``, ``X``.
    """
    n, k, d = X.shape
    c = mid.shape[0]
    cap = n * c
    parent = np.empty(cap, dtype=np.int64)
    child = np.empty(cap, dtype=np.int64)
    Yc = np.empty((cap, k, d), dtype=np.int64)
    ec = np.empty((cap, k))
    Xc = np.empty((cap, k, d))
    m = 0
    for i in range(n):
        for q in range(c):
            emin, emax = np.inf, -np.inf
            for v in range(k):
                a, b = mid[q, v, 0], mid[q, v, 1]
                e = 0.5 * (ell[i, a] + ell[i, b])
                ec[m, v] = e
                emin = min(emin, e)
                emax = max(emax, e)
            if emin > tol or emax < -tol:
                continue
            outside = False
            for j in range(d):
                below, above = True, True
                for v in range(k):
                    a, b = mid[q, v, 0], mid[q, v, 1]
                    x = 0.5 * (X[i, a, j] + X[i, b, j])
                    Xc[m, v, j] = x
                    Yc[m, v, j] = Yi[i, a, j] + Yi[i, b, j]
                    below = below and x < lo[j]
                    above = above and x > hi[j]
                outside = outside or below or above
            if outside:
                continue
            parent[m] = i
            child[m] = q
            m += 1
    return parent[:m], child[:m], Yc[:m], ec[:m], Xc[:m]


@njit(cache=True, parallel=True)
def cell_bounds(ell, m, rho, X, tol, euclid):
    """Upper bound of fn on the surface part of each cell (``docs/proofs.md``).

    ``ell`` (n, k) values defining the surface, ``m`` (n, k) fn at the vertices, ``rho``
    (n, k, d) per-vertex rates, ``X`` (n, k, d) vertices. Bound = max of the interpolant of
    ``m`` over ``{ell = 0}`` (section vertices on edges with opposite signs, or vertices with
    ``|ell| <= tol``) + ``sum_j max_v rho_vj · w_j / 2`` (``euclid``: ``rho_00 · |w / 2|``),
    or, where smaller, ``min_v (m_v + sum_j rho_vj e_vj)`` with ``e_vj`` the cell's largest
    extent from vertex ``v`` in coordinate ``j`` (one vertex's bound holds on the whole cell).
    """
    n, k = ell.shape
    d = X.shape[2]
    out = np.empty(n)
    for i in prange(n):
        top = -np.inf
        for a in range(k):
            ea = ell[i, a]
            if abs(ea) <= tol:
                top = max(top, m[i, a])
            for b in range(a + 1, k):
                eb = ell[i, b]
                if (ea < 0.0 and eb > 0.0) or (ea > 0.0 and eb < 0.0):
                    t = ea / (ea - eb)
                    top = max(top, m[i, a] + t * (m[i, b] - m[i, a]))
        slack = 0.0
        for j in range(d):
            xmin, xmax, r = np.inf, -np.inf, 0.0
            for v in range(k):
                xmin = min(xmin, X[i, v, j])
                xmax = max(xmax, X[i, v, j])
                r = max(r, rho[i, v, j])
            h = 0.5 * (xmax - xmin)
            if euclid:
                slack += h * h
            else:
                slack += r * h
        if euclid:
            slack = rho[i, 0, 0] * np.sqrt(slack)
        # each vertex alone: fn(x) <= m_v + sum_j rho_vj |x_j - v_j| <= m_v + sum_j rho_vj e_vj
        # for x in the cell, e_vj the cell's largest extent from v in coordinate j
        alone = np.inf
        for v in range(k):
            s = 0.0
            for j in range(d):
                e = 0.0
                for u in range(k):
                    e = max(e, abs(X[i, u, j] - X[i, v, j]))
                s += (e * e) if euclid else rho[i, v, j] * e
            if euclid:
                s = rho[i, v, 0] * np.sqrt(s)
            alone = min(alone, m[i, v] + s)
        out[i] = min(top + slack, alone)
    return out


@njit(cache=True, parallel=True)
def lever_arms(
    T, links, points, npoints, rest, ch_link, ch_q, ch_prism, ch_axis, ch_mult, nchain, out
):
    """Per configuration and primitive, the largest distance of the primitive's points to each
    ancestor joint's axis (1 for a prismatic joint), times ``|ch_mult|``, *added* into ``out``
    (n, P, dof), which the caller zeroes.

    ``T`` (n, L, 4, 4) link poses; per primitive ``i``: its link ``links[i]``, ``npoints[i]``
    points ``points[i]`` (link frame) within ``rest[i]`` of the solid; its ``nchain[i]``
    ancestor joints: child link, the coordinate that moves it, prismatic flag, axis (child-link
    frame) and the rate at which it follows that coordinate (1; a mimic joint's multiplier,
    so a coordinate that moves several joints of the chain gets the sum of their arms).
    """
    n = T.shape[0]
    P = links.shape[0]
    for s in prange(n):
        for i in range(P):
            L = links[i]
            for c in range(nchain[i]):
                q = ch_q[i, c]
                rate = abs(ch_mult[i, c])
                if ch_prism[i, c]:
                    out[s, i, q] += rate
                    continue
                J = ch_link[i, c]
                # axis through the child link's origin, direction R_J @ axis
                a0 = T[s, J, 0, 0] * ch_axis[i, c, 0] + T[s, J, 0, 1] * ch_axis[i, c, 1]
                a0 += T[s, J, 0, 2] * ch_axis[i, c, 2]
                a1 = T[s, J, 1, 0] * ch_axis[i, c, 0] + T[s, J, 1, 1] * ch_axis[i, c, 1]
                a1 += T[s, J, 1, 2] * ch_axis[i, c, 2]
                a2 = T[s, J, 2, 0] * ch_axis[i, c, 0] + T[s, J, 2, 1] * ch_axis[i, c, 1]
                a2 += T[s, J, 2, 2] * ch_axis[i, c, 2]
                best = 0.0
                for m in range(npoints[i]):
                    w = np.empty(3)
                    for r in range(3):
                        w[r] = (
                            T[s, L, r, 0] * points[i, m, 0]
                            + T[s, L, r, 1] * points[i, m, 1]
                            + T[s, L, r, 2] * points[i, m, 2]
                            + T[s, L, r, 3]
                            - T[s, J, r, 3]
                        )
                    along = w[0] * a0 + w[1] * a1 + w[2] * a2
                    e0, e1, e2 = w[0] - along * a0, w[1] - along * a1, w[2] - along * a2
                    best = max(best, e0 * e0 + e1 * e1 + e2 * e2)
                out[s, i, q] += rate * (np.sqrt(best) + rest[i])


@njit(cache=True)
def union_labels(n, a, b):
    """(n,) component label (the smallest member) of ``n`` nodes joined by the edges ``a[k]`` --
    ``b[k]`` (union-find with path halving)."""
    parent = np.arange(n)
    for k in range(a.shape[0]):
        x, y = a[k], b[k]
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        while parent[y] != y:
            parent[y] = parent[parent[y]]
            y = parent[y]
        if x < y:
            parent[y] = x
        elif y < x:
            parent[x] = y
    for i in range(n):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
    return parent


@njit(cache=True)
def _into_box(x, R, t, h, out):
    """The point of the box (rotation ``R``, centre ``t``, half extents ``h``) nearest ``x``."""
    for r in range(3):
        out[r] = t[r]
    for c in range(3):
        u = R[0, c] * (x[0] - t[0]) + R[1, c] * (x[1] - t[1]) + R[2, c] * (x[2] - t[2])
        u = min(max(u, -h[c]), h[c])
        for r in range(3):
            out[r] += R[r, c] * u


@njit(cache=True, parallel=True)
def box_box_distance_above(RA, tA, hA, RB, tB, hB, iters):
    """(n,) an upper bound of the distance of box A (n, 3, 3), (n, 3), half extents (n, 3) and
    box B, from alternating projections: ``p`` in A, ``q`` in B, ``|p - q|`` after ``iters``
    rounds (each round moves ``q`` to B's point nearest ``p`` and ``p`` to A's nearest ``q``;
    the distance never grows and tends to the boxes' distance). Every ``|p - q|`` is the
    distance of a point of A to a point of B, so it is at least the boxes' distance."""
    n = RA.shape[0]
    out = np.empty(n)
    for i in prange(n):
        p = tA[i].copy()
        q = np.empty(3)
        for _ in range(iters):
            _into_box(p, RB[i], tB[i], hB[i], q)
            _into_box(q, RA[i], tA[i], hA[i], p)
        _into_box(p, RB[i], tB[i], hB[i], q)
        out[i] = np.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)
    return out
