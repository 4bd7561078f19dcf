"""A second oracle of the geometry tests: closed-form certificates, independent of coal and of
nopath's kernels.

A point x with sd_A(x) < 0 and sd_B(x) < 0 proves that two solids interpenetrate; a unit
direction u with max_{x in A} u.x < min_{y in B} u.y proves them apart by at least the
difference (the gap along u). Both are checked here with exact closed-form point signed
distances and support functions; Nelder-Mead (or a list of candidate directions, wherever they
come from: coal's witnesses, the separating axes of two boxes, the direction of GJK's own lower
bound) only proposes them. Loaded by the tests from this file (``tests/data``: no package).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from nopath import geometry as g

#: GJK pairs of nopath.geometry, in kind order.
GJK_PAIRS = {(g.CAPSULE, g.CYLINDER), (g.BOX, g.CYLINDER), (g.CYLINDER, g.CYLINDER)}


def sd_np(kind, p, R, t, x):
    l = R.T @ (np.asarray(x, float) - t)
    if kind == g.SPHERE:
        return np.linalg.norm(l) - p[0]
    if kind == g.CAPSULE:
        s = np.clip(l[2], -p[1], p[1])
        return np.linalg.norm(l - np.array([0, 0, s])) - p[0]
    if kind == g.BOX:
        q = np.abs(l) - p[:3]
        return np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0)
    if kind == g.CYLINDER:
        q = np.array([np.hypot(l[0], l[1]) - p[0], abs(l[2]) - p[1]])
        return np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0)
    return l[2]


def h_np(kind, p, R, t, u):
    """support value max_{x in solid} u.x (u unit)"""
    l = R.T @ u
    base = t @ u
    if kind == g.SPHERE:
        return base + p[0]
    if kind == g.CAPSULE:
        return base + p[1] * abs(l[2]) + p[0]
    if kind == g.BOX:
        return base + np.abs(l) @ p[:3]
    if kind == g.CYLINDER:
        return base + p[1] * abs(l[2]) + p[0] * np.hypot(l[0], l[1])
    return np.inf if abs(l[2] - 1) > 0 else base


def h_batch(kind, p, R, t, u):
    """Vectorised :func:`h_np`: support values max_{x in solid} u_i.x for unit rows u (N, 3)
    (bounded kinds only)."""
    l = np.einsum("nji,nj->ni", R, u)
    base = np.einsum("ni,ni->n", t, u)
    if kind == g.SPHERE:
        return base + p[0]
    if kind == g.CAPSULE:
        return base + p[1] * np.abs(l[:, 2]) + p[0]
    if kind == g.BOX:
        return base + np.abs(l) @ p[:3]
    if kind == g.CYLINDER:
        return base + p[1] * np.abs(l[:, 2]) + p[0] * np.hypot(l[:, 0], l[:, 1])
    raise AssertionError(kind)


def sat_axes(Ra, Rb):
    """The 15 separating-axis candidates of two boxes (face normals of each, cross products of
    their edge directions), (15, N, 3); parallel-edge crosses come out zero and are skipped."""
    axes = [Ra[:, :, i] for i in range(3)] + [Rb[:, :, j] for j in range(3)]
    axes += [np.cross(Ra[:, :, i], Rb[:, :, j]) for i in range(3) for j in range(3)]
    return np.stack(axes)


def proven_gap(ka, pa, Ra, ta, kb, pb, Rb, tb, U):
    """Separating-direction certificates: for each pose the gap -h_B(-u) - h_A(u) (u from A to
    B) along the best of the candidate directions +-U (K, N, 3), normalised here. A gap g > 0
    proves the solids apart by at least g (exact closed-form support functions; rounding
    ~1e-15). For a halfspace B the only finite direction is -n: the gap is then the height of A
    above it."""
    if kb == g.HALFSPACE:
        n = Rb[:, :, 2]
        return -np.einsum("ni,ni->n", n, tb) - h_batch(ka, pa, Ra, ta, -n)
    best = np.full(len(ta), -np.inf)
    for u in U:
        nrm = np.linalg.norm(u, axis=1, keepdims=True)
        good = np.all(np.isfinite(u), axis=1) & (nrm[:, 0] > 0)
        u = np.where(good[:, None], u / np.where(nrm > 0, nrm, 1.0), [[1.0, 0.0, 0.0]])
        for sg in (1.0, -1.0):  # candidates of either orientation (SAT axes have none)
            gap = -h_batch(kb, pb, Rb, tb, -sg * u) - h_batch(ka, pa, Ra, ta, sg * u)
            best = np.maximum(best, np.where(good, gap, -np.inf))
    return best


def certified_gap(ka, pa, kb, pb, poses, oracle, idx, enough):
    """Proven distance lower bounds at the poses ``idx``: the best separating-direction gap
    (:func:`proven_gap`) over coal's normal and witness direction, the 15 SAT axes (box-box)
    and the direction GJK's lower bound came from (GJK pairs: a candidate like any other, the
    gap along it is computed here with our own support functions); where that is still below
    ``enough`` (array), a Nelder-Mead search from those starts. Returns (gaps, searches)."""
    Ra, ta, Rb, tb = (p[idx] for p in poses)
    U = [oracle["normal"][idx], oracle["p2"][idx] - oracle["p1"][idx]]
    if ka == kb == g.BOX:
        U += list(sat_axes(Ra, Rb))
    elif (min(ka, kb), max(ka, kb)) in GJK_PAIRS:
        U.append(g._gjk_lower_bound_directions(ka, pa, Ra, ta, kb, pb, Rb, tb))
    gap = proven_gap(ka, pa, Ra, ta, kb, pb, Rb, tb, np.stack(U))
    searched = np.flatnonzero(gap < enough)
    for m in searched:
        starts = [u[m] for u in U if np.all(np.isfinite(u[m])) and np.any(u[m] != 0)]
        starts.append(tb[m] - ta[m] + 1e-9)
        args = (ka, pa, Ra[m], ta[m], kb, pb, Rb[m], tb[m])
        gap[m] = max(gap[m], search_gap(*args, starts, enough=enough[m]))
    return gap, len(searched)


def search_overlap(ka, pa, Ra, ta, kb, pb, Rb, tb, x0s):
    """min_x max(sd_A(x), sd_B(x)) found from the starts x0s (stopping at the first start that
    reaches < 0): a value < 0 proves interpenetration (x is inside both solids)."""

    def F(x):
        return max(sd_np(ka, pa, Ra, ta, x), sd_np(kb, pb, Rb, tb, x))

    best = np.inf
    for x0 in x0s:
        r = minimize(
            F,
            x0,
            method="Nelder-Mead",
            options=dict(
                xatol=1e-13,
                fatol=1e-15,
                maxiter=4000,
                initial_simplex=x0 + 1e-4 * np.vstack([np.zeros(3), np.eye(3)]),
            ),
        )
        best = min(best, r.fun)
        if best < 0:
            break
    return best


def search_gap(ka, pa, Ra, ta, kb, pb, Rb, tb, u0s, enough=0.0):
    """max_u gap(u) = -h_B(-u) - h_A(u) found from the starts u0s (stopping at the first start
    whose gap exceeds ``enough``): a value > 0 proves the solids apart by at least that much."""

    def G(u):
        u = u / np.linalg.norm(u)
        return -(-h_np(kb, pb, Rb, tb, -u) - h_np(ka, pa, Ra, ta, u))

    gbest = -np.inf
    for u0 in u0s:
        r = minimize(
            G,
            u0,
            method="Nelder-Mead",
            options=dict(
                xatol=1e-13,
                fatol=1e-15,
                maxiter=4000,
                initial_simplex=u0 + 1e-3 * np.vstack([np.zeros(3), np.eye(3)]),
            ),
        )
        gbest = max(gbest, -r.fun)
        if gbest > enough:
            break
    return gbest


def arbitrate(ka, pa, kb, pb, Ra, ta, Rb, tb, idx, oracle, claim):
    """For each pose index: +1 proven apart, -1 proven interpenetrating, 0 undecided. The
    searches start from coal's witness points and normal (``oracle``, from :func:`coal_eval`);
    the proof of ``claim`` (our sign, +-1 per index) is looked for first, the other only when
    that fails (the two cannot both exist)."""
    out = np.zeros(len(idx), dtype=int)
    for m, i in enumerate(idx):
        p1 = oracle["p1"][i]
        p2 = oracle["p2"][i]
        x0 = 0.5 * (p1 + p2)
        jitter = np.random.default_rng(i).normal(size=(8, 3)) * 1e-3
        xs = [p1, p2, x0, 0.5 * (ta[i] + tb[i]), *(x0 + jitter)]
        us = [oracle["normal"][i], tb[i] - ta[i] + 1e-9, *jitter[:4] * 1e3]
        xs = [x for x in xs if np.all(np.isfinite(x))]
        us = [u for u in us if np.all(np.isfinite(u)) and np.any(u != 0)]
        args = (ka, pa, Ra[i], ta[i], kb, pb, Rb[i], tb[i])
        for side in (claim[m], -claim[m]):
            if side > 0 and search_gap(*args, us) > 0:
                out[m] = 1
                break
            if side < 0 and search_overlap(*args, xs) < 0:
                out[m] = -1
                break
    return out
