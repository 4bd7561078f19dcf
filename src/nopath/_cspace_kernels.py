"""Compiled kernel of the configuration-space signed distance (private; see :mod:`nopath.cspace`).

One fused Numba kernel: ``prange`` over blocks of configurations; per configuration, forward
kinematics into small per-block arrays, then every (moving robot primitive, obstacle) pair.

Culling keeps the result exact. For each pair we first compute a cheap lower bound ``lb`` of the
value :func:`nopath.geometry.pair_separation` returns; the pair with the smallest ``lb`` is
evaluated first, and any other pair whose ``lb`` is not below the current minimum is skipped
(it cannot lower it). The bounds:

* generic pair: ``|c_a - c_b| - r_a - r_b`` (bounding balls about the primitive centres). The
  exact distance of two solids is at least that of their bounding balls; when they interpenetrate,
  moving them ``r_a + r_b - |c_a - c_b|`` apart separates the balls and hence the solids, so the
  penetration depth is at most that and ``-depth >= lb``.
* halfspace obstacle: ``n.c_a - offset - r_a`` (the closed form for a ball; a solid inside the ball
  reaches no deeper).
* box-box: the separating-axis value is only a lower bound of the distance, possibly below the
  ball bound, so we bound it through its own face-axis terms: for a face axis ``a_i`` of box A,
  the SAT gap ``|d.a_i| - h_i - proj_B(a_i)`` is at least ``|d.a_i| - h_i - r_b``; the SAT value is
  the maximum over its axes, so it is at least the maximum of these terms (and of B's).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from nopath.geometry import BOX, HALFSPACE, pair_separation
from nopath.robot import _fk_into


@njit(cache=True, inline="always")
def _cull_bound(ka, pa, Ra, ta, ra, kb, pb, Rb, tb, rb, nb, offb):
    """Lower bound of pair_separation(a, b) for robot primitive a and obstacle b (see module)."""
    if kb == HALFSPACE:
        return nb[0] * ta[0] + nb[1] * ta[1] + nb[2] * ta[2] - offb - ra
    d0 = tb[0] - ta[0]
    d1 = tb[1] - ta[1]
    d2 = tb[2] - ta[2]
    if ka == BOX and kb == BOX:
        best = -math.inf
        for i in range(3):
            g = abs(d0 * Ra[0, i] + d1 * Ra[1, i] + d2 * Ra[2, i]) - pa[i] - rb
            if g > best:
                best = g
            g = abs(d0 * Rb[0, i] + d1 * Rb[1, i] + d2 * Rb[2, i]) - pb[i] - ra
            if g > best:
                best = g
        return best
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - ra - rb


@njit(cache=True)
def _sdf_block(
    lo,
    hi,
    lR,
    lt,
    wR,
    wt,
    lb,
    Q,
    order,
    parent,
    jtype,
    qidx,
    origin_R,
    origin_t,
    axis,
    m_link,
    m_kind,
    m_params,
    m_R,
    m_t,
    m_rad,
    o_kind,
    o_params,
    o_R,
    o_t,
    o_rad,
    o_n,
    o_off,
    static_val,
    static_id,
    cull,
    out_val,
    out_id,
):
    """Evaluate configurations ``lo..hi-1`` into ``out_val``/``out_id`` (scratch arrays given)."""
    P = m_link.shape[0]
    O = o_kind.shape[0]
    for i in range(lo, hi):
        _fk_into(Q[i], order, parent, jtype, qidx, origin_R, origin_t, axis, lR, lt)
        for p in range(P):
            k = m_link[p]
            for a in range(3):
                s = lt[k, a]
                for c in range(3):
                    s += lR[k, a, c] * m_t[p, c]
                wt[p, a] = s
                for b in range(3):
                    s = 0.0
                    for c in range(3):
                        s += lR[k, a, c] * m_R[p, c, b]
                    wR[p, a, b] = s
        best = static_val
        best_id = static_id
        if cull:
            first = -1
            first_lb = math.inf
            for p in range(P):
                for o in range(O):
                    v = _cull_bound(
                        m_kind[p],
                        m_params[p],
                        wR[p],
                        wt[p],
                        m_rad[p],
                        o_kind[o],
                        o_params[o],
                        o_R[o],
                        o_t[o],
                        o_rad[o],
                        o_n[o],
                        o_off[o],
                    )
                    lb[p * O + o] = v
                    if v < first_lb:
                        first_lb = v
                        first = p * O + o
            if first >= 0 and first_lb < best:
                p = first // O
                o = first - p * O
                v = pair_separation(
                    m_kind[p], m_params[p], wR[p], wt[p], o_kind[o], o_params[o], o_R[o], o_t[o]
                )
                if v < best:
                    best = v
                    best_id = o
            for p in range(P):
                for o in range(O):
                    j = p * O + o
                    if j == first or lb[j] >= best:
                        continue
                    v = pair_separation(
                        m_kind[p],
                        m_params[p],
                        wR[p],
                        wt[p],
                        o_kind[o],
                        o_params[o],
                        o_R[o],
                        o_t[o],
                    )
                    if v < best:
                        best = v
                        best_id = o
        else:
            for p in range(P):
                for o in range(O):
                    v = pair_separation(
                        m_kind[p],
                        m_params[p],
                        wR[p],
                        wt[p],
                        o_kind[o],
                        o_params[o],
                        o_R[o],
                        o_t[o],
                    )
                    if v < best:
                        best = v
                        best_id = o
        out_val[i] = best
        out_id[i] = best_id


@njit(cache=True, parallel=True)
def sdf_kernel(
    Q,
    order,
    parent,
    jtype,
    qidx,
    origin_R,
    origin_t,
    axis,
    m_link,
    m_kind,
    m_params,
    m_R,
    m_t,
    m_rad,
    o_kind,
    o_params,
    o_R,
    o_t,
    o_rad,
    o_n,
    o_off,
    static_val,
    static_id,
    block,
    cull,
    out_val,
    out_id,
):
    """Signed distance out_val (N,) and argmin obstacle out_id (N,) for configurations Q (N, dof).

    Robot tables as in :class:`nopath.robot._Tables`; ``m_*`` (P, ...) describe the primitives on
    moving links (link index, kind, params (4,), local pose R (3, 3) / t (3,), bounding radius);
    ``o_*`` (O, ...) the obstacles (kind, params, pose, bounding radius, halfspace normal (3,) and
    offset). ``static_val``/``static_id`` are the precomputed minimum over primitives on links
    that no moving joint affects (inf / -1 if none).
    """
    N = Q.shape[0]
    L = order.shape[0]
    P = m_link.shape[0]
    O = o_kind.shape[0]
    n_blocks = (N + block - 1) // block
    for blk in prange(n_blocks):
        lR = np.empty((L, 3, 3))
        lt = np.empty((L, 3))
        wR = np.empty((P, 3, 3))
        wt = np.empty((P, 3))
        lb = np.empty(P * O)
        stop = min(N, (blk + 1) * block)
        _sdf_block(
            blk * block,
            stop,
            lR,
            lt,
            wR,
            wt,
            lb,
            Q,
            order,
            parent,
            jtype,
            qidx,
            origin_R,
            origin_t,
            axis,
            m_link,
            m_kind,
            m_params,
            m_R,
            m_t,
            m_rad,
            o_kind,
            o_params,
            o_R,
            o_t,
            o_rad,
            o_n,
            o_off,
            static_val,
            static_id,
            cull,
            out_val,
            out_id,
        )


@njit(cache=True)
def sdf_kernel_serial(
    Q,
    order,
    parent,
    jtype,
    qidx,
    origin_R,
    origin_t,
    axis,
    m_link,
    m_kind,
    m_params,
    m_R,
    m_t,
    m_rad,
    o_kind,
    o_params,
    o_R,
    o_t,
    o_rad,
    o_n,
    o_off,
    static_val,
    static_id,
    block,
    cull,
    out_val,
    out_id,
):
    """Single-threaded :func:`sdf_kernel` for small batches (no thread-pool wake-up)."""
    N = Q.shape[0]
    L = order.shape[0]
    P = m_link.shape[0]
    O = o_kind.shape[0]
    lR = np.empty((L, 3, 3))
    lt = np.empty((L, 3))
    wR = np.empty((P, 3, 3))
    wt = np.empty((P, 3))
    lb = np.empty(P * O)
    _sdf_block(
        0,
        N,
        lR,
        lt,
        wR,
        wt,
        lb,
        Q,
        order,
        parent,
        jtype,
        qidx,
        origin_R,
        origin_t,
        axis,
        m_link,
        m_kind,
        m_params,
        m_R,
        m_t,
        m_rad,
        o_kind,
        o_params,
        o_R,
        o_t,
        o_rad,
        o_n,
        o_off,
        static_val,
        static_id,
        cull,
        out_val,
        out_id,
    )


@njit(cache=True)
def static_min(s_kind, s_params, s_R, s_t, o_kind, o_params, o_R, o_t):
    """Minimum pair_separation (and argmin obstacle) over fixed primitives (S, ...) x obstacles."""
    best = math.inf
    best_id = -1
    for p in range(s_kind.shape[0]):
        for o in range(o_kind.shape[0]):
            v = pair_separation(
                s_kind[p], s_params[p], s_R[p], s_t[p], o_kind[o], o_params[o], o_R[o], o_t[o]
            )
            if v < best:
                best = v
                best_id = o
    return best, best_id
