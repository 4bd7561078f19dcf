"""Compiled kernel of the configuration-space signed distance (private; see :mod:`nopath.cspace`).

One fused Numba kernel: ``prange`` over blocks of configurations; per configuration, forward
kinematics into small per-block arrays, then every (moving robot primitive, obstacle) pair.

Culling keeps the result exact. For each pair we first compute a cheap lower bound ``lb`` of the
value :func:`nopath.geometry.pair_separation` returns; the pair with the smallest ``lb`` is
evaluated first, and any other pair whose ``lb`` is not below the current minimum is skipped
(it cannot lower it). The bounds (radii inflated slightly against rounding, see
``nopath.cspace.CULL_RADIUS_REL``):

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

The pairs that are evaluated only need their value when it is below the current minimum:
:func:`nopath.geometry.box_box_sat` stops at the first separating axis whose gap is above it
(the exact value, bit-identical, whenever it is not).

Speed notes (measured): the hot box-box and sphere-box pairs read table entries as scalars
(:func:`_pair_above`), which avoids most array views. Compiling the block with Numba's private
``_nrt=False`` flag (no reference counting) was about 2x faster still, but fails to compile on
a fresh cache as soon as a pair in the call graph allocates (GJK for cylinders), so it is off.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from nopath.geometry import (
    BOX,
    HALFSPACE,
    SPHERE,
    box_box_sat,
    pair_separation,
    pair_separation_above,
    sphere_box_sd,
)
from nopath.robot import _fk_into


@njit(cache=True, inline="always")
def _cull_bound(
    p, o, m_kind, m_params, wR, wt, m_rad, o_kind, o_params, o_R, o_t, o_rad, o_n, o_off
):
    """Lower bound of the pair value of robot primitive p and obstacle o (see module)."""
    kb = o_kind[o]
    if kb == HALFSPACE:
        h = o_n[o, 0] * wt[p, 0] + o_n[o, 1] * wt[p, 1] + o_n[o, 2] * wt[p, 2]
        return h - o_off[o] - m_rad[p]
    d0 = o_t[o, 0] - wt[p, 0]
    d1 = o_t[o, 1] - wt[p, 1]
    d2 = o_t[o, 2] - wt[p, 2]
    if m_kind[p] == BOX and kb == BOX:
        ra = m_rad[p]
        rb = o_rad[o]
        best = -math.inf
        for i in range(3):
            g = abs(d0 * wR[p, 0, i] + d1 * wR[p, 1, i] + d2 * wR[p, 2, i]) - m_params[p, i] - rb
            if g > best:
                best = g
            g = abs(d0 * o_R[o, 0, i] + d1 * o_R[o, 1, i] + d2 * o_R[o, 2, i]) - o_params[o, i] - ra
            if g > best:
                best = g
        return best
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - m_rad[p] - o_rad[o]


@njit(cache=True, inline="always")
def _rot9(R, k):
    """Rotation R[k] (3, 3) as a row-major 9-tuple (no view)."""
    return (
        R[k, 0, 0], R[k, 0, 1], R[k, 0, 2],
        R[k, 1, 0], R[k, 1, 1], R[k, 1, 2],
        R[k, 2, 0], R[k, 2, 1], R[k, 2, 2],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _pair_above(p, o, m_kind, m_params, wR, wt, o_kind, o_params, o_R, o_t, bound):
    """pair_separation_above(robot primitive p, obstacle o, bound) from the tables.

    Box-box and sphere-box (the paper's scenes) read the table entries as scalars: no array
    views, whose atomic reference counts on the shared tables would serialise the threads.
    Other pairs go through the array API (bit-identical either way).
    """
    ka = m_kind[p]
    kb = o_kind[o]
    if ka == BOX and kb == BOX:
        return box_box_sat(
            (m_params[p, 0], m_params[p, 1], m_params[p, 2]),
            _rot9(wR, p),
            (wt[p, 0], wt[p, 1], wt[p, 2]),
            (o_params[o, 0], o_params[o, 1], o_params[o, 2]),
            _rot9(o_R, o),
            (o_t[o, 0], o_t[o, 1], o_t[o, 2]),
            bound,
        )
    if ka == BOX and kb == SPHERE:
        return sphere_box_sd(
            (o_t[o, 0], o_t[o, 1], o_t[o, 2]),
            o_params[o, 0],
            _rot9(wR, p),
            (wt[p, 0], wt[p, 1], wt[p, 2]),
            (m_params[p, 0], m_params[p, 1], m_params[p, 2]),
        )
    if ka == SPHERE and kb == BOX:
        return sphere_box_sd(
            (wt[p, 0], wt[p, 1], wt[p, 2]),
            m_params[p, 0],
            _rot9(o_R, o),
            (o_t[o, 0], o_t[o, 1], o_t[o, 2]),
            (o_params[o, 0], o_params[o, 1], o_params[o, 2]),
        )
    return pair_separation_above(
        ka, m_params[p], wR[p], wt[p], kb, o_params[o], o_R[o], o_t[o], bound
    )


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
        _fk_into(Q, i, order, parent, jtype, qidx, origin_R, origin_t, axis, lR, lt)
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
            # Ties go to the fixed geometry, then to the lowest pair index p * O + o: the same
            # argmin as the plain loop (cull=False), whatever order the pairs are evaluated in.
            best_j = -1
            first = -1
            first_lb = math.inf
            for p in range(P):
                for o in range(O):
                    v = _cull_bound(
                        p, o, m_kind, m_params, wR, wt, m_rad, o_kind, o_params, o_R, o_t,
                        o_rad, o_n, o_off,
                    )  # fmt: skip
                    lb[p * O + o] = v
                    if v < first_lb:
                        first_lb = v
                        first = p * O + o
            if first >= 0 and first_lb <= best:
                p = first // O
                o = first - p * O
                v = _pair_above(p, o, m_kind, m_params, wR, wt, o_kind, o_params, o_R, o_t, best)
                if v < best or (v == best and static_id < 0):
                    best = v
                    best_id = o
                    best_j = first
            for p in range(P):
                for o in range(O):
                    j = p * O + o
                    if j == first or lb[j] > best:
                        continue
                    v = _pair_above(
                        p, o, m_kind, m_params, wR, wt, o_kind, o_params, o_R, o_t, best
                    )
                    if v < best or (v == best and best_j >= 0 and j < best_j):
                        best = v
                        best_id = o
                        best_j = j
        else:
            # reference path (tests): every pair in full through the array API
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
