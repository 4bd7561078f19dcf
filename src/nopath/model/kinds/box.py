"""The box: ``params [hx, hy, hz, 0]``, HALF extents about the origin (files give FULL sizes)."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import BOX
from nopath.model.kinds.spec import KindSpec, box_faces, placed_entry


def _read_scene(f):
    t = f.vector("center", 3)
    params = np.zeros(4)
    params[:3] = 0.5 * f.vector("size", 3, positive=True)
    return params, f.orientation(), t


def _write_scene(p, R, t) -> dict:
    return placed_entry(R, t, {"size": [float(2.0 * v) for v in p[:3]]}, oriented=True)


def _read_urdf(f) -> np.ndarray:
    size = f.floats("size", 3)
    if np.any(size < 0):
        raise f.error("size", f"must be >= 0, got {f.raw('size')!r}")
    params = np.zeros(4)
    params[:3] = 0.5 * size
    return params


def _extreme_points(p, vertices, R, t):
    corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T * p[:3]
    return t + corners @ R.T, 0.0


SPEC = KindSpec(
    name="box",
    code=BOX,
    fields=("center", "size"),
    oriented=True,
    read_scene=_read_scene,
    write_scene=_write_scene,
    read_urdf=_read_urdf,
    thickness=lambda p: float(2.0 * min(p[0], p[1], p[2])),
    half_extents=lambda p: p[:3].copy(),
    extreme_points=_extreme_points,
    faces=lambda p, n_around: box_faces(p[:3]),
)
