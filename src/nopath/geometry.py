"""Signed separation of two convex primitives (robot link geometry against obstacles).

The configuration-space function ``sdf(q)`` is a minimum of the pair values computed here, and a
certificate of infeasibility is only as true as their **sign** (DESIGN.md §6). Every pair function
therefore returns a continuous value that is ``> 0`` iff the solids are apart, ``0`` at contact and
``< 0`` iff they interpenetrate; where it can only bound the truth it errs toward "apart".

Primitives (``kind`` code, ``params`` float64 (4,), in the primitive's local frame):

* ``SPHERE``    ``[r, 0, 0, 0]``
* ``CAPSULE``   ``[r, half_length, 0, 0]``  -- segment along local z, -half_length..+half_length
* ``BOX``       ``[hx, hy, hz, 0]``         -- HALF extents
* ``CYLINDER``  ``[r, half_height, 0, 0]``  -- axis local z
* ``HALFSPACE`` ``[0, 0, 0, 0]``            -- solid ``{local z <= 0}``, outward normal local +z

A pose is a rotation ``R`` (3, 3) whose columns are the local axes in world coordinates, and a
translation ``t`` (3,).

Method per pair (argument order does not matter; the pair is put in kind order first):

* exact Euclidean distance (exact signed distance where noted) in closed form:
  sphere-{sphere, capsule, box, cylinder, halfspace} (point-to-solid signed distance minus r),
  capsule-capsule (segment-segment distance), capsule-box (minimum over the segment of the
  point-box signed distance, a convex 1-D function minimised by exact enumeration of its
  pieces), and every pair with a halfspace (support function of the solid along the normal,
  which is also the exact penetration depth);
* box-box: separating-axis test on the 15 axes (value = the largest gap, a lower bound of the
  distance when apart; minus the penetration along the best axis when overlapping). Sign exact.
* capsule-cylinder, box-cylinder, cylinder-cylinder: GJK on exact support functions (see
  :func:`_gjk_separation` for the guarantee).

Two entry points share these methods. :func:`pair_separation` is the value for tracing C_obs:
where GJK leaves the sign undecided (a band of width <= GJK_TOL + GJK_REL_TOL*|value| when it
converges) it errs toward "apart", so a traced obstacle is truly an obstacle.
:func:`pair_clearance` is the value for certifying a path: ``c > 0`` implies the solids are apart
by at least ``c`` (the exact distance for the closed-form pairs, the SAT gap for box-box, the
proven GJK/EPA lower bound for the GJK pairs), and ``c <= pair_separation`` everywhere; the
rounding allowance :data:`nopath.tolerances.CLEARANCE_ROUNDING_M` is the caller's to subtract.

All functions are ``@njit(cache=True)`` and allocate at most a few tiny fixed-size arrays; they are
meant to be called from a ``prange`` loop of another kernel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.tolerances import (
    EPA_REL_TOL,
    EPA_TOL,
    GJK_MAX_ITERS,
    GJK_MAX_RESTARTS,
    GJK_REL_TOL,
    GJK_TOL,
    SAT_AXIS_MIN_SQ,
    SIMPLEX_DEGENERATE_REL,
)

SPHERE, CAPSULE, BOX, CYLINDER, HALFSPACE = 0, 1, 2, 3, 4

KIND_NAMES = ("sphere", "capsule", "box", "cylinder", "halfspace")

_EPA_MAX_V = 64
_EPA_MAX_F = 2 * _EPA_MAX_V
_EPA_MAX_ITERS = _EPA_MAX_V - 4


# ----------------------------------------------------------------------------------------------
# small scalar helpers
# ----------------------------------------------------------------------------------------------


@njit(cache=True, fastmath=False, inline="always")
def _to_local(R, t, px, py, pz):
    """R^T (p - t): world point to the local frame of pose (R, t)."""
    dx = px - t[0]
    dy = py - t[1]
    dz = pz - t[2]
    return (
        R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz,
        R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz,
        R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz,
    )


@njit(cache=True, fastmath=False, inline="always")
def _clamp(x, lo, hi):
    return min(max(x, lo), hi)


@njit(cache=True, fastmath=False)
def _sd_point_box(x, y, z, hx, hy, hz):
    """Exact signed distance from a local point to the box [-h, h]^3."""
    qx = abs(x) - hx
    qy = abs(y) - hy
    qz = abs(z) - hz
    ox = max(qx, 0.0)
    oy = max(qy, 0.0)
    oz = max(qz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)


@njit(cache=True, fastmath=False)
def _sd_point_cylinder(x, y, z, r, h):
    """Exact signed distance from a local point to the cylinder {x^2+y^2 <= r^2, |z| <= h}."""
    qr = math.sqrt(x * x + y * y) - r
    qz = abs(z) - h
    o1 = max(qr, 0.0)
    o2 = max(qz, 0.0)
    return math.sqrt(o1 * o1 + o2 * o2) + min(max(qr, qz), 0.0)


@njit(cache=True, fastmath=False)
def _dist_point_segment(px, py, pz, cx, cy, cz, ax, ay, az, h):
    """Distance from point p to the segment c + s a, |s| <= h (a unit)."""
    wx = px - cx
    wy = py - cy
    wz = pz - cz
    aa = ax * ax + ay * ay + az * az
    s = 0.0
    if aa > 0.0:
        s = _clamp((wx * ax + wy * ay + wz * az) / aa, -h, h)
    ex = wx - s * ax
    ey = wy - s * ay
    ez = wz - s * az
    return math.sqrt(ex * ex + ey * ey + ez * ez)


@njit(cache=True, fastmath=False, inline="always")
def _seg_seg_d2(wx, wy, wz, ax, ay, az, bx, by, bz, s, t):
    ex = wx + s * ax - t * bx
    ey = wy + s * ay - t * by
    ez = wz + s * az - t * bz
    return ex * ex + ey * ey + ez * ez


@njit(cache=True, fastmath=False)
def _dist_segment_segment(c1x, c1y, c1z, a1x, a1y, a1z, h1, c2x, c2y, c2z, a2x, a2y, a2z, h2):
    """Distance between segments c1 + s a1 (|s| <= h1) and c2 + t a2 (|t| <= h2).

    |w + s a1 - t a2|^2 is a convex quadratic on the rectangle [-h1, h1] x [-h2, h2]; its minimum
    is the interior stationary point (if the segments are not parallel and it lies inside) or on
    one of the four edges, where the 1-D minimum is the clamped vertex. Evaluating all five
    candidates and taking the least is exact and needs no parallel special case.
    """
    wx = c1x - c2x
    wy = c1y - c2y
    wz = c1z - c2z
    aa = a1x * a1x + a1y * a1y + a1z * a1z
    cc = a2x * a2x + a2y * a2y + a2z * a2z
    b = a1x * a2x + a1y * a2y + a1z * a2z
    d = a1x * wx + a1y * wy + a1z * wz
    e = a2x * wx + a2y * wy + a2z * wz
    best = np.inf
    det = aa * cc - b * b
    if det > SIMPLEX_DEGENERATE_REL * aa * cc and det > 0.0:
        s = (b * e - cc * d) / det
        t = (aa * e - b * d) / det
        if abs(s) <= h1 and abs(t) <= h2:
            best = _seg_seg_d2(wx, wy, wz, a1x, a1y, a1z, a2x, a2y, a2z, s, t)
    for k in range(2):
        s = h1 if k == 0 else -h1
        t = _clamp((b * s + e) / cc, -h2, h2) if cc > 0.0 else 0.0
        best = min(best, _seg_seg_d2(wx, wy, wz, a1x, a1y, a1z, a2x, a2y, a2z, s, t))
        t = h2 if k == 0 else -h2
        s = _clamp((b * t - d) / aa, -h1, h1) if aa > 0.0 else 0.0
        best = min(best, _seg_seg_d2(wx, wy, wz, a1x, a1y, a1z, a2x, a2y, a2z, s, t))
    return math.sqrt(best)


@njit(cache=True, fastmath=False)
def _min_sd_segment_box(px, py, pz, dx, dy, dz, h, hx, hy, hz):
    """min over |s| <= h of the signed distance from p + s d to the box [-h, h]^3 (box frame).

    g(s) = sd(p + s d) is convex. Where g > 0 its square is a sum of per-axis clamped-excess
    squares, a quadratic on each piece between the breakpoints p_i + s d_i = +-h_i; the piece
    minimum is the clamped stationary point. Where g < 0 it equals max_j l_j(s) over the six
    linear functions +-(p_i + s d_i) - h_i, whose minimum on an interval is at an end point or at
    a crossing of two of them. Every candidate is evaluated with the exact sd, so the result is
    the exact minimum (never below it).
    """
    P = (px, py, pz)
    D = (dx, dy, dz)
    H = (hx, hy, hz)
    best = min(
        _sd_point_box(px - h * dx, py - h * dy, pz - h * dz, hx, hy, hz),
        _sd_point_box(px + h * dx, py + h * dy, pz + h * dz, hx, hy, hz),
    )
    bp = np.empty(8)
    bp[0] = -h
    bp[1] = h
    nb = 2
    for i in range(3):
        if D[i] != 0.0:
            for sg in (-1.0, 1.0):
                s = (sg * H[i] - P[i]) / D[i]
                if -h < s < h:
                    bp[nb] = s
                    nb += 1
    # insertion sort of the breakpoints
    for i in range(1, nb):
        x = bp[i]
        j = i - 1
        while j >= 0 and bp[j] > x:
            bp[j + 1] = bp[j]
            j -= 1
        bp[j + 1] = x
    for k in range(nb - 1):
        lo = bp[k]
        hi = bp[k + 1]
        s = lo
        best = min(best, _sd_point_box(px + s * dx, py + s * dy, pz + s * dz, hx, hy, hz))
        if hi <= lo:
            continue
        m = 0.5 * (lo + hi)
        num = 0.0
        den = 0.0
        for i in range(3):
            xi = P[i] + m * D[i]
            if xi > H[i]:
                num += D[i] * (P[i] - H[i])
                den += D[i] * D[i]
            elif xi < -H[i]:
                num += D[i] * (P[i] + H[i])
                den += D[i] * D[i]
        if den > 0.0:
            s = _clamp(-num / den, lo, hi)
            best = min(best, _sd_point_box(px + s * dx, py + s * dy, pz + s * dz, hx, hy, hz))
    # interior part: crossings of the six linear functions sg*(P_i + s D_i) - H_i
    for j in range(6):
        ij = j // 2
        sj = 1.0 if j % 2 == 0 else -1.0
        slope_j = sj * D[ij]
        icpt_j = sj * P[ij] - H[ij]
        for k in range(j + 1, 6):
            ik = k // 2
            sk = 1.0 if k % 2 == 0 else -1.0
            slope_k = sk * D[ik]
            icpt_k = sk * P[ik] - H[ik]
            ds = slope_j - slope_k
            if ds != 0.0:
                s = (icpt_k - icpt_j) / ds
                if -h < s < h:
                    best = min(
                        best, _sd_point_box(px + s * dx, py + s * dy, pz + s * dz, hx, hy, hz)
                    )
    return best


# ----------------------------------------------------------------------------------------------
# closed-form pair functions (arguments already in kind order)
# ----------------------------------------------------------------------------------------------


@njit(cache=True, fastmath=False)
def _sphere_vs(pa, ta, kb, pb, Rb, tb):
    """Sphere (pa, centre ta) against a primitive kb: signed distance of the centre minus r."""
    r = pa[0]
    if kb == SPHERE:
        dx = ta[0] - tb[0]
        dy = ta[1] - tb[1]
        dz = ta[2] - tb[2]
        return math.sqrt(dx * dx + dy * dy + dz * dz) - r - pb[0]
    if kb == CAPSULE:
        d = _dist_point_segment(
            ta[0], ta[1], ta[2], tb[0], tb[1], tb[2], Rb[0, 2], Rb[1, 2], Rb[2, 2], pb[1]
        )
        return d - r - pb[0]
    x, y, z = _to_local(Rb, tb, ta[0], ta[1], ta[2])
    if kb == BOX:
        return _sd_point_box(x, y, z, pb[0], pb[1], pb[2]) - r
    if kb == CYLINDER:
        return _sd_point_cylinder(x, y, z, pb[0], pb[1]) - r
    return z - r  # HALFSPACE


@njit(cache=True, fastmath=False, inline="always")
def sphere_box_sd(c, r, rb, tb, hb):
    """Sphere (centre ``c`` 3-tuple, radius ``r``) against the box (rotation ``rb`` 9-tuple
    row-major, centre ``tb``, half extents ``hb``), from scalars: bit-identical to
    :func:`pair_separation` of the pair (the C-space kernel's view-free path, see
    :func:`box_box_sat`)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rb
    dx = c[0] - tb[0]
    dy = c[1] - tb[1]
    dz = c[2] - tb[2]
    x = r00 * dx + r10 * dy + r20 * dz
    y = r01 * dx + r11 * dy + r21 * dz
    z = r02 * dx + r12 * dy + r22 * dz
    return _sd_point_box(x, y, z, hb[0], hb[1], hb[2]) - r


@njit(cache=True, fastmath=False)
def _halfspace_gap(ka, pa, Ra, ta, Rh, th):
    """Signed separation of a bounded primitive from the halfspace (Rh, th): the height of the
    primitive's lowest point above the plane (support function along -n), exact both signs."""
    nx = Rh[0, 2]
    ny = Rh[1, 2]
    nz = Rh[2, 2]
    zc = (ta[0] - th[0]) * nx + (ta[1] - th[1]) * ny + (ta[2] - th[2]) * nz
    if ka == SPHERE:
        return zc - pa[0]
    # components of n in the primitive's local frame
    l0 = Ra[0, 0] * nx + Ra[1, 0] * ny + Ra[2, 0] * nz
    l1 = Ra[0, 1] * nx + Ra[1, 1] * ny + Ra[2, 1] * nz
    l2 = Ra[0, 2] * nx + Ra[1, 2] * ny + Ra[2, 2] * nz
    if ka == CAPSULE:
        return zc - pa[1] * abs(l2) - pa[0]
    if ka == BOX:
        return zc - pa[0] * abs(l0) - pa[1] * abs(l1) - pa[2] * abs(l2)
    if ka == CYLINDER:
        # radial part |n - (n.a) a| = sqrt(l0^2 + l1^2), free of the cancellation in 1 - l2^2
        return zc - pa[1] * abs(l2) - pa[0] * math.sqrt(l0 * l0 + l1 * l1)
    # HALFSPACE-HALFSPACE: apart only when exactly antiparallel with a gap between the planes.
    dot = l2
    if dot <= -1.0 + 1e-15:
        return -zc
    return -np.inf


@njit(cache=True, fastmath=False)
def _capsule_capsule(pa, Ra, ta, pb, Rb, tb):
    d = _dist_segment_segment(
        ta[0],
        ta[1],
        ta[2],
        Ra[0, 2],
        Ra[1, 2],
        Ra[2, 2],
        pa[1],
        tb[0],
        tb[1],
        tb[2],
        Rb[0, 2],
        Rb[1, 2],
        Rb[2, 2],
        pb[1],
    )
    return d - pa[0] - pb[0]


@njit(cache=True, fastmath=False)
def _capsule_box(pa, Ra, ta, pb, Rb, tb):
    px, py, pz = _to_local(Rb, tb, ta[0], ta[1], ta[2])
    ax = Ra[0, 2]
    ay = Ra[1, 2]
    az = Ra[2, 2]
    dx = Rb[0, 0] * ax + Rb[1, 0] * ay + Rb[2, 0] * az
    dy = Rb[0, 1] * ax + Rb[1, 1] * ay + Rb[2, 1] * az
    dz = Rb[0, 2] * ax + Rb[1, 2] * ay + Rb[2, 2] * az
    g = _min_sd_segment_box(px, py, pz, dx, dy, dz, pa[1], pb[0], pb[1], pb[2])
    return g - pa[0]


@njit(cache=True, fastmath=False)
def _box_box(pa, Ra, ta, pb, Rb, tb):
    """15-axis separating-axis test, in A's frame.

    For a unit axis u the gap |T.u| - h_A(u) - h_B(u) is a lower bound of the distance, and the
    boxes are disjoint iff some axis of the 15 has a positive gap. Cross-product axes are used
    unnormalised: a positive gap is scaled by |u| <= 1 (still a lower bound), a negative one is
    divided by |u| (still a penetration along u, and -> -inf as the edges become parallel), so the
    maximum is continuous through (near-)parallel edges, where the face axes are complete.
    """
    return _box_box_above(pa, Ra, ta, pb, Rb, tb, np.inf)


@njit(cache=True, fastmath=False, inline="always")
def _box_box_above(pa, Ra, ta, pb, Rb, tb, bound):
    """:func:`_box_box`, or (early) some value ``> bound`` once one axis proves it (see
    :func:`box_box_sat`)."""
    return box_box_sat(
        (pa[0], pa[1], pa[2]),
        (Ra[0, 0], Ra[0, 1], Ra[0, 2], Ra[1, 0], Ra[1, 1], Ra[1, 2], Ra[2, 0], Ra[2, 1], Ra[2, 2]),
        (ta[0], ta[1], ta[2]),
        (pb[0], pb[1], pb[2]),
        (Rb[0, 0], Rb[0, 1], Rb[0, 2], Rb[1, 0], Rb[1, 1], Rb[1, 2], Rb[2, 0], Rb[2, 1], Rb[2, 2]),
        (tb[0], tb[1], tb[2]),
        bound,
    )


@njit(cache=True, fastmath=False, inline="always")
def _sat_edge(T0, T1, T2, a0, a1, a2, bk1, k1x, k1y, k1z, bk2, k2x, k2y, k2z, ux, uy, uz):
    """Gap along the edge-edge axis u = e_i x c_j (A frame; (bk1, k1), (bk2, k2): B's other two
    half extents and axes), or -inf when u is degenerate (parallel edges: face axes complete).

    s = |T.u| - h_A(u) - h_B(u) is the gap along u scaled by |u| <= 1. A positive s is returned
    unscaled: s <= s / |u| is still a lower bound of the distance, and dividing a rounding-level
    positive s by a tiny |u| could invent a gap. A negative s is divided by |u|: the penetration
    along the unit axis (-> -inf as the edges become parallel)."""
    uu = ux * ux + uy * uy + uz * uz
    if uu <= SAT_AXIS_MIN_SQ:
        return -np.inf
    ra = a0 * abs(ux) + a1 * abs(uy) + a2 * abs(uz)
    rb = 0.0
    rb += bk1 * abs(ux * k1x + uy * k1y + uz * k1z)
    rb += bk2 * abs(ux * k2x + uy * k2y + uz * k2z)
    s = abs(T0 * ux + T1 * uy + T2 * uz) - ra - rb
    return s if s > 0.0 else s / math.sqrt(uu)


@njit(cache=True, fastmath=False, inline="always")
def box_box_sat(ha, ra, ta, hb, rb, tb, bound):
    """Box-box separating-axis value of :func:`_box_box` from scalars, with an early exit.

    Box A: half extents ``ha`` (3-tuple), rotation ``ra`` (9-tuple, row-major), centre ``ta``
    (3-tuple); box B likewise (``hb``, ``rb``, ``tb``). Returns the SAT value, except that it
    may return early with some value ``> bound`` as soon as one axis gap exceeds ``bound`` (the
    value is the maximum over the axes, so it is then above ``bound`` too). A caller keeping a
    running minimum passes it as ``bound``: such a pair cannot become the minimum. Whenever the
    value is ``<= bound`` no early exit happens and the result is bit-identical to the full test
    (same operations in the same order; the maximum is order-free); ``bound = inf`` is the full
    test. Scalar/tuple arguments, so that the C-space kernel can call it on table entries
    without array views. Rows of C = Ra^T Rb are formed just before their face axis, so an early
    exit on the first face axes skips most of the work.
    """
    a0, a1, a2 = ha
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = ra
    b0, b1, b2 = hb
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = rb
    # T = Ra^T (tb - ta)
    dx = tb[0] - ta[0]
    dy = tb[1] - ta[1]
    dz = tb[2] - ta[2]
    T0 = r00 * dx + r10 * dy + r20 * dz
    T1 = r01 * dx + r11 * dy + r21 * dz
    T2 = r02 * dx + r12 * dy + r22 * dz
    best = -np.inf
    # face axes of A (c_ij = a_i . b_j, row i of C formed just before its axis)
    c00 = r00 * s00 + r10 * s10 + r20 * s20
    c01 = r00 * s01 + r10 * s11 + r20 * s21
    c02 = r00 * s02 + r10 * s12 + r20 * s22
    g = abs(T0) - a0 - (b0 * abs(c00) + b1 * abs(c01) + b2 * abs(c02))
    if g > bound:
        return g
    best = max(best, g)
    c10 = r01 * s00 + r11 * s10 + r21 * s20
    c11 = r01 * s01 + r11 * s11 + r21 * s21
    c12 = r01 * s02 + r11 * s12 + r21 * s22
    g = abs(T1) - a1 - (b0 * abs(c10) + b1 * abs(c11) + b2 * abs(c12))
    if g > bound:
        return g
    best = max(best, g)
    c20 = r02 * s00 + r12 * s10 + r22 * s20
    c21 = r02 * s01 + r12 * s11 + r22 * s21
    c22 = r02 * s02 + r12 * s12 + r22 * s22
    g = abs(T2) - a2 - (b0 * abs(c20) + b1 * abs(c21) + b2 * abs(c22))
    if g > bound:
        return g
    best = max(best, g)
    # face axes of B
    g = abs(T0 * c00 + T1 * c10 + T2 * c20) - b0 - (a0 * abs(c00) + a1 * abs(c10) + a2 * abs(c20))
    if g > bound:
        return g
    best = max(best, g)
    g = abs(T0 * c01 + T1 * c11 + T2 * c21) - b1 - (a0 * abs(c01) + a1 * abs(c11) + a2 * abs(c21))
    if g > bound:
        return g
    best = max(best, g)
    g = abs(T0 * c02 + T1 * c12 + T2 * c22) - b2 - (a0 * abs(c02) + a1 * abs(c12) + a2 * abs(c22))
    if g > bound:
        return g
    best = max(best, g)
    # edge-edge axes e_i x c_j, c = column j of C: e_0 x c = (0, -cz, cy),
    # e_1 x c = (cz, 0, -cx), e_2 x c = (-cy, cx, 0)
    for i in range(3):
        for j in range(3):
            if j == 0:
                cx, cy, cz = c00, c10, c20
                bk1, k1x, k1y, k1z = b1, c01, c11, c21
                bk2, k2x, k2y, k2z = b2, c02, c12, c22
            elif j == 1:
                cx, cy, cz = c01, c11, c21
                bk1, k1x, k1y, k1z = b0, c00, c10, c20
                bk2, k2x, k2y, k2z = b2, c02, c12, c22
            else:
                cx, cy, cz = c02, c12, c22
                bk1, k1x, k1y, k1z = b0, c00, c10, c20
                bk2, k2x, k2y, k2z = b1, c01, c11, c21
            if i == 0:
                ux, uy, uz = 0.0, -cz, cy
            elif i == 1:
                ux, uy, uz = cz, 0.0, -cx
            else:
                ux, uy, uz = -cy, cx, 0.0
            g = _sat_edge(
                T0, T1, T2, a0, a1, a2, bk1, k1x, k1y, k1z, bk2, k2x, k2y, k2z, ux, uy, uz
            )
            if g > bound:
                return g
            best = max(best, g)
    return best


# ----------------------------------------------------------------------------------------------
# GJK on support functions
# ----------------------------------------------------------------------------------------------


@njit(cache=True, fastmath=False)
def _support(kind, p, R, t, dx, dy, dz):
    """World support point of the *core* of a primitive in world direction d.

    Cores: sphere -> its centre, capsule -> its segment, box and cylinder -> themselves. The
    swept radius (sphere, capsule) is handled by the caller. Ties (d orthogonal to a face) pick
    the face centre, which attains the maximum, so the support *value* is exact to rounding.
    """
    lx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    ly = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    lz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    sx = 0.0
    sy = 0.0
    sz = 0.0
    if kind == CAPSULE:
        sz = p[1] * np.sign(lz)
    elif kind == BOX:
        sx = p[0] * np.sign(lx)
        sy = p[1] * np.sign(ly)
        sz = p[2] * np.sign(lz)
    elif kind == CYLINDER:
        rho = math.sqrt(lx * lx + ly * ly)
        if rho > 0.0:
            sx = p[0] * lx / rho
            sy = p[0] * ly / rho
        sz = p[1] * np.sign(lz)
    return (
        t[0] + R[0, 0] * sx + R[0, 1] * sy + R[0, 2] * sz,
        t[1] + R[1, 0] * sx + R[1, 1] * sy + R[1, 2] * sz,
        t[2] + R[2, 0] * sx + R[2, 1] * sy + R[2, 2] * sz,
    )


@njit(cache=True, fastmath=False)
def _closest_segment(W, i, j):
    """Closest point to the origin on segment W[i]W[j]; returns (x, y, z, keep_i, keep_j)."""
    ax = W[i, 0]
    ay = W[i, 1]
    az = W[i, 2]
    ex = W[j, 0] - ax
    ey = W[j, 1] - ay
    ez = W[j, 2] - az
    ee = ex * ex + ey * ey + ez * ez
    if ee <= 0.0:
        return ax, ay, az, True, False
    u = -(ax * ex + ay * ey + az * ez) / ee
    if u <= 0.0:
        return ax, ay, az, True, False
    if u >= 1.0:
        return W[j, 0], W[j, 1], W[j, 2], False, True
    return ax + u * ex, ay + u * ey, az + u * ez, True, True


@njit(cache=True, fastmath=False)
def _closest_triangle(W, i, j, k):
    """Closest point to the origin on triangle W[i]W[j]W[k]; returns (x, y, z, mask) with the
    mask bits 1, 2, 4 for the kept vertices i, j, k."""
    ax = W[i, 0]
    ay = W[i, 1]
    az = W[i, 2]
    e1x = W[j, 0] - ax
    e1y = W[j, 1] - ay
    e1z = W[j, 2] - az
    e2x = W[k, 0] - ax
    e2y = W[k, 1] - ay
    e2z = W[k, 2] - az
    m11 = e1x * e1x + e1y * e1y + e1z * e1z
    m22 = e2x * e2x + e2y * e2y + e2z * e2z
    m12 = e1x * e2x + e1y * e2y + e1z * e2z
    det = m11 * m22 - m12 * m12
    if det > SIMPLEX_DEGENERATE_REL * m11 * m22 and det > 0.0:
        r1 = -(ax * e1x + ay * e1y + az * e1z)
        r2 = -(ax * e2x + ay * e2y + az * e2z)
        u = (m22 * r1 - m12 * r2) / det
        w = (m11 * r2 - m12 * r1) / det
        if u > 0.0 and w > 0.0 and u + w < 1.0:
            return ax + u * e1x + w * e2x, ay + u * e1y + w * e2y, az + u * e1z + w * e2z, 7
    # projection outside (or degenerate triangle): the closest point lies on an edge
    bx, by, bz, ki, kj = _closest_segment(W, i, j)
    best = bx * bx + by * by + bz * bz
    mask = (1 if ki else 0) | (2 if kj else 0)
    x, y, z, ki, kj = _closest_segment(W, j, k)
    d2 = x * x + y * y + z * z
    if d2 < best:
        best = d2
        bx, by, bz = x, y, z
        mask = (2 if ki else 0) | (4 if kj else 0)
    x, y, z, ki, kj = _closest_segment(W, k, i)
    d2 = x * x + y * y + z * z
    if d2 < best:
        bx, by, bz = x, y, z
        mask = (4 if ki else 0) | (1 if kj else 0)
    return bx, by, bz, mask


@njit(cache=True, fastmath=False)
def _det3(ax, ay, az, bx, by, bz, cx, cy, cz):
    return ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)


@njit(cache=True, fastmath=False)
def _closest_tetrahedron(W):
    """Closest point to the origin on tetrahedron W[0..3]; (x, y, z, mask, inside)."""
    ax = W[0, 0]
    ay = W[0, 1]
    az = W[0, 2]
    e1x = W[1, 0] - ax
    e1y = W[1, 1] - ay
    e1z = W[1, 2] - az
    e2x = W[2, 0] - ax
    e2y = W[2, 1] - ay
    e2z = W[2, 2] - az
    e3x = W[3, 0] - ax
    e3y = W[3, 1] - ay
    e3z = W[3, 2] - az
    det = _det3(e1x, e1y, e1z, e2x, e2y, e2z, e3x, e3y, e3z)
    n1 = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    n2 = math.sqrt(e2x * e2x + e2y * e2y + e2z * e2z)
    n3 = math.sqrt(e3x * e3x + e3y * e3y + e3z * e3z)
    if abs(det) > SIMPLEX_DEGENERATE_REL * n1 * n2 * n3:
        # origin = a + x e1 + y e2 + z e3  (Cramer)
        x = _det3(-ax, -ay, -az, e2x, e2y, e2z, e3x, e3y, e3z) / det
        y = _det3(e1x, e1y, e1z, -ax, -ay, -az, e3x, e3y, e3z) / det
        z = _det3(e1x, e1y, e1z, e2x, e2y, e2z, -ax, -ay, -az) / det
        if x >= 0.0 and y >= 0.0 and z >= 0.0 and x + y + z <= 1.0:
            return 0.0, 0.0, 0.0, 15, True
    best = np.inf
    bx = 0.0
    by = 0.0
    bz = 0.0
    mask = 0
    for f in range(4):
        # faces opposite vertex f
        if f == 0:
            i, j, k = 1, 2, 3
        elif f == 1:
            i, j, k = 0, 2, 3
        elif f == 2:
            i, j, k = 0, 1, 3
        else:
            i, j, k = 0, 1, 2
        x, y, z, m = _closest_triangle(W, i, j, k)
        d2 = x * x + y * y + z * z
        if d2 < best:
            best = d2
            bx, by, bz = x, y, z
            mask = ((1 << i) if m & 1 else 0) | ((1 << j) if m & 2 else 0)
            mask |= (1 << k) if m & 4 else 0
    return bx, by, bz, mask, False


@njit(cache=True, fastmath=False)
def _compact(W, n, mask):
    """Keep the rows of W[0:n] whose bit is set in mask, in order; return the new count."""
    m = 0
    for i in range(n):
        if mask & (1 << i):
            if m != i:
                W[m, 0] = W[i, 0]
                W[m, 1] = W[i, 1]
                W[m, 2] = W[i, 2]
            m += 1
    return m


@njit(cache=True, fastmath=False, inline="always")
def _support_diff(ka, pa, Ra, ta, kb, pb, Rb, tb, dx, dy, dz):
    """Support point of D = core A - core B in direction d."""
    ax_, ay_, az_ = _support(ka, pa, Ra, ta, dx, dy, dz)
    bx_, by_, bz_ = _support(kb, pb, Rb, tb, -dx, -dy, -dz)
    return ax_ - bx_, ay_ - by_, az_ - bz_


@njit(cache=True, fastmath=False)
def _epa_face(V, i, j, k, cx, cy, cz, N, Dd, f):
    """Unit outward normal (away from the interior point c) and origin distance of face f = ijk.
    Returns (oriented i, j, k, ok); ok is False for a degenerate face."""
    e1x = V[j, 0] - V[i, 0]
    e1y = V[j, 1] - V[i, 1]
    e1z = V[j, 2] - V[i, 2]
    e2x = V[k, 0] - V[i, 0]
    e2y = V[k, 1] - V[i, 1]
    e2z = V[k, 2] - V[i, 2]
    nx = e1y * e2z - e1z * e2y
    ny = e1z * e2x - e1x * e2z
    nz = e1x * e2y - e1y * e2x
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn <= 0.0:
        return i, j, k, False
    nx /= nn
    ny /= nn
    nz /= nn
    if nx * (cx - V[i, 0]) + ny * (cy - V[i, 1]) + nz * (cz - V[i, 2]) > 0.0:
        nx = -nx
        ny = -ny
        nz = -nz
        j, k = k, j
    N[f, 0] = nx
    N[f, 1] = ny
    N[f, 2] = nz
    Dd[f] = nx * V[i, 0] + ny * V[i, 1] + nz * V[i, 2]
    return i, j, k, True


@njit(cache=True, fastmath=False)
def _epa_depth(ka, pa, Ra, ta, kb, pb, Rb, tb, W, n):
    """Expanding-polytope decision: (rho, sep) for the cores, with the origin in or near D.

    Starts from the GJK simplex W[0:n] (points of D), completes it to a tetrahedron with support
    points, then repeatedly pushes the face nearest the origin out to the support point along its
    normal. Every vertex is a point of D, so the polytope P is inside D and the distance from the
    origin to the boundary of P, rho = min over faces of the face-plane distance, is <= the true
    depth; rho > 0 proves that the origin is interior to D, i.e. that the solids interpenetrate.
    Every support query along a unit normal u also gives sep = -max_{x in D} u.x; sep > 0 proves
    the cores apart by at least sep (a separating plane). Returns (max(rho, 0), best sep); both
    are 0 / -inf when nothing could be proven (D flat, or the origin on its boundary).
    """
    sep = -np.inf
    V = np.empty((_EPA_MAX_V, 3))
    for i in range(n):
        V[i, 0] = W[i, 0]
        V[i, 1] = W[i, 1]
        V[i, 2] = W[i, 2]
    nv = n
    # complete the simplex to a tetrahedron
    while nv < 4:
        if nv == 1:
            best = 0.0
            for k in range(6):
                dx = 1.0 if k == 0 else (-1.0 if k == 1 else 0.0)
                dy = 1.0 if k == 2 else (-1.0 if k == 3 else 0.0)
                dz = 1.0 if k == 4 else (-1.0 if k == 5 else 0.0)
                wx, wy, wz = _support_diff(ka, pa, Ra, ta, kb, pb, Rb, tb, dx, dy, dz)
                sep = max(sep, -(dx * wx + dy * wy + dz * wz))
                d2 = (wx - V[0, 0]) ** 2 + (wy - V[0, 1]) ** 2 + (wz - V[0, 2]) ** 2
                if d2 > best:
                    best = d2
                    V[1, 0] = wx
                    V[1, 1] = wy
                    V[1, 2] = wz
            if best <= 0.0:
                return 0.0, sep
            nv = 2
            continue
        if nv == 2:
            ex = V[1, 0] - V[0, 0]
            ey = V[1, 1] - V[0, 1]
            ez = V[1, 2] - V[0, 2]
            # cross with the coordinate axis least aligned with e
            if abs(ex) <= abs(ey) and abs(ex) <= abs(ez):
                dx, dy, dz = 0.0, ez, -ey
            elif abs(ey) <= abs(ez):
                dx, dy, dz = -ez, 0.0, ex
            else:
                dx, dy, dz = ey, -ex, 0.0
        else:
            e1x = V[1, 0] - V[0, 0]
            e1y = V[1, 1] - V[0, 1]
            e1z = V[1, 2] - V[0, 2]
            e2x = V[2, 0] - V[0, 0]
            e2y = V[2, 1] - V[0, 1]
            e2z = V[2, 2] - V[0, 2]
            dx = e1y * e2z - e1z * e2y
            dy = e1z * e2x - e1x * e2z
            dz = e1x * e2y - e1y * e2x
        best = 0.0
        for sg in (1.0, -1.0):
            wx, wy, wz = _support_diff(ka, pa, Ra, ta, kb, pb, Rb, tb, sg * dx, sg * dy, sg * dz)
            dn = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dn > 0.0:
                sep = max(sep, -sg * (dx * wx + dy * wy + dz * wz) / dn)
            h = abs((wx - V[0, 0]) * dx + (wy - V[0, 1]) * dy + (wz - V[0, 2]) * dz)
            if h > best:
                best = h
                V[nv, 0] = wx
                V[nv, 1] = wy
                V[nv, 2] = wz
        if best <= 0.0:
            return 0.0, sep  # D is flat: the solids cannot interpenetrate
        nv += 1
    cx = 0.25 * (V[0, 0] + V[1, 0] + V[2, 0] + V[3, 0])
    cy = 0.25 * (V[0, 1] + V[1, 1] + V[2, 1] + V[3, 1])
    cz = 0.25 * (V[0, 2] + V[1, 2] + V[2, 2] + V[3, 2])
    F = np.empty((_EPA_MAX_F, 3), dtype=np.int64)
    N = np.empty((_EPA_MAX_F, 3))
    Dd = np.empty(_EPA_MAX_F)
    alive = np.zeros(_EPA_MAX_F, dtype=np.bool_)
    nf = 0
    for f in range(4):
        i, j, k = (
            (1, 2, 3) if f == 0 else ((0, 2, 3) if f == 1 else ((0, 1, 3) if f == 2 else (0, 1, 2)))
        )
        i, j, k, ok = _epa_face(V, i, j, k, cx, cy, cz, N, Dd, nf)
        if not ok:
            return 0.0, sep
        F[nf, 0] = i
        F[nf, 1] = j
        F[nf, 2] = k
        alive[nf] = True
        nf += 1
    E = np.empty((3 * _EPA_MAX_F, 2), dtype=np.int64)
    NF = np.empty((3 * _EPA_MAX_F, 3), dtype=np.int64)
    for _ in range(_EPA_MAX_ITERS):
        fmin = -1
        dmin = np.inf
        for f in range(nf):
            if alive[f] and Dd[f] < dmin:
                dmin = Dd[f]
                fmin = f
        if fmin < 0:
            return 0.0, sep
        nx = N[fmin, 0]
        ny = N[fmin, 1]
        nz = N[fmin, 2]
        wx, wy, wz = _support_diff(ka, pa, Ra, ta, kb, pb, Rb, tb, nx, ny, nz)
        hw = nx * wx + ny * wy + nz * wz
        sep = max(sep, -hw)
        if hw - dmin <= EPA_TOL + EPA_REL_TOL * abs(dmin):
            break
        if nv >= _EPA_MAX_V:
            break
        # faces visible from w, and their boundary (horizon) edges
        ne = 0
        for f in range(nf):
            if alive[f]:
                a = F[f, 0]
                vis = (
                    N[f, 0] * (wx - V[a, 0]) + N[f, 1] * (wy - V[a, 1]) + N[f, 2] * (wz - V[a, 2])
                    > 0.0
                )
                if vis:
                    for e in range(3):
                        E[ne, 0] = F[f, e]
                        E[ne, 1] = F[f, (e + 1) % 3]
                        ne += 1
        nh = 0
        for e in range(ne):
            shared = False
            for e2 in range(ne):
                if E[e2, 0] == E[e, 1] and E[e2, 1] == E[e, 0]:
                    shared = True
                    break
            if not shared:
                NF[nh, 0] = E[e, 0]
                NF[nh, 1] = E[e, 1]
                nh += 1
        if nf + nh > _EPA_MAX_F:
            break
        V[nv, 0] = wx
        V[nv, 1] = wy
        V[nv, 2] = wz
        # build the new faces in scratch slots first; give up (keeping P) on a degenerate one
        ok_all = True
        for h in range(nh):
            i, j, k, ok = _epa_face(V, NF[h, 0], NF[h, 1], nv, cx, cy, cz, N, Dd, nf + h)
            if not ok:
                ok_all = False
                break
            F[nf + h, 0] = i
            F[nf + h, 1] = j
            F[nf + h, 2] = k
        if not ok_all:
            break
        for f in range(nf):
            if alive[f]:
                a = F[f, 0]
                if (
                    N[f, 0] * (wx - V[a, 0]) + N[f, 1] * (wy - V[a, 1]) + N[f, 2] * (wz - V[a, 2])
                    > 0.0
                ):
                    alive[f] = False
        for h in range(nh):
            alive[nf + h] = True
        nf += nh
        nv += 1
    rho = np.inf
    for f in range(nf):
        if alive[f] and Dd[f] < rho:
            rho = Dd[f]
    if not rho > 0.0:
        return 0.0, sep
    return rho, sep


@njit(cache=True, fastmath=False)
def _gjk_bounds(ka, pa, Ra, ta, kb, pb, Rb, tb, rs, W):
    """GJK on the Minkowski difference D = core A - core B with exact support functions.

    Returns ``(lower, (ux, uy, uz), upper, n, inside, restarts, stalled)`` and leaves the final
    simplex, n points of D, in ``W[0:n]`` (W: (4, 3) scratch). ``u`` is the direction that
    proved ``lower`` (unnormalised: the v of that iteration), the certificate of the bound:
    D lies in {x : u.x >= lower |u|}, i.e. core B is at least ``lower`` beyond core A along -u.

    Every simplex vertex is a point of D: a support point, or after a restart the closest point
    v of an earlier simplex (a convex combination of its vertices). So ``upper`` = |v| (v the
    closest point of the current simplex hull, never increasing) is an upper bound U of the core
    distance d; every support query w along -v gives the lower bound ``lower`` = max v.w/|v| (a
    separating plane: D lies in {x : v.x >= v.w}). The loop stops when
    U - L <= GJK_TOL + GJK_REL_TOL * |U - rs|,
    or when a tetrahedron of D-points contains the origin (``inside``; U is then meaningless),
    or after GJK_MAX_ITERS support queries.

    When a new simplex brings no progress (its closest point is not strictly closer than v:
    rounding in the barycentric solve of a sliver simplex next to the origin), the simplex is
    restarted from the single point v, keeping both bounds; a segment solve from there is well
    conditioned. No restart when |v| <= GJK_TOL (the origin lies on the simplex to rounding; the
    expanding polytope decides). At most GJK_MAX_RESTARTS restarts; ``stalled`` is True when GJK
    gave up on no progress (a restarted simplex that again made none, |v| <= GJK_TOL, or the
    restarts spent).
    """
    dx = ta[0] - tb[0]
    dy = ta[1] - tb[1]
    dz = ta[2] - tb[2]
    if dx == 0.0 and dy == 0.0 and dz == 0.0:
        dx = 1.0
    # start from the support point of D in direction -(ta - tb) (points roughly at the origin)
    ax_, ay_, az_ = _support(ka, pa, Ra, ta, -dx, -dy, -dz)
    bx_, by_, bz_ = _support(kb, pb, Rb, tb, dx, dy, dz)
    vx = ax_ - bx_
    vy = ay_ - by_
    vz = az_ - bz_
    W[0, 0] = vx
    W[0, 1] = vy
    W[0, 2] = vz
    n = 1
    lower = -np.inf
    ux = vx
    uy = vy
    uz = vz
    inside = False
    restarts = 0
    fresh = False  # True from a restart until the next progress
    stalled = False
    for _ in range(GJK_MAX_ITERS):
        vv = vx * vx + vy * vy + vz * vz
        if vv <= 0.0:
            inside = True
            break
        vn = math.sqrt(vv)
        ax_, ay_, az_ = _support(ka, pa, Ra, ta, -vx, -vy, -vz)
        bx_, by_, bz_ = _support(kb, pb, Rb, tb, vx, vy, vz)
        wx = ax_ - bx_
        wy = ay_ - by_
        wz = az_ - bz_
        lb = (vx * wx + vy * wy + vz * wz) / vn
        if lb > lower:
            lower = lb
            ux = vx
            uy = vy
            uz = vz
        if vn - lower <= GJK_TOL + GJK_REL_TOL * abs(vn - rs):
            break
        W[n, 0] = wx
        W[n, 1] = wy
        W[n, 2] = wz
        n += 1
        if n == 2:
            x, y, z, ki, kj = _closest_segment(W, 0, 1)
            mask = (1 if ki else 0) | (2 if kj else 0)
        elif n == 3:
            x, y, z, mask = _closest_triangle(W, 0, 1, 2)
        else:
            x, y, z, mask, inside = _closest_tetrahedron(W)
            if inside:
                break
        n = _compact(W, n, mask)
        nv = x * x + y * y + z * z
        if nv >= vv:
            # No progress (rounding). Right after a restart the same step would repeat exactly
            # (same v, same support point), so give up; likewise when v is within GJK_TOL of the
            # origin (the origin is on the simplex to rounding: no bound to tighten, and such a
            # v would be a degenerate vertex for the expanding polytope). Else restart from v.
            if fresh or restarts >= GJK_MAX_RESTARTS or vv <= GJK_TOL * GJK_TOL:
                stalled = True
                break
            W[0, 0] = vx
            W[0, 1] = vy
            W[0, 2] = vz
            n = 1
            restarts += 1
            fresh = True
            continue
        fresh = False
        vx = x
        vy = y
        vz = z
    upper = math.sqrt(vx * vx + vy * vy + vz * vz)
    return lower, (ux, uy, uz), upper, n, inside, restarts, stalled


@njit(cache=True, fastmath=False)
def _gjk_separation(ka, pa, Ra, ta, kb, pb, Rb, tb, rs, clearance):
    """Signed separation (``clearance`` False) or proven clearance (``clearance`` True) of
    (core A ⊕ ball rs_a) and (core B ⊕ ball rs_b), rs = rs_a + rs_b, from :func:`_gjk_bounds`
    (bounds L <= d <= U of the core distance d) and, where GJK leaves the sign undecided, the
    expanding polytope :func:`_epa_depth` (which adds a separating-plane bound S <= d).

    Guarantee (up to floating-point rounding of the support points, ~1e-16 x the pose scale):

    * *proven apart*: when max(L, S) - rs > 0 that is the value (both modes), a lower bound of
      the distance (within the final duality gap U - L of it when GJK converged);
    * *proven interpenetrating*: when U - rs < 0 (a point of D closer than rs) that is the
      value; when the expanding polytope (run when GJK encloses the origin or stops undecided)
      holds the origin at depth rho > 0 the value is -(rs + rho) (rho <= the true core depth, a
      conservative, too-shallow measure); when GJK enclosed the origin (the cores meet) but EPA
      could prove no depth, -rs;
    * *undecided* (max(L, S) - rs <= 0 <= U - rs, the true value lies in between): the
      separation is U - rs >= 0, erring toward "apart" / "touching", never toward
      "interpenetrating" (the right side for tracing C_obs: a traced obstacle is truly one);
      the clearance is the proven bound max(L, S) - rs <= 0 (L - rs when GJK converged inside
      the band, EPA not run), never U - rs: it errs toward "not apart", the right side for
      certifying a path.

    So a separation <= 0 and a clearance > 0 are always proofs, clearance <= separation, and the
    sign of both is exact outside the band [max(L, S) - rs, U - rs]. Its width is <= GJK_TOL +
    GJK_REL_TOL*|value| when GJK converges; after a stall that the restarts of
    :func:`_gjk_bounds` do not cure it was measured <= 1.3e-8 m (tests/test_geometry.py,
    GJK_STALL_REL).
    """
    W = np.empty((4, 3))
    lower, _, upper, n, inside, _, _ = _gjk_bounds(ka, pa, Ra, ta, kb, pb, Rb, tb, rs, W)
    if not inside:
        if lower - rs > 0.0:
            return lower - rs  # proven apart
        if upper - rs < 0.0:
            return upper - rs  # proven interpenetrating (a point of D closer than rs)
        if upper - lower <= GJK_TOL + GJK_REL_TOL * abs(upper - rs):
            # converged inside the band: the separation errs toward "apart", the clearance
            # keeps the proven bound (<= 0 here)
            return lower - rs if clearance else upper - rs
    # GJK enclosed the origin, or stopped (stall, iteration limit) with an undecided gap: the
    # expanding polytope decides with a proof either way.
    rho, sep = _epa_depth(ka, pa, Ra, ta, kb, pb, Rb, tb, W, n)
    if rho > 0.0:
        return -(rs + rho)
    sep = max(sep, lower)
    if sep - rs > 0.0:
        return sep - rs
    if inside:
        return -rs
    return sep - rs if clearance else upper - rs


# ----------------------------------------------------------------------------------------------
# public kernels
# ----------------------------------------------------------------------------------------------


@njit(cache=True, fastmath=False)
def pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb):
    """Signed separation of two primitives: > 0 iff apart, 0 at contact, < 0 iff interpenetrating.

    ka, kb: kind codes; pa, pb: float64 (4,) params; Ra, Rb: (3, 3) rotations (columns = local
    axes in world); ta, tb: (3,) translations. Symmetric in the argument order (the pair is put in
    kind order first). Never NaN for finite inputs. See the module docstring for the method and
    guarantee of each pair.
    """
    if ka > kb:
        # re-dispatch rather than swap locals: the two poses may have different array layouts
        return _pair_ordered(kb, pb, Rb, tb, ka, pa, Ra, ta, False)
    return _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, False)


@njit(cache=True, fastmath=False, inline="always")
def pair_separation_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound):
    """:func:`pair_separation`, or some value ``> bound`` when the pair's value is above it.

    For a caller that only needs the pair's value when it is at most ``bound`` (a running
    minimum): whenever the exact value is ``<= bound`` it is returned, bit-identical to
    :func:`pair_separation`; otherwise the result may be any number ``> bound``. Box-box stops at
    the first separating-axis gap above ``bound``; the other pairs are evaluated in full.
    """
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    return pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb)


@njit(cache=True, fastmath=False)
def pair_clearance(ka, pa, Ra, ta, kb, pb, Rb, tb):
    """Proven clearance of two primitives: a value ``c > 0`` implies that the solids are apart
    with Euclidean distance ``>= c``; ``c <= 0`` proves nothing (the solids may touch or overlap).

    Same arguments as :func:`pair_separation`, and ``c <= pair_separation(...)`` always. For the
    closed-form pairs and box-box it *is* :func:`pair_separation` (the exact distance, or the
    separating-axis gap, a lower bound when positive). The GJK pairs (capsule-cylinder,
    box-cylinder, cylinder-cylinder) differ inside GJK's undecided band: there the separation is
    an upper bound (it errs toward "apart", right for tracing C_obs) while the clearance is the
    proven lower bound max(L, EPA's separating-plane bound) - radii, then ``<= 0`` (see
    :func:`_gjk_separation`). Use it to certify a path's clearance.

    The guarantee is up to floating-point rounding of the poses and support points; a caller
    certifying a clearance subtracts :data:`nopath.tolerances.CLEARANCE_ROUNDING_M`.
    """
    if ka > kb:
        return _pair_ordered(kb, pb, Rb, tb, ka, pa, Ra, ta, True)
    return _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, True)


@njit(cache=True, fastmath=False, inline="always")
def pair_clearance_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound):
    """:func:`pair_clearance`, or some value ``> bound`` when the pair's clearance is above it
    (bit-identical to :func:`pair_clearance` whenever that is ``<= bound``; see
    :func:`pair_separation_above`)."""
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    return pair_clearance(ka, pa, Ra, ta, kb, pb, Rb, tb)


@njit(cache=True, fastmath=False)
def _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance):
    """pair_separation (``clearance`` False) or pair_clearance (True) for ka <= kb."""
    if ka == SPHERE:
        return _sphere_vs(pa, ta, kb, pb, Rb, tb)
    if kb == HALFSPACE:
        return _halfspace_gap(ka, pa, Ra, ta, Rb, tb)
    if ka == CAPSULE:
        if kb == CAPSULE:
            return _capsule_capsule(pa, Ra, ta, pb, Rb, tb)
        if kb == BOX:
            return _capsule_box(pa, Ra, ta, pb, Rb, tb)
        return _gjk_separation(CAPSULE, pa, Ra, ta, kb, pb, Rb, tb, pa[0], clearance)
    if ka == BOX and kb == BOX:
        return _box_box(pa, Ra, ta, pb, Rb, tb)
    # box-cylinder, cylinder-cylinder
    return _gjk_separation(ka, pa, Ra, ta, kb, pb, Rb, tb, 0.0, clearance)


@njit(cache=True, fastmath=False)
def bounding_radius(kind, params):
    """Radius of a sphere about the primitive's origin that contains it (inf for HALFSPACE)."""
    if kind == SPHERE:
        return params[0]
    if kind == CAPSULE:
        return params[0] + params[1]
    if kind == BOX:
        return math.sqrt(params[0] ** 2 + params[1] ** 2 + params[2] ** 2)
    if kind == CYLINDER:
        return math.sqrt(params[0] ** 2 + params[1] ** 2)
    return np.inf


@njit(cache=True, fastmath=False)
def _pair_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out, clearance):
    n = out.shape[0]
    ia = Ra.shape[0] > 1
    ib = Rb.shape[0] > 1
    ja = ta.shape[0] > 1
    jb = tb.shape[0] > 1
    for i in range(n):
        a = Ra[i if ia else 0]
        b = Rb[i if ib else 0]
        u = ta[i if ja else 0]
        w = tb[i if jb else 0]
        if clearance:
            out[i] = pair_clearance(ka, pa, a, u, kb, pb, b, w)
        else:
            out[i] = pair_separation(ka, pa, a, u, kb, pb, b, w)


def _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance: bool) -> np.ndarray:
    pa = np.ascontiguousarray(pa, dtype=np.float64).reshape(4)
    pb = np.ascontiguousarray(pb, dtype=np.float64).reshape(4)
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    sizes = {a.shape[0] for a in (Ra, Rb, ta, tb)} - {1}
    if len(sizes) > 1:
        raise ValueError(f"inconsistent batch sizes {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    out = np.empty(n, dtype=np.float64)
    _pair_batch(int(ka), pa, Ra, ta, int(kb), pb, Rb, tb, out, bool(clearance))
    return out


def separation(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """Batched :func:`pair_separation` for NumPy callers (tests, benchmarks).

    Ra, Rb: (N, 3, 3) or (3, 3); ta, tb: (N, 3) or (3,); params (4,). Returns (N,) float64.
    """
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, False)


def clearance(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """Batched :func:`pair_clearance` (arguments as :func:`separation`). Returns (N,) float64."""
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, True)


@njit(cache=True, fastmath=False)
def _gjk_direction_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out):
    W = np.empty((4, 3))
    rs = pa[0] if ka == CAPSULE else 0.0
    for i in range(out.shape[0]):
        _, u, _, _, _, _, _ = _gjk_bounds(ka, pa, Ra[i], ta[i], kb, pb, Rb[i], tb[i], rs, W)
        out[i, 0] = u[0]
        out[i, 1] = u[1]
        out[i, 2] = u[2]


def _gjk_lower_bound_directions(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """For tests and diagnostics: per pose, the unit direction u, from solid A to solid B (the
    argument order), along which GJK proved its lower bound for a GJK pair (capsule-cylinder,
    box-cylinder, cylinder-cylinder; ValueError otherwise). The bound is
    ``min_{y in B} u.y - max_{x in A} u.x``, so anyone with support functions can check a
    positive :func:`pair_clearance` (when it came from GJK rather than EPA) independently.

    Ra, Rb: (N, 3, 3); ta, tb: (N, 3); params (4,). Returns (N, 3) float64.
    """
    ka = int(ka)
    kb = int(kb)
    flip = ka > kb
    if flip:
        ka, pa, Ra, ta, kb, pb, Rb, tb = kb, pb, Rb, tb, ka, pa, Ra, ta
    if not ((ka == CAPSULE and kb == CYLINDER) or (ka in (BOX, CYLINDER) and kb == CYLINDER)):
        raise ValueError(f"not a GJK pair: {KIND_NAMES[ka]}-{KIND_NAMES[kb]}")
    pa = np.ascontiguousarray(pa, dtype=np.float64).reshape(4)
    pb = np.ascontiguousarray(pb, dtype=np.float64).reshape(4)
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(Ra), 3))
    _gjk_direction_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out)
    # D = A - B in kind order lies in {x : v.x >= lower |v|}: B is beyond A along -v
    nrm = np.linalg.norm(out, axis=1, keepdims=True)
    u = -out / np.where(nrm > 0, nrm, 1.0)
    return -u if flip else u
