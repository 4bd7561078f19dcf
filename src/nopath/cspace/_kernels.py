"""Compiled kernel of the configuration-space signed distance (private; see
:mod:`nopath.cspace.signed_distance`).

One fused Numba kernel: ``prange`` over blocks of configurations; per configuration, forward
kinematics into small per-block arrays, then every *collision pair* of the model. A pair joins a
robot primitive to another solid: an obstacle, or another robot primitive (self-collision);
``pair_id[j]`` is the index of the name the user reads (an obstacle, or
``self:<link_a>/<link_b>``). The pair list *is* the collision model: allowed contacts, adjacent
links and masked obstacles are simply not in it, so changing the model never recompiles.

Culling keeps the result exact. For each pair we first compute a cheap lower bound ``lb`` of the
value :func:`nopath.geometry.pair_separation` returns; the pair with the smallest ``lb`` is
evaluated first, and any other pair whose ``lb`` is not below the current minimum is skipped
(it cannot lower it). The bounds (radii inflated slightly against rounding, see
``nopath.tolerances.CULL_RADIUS_REL``):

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

``clearance=True`` evaluates :func:`nopath.geometry.pair_clearance` instead: every value is then a
guaranteed lower bound of the pair's distance where it is positive (the witness re-check uses
it). The culling argument still holds: a skipped pair has a true distance at least its ``lb``,
which is above the running minimum, so the minimum stays a lower bound of every pair's distance.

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
    pair_value,
    sphere_box_sd,
)
from nopath.model.robot import _fk_into


@njit(cache=True, inline="always")
def _cull_bound(ka, pa, Ra, ta, ra, ia, kb, pb, Rb, tb, rb, ib, nb, offb):
    """Lower bound of the pair value of solids ``ia`` (side A tables) and ``ib`` (side B)."""
    kB = kb[ib]
    if kB == HALFSPACE:
        h = nb[ib, 0] * ta[ia, 0] + nb[ib, 1] * ta[ia, 1] + nb[ib, 2] * ta[ia, 2]
        return h - offb[ib] - ra[ia]
    d0 = tb[ib, 0] - ta[ia, 0]
    d1 = tb[ib, 1] - ta[ia, 1]
    d2 = tb[ib, 2] - ta[ia, 2]
    if ka[ia] == BOX and kB == BOX:
        rA = ra[ia]
        rB = rb[ib]
        best = -math.inf
        for i in range(3):
            g = abs(d0 * Ra[ia, 0, i] + d1 * Ra[ia, 1, i] + d2 * Ra[ia, 2, i]) - pa[ia, i] - rB
            if g > best:
                best = g
            g = abs(d0 * Rb[ib, 0, i] + d1 * Rb[ib, 1, i] + d2 * Rb[ib, 2, i]) - pb[ib, i] - rA
            if g > best:
                best = g
        return best
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - ra[ia] - rb[ib]


@njit(cache=True, inline="always")
def _rot9(R, k):
    """Rotation R[k] (3, 3) as a row-major 9-tuple (no view)."""
    return (
        R[k, 0, 0], R[k, 0, 1], R[k, 0, 2],
        R[k, 1, 0], R[k, 1, 1], R[k, 1, 2],
        R[k, 2, 0], R[k, 2, 1], R[k, 2, 2],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _pair_above(ka, pa, Ra, ta, Va, ia, kb, pb, Rb, tb, Vb, ib, bound, clearance):
    """pair_separation_above (or pair_clearance_above) of solids ``ia`` and ``ib``, from tables.

    Box-box and sphere-box (the paper's scenes) read the table entries as scalars: no array
    views, whose atomic reference counts on the shared tables would serialise the threads.
    Their values are the same for both modes (the SAT value is a lower bound of the distance
    when positive; the sphere-box value is exact). Other pairs go through the array API, with
    the vertex tables ``Va``/``Vb`` of their sides (convex hulls).
    """
    kA = ka[ia]
    kB = kb[ib]
    if kA == BOX and kB == BOX:
        return box_box_sat(
            (pa[ia, 0], pa[ia, 1], pa[ia, 2]),
            _rot9(Ra, ia),
            (ta[ia, 0], ta[ia, 1], ta[ia, 2]),
            (pb[ib, 0], pb[ib, 1], pb[ib, 2]),
            _rot9(Rb, ib),
            (tb[ib, 0], tb[ib, 1], tb[ib, 2]),
            bound,
        )
    if kA == BOX and kB == SPHERE:
        return sphere_box_sd(
            (tb[ib, 0], tb[ib, 1], tb[ib, 2]),
            pb[ib, 0],
            _rot9(Ra, ia),
            (ta[ia, 0], ta[ia, 1], ta[ia, 2]),
            (pa[ia, 0], pa[ia, 1], pa[ia, 2]),
        )
    if kA == SPHERE and kB == BOX:
        return sphere_box_sd(
            (ta[ia, 0], ta[ia, 1], ta[ia, 2]),
            pa[ia, 0],
            _rot9(Rb, ib),
            (tb[ib, 0], tb[ib, 1], tb[ib, 2]),
            (pb[ib, 0], pb[ib, 1], pb[ib, 2]),
        )
    return pair_value(
        kA, pa[ia], Ra[ia], ta[ia], Va, kB, pb[ib], Rb[ib], tb[ib], Vb, bound, clearance
    )


@njit(cache=True, inline="always")
def _pair_loop(J, start, lb, pa_, pb_, ids, ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, cull,
               clearance, best, best_id, best_j, j0):  # fmt: skip
    """Evaluate pairs ``start, start+1, ... (mod J)`` of one pair list (indices ``pa_``/``pb_``
    into side A / side B tables, names ``ids``), skipping those whose cull bound ``lb`` is above
    the running minimum. ``j0`` offsets the list's pair indices for the tie-break (lowest
    index wins a tie). Returns the updated ``(best, best_id, best_j)``."""
    for k in range(J):
        j = start + k
        if j >= J:
            j -= J
        if cull and lb[j0 + j] > best:
            continue
        v = _pair_above(ka, pa, Ra, ta, Va, pa_[j], kb, pb, Rb, tb, Vb, pb_[j], best, clearance)
        if v < best or (v == best and (j0 + j < best_j if best_j >= 0 else best_id < 0)):
            best = v
            best_id = ids[j]
            best_j = j0 + j
    return best, best_id, best_j


@njit(cache=True)
def _sdf_block(
    lo, hi, lR, lt, wR, wt, lb, Q, order, parent, jtype, qidx, origin_R, origin_t, axis,
    r_link, r_kind, r_params, r_R, r_t, r_rad, r_verts, o_kind, o_params, o_R, o_t, o_rad, o_n,
    o_off, o_verts, op_a, op_b, op_id, sp_a, sp_b, sp_id, static_val, static_id, cull, clearance,
    out_val, out_id, out_pair,
):  # fmt: skip
    """Evaluate configurations ``lo..hi-1`` into ``out_val``/``out_id``/``out_pair`` (scratch
    arrays given); ``out_pair`` is the argmin pair's index (obstacle pairs, then self pairs;
    -1 for a pair that does not depend on q).

    Two pair lists: obstacle pairs ``(op_a[j], op_b[j])`` (robot primitive, obstacle) and self
    pairs ``(sp_a[j], sp_b[j])`` (two robot primitives), with name ids ``op_id`` / ``sp_id``.
    Each list is walked once (:func:`_pair_loop`, one inlined call site for both), starting at
    its pair of smallest cull bound so that the running minimum is tight early; the list holding the
    overall smallest bound goes first.
    """
    R_ = r_link.shape[0]
    Jo = op_a.shape[0]
    Js = sp_a.shape[0]
    for i in range(lo, hi):
        _fk_into(Q, i, order, parent, jtype, qidx, origin_R, origin_t, axis, lR, lt)
        for p in range(R_):
            k = r_link[p]
            for a in range(3):
                s = lt[k, a]
                for c in range(3):
                    s += lR[k, a, c] * r_t[p, c]
                wt[p, a] = s
                for b in range(3):
                    s = 0.0
                    for c in range(3):
                        s += lR[k, a, c] * r_R[p, c, b]
                    wR[p, a, b] = s
        best = static_val
        best_id = static_id
        best_j = -1
        o_first = 0
        s_first = 0
        if cull:
            lo_o = math.inf
            for j in range(Jo):
                v = _cull_bound(
                    r_kind, r_params, wR, wt, r_rad, op_a[j], o_kind, o_params, o_R, o_t, o_rad,
                    op_b[j], o_n, o_off,
                )  # fmt: skip
                lb[j] = v
                if v < lo_o:
                    lo_o = v
                    o_first = j
            lo_s = math.inf
            for j in range(Js):
                v = _cull_bound(
                    r_kind, r_params, wR, wt, r_rad, sp_a[j], r_kind, r_params, wR, wt, r_rad,
                    sp_b[j], o_n, o_off,
                )  # fmt: skip
                lb[Jo + j] = v
                if v < lo_s:
                    lo_s = v
                    s_first = j
            self_first = lo_s < lo_o  # the most promising list first
        else:
            self_first = False
        for phase in range(2):
            # One (inlined) call site for both lists: pick the list and its side-B tables.
            if (phase == 0) == self_first:
                J, first, pa_, pb_, ids, j0 = Js, s_first, sp_a, sp_b, sp_id, Jo
                kb, pb, Rb, tb, vb = r_kind, r_params, wR, wt, r_verts
            else:
                J, first, pa_, pb_, ids, j0 = Jo, o_first, op_a, op_b, op_id, 0
                kb, pb, Rb, tb, vb = o_kind, o_params, o_R, o_t, o_verts
            best, best_id, best_j = _pair_loop(
                J, first, lb, pa_, pb_, ids, r_kind, r_params, wR, wt, r_verts, kb, pb, Rb, tb,
                vb, cull, clearance, best, best_id, best_j, j0,
            )  # fmt: skip
        out_val[i] = best
        out_id[i] = best_id
        out_pair[i] = best_j


@njit(cache=True, parallel=True)
def sdf_kernel(
    Q, order, parent, jtype, qidx, origin_R, origin_t, axis,
    r_link, r_kind, r_params, r_R, r_t, r_rad, r_verts, o_kind, o_params, o_R, o_t, o_rad, o_n,
    o_off, o_verts, op_a, op_b, op_id, sp_a, sp_b, sp_id, static_val, static_id, block, cull,
    clearance, out_val, out_id, out_pair,
):  # fmt: skip
    """Signed distance out_val (N,) and argmin name id out_id (N,) for configurations Q (N, dof).

    Robot tables as in :class:`nopath.model.robot._Tables`; ``r_*`` (R, ...) describe the robot
    primitives that appear in some q-dependent pair (link index, kind, params (4,), local pose
    R (3, 3) / t (3,), inflated bounding radius); ``o_*`` (O, ...) the obstacles (kind, params,
    pose, inflated bounding radius, halfspace normal (3,) and offset). ``r_verts`` / ``o_verts``
    (M, 3) are the vertex tables of the robot's and the obstacles' convex hulls (rows named by
    a CONVEX solid's params; (0, 3) when there is none): one array each, so a model with hulls
    uses the same compiled kernel. The pair lists are
    described in :func:`_sdf_block`; ``static_val``/``static_id`` are the precomputed minimum
    over the pairs that do not depend on q (inf / -1 if none).
    """
    N = Q.shape[0]
    L = order.shape[0]
    R_ = r_link.shape[0]
    J = op_a.shape[0] + sp_a.shape[0]
    n_blocks = (N + block - 1) // block
    for blk in prange(n_blocks):
        lR = np.empty((L, 3, 3))
        lt = np.empty((L, 3))
        wR = np.empty((R_, 3, 3))
        wt = np.empty((R_, 3))
        lb = np.empty(J)
        stop = min(N, (blk + 1) * block)
        _sdf_block(
            blk * block, stop, lR, lt, wR, wt, lb, Q, order, parent, jtype, qidx, origin_R,
            origin_t, axis, r_link, r_kind, r_params, r_R, r_t, r_rad, r_verts, o_kind, o_params,
            o_R, o_t, o_rad, o_n, o_off, o_verts, op_a, op_b, op_id, sp_a, sp_b, sp_id,
            static_val, static_id, cull, clearance, out_val, out_id, out_pair,
        )  # fmt: skip


@njit(cache=True)
def pair_values(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, clearance, out):
    """``out[j]`` = pair value of solid ``j`` of side A against solid ``j`` of side B (world
    poses given, vertex tables ``Va``/``Vb`` of the two sides; used for the fixed pairs and for
    diagnostics)."""
    for j in range(ka.shape[0]):
        out[j] = pair_value(
            ka[j], pa[j], Ra[j], ta[j], Va, kb[j], pb[j], Rb[j], tb[j], Vb, math.inf, clearance
        )
