"""GJK and the expanding polytope on exact support functions (capsule-cylinder, box-cylinder,
cylinder-cylinder, and every pair with a convex hull): proven bounds on both sides, see
:func:`_gjk_separation`.

Every function takes the vertex tables ``Va``, ``Vb`` ((M, 3) float64, local coordinates) of
its two sides; a ``CONVEX`` solid's params ``[first, count, radius, 0]`` select its rows
``first .. first + count - 1``. Other kinds ignore the tables (pass an empty (0, 3) array)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.geometry.kinds import support as _support
from nopath.tolerances import (
    EPA_REL_TOL,
    EPA_TOL,
    GJK_ABOVE_MARGIN_M,
    GJK_MAX_ITERS,
    GJK_MAX_RESTARTS,
    GJK_REL_TOL,
    GJK_TOL,
    SIMPLEX_DEGENERATE_REL,
)

_EPA_MAX_V = 64
_EPA_MAX_F = 2 * _EPA_MAX_V
_EPA_MAX_ITERS = _EPA_MAX_V - 4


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
def _support_diff(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, dx, dy, dz):
    """Support point of D = core A - core B in direction d."""
    ax_, ay_, az_ = _support(ka, pa, Ra, ta, Va, dx, dy, dz)
    bx_, by_, bz_ = _support(kb, pb, Rb, tb, Vb, -dx, -dy, -dz)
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
def _epa_tetrahedron(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, W, n, V):
    """Complete the GJK simplex W[0:n] to a tetrahedron V[0:4] of support points of D.

    Returns (ok, sep): ok is False when D is flat (the solids cannot interpenetrate); sep is the
    best separating-plane bound of the support queries made (-inf if none).
    """
    sep = -np.inf
    for i in range(n):
        V[i, 0] = W[i, 0]
        V[i, 1] = W[i, 1]
        V[i, 2] = W[i, 2]
    nv = n
    while nv < 4:
        if nv == 1:
            best = 0.0
            for k in range(6):
                dx = 1.0 if k == 0 else (-1.0 if k == 1 else 0.0)
                dy = 1.0 if k == 2 else (-1.0 if k == 3 else 0.0)
                dz = 1.0 if k == 4 else (-1.0 if k == 5 else 0.0)
                wx, wy, wz = _support_diff(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, dx, dy, dz)
                sep = max(sep, -(dx * wx + dy * wy + dz * wz))
                d2 = (wx - V[0, 0]) ** 2 + (wy - V[0, 1]) ** 2 + (wz - V[0, 2]) ** 2
                if d2 > best:
                    best = d2
                    V[1, 0] = wx
                    V[1, 1] = wy
                    V[1, 2] = wz
            if best <= 0.0:
                return False, sep
            nv = 2
            continue
        dx, dy, dz = _epa_normal_direction(V, nv)
        best = 0.0
        for sg in (1.0, -1.0):
            wx, wy, wz = _support_diff(
                ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, sg * dx, sg * dy, sg * dz
            )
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
            return False, sep  # D is flat: the solids cannot interpenetrate
        nv += 1
    return True, sep


@njit(cache=True, fastmath=False)
def _epa_normal_direction(V, nv):
    """A direction off the segment (nv = 2: cross with the least aligned axis) or normal to the
    triangle (nv = 3) of V[0:nv]."""
    if nv == 2:
        ex = V[1, 0] - V[0, 0]
        ey = V[1, 1] - V[0, 1]
        ez = V[1, 2] - V[0, 2]
        if abs(ex) <= abs(ey) and abs(ex) <= abs(ez):
            return 0.0, ez, -ey
        if abs(ey) <= abs(ez):
            return -ez, 0.0, ex
        return ey, -ex, 0.0
    e1x = V[1, 0] - V[0, 0]
    e1y = V[1, 1] - V[0, 1]
    e1z = V[1, 2] - V[0, 2]
    e2x = V[2, 0] - V[0, 0]
    e2y = V[2, 1] - V[0, 1]
    e2z = V[2, 2] - V[0, 2]
    return e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x


@njit(cache=True, fastmath=False)
def _epa_horizon(F, N, alive, nf, V, wx, wy, wz, E, NF):
    """The horizon of the point w: boundary edges of the faces visible from w, into NF[0:nh]
    (edges oriented as in their visible face). Returns nh."""
    ne = 0
    for f in range(nf):
        if alive[f]:
            a = F[f, 0]
            vis = (
                N[f, 0] * (wx - V[a, 0]) + N[f, 1] * (wy - V[a, 1]) + N[f, 2] * (wz - V[a, 2]) > 0.0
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
    return nh


@njit(cache=True, fastmath=False)
def _epa_depth(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, W, n, stop):
    """Expanding-polytope decision: (rho, sep) for the cores, with the origin in or near D.

    Starts from the GJK simplex W[0:n] (points of D), completes it to a tetrahedron with support
    points, then repeatedly pushes the face nearest the origin out to the support point along its
    normal. Every vertex is a point of D, so the polytope P is inside D and the distance from the
    origin to the boundary of P, rho = min over faces of the face-plane distance, is <= the true
    depth; rho > 0 proves that the origin is interior to D, i.e. that the solids interpenetrate.
    Every support query along a unit normal u also gives sep = -max_{x in D} u.x; sep > 0 proves
    the cores apart by at least sep (a separating plane). Returns (max(rho, 0), best sep); both
    are 0 / -inf when nothing could be proven (D flat, or the origin on its boundary).

    Returns early with (0, sep) as soon as ``sep > stop`` (a caller that needs only values up
    to some bound; ``stop = inf`` never returns early): every support query along a unit u
    bounds the core depth, depth <= h_D(u), so sep <= -depth, and sep <= the core distance
    when the cores are apart.
    """
    V = np.empty((_EPA_MAX_V, 3))
    ok, sep = _epa_tetrahedron(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, W, n, V)
    if not ok or sep > stop:
        return 0.0, sep
    nv = 4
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
        wx, wy, wz = _support_diff(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, nx, ny, nz)
        hw = nx * wx + ny * wy + nz * wz
        sep = max(sep, -hw)
        if sep > stop:
            return 0.0, sep
        if hw - dmin <= EPA_TOL + EPA_REL_TOL * abs(dmin):
            break
        if nv >= _EPA_MAX_V:
            break
        nh = _epa_horizon(F, N, alive, nf, V, wx, wy, wz, E, NF)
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
def _gjk_bounds(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, rs, W, stop):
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
    or after GJK_MAX_ITERS support queries, or as soon as ``lower - rs > stop`` (a caller that
    only needs values up to ``stop``; ``stop = inf`` never stops early, and the iterations up to
    a stop are the same operations as without one).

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
    ax_, ay_, az_ = _support(ka, pa, Ra, ta, Va, -dx, -dy, -dz)
    bx_, by_, bz_ = _support(kb, pb, Rb, tb, Vb, dx, dy, dz)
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
        ax_, ay_, az_ = _support(ka, pa, Ra, ta, Va, -vx, -vy, -vz)
        bx_, by_, bz_ = _support(kb, pb, Rb, tb, Vb, vx, vy, vz)
        wx = ax_ - bx_
        wy = ay_ - by_
        wz = az_ - bz_
        lb = (vx * wx + vy * wy + vz * wz) / vn
        if lb > lower:
            lower = lb
            ux = vx
            uy = vy
            uz = vz
            if lower - rs > stop:
                break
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
def _gjk_separation(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, rs, clearance, bound):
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

    ``bound``: a caller that needs the value only where it is ``<= bound`` (a running minimum;
    ``inf`` for the value itself). GJK stops as soon as its lower bound L proves
    ``L - rs > bound + GJK_ABOVE_MARGIN_M`` and returns ``L - rs``; likewise the expanding
    polytope with its separating-plane bound S. That is sound: L and S are at most the signed
    core distance (a separating plane when apart; when the cores overlap, minus the support of
    D along a unit direction, which is at least the depth), and every value above is ``>= L -
    rs`` and ``>= S - rs`` for every L and S proved: the proven-apart value is the final
    (largest) L - rs; U - rs >= L - rs; EPA's -(rs + rho) with rho <= the depth <= -L, -S;
    EPA's separating bound is max(S, L). So the value without the stop is above ``bound`` as
    well (the margin absorbs rounding), and whenever it is ``<= bound`` no stop happens and it
    is bit-identical.
    """
    W = np.empty((4, 3))
    stop = bound + GJK_ABOVE_MARGIN_M
    lower, _, upper, n, inside, _, _ = _gjk_bounds(
        ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, rs, W, stop
    )
    if lower - rs > stop:
        return lower - rs  # proven above the caller's bound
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
    rho, sep = _epa_depth(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, W, n, stop + rs)
    if sep - rs > stop:
        return sep - rs  # proven above the caller's bound
    if rho > 0.0:
        return -(rs + rho)
    sep = max(sep, lower)
    if sep - rs > 0.0:
        return sep - rs
    if inside:
        return -rs
    return sep - rs if clearance else upper - rs
