"""The capsule: ``params [r, half_length, 0, 0]``, the points within ``r`` of the segment
along local z from ``-half_length`` to ``+half_length`` (``length`` is the cylindrical part)."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import CAPSULE
from nopath.model.kinds.spec import (
    KindSpec,
    axis_ends,
    lathe_faces,
    read_round,
    read_round_urdf,
    write_round,
)


def _faces(p, n_around):
    r, h = p[0], p[1]
    th = np.linspace(np.pi, np.pi / 2, 5)
    lower = np.stack([r * np.sin(th), -h + r * np.cos(th)], axis=1)
    upper = np.stack([r * np.sin(th[::-1]), h - r * np.cos(th[::-1])], axis=1)
    return lathe_faces(np.concatenate([lower, upper]), n_around)


SPEC = KindSpec(
    name="capsule",
    code=CAPSULE,
    fields=("center", "radius", "length"),
    oriented=True,
    read_scene=lambda f: read_round(f, "length"),
    write_scene=lambda p, R, t: write_round(p, R, t, "length"),
    read_urdf=read_round_urdf,
    thickness=lambda p: float(2.0 * p[0]),
    half_extents=lambda p: np.array([p[0], p[0], p[0] + p[1]]),
    extreme_points=axis_ends,
    faces=_faces,
)
