"""Closed-form separations: point, segment and solid distances, sphere, capsule and halfspace
pairs (exact Euclidean distance, exact signed distance where noted)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.tolerances import SIMPLEX_DEGENERATE_REL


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
def _halfspace_convex(pc, Rc, tc, Vc, Rh, th):
    """Signed separation of a convex hull (params ``pc`` = [first, count, radius, 0], vertex
    table ``Vc``, pose (Rc, tc)) from the halfspace (Rh, th): the height of its lowest vertex
    above the plane (the support function along -n, minimised over the vertices by
    enumeration), exact both signs."""
    nx = Rh[0, 2]
    ny = Rh[1, 2]
    nz = Rh[2, 2]
    zc = (tc[0] - th[0]) * nx + (tc[1] - th[1]) * ny + (tc[2] - th[2]) * nz
    l0 = Rc[0, 0] * nx + Rc[1, 0] * ny + Rc[2, 0] * nz
    l1 = Rc[0, 1] * nx + Rc[1, 1] * ny + Rc[2, 1] * nz
    l2 = Rc[0, 2] * nx + Rc[1, 2] * ny + Rc[2, 2] * nz
    first = np.int64(pc[0])
    low = np.inf
    for i in range(first, first + np.int64(pc[1])):
        h = Vc[i, 0] * l0 + Vc[i, 1] * l1 + Vc[i, 2] * l2
        if h < low:
            low = h
    return zc + low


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
