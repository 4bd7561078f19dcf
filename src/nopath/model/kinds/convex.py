"""The convex hull of a mesh link: ``params [first, count, radius, 0]`` over a vertex table
(:mod:`nopath.model.meshes` makes it from a URDF ``<mesh>``). A robot solid only."""

from __future__ import annotations

import itertools

import numpy as np

from nopath.geometry.kinds import CONVEX
from nopath.model.kinds.spec import KindSpec


def _extreme_points(p, vertices, R, t):
    """The corners of the vertices' bounding box in the hull's frame (it holds the hull)."""
    if vertices is None:
        return None
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    return t + corners @ R.T, 0.0


SPEC = KindSpec(name="convex", code=CONVEX, hull=True, extreme_points=_extreme_points)
