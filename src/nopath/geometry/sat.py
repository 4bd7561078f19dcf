"""Box-box separation by the separating-axis test on the 15 axes (sign exact; a lower bound of the
distance when apart; minus the penetration along the best axis when overlapping)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.tolerances import SAT_AXIS_MIN_SQ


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
