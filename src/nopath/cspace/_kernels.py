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
(it cannot lower it). Every bound is a lower bound of the two solids' signed distance, taken
over solids that contain them (the signed distance only decreases when the solids grow: a
translation that separates the larger ones separates the smaller ones). ``lb`` is the largest
of those that apply (all with half widths and radii inflated slightly against rounding, see
``nopath.tolerances.CULL_RADIUS_REL``):

* balls: ``|c_a - c_b| - r_a - r_b``, bounding balls about the solids' bound centres (a
  primitive's origin; the centre of a convex hull's vertex box). Not for box-box (below).
* separating axes: for a unit axis ``u``, ``|d.u| - w_a(u) - w_b(u)`` (``d = c_b - c_a``,
  ``w(u)`` a solid's half width along ``u``: exact for spheres, capsules, cylinders and boxes,
  that of the enclosing box for a hull). Outside, the gap along any axis is at most the
  distance; inside, moving the solids apart by the overlap along ``u`` separates them, so the
  penetration depth is at most it. Axes: a box's (or a hull's enclosing box's) three face
  axes, a capsule's or cylinder's own axis. Box-box pairs use only the six face axes: the
  SAT value is the maximum over its 15 axes (a lower bound of the distance, possibly below the
  ball bound), so it is at least these terms; a robot box against a box obstacle (the paper's
  scenes) takes the other box's ball radius for its half width (cheaper, looser: the SAT
  evaluation of a pair it lets through stops early anyway).
* two capsules or cylinders: the distance of their axis segments minus the radii (the
  capsules about the segments contain the solids; capsule-capsule: the pair's own closed form).
* halfspace obstacle: ``n.c_a - offset - w_a(n)``.
* a pair decided by GJK (a cylinder with anything but a sphere or halfspace, a convex hull
  with anything but a halfspace) returns, when apart, GJK's proven lower bound of the distance,
  which can lie a little below it (its stopping gap; a stall): its ``lb`` is lowered by
  ``nopath.tolerances.CULL_GJK_MARGIN_ABS_M`` (+ ``CULL_GJK_MARGIN_REL`` relative), far more
  than either. (The sign cannot change through this in any case: a pair whose returned value
  lies below its distance has a positive value.)

Cheap forms of the same bounds (same values up to rounding, which the inflation covers):

* a sphere, capsule or cylinder against a box: the box's axes are those of one of the scene's
  few distinct box orientations (``frames``); per configuration each such robot primitive's
  centre, half widths along the frame's axes and own axis are expressed in each frame once
  (``pf``), and a pair's bound is then a few subtractions.
* self pairs, when the model has many primitive pairs per link pair (the Panda's sphere
  models): one ball about each link's solids bounds every pair of two links (``g_*``, ``lk_*``);
  a pair gets its own bound only where that link-pair bound does not skip it, and the pairs of
  the most promising link pair get theirs up front to pick the self list's first pair.

The pairs that are evaluated only need their value when it is below the current minimum:
:func:`nopath.geometry.box_box_sat` stops at the first separating axis whose gap is above it,
GJK and the expanding polytope as soon as their own proven lower bound is above it
(:func:`nopath.geometry.gjk._gjk_separation`); either way the value is exact, bit-identical,
whenever it is not above. So the minimum, its pair and its name id are those of evaluating
every pair in full, bit for bit (ties go to the lowest pair index, whatever the order), and
the order and the bounds above only change how much is computed.

``clearance=True`` evaluates :func:`nopath.geometry.pair_clearance` instead: every value is then a
guaranteed lower bound of the pair's distance where it is positive (the witness re-check uses
it). The culling argument still holds: a skipped pair has a true distance at least its ``lb``,
which is above the running minimum, so the minimum stays a lower bound of every pair's distance.

Speed notes (measured): the bound loop and the hot box-box and sphere-box pairs read table
entries as scalars (:func:`_pair_above`) and pass only scalars and tuples to their helpers: an
array argument of an inlined helper costs atomic reference counts per call, which made a
16-array bound helper ~90 ns a pair (10x the arithmetic), and atomics serialise the threads.
Compiling the block with Numba's private ``_nrt=False`` flag (no reference counting) was about
2x faster still, but fails to compile on a fresh cache as soon as a pair in the call graph
allocates (GJK for cylinders), so it is off. :func:`_cull_bound` (scalar arguments) is a
plain call rather than inlined at its three sites: 2-5% slower, but a fresh-cache compile of
the kernel takes ~29 s instead of ~49 s (16 s before these bounds). What remains on the
real-robot scenes is mostly the exact GJK / expanding polytope of the closest pair (1-10 us
for curved solids near or in contact), which the bit-identical values require.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from nopath.geometry import (
    BOX,
    CAPSULE,
    CONVEX,
    CYLINDER,
    HALFSPACE,
    SPHERE,
    box_box_sat,
    sphere_box_sd,
)
from nopath.geometry.closed_form import _dist_segment_segment
from nopath.geometry.kinds import half_width as _half_width
from nopath.geometry.pairs import decided_by_gjk, pair_value_gjk
from nopath.model.robot import _fk_into
from nopath.tolerances import (
    CULL_GJK_MARGIN_ABS_M,
    CULL_GJK_MARGIN_REL,
    CULL_RADIUS_ABS_M,
    CULL_RADIUS_REL,
)


@njit(cache=True, inline="always")
def _axis_gap(d0, d1, d2, ux, uy, uz, wA, kB, pB0, pB1, eB, RB):
    """Separating-axis gap of two solids along the unit axis ``u`` (``d`` = centre of B - centre
    of A, ``wA`` the half width of A along ``u``), a lower bound of their signed distance; the
    half widths are inflated against rounding as the cull radii are."""
    w = wA + _half_width(kB, pB0, pB1, eB, RB, ux, uy, uz)
    return abs(d0 * ux + d1 * uy + d2 * uz) - w * (1.0 + CULL_RADIUS_REL) - CULL_RADIUS_ABS_M


@njit(cache=True, inline="always")
def _own_axis_width(k, p0, p1, e, m, seg):
    """Half width of a solid along its own axis ``m`` (2 for a capsule or a cylinder, whose
    axis is local z; a box's or a hull's enclosing box's half extent ``e[m]``): exact up to the
    rounding of the axis, which the inflation of the gaps covers."""
    if seg:
        return p0 + p1 if k == CAPSULE else p1
    return e[m]


@njit(cache=True, inline="always")
def _gjk_margin(kA, kB, lb):
    """``lb`` lowered by the GJK margin when the pair is decided by GJK (tolerances)."""
    if decided_by_gjk(kA, kB):
        return lb - (CULL_GJK_MARGIN_ABS_M + CULL_GJK_MARGIN_REL * abs(lb))
    return lb


@njit(cache=True, inline="always")
def _halfspace_bound(kA, pA0, pA1, eA, RA, cA, n, off):
    """Cull bound of a solid (as in :func:`_cull_bound`) against the halfspace ``n.x <= off``:
    the height of its centre minus its half width along ``n`` (exact for the primitives)."""
    w = _half_width(kA, pA0, pA1, eA, RA, n[0], n[1], n[2])
    h = n[0] * cA[0] + n[1] * cA[1] + n[2] * cA[2]
    return h - off - w * (1.0 + CULL_RADIUS_REL) - CULL_RADIUS_ABS_M


@njit(cache=True)
def _cull_bound(kA, pA0, pA1, eA, RA, cA, rA, kB, pB0, pB1, eB, RB, cB, rB):
    """Lower bound of the pair value of solids A and B (neither a halfspace): the largest of
    the bounds in the module docstring that apply to the two kinds. Per side: kind, params
    ``p0``/``p1``, enclosing-box half extents ``e`` (3-tuple), rotation ``R`` (row-major
    9-tuple), bound centre ``c`` (3-tuple), inflated bounding radius ``r`` about ``c``."""
    d0 = cB[0] - cA[0]
    d1 = cB[1] - cA[1]
    d2 = cB[2] - cA[2]
    if kA == BOX and kB == BOX:
        best = -math.inf  # the SAT value may lie below the ball bound: face axes only
    else:
        best = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - rA - rB
    # face axes of a box or a hull's enclosing box, the axis of a capsule or a cylinder
    segA = kA == CAPSULE or kA == CYLINDER
    segB = kB == CAPSULE or kB == CYLINDER
    mA = 0 if (kA == BOX or kA == CONVEX) else (2 if segA else 3)
    mB = 0 if (kB == BOX or kB == CONVEX) else (2 if segB else 3)
    for m in range(mA, 3):
        ux = RA[m]
        uy = RA[3 + m]
        uz = RA[6 + m]
        wA = _own_axis_width(kA, pA0, pA1, eA, m, segA)
        g = _axis_gap(d0, d1, d2, ux, uy, uz, wA, kB, pB0, pB1, eB, RB)
        if g > best:
            best = g
    for m in range(mB, 3):
        ux = RB[m]
        uy = RB[3 + m]
        uz = RB[6 + m]
        wB = _own_axis_width(kB, pB0, pB1, eB, m, segB)
        g = _axis_gap(d0, d1, d2, ux, uy, uz, wB, kA, pA0, pA1, eA, RA)
        if g > best:
            best = g
    if segA and segB:
        # the capsules about the two axis segments contain the solids
        g = _dist_segment_segment(
            cA[0], cA[1], cA[2], RA[2], RA[5], RA[8], pA1, cB[0], cB[1], cB[2], RB[2], RB[5],
            RB[8], pB1,
        )  # fmt: skip
        g -= (pA0 + pB0 + pA1 + pB1) * CULL_RADIUS_REL + CULL_RADIUS_ABS_M
        g -= pA0 + pB0
        if g > best:
            best = g
    return _gjk_margin(kA, kB, best)


@njit(cache=True, inline="always")
def _framed_box_bound(kA, pA0, pA1, rA, c, w, z, cB, eB, rB):
    """:func:`_cull_bound` of a sphere, capsule or cylinder against a box whose axes are those
    of a frame, from the solid's centre ``c``, half widths ``w`` along the frame axes and own
    axis ``z`` (3-tuples, frame coordinates; ``pf`` of :func:`_sdf_block`) and the box's
    centre ``cB`` in frame coordinates, half extents ``eB`` and radius ``rB``: the same bounds
    (ball, the box's face axes, the solid's own axis) at a fraction of the cost."""
    d0 = cB[0] - c[0]
    d1 = cB[1] - c[1]
    d2 = cB[2] - c[2]
    k = 1.0 + CULL_RADIUS_REL
    best = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - rA - rB
    g = abs(d0) - (eB[0] + w[0]) * k - CULL_RADIUS_ABS_M
    if g > best:
        best = g
    g = abs(d1) - (eB[1] + w[1]) * k - CULL_RADIUS_ABS_M
    if g > best:
        best = g
    g = abs(d2) - (eB[2] + w[2]) * k - CULL_RADIUS_ABS_M
    if g > best:
        best = g
    if kA != SPHERE:
        z0 = z[0]
        z1 = z[1]
        z2 = z[2]
        wA = pA1 if kA == CYLINDER else pA0 + pA1
        wB = eB[0] * abs(z0) + eB[1] * abs(z1) + eB[2] * abs(z2)
        g = abs(d0 * z0 + d1 * z1 + d2 * z2) - (wA + wB) * k - CULL_RADIUS_ABS_M
        if g > best:
            best = g
    return _gjk_margin(kA, BOX, best)


@njit(cache=True, inline="always")
def _rot9(R, k):
    """Rotation R[k] (3, 3) as a row-major 9-tuple (no view)."""
    return (
        R[k, 0, 0], R[k, 0, 1], R[k, 0, 2],
        R[k, 1, 0], R[k, 1, 1], R[k, 1, 2],
        R[k, 2, 0], R[k, 2, 1], R[k, 2, 2],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _pair_above(ka, pa, Ra, ta, Va, ia, kb, pb, Rb, tb, Vb, ib, bound, clearance, gjk):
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
    return pair_value_gjk(
        kA, pa[ia], Ra[ia], ta[ia], Va, kB, pb[ib], Rb[ib], tb[ib], Vb, bound, clearance, gjk
    )


@njit(cache=True, inline="always")
def _pair_loop(J, start, lb, pa_, pb_, ids, ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, cull,
               clearance, state, j0, fine, ca, ea, ra, cb, eb, rb, group, pick, gjk):  # fmt: skip
    """Evaluate pairs ``start, start+1, ... (mod J)`` of one pair list (indices ``pa_``/``pb_``
    into side A / side B tables, names ``ids``), skipping those whose cull bound ``lb`` is above
    the running minimum. ``j0`` offsets the list's pair indices for the tie-break (lowest
    index wins a tie). ``state``: ``(best, best_id, best_j)``, returned updated (at most 30
    arguments: CPython passes more through a tuple, which Numba cannot inline).

    ``fine[j]`` False: ``lb[j0 + j]`` is only a coarse bound (the link-pair ball of the self
    pairs); a pair it does not skip gets its own bound first (:func:`_cull_bound`, from the
    bound centres ``ca``/``cb``, enclosing boxes ``ea``/``eb`` and radii ``ra``/``rb``). With
    ``pick >= 0`` nothing is evaluated: the pairs of ``group[j] == pick`` get their own bounds,
    and ``(least bound, -1, its pair)`` is returned (the most promising first pair)."""
    best, best_id, best_j = state
    lo_p = math.inf
    first = start
    for k in range(J):
        j = start + k
        if j >= J:
            j -= J
        if pick >= 0 and group[j] != pick:
            continue
        if cull and pick < 0 and lb[j0 + j] > best:
            continue
        if cull and not fine[j]:
            ia = pa_[j]
            ib = pb_[j]
            v = _cull_bound(
                ka[ia], pa[ia, 0], pa[ia, 1], (ea[ia, 0], ea[ia, 1], ea[ia, 2]),
                (
                    Ra[ia, 0, 0], Ra[ia, 0, 1], Ra[ia, 0, 2],
                    Ra[ia, 1, 0], Ra[ia, 1, 1], Ra[ia, 1, 2],
                    Ra[ia, 2, 0], Ra[ia, 2, 1], Ra[ia, 2, 2],
                ),
                (ca[ia, 0], ca[ia, 1], ca[ia, 2]), ra[ia],
                kb[ib], pb[ib, 0], pb[ib, 1], (eb[ib, 0], eb[ib, 1], eb[ib, 2]),
                (
                    Rb[ib, 0, 0], Rb[ib, 0, 1], Rb[ib, 0, 2],
                    Rb[ib, 1, 0], Rb[ib, 1, 1], Rb[ib, 1, 2],
                    Rb[ib, 2, 0], Rb[ib, 2, 1], Rb[ib, 2, 2],
                ),
                (cb[ib, 0], cb[ib, 1], cb[ib, 2]), rb[ib],
            )  # fmt: skip
            lb[j0 + j] = v
            fine[j] = True
            if pick >= 0:
                if v < lo_p:
                    lo_p = v
                    first = j
                continue
            if v > best:
                continue
        elif pick >= 0:
            if lb[j0 + j] < lo_p:
                lo_p = lb[j0 + j]
                first = j
            continue
        v = _pair_above(
            ka, pa, Ra, ta, Va, pa_[j], kb, pb, Rb, tb, Vb, pb_[j], best, clearance, gjk
        )
        if v < best or (v == best and (j0 + j < best_j if best_j >= 0 else best_id < 0)):
            best = v
            best_id = ids[j]
            best_j = j0 + j
    if pick >= 0:
        return lo_p, -1, first
    return best, best_id, best_j


@njit(cache=True)
def _sdf_block(
    lo, hi, lR, lt, wR, wt, wc, pf, wl, gb, fine_o, fine_s, lb, Q, order, parent, jtype, qidx,
    origin_R, origin_t, axis, r_link, r_kind, r_params, r_R, r_t, r_c, r_e, r_rad, r_verts,
    o_kind, o_params, o_R, o_t, o_c, o_e, o_rad, o_n, o_off, o_verts, frames, o_frame, o_cf,
    op_a, op_b, op_id, sp_a, sp_b, sp_id, sp_g, g_a, g_b, g_ok, lk_c, lk_r, static_val,
    static_id, cull, clearance, gjk, out_val, out_id, out_pair,
):  # fmt: skip
    """Evaluate configurations ``lo..hi-1`` into ``out_val``/``out_id``/``out_pair`` (scratch
    arrays given); ``out_pair`` is the argmin pair's index (obstacle pairs, then self pairs;
    -1 for a pair that does not depend on q).

    Two pair lists: obstacle pairs ``(op_a[j], op_b[j])`` (robot primitive, obstacle) and self
    pairs ``(sp_a[j], sp_b[j])`` (two robot primitives), with name ids ``op_id`` / ``sp_id``.
    Each list is walked once (:func:`_pair_loop`, one inlined call site for both), starting at
    its pair of smallest cull bound so that the running minimum is tight early; the list holding the
    overall smallest bound goes first. Self pairs start with their link pair's ball bound
    (groups ``sp_g``: links ``g_a``/``g_b``, ball-bound valid ``g_ok``; link balls ``lk_c``
    (link frame) / ``lk_r``), refined in the walk; a model with few pairs per link pair has
    one group that is never valid, so every self pair is bounded before the walk.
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
        for p in range(R_):
            for a in range(3):
                wc[p, a] = (
                    wt[p, a] + wR[p, a, 0] * r_c[p, 0] + wR[p, a, 1] * r_c[p, 1]
                    + wR[p, a, 2] * r_c[p, 2]
                )  # fmt: skip
        if cull:
            # per (round robot primitive, box frame): its centre, half widths and axis in the
            # frame's coordinates, shared by its pairs with every box of that orientation
            for p in range(R_):
                kp = r_kind[p]
                if kp != SPHERE and kp != CAPSULE and kp != CYLINDER:
                    continue
                Rp = (
                    wR[p, 0, 0], wR[p, 0, 1], wR[p, 0, 2],
                    wR[p, 1, 0], wR[p, 1, 1], wR[p, 1, 2],
                    wR[p, 2, 0], wR[p, 2, 1], wR[p, 2, 2],
                )  # fmt: skip
                ep = (r_e[p, 0], r_e[p, 1], r_e[p, 2])
                for f in range(frames.shape[0]):
                    for m in range(3):
                        u0 = frames[f, 0, m]
                        u1 = frames[f, 1, m]
                        u2 = frames[f, 2, m]
                        pf[p, f, m] = u0 * wc[p, 0] + u1 * wc[p, 1] + u2 * wc[p, 2]
                        pf[p, f, 3 + m] = _half_width(
                            kp, r_params[p, 0], r_params[p, 1], ep, Rp, u0, u1, u2
                        )
                        pf[p, f, 6 + m] = u0 * wR[p, 0, 2] + u1 * wR[p, 1, 2] + u2 * wR[p, 2, 2]
        best = static_val
        best_id = static_id
        best_j = -1
        o_first = 0
        s_first = 0
        if cull:
            # obstacle pairs: the bound loop reads table entries as scalars (its helpers take
            # no array)
            lo_o = math.inf
            for j in range(Jo):
                ia = op_a[j]
                ib = op_b[j]
                kA = r_kind[ia]
                kB = o_kind[ib]
                if o_frame[ib] >= 0 and (kA == SPHERE or kA == CAPSULE or kA == CYLINDER):
                    f = o_frame[ib]
                    v = _framed_box_bound(
                        kA, r_params[ia, 0], r_params[ia, 1], r_rad[ia],
                        (pf[ia, f, 0], pf[ia, f, 1], pf[ia, f, 2]),
                        (pf[ia, f, 3], pf[ia, f, 4], pf[ia, f, 5]),
                        (pf[ia, f, 6], pf[ia, f, 7], pf[ia, f, 8]),
                        (o_cf[ib, 0], o_cf[ib, 1], o_cf[ib, 2]),
                        (o_e[ib, 0], o_e[ib, 1], o_e[ib, 2]), o_rad[ib],
                    )  # fmt: skip
                    lb[j] = v
                    if v < lo_o:
                        lo_o = v
                        o_first = j
                    continue
                if kA == BOX and kB == BOX:
                    # the paper's scenes: each box's face axes against the other's ball (cheap;
                    # the SAT evaluation of a pair it lets through stops early anyway)
                    d0 = o_t[ib, 0] - wt[ia, 0]
                    d1 = o_t[ib, 1] - wt[ia, 1]
                    d2 = o_t[ib, 2] - wt[ia, 2]
                    v = -math.inf
                    for m in range(3):
                        g = abs(d0 * wR[ia, 0, m] + d1 * wR[ia, 1, m] + d2 * wR[ia, 2, m])
                        g -= r_params[ia, m] + o_rad[ib]
                        if g > v:
                            v = g
                        g = abs(d0 * o_R[ib, 0, m] + d1 * o_R[ib, 1, m] + d2 * o_R[ib, 2, m])
                        g -= o_params[ib, m] + r_rad[ia]
                        if g > v:
                            v = g
                    lb[j] = v
                    if v < lo_o:
                        lo_o = v
                        o_first = j
                    continue
                RA = (
                    wR[ia, 0, 0], wR[ia, 0, 1], wR[ia, 0, 2],
                    wR[ia, 1, 0], wR[ia, 1, 1], wR[ia, 1, 2],
                    wR[ia, 2, 0], wR[ia, 2, 1], wR[ia, 2, 2],
                )  # fmt: skip
                cA = (wc[ia, 0], wc[ia, 1], wc[ia, 2])
                eA = (r_e[ia, 0], r_e[ia, 1], r_e[ia, 2])
                if kB == HALFSPACE:
                    v = _halfspace_bound(
                        kA, r_params[ia, 0], r_params[ia, 1], eA, RA, cA,
                        (o_n[ib, 0], o_n[ib, 1], o_n[ib, 2]), o_off[ib],
                    )  # fmt: skip
                else:
                    RB = (
                        o_R[ib, 0, 0], o_R[ib, 0, 1], o_R[ib, 0, 2],
                        o_R[ib, 1, 0], o_R[ib, 1, 1], o_R[ib, 1, 2],
                        o_R[ib, 2, 0], o_R[ib, 2, 1], o_R[ib, 2, 2],
                    )  # fmt: skip
                    v = _cull_bound(
                        kA, r_params[ia, 0], r_params[ia, 1], eA, RA, cA, r_rad[ia],
                        kB, o_params[ib, 0], o_params[ib, 1],
                        (o_e[ib, 0], o_e[ib, 1], o_e[ib, 2]), RB,
                        (o_c[ib, 0], o_c[ib, 1], o_c[ib, 2]), o_rad[ib],
                    )  # fmt: skip
                lb[j] = v
                if v < lo_o:
                    lo_o = v
                    o_first = j
            # self pairs: the ball about each link's solids bounds every pair of two links;
            # a pair gets its own bound only where that does not skip it (in _pair_loop)
            for n in range(g_a.shape[0]):
                for side in range(2):
                    l = g_a[n] if side == 0 else g_b[n]
                    for a in range(3):
                        wl[l, a] = (
                            lt[l, a] + lR[l, a, 0] * lk_c[l, 0] + lR[l, a, 1] * lk_c[l, 1]
                            + lR[l, a, 2] * lk_c[l, 2]
                        )  # fmt: skip
            lo_s = math.inf
            lo_s2 = math.inf
            g_min = -1
            for n in range(g_a.shape[0]):
                if g_ok[n]:
                    la = g_a[n]
                    lb_ = g_b[n]
                    d0 = wl[lb_, 0] - wl[la, 0]
                    d1 = wl[lb_, 1] - wl[la, 1]
                    d2 = wl[lb_, 2] - wl[la, 2]
                    v = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - lk_r[la] - lk_r[lb_]
                    v -= CULL_GJK_MARGIN_ABS_M + CULL_GJK_MARGIN_REL * abs(v)
                else:
                    v = -math.inf  # a box-box pair: the SAT value may lie below a ball bound
                gb[n] = v
                if v < lo_s:
                    lo_s2 = lo_s
                    lo_s = v
                    g_min = n
                elif v < lo_s2:
                    lo_s2 = v
            for j in range(Js):
                lb[Jo + j] = gb[sp_g[j]]
                fine_s[j] = False
            if g_min >= 0:
                # the most promising group's pairs get their own bounds: the least is the
                # self list's first pair
                lo_g, _, s_first = _pair_loop(
                    Js, 0, lb, sp_a, sp_b, sp_id, r_kind, r_params, wR, wt, r_verts, r_kind,
                    r_params, wR, wt, r_verts, cull, clearance, (math.inf, -1, -1), Jo, fine_s, wc,
                    r_e, r_rad, wc, r_e, r_rad, sp_g, g_min, gjk,
                )  # fmt: skip
                lo_s = min(lo_g, lo_s2)
            self_first = lo_s < lo_o  # the most promising list first
        else:
            self_first = False
        for phase in range(2):
            # One (inlined) call site for both lists: pick the list and its side-B tables.
            if (phase == 0) == self_first:
                J, first, pa_, pb_, ids, j0, fine = Js, s_first, sp_a, sp_b, sp_id, Jo, fine_s
                kb, pb, Rb, tb, vb = r_kind, r_params, wR, wt, r_verts
                cb, eb, rb = wc, r_e, r_rad
            else:
                J, first, pa_, pb_, ids, j0, fine = Jo, o_first, op_a, op_b, op_id, 0, fine_o
                kb, pb, Rb, tb, vb = o_kind, o_params, o_R, o_t, o_verts
                cb, eb, rb = o_c, o_e, o_rad
            best, best_id, best_j = _pair_loop(
                J, first, lb, pa_, pb_, ids, r_kind, r_params, wR, wt, r_verts, kb, pb, Rb, tb,
                vb, cull, clearance, (best, best_id, best_j), j0, fine, wc, r_e, r_rad, cb, eb, rb,
                sp_g, -1, gjk,
            )  # fmt: skip
        out_val[i] = best
        out_id[i] = best_id
        out_pair[i] = best_j


@njit(cache=True, parallel=True)
def sdf_kernel(
    Q, order, parent, jtype, qidx, origin_R, origin_t, axis,
    r_link, r_kind, r_params, r_R, r_t, r_c, r_e, r_rad, r_verts, o_kind, o_params, o_R, o_t,
    o_c, o_e, o_rad, o_n, o_off, o_verts, frames, o_frame, o_cf, op_a, op_b, op_id, sp_a, sp_b,
    sp_id, sp_g, g_a, g_b, g_ok, lk_c, lk_r, static_val, static_id, block, cull, clearance, gjk,
    out_val, out_id, out_pair,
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
    over the pairs that do not depend on q (inf / -1 if none). ``gjk``: True, or None for a
    model in which no pair is decided by GJK/EPA (:func:`nopath.geometry.pairs.needs_gjk`): the
    kernel is then compiled without them (:func:`nopath.geometry.pairs.pair_value_gjk`).
    """
    n_blocks = (Q.shape[0] + block - 1) // block
    for blk in prange(n_blocks):
        _sdf_blocks(
            blk, blk + 1, Q, order, parent, jtype, qidx, origin_R, origin_t, axis, r_link,
            r_kind, r_params, r_R, r_t, r_c, r_e, r_rad, r_verts, o_kind, o_params, o_R, o_t,
            o_c, o_e, o_rad, o_n, o_off, o_verts, frames, o_frame, o_cf, op_a, op_b, op_id,
            sp_a, sp_b, sp_id, sp_g, g_a, g_b, g_ok, lk_c, lk_r, static_val, static_id, block,
            cull, clearance, gjk, out_val, out_id, out_pair,
        )  # fmt: skip


@njit(cache=True)
def sdf_kernel_serial(*args):
    """:func:`sdf_kernel` (the same arguments) on the calling thread: for a few
    configurations (a planner's motion check) it saves the parallel launch, which costs more
    than the evaluation."""
    _sdf_blocks(0, args[0].shape[0], *args)


@njit(cache=True)
def _sdf_blocks(
    b0, b1, Q, order, parent, jtype, qidx, origin_R, origin_t, axis,
    r_link, r_kind, r_params, r_R, r_t, r_c, r_e, r_rad, r_verts, o_kind, o_params, o_R, o_t,
    o_c, o_e, o_rad, o_n, o_off, o_verts, frames, o_frame, o_cf, op_a, op_b, op_id, sp_a, sp_b,
    sp_id, sp_g, g_a, g_b, g_ok, lk_c, lk_r, static_val, static_id, block, cull, clearance, gjk,
    out_val, out_id, out_pair,
):  # fmt: skip
    """Blocks ``b0 .. b1 - 1`` of :func:`sdf_kernel` (``block`` configurations each; blocks
    past the end of ``Q`` are skipped), with their own scratch arrays."""
    N = Q.shape[0]
    L = order.shape[0]
    R_ = r_link.shape[0]
    J = op_a.shape[0] + sp_a.shape[0]
    lR = np.empty((L, 3, 3))
    lt = np.empty((L, 3))
    wR = np.empty((R_, 3, 3))
    wt = np.empty((R_, 3))
    wc = np.empty((R_, 3))
    pf = np.empty((R_, frames.shape[0], 9))
    wl = np.empty((L, 3))
    gb = np.empty(g_a.shape[0])
    fine_o = np.ones(op_a.shape[0], dtype=np.bool_)
    fine_s = np.ones(sp_a.shape[0], dtype=np.bool_)
    lb = np.empty(J)
    for blk in range(b0, b1):
        if blk * block >= N:
            break
        fine_o[:] = True
        fine_s[:] = True
        stop = min(N, (blk + 1) * block)
        _sdf_block(
            blk * block, stop, lR, lt, wR, wt, wc, pf, wl, gb, fine_o, fine_s, lb, Q, order,
            parent, jtype, qidx, origin_R, origin_t, axis, r_link, r_kind, r_params, r_R, r_t,
            r_c, r_e, r_rad, r_verts, o_kind, o_params, o_R, o_t, o_c, o_e, o_rad, o_n, o_off,
            o_verts, frames, o_frame, o_cf, op_a, op_b, op_id, sp_a, sp_b, sp_id, sp_g, g_a, g_b,
            g_ok, lk_c, lk_r, static_val, static_id, cull, clearance, gjk, out_val, out_id,
            out_pair,
        )  # fmt: skip


@njit(cache=True)
def pair_values(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, clearance, gjk, out):
    """``out[j]`` = pair value of solid ``j`` of side A against solid ``j`` of side B (world
    poses given, vertex tables ``Va``/``Vb`` of the two sides; used for the fixed pairs and for
    diagnostics). ``gjk``: True, or None where no pair is decided by GJK/EPA
    (:func:`nopath.geometry.pairs.pair_value_gjk`)."""
    for j in range(ka.shape[0]):
        out[j] = pair_value_gjk(
            ka[j], pa[j], Ra[j], ta[j], Va, kb[j], pb[j], Rb[j], tb[j], Vb, math.inf, clearance,
            gjk,
        )  # fmt: skip
