"""The cylinder: ``params [r, half_height, 0, 0]``, axis local z."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import CYLINDER
from nopath.model.kinds.spec import KindSpec, axis_ends, lathe_faces, placed_entry


def _read_scene(f):
    t = f.vector("center", 3)
    params = np.zeros(4)
    params[0] = f.scalar("radius")
    params[1] = 0.5 * f.scalar("height")
    return params, f.orientation(), t


def _write_scene(p, R, t) -> dict:
    fields = {"radius": float(p[0]), "height": float(2.0 * p[1])}
    return placed_entry(R, t, fields, oriented=True)


def _read_urdf(f) -> np.ndarray:
    params = np.zeros(4)
    params[0] = f.size("radius")
    params[1] = 0.5 * f.size("length")
    return params


def _faces(p, n_around):
    r, h = p[0], p[1]
    return lathe_faces(np.array([[0.0, -h], [r, -h], [r, h], [0.0, h]]), n_around)


SPEC = KindSpec(
    name="cylinder",
    code=CYLINDER,
    fields=("center", "radius", "height"),
    oriented=True,
    read_scene=_read_scene,
    write_scene=_write_scene,
    read_urdf=_read_urdf,
    thickness=lambda p: float(2.0 * min(p[0], p[1])),
    half_extents=lambda p: np.array([p[0], p[0], p[1]]),
    extreme_points=axis_ends,
    faces=_faces,
)
