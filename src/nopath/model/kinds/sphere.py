"""The sphere: ``params [r, 0, 0, 0]``, centre at the origin."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import SPHERE
from nopath.model.kinds.spec import KindSpec, lathe_faces, placed_entry


def _read_scene(f):
    t = f.vector("center", 3)
    params = np.zeros(4)
    params[0] = f.scalar("radius")
    return params, np.eye(3), t


def _write_scene(p, R, t) -> dict:
    return placed_entry(R, t, {"radius": float(p[0])}, oriented=False)


def _read_urdf(f) -> np.ndarray:
    params = np.zeros(4)
    params[0] = f.size("radius")
    return params


def _faces(p, n_around):
    th = np.linspace(np.pi, 0.0, 9)
    return lathe_faces(np.stack([p[0] * np.sin(th), p[0] * np.cos(th)], axis=1), n_around)


def _extreme_points(p, vertices, R, t):
    return t[None, :].copy(), float(p[0])


SPEC = KindSpec(
    name="sphere",
    code=SPHERE,
    fields=("center", "radius"),
    read_scene=_read_scene,
    write_scene=_write_scene,
    read_urdf=_read_urdf,
    thickness=lambda p: float(2.0 * p[0]),
    half_extents=lambda p: np.full(3, p[0]),
    extreme_points=_extreme_points,
    faces=_faces,
)
