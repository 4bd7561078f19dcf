"""Primitive kinds and their parameters (see :mod:`nopath.geometry` for the conventions)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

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
