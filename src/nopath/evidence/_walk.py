"""The certified walk of one straight motion, compiled (:mod:`nopath.evidence.paths`' walk).

A planner checks motions one at a time: the NumPy walk then spends most of a check in
Python calls on arrays of a few rows. :func:`walk_kernel` runs the same walk on one interval
in one Numba call, evaluating the robot model's kernel (:func:`nopath.cspace._kernels._sdf_blocks`)
on each split directly. The rules are those of the module docstring of
:mod:`nopath.evidence.paths`: an interval is accepted when both ends are free and it is shorter
than ``max(STEP_FACTOR · (max(c_p, c_q) − ε) / L, accept_below)``; otherwise it is split into
``clip(ceil(length / max(radius, step_floor)), 2, 64)`` equal pieces. Intervals are taken depth
first (the NumPy walk goes breadth first): a motion that passes evaluates the same
configurations either way.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nopath.cspace._kernels import _sdf_blocks

#: Answers of :func:`walk_kernel`.
VALID, COLLISION, GRAZES, BUDGET = 0, 1, 2, 3

_MAX_PIECES = 64


@njit(cache=True)
def _into(x, row, X, periodic, lower, period, mim_c, mim_mult, mim_off):
    """``X[row]``: the configuration ``x`` (d,) taken into the box, then its mimic joints."""
    d = x.shape[0]
    for k in range(d):
        v = x[k]
        if periodic[k]:
            u = v - lower[k]
            v = lower[k] + (u - period[k] * math.floor(u / period[k]))
        X[row, k] = v
    for m in range(mim_c.shape[0]):
        X[row, d + m] = mim_mult[m] * X[row, mim_c[m]] + mim_off[m]


@njit(cache=True)
def walk_kernel(
    a, b, lipschitz, step_factor, rounding, step_floor, max_checks, accept_below,
    periodic, lower, period, mim_c, mim_mult, mim_off, padding, tables,
):  # fmt: skip
    """Walk the motion ``a -> b`` ((d,) each; its ends are evaluated first).

    ``periodic`` (d,) bool with ``lower`` / ``period`` (d,): configurations are taken into the
    box before they are evaluated. ``mim_c`` / ``mim_mult`` / ``mim_off`` (M,): each mimic
    joint's value is ``mult * q[c] + off`` (the model's joint vector, as
    ``Robot._expand``). ``padding``: subtracted from every model value. ``tables``: the model
    kernel's arguments between ``Q`` and its outputs (:meth:`SignedDistance.walk_tables`).

    Returns ``(answer, smallest value, configurations evaluated, the ends included)``; ``answer`` is
    :data:`VALID`, :data:`COLLISION` (a value ``<= rounding``), :data:`GRAZES` (an interval
    shorter than ``step_floor`` still needed splitting) or :data:`BUDGET` (``max_checks``).
    """
    d = a.shape[0]
    M = mim_c.shape[0]
    X = np.empty((_MAX_PIECES, d + M))
    vals = np.empty(_MAX_PIECES)
    ids = np.empty(_MAX_PIECES, dtype=np.int32)
    pair = np.empty(_MAX_PIECES, dtype=np.int64)
    _into(a, 0, X, periodic, lower, period, mim_c, mim_mult, mim_off)
    _into(b, 1, X, periodic, lower, period, mim_c, mim_mult, mim_off)
    _sdf_blocks(0, 2, X[:2], *tables, vals, ids, pair)
    fa = vals[0] - padding
    fb = vals[1] - padding
    vmin = min(fa, fb)
    if not (fa > rounding) or not (fb > rounding):
        return COLLISION, vmin, 2
    cap = 4 * _MAX_PIECES
    SP = np.empty((cap, d))
    SQ = np.empty((cap, d))
    SF = np.empty((cap, 2))
    SP[0] = a
    SQ[0] = b
    SF[0, 0] = fa
    SF[0, 1] = fb
    top = 1
    nodes = np.empty((_MAX_PIECES + 1, d))
    fn = np.empty(_MAX_PIECES + 1)
    p = np.empty(d)
    q = np.empty(d)
    count = 2
    while top > 0:
        top -= 1
        p[:] = SP[top]
        q[:] = SQ[top]
        fp = SF[top, 0]
        fq = SF[top, 1]
        length = 0.0
        for k in range(d):
            length += (q[k] - p[k]) ** 2
        length = math.sqrt(length)
        radius = math.inf
        if lipschitz > 0:
            radius = step_factor * (max(fp, fq) - rounding) / lipschitz
        radius = max(radius, accept_below)
        if length < radius:
            continue
        if length < step_floor:
            return GRAZES, vmin, count
        pieces = int(min(max(math.ceil(length / max(radius, step_floor)), 2.0), _MAX_PIECES))
        if count + pieces - 1 > max_checks:
            return BUDGET, vmin, count
        nodes[0] = p
        nodes[pieces] = q
        fn[0] = fp
        fn[pieces] = fq
        for j in range(1, pieces):
            t = j / pieces
            for k in range(d):
                nodes[j, k] = p[k] + t * (q[k] - p[k])
            _into(nodes[j], j - 1, X, periodic, lower, period, mim_c, mim_mult, mim_off)
        n = pieces - 1
        _sdf_blocks(0, n, X[:n], *tables, vals, ids, pair)
        count += n
        for j in range(n):
            v = vals[j] - padding
            fn[j + 1] = v
            if v < vmin:
                vmin = v
            if not (v > rounding):
                return COLLISION, vmin, count
        if top + pieces > SP.shape[0]:
            grow = 2 * SP.shape[0] + pieces
            SP2 = np.empty((grow, d))
            SQ2 = np.empty((grow, d))
            SF2 = np.empty((grow, 2))
            SP2[:top] = SP[:top]
            SQ2[:top] = SQ[:top]
            SF2[:top] = SF[:top]
            SP, SQ, SF = SP2, SQ2, SF2
        for j in range(pieces - 1, -1, -1):  # the first piece on top: walked first
            SP[top] = nodes[j]
            SQ[top] = nodes[j + 1]
            SF[top, 0] = fn[j]
            SF[top, 1] = fn[j + 1]
            top += 1
    return VALID, vmin, count
