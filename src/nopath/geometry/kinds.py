"""Primitive kinds: their codes and the compiled per-kind dispatch (see :mod:`nopath.geometry`
for the conventions).

Numba kernels cannot look a Python object up at run time, so every operation that depends on
one solid's kind is a static ``if kind == ...`` chain, and all of them are here: the bounding
radius, the support point (GJK), the support along a halfspace's normal, the signed distance
from a point (sphere pairs) and the half width along a direction (cull bounds). A new kind adds
its code, its name and a branch in each of these; pair routing (:mod:`nopath.geometry.pairs`)
sends every pair without a closed form to GJK on :func:`support`, and the plain-Python side of
a kind is its spec in :mod:`nopath.model.kinds`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.geometry.closed_form import (
    _dist_point_segment,
    _sd_point_box,
    _sd_point_cylinder,
    _to_local,
)

SPHERE, CAPSULE, BOX, CYLINDER, HALFSPACE, CONVEX = 0, 1, 2, 3, 4, 5

KIND_NAMES = ("sphere", "capsule", "box", "cylinder", "halfspace", "convex")

#: An empty vertex table, for pairs without a convex hull (the tables' dtype and layout).
NO_VERTICES = np.empty((0, 3), dtype=np.float64)


@njit(cache=True, fastmath=False)
def bounding_radius(kind, params):
    """Radius of a sphere about the primitive's origin that contains it (inf for HALFSPACE; a
    CONVEX hull's is its params[2], stored with the hull)."""
    if kind == SPHERE:
        return params[0]
    if kind == CAPSULE:
        return params[0] + params[1]
    if kind == BOX:
        return math.sqrt(params[0] ** 2 + params[1] ** 2 + params[2] ** 2)
    if kind == CYLINDER:
        return math.sqrt(params[0] ** 2 + params[1] ** 2)
    if kind == CONVEX:
        return params[2]
    return np.inf


@njit(cache=True, fastmath=False, inline="always")
def has_point_distance(kind):
    """True for the kinds with a closed-form signed distance from a point (:func:`sphere_vs`);
    a sphere against any other kind is decided by GJK."""
    return kind == SPHERE or kind == CAPSULE or kind == BOX or kind == CYLINDER or kind == HALFSPACE


@njit(cache=True, fastmath=False)
def support(kind, p, R, t, V, dx, dy, dz):
    """World support point of the *core* of a primitive in world direction d.

    Cores: sphere -> its centre, capsule -> its segment, box, cylinder and convex hull ->
    themselves. The swept radius (sphere, capsule) is handled by the caller. Ties (d orthogonal
    to a face) pick the face centre, which attains the maximum, so the support *value* is exact
    to rounding. A convex hull's support point is its vertex (rows ``p[0] .. p[0] + p[1] - 1``
    of ``V``) of largest ``v . R^T d``, found by enumeration: the support function of a finite
    point set is that of its convex hull, so the value is exact to rounding as well.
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
    elif kind == CONVEX:
        first = np.int64(p[0])
        best = -np.inf
        bi = first
        for i in range(first, first + np.int64(p[1])):
            h = V[i, 0] * lx + V[i, 1] * ly + V[i, 2] * lz
            if h > best:
                best = h
                bi = i
        sx = V[bi, 0]
        sy = V[bi, 1]
        sz = V[bi, 2]
    return (
        t[0] + R[0, 0] * sx + R[0, 1] * sy + R[0, 2] * sz,
        t[1] + R[1, 0] * sx + R[1, 1] * sy + R[1, 2] * sz,
        t[2] + R[2, 0] * sx + R[2, 1] * sy + R[2, 2] * sz,
    )


@njit(cache=True, fastmath=False)
def sphere_vs(pa, ta, kb, pb, Rb, tb):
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


@njit(cache=True, fastmath=False)
def halfspace_gap(ka, pa, Ra, ta, Rh, th):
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


@njit(cache=True, inline="always")
def half_width(k, p0, p1, e, R, ux, uy, uz):
    """``max u.(x - c)`` over a solid for a unit world direction ``u``, ``c`` its bound centre:
    exact for the primitive kinds (kind ``k``, params ``p0``, ``p1``), that of its enclosing box
    (half extents ``e``, the solid's axes) for a convex hull and any kind without a branch
    here (its spec's ``half_extents``). ``R``: rotation, row-major
    9-tuple. Scalar arguments only: an array argument of a helper costs atomic reference
    counts per call, which dominated this loop."""
    if k == SPHERE:
        return p0
    lx = R[0] * ux + R[3] * uy + R[6] * uz
    ly = R[1] * ux + R[4] * uy + R[7] * uz
    lz = R[2] * ux + R[5] * uy + R[8] * uz
    if k == CAPSULE:
        return p0 + p1 * abs(lz)
    if k == CYLINDER:
        return p0 * math.sqrt(lx * lx + ly * ly) + p1 * abs(lz)
    return e[0] * abs(lx) + e[1] * abs(ly) + e[2] * abs(lz)
