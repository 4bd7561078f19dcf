"""The cylinder: ``params [r, half_height, 0, 0]``, axis local z."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import CYLINDER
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
    return lathe_faces(np.array([[0.0, -h], [r, -h], [r, h], [0.0, h]]), n_around)


SPEC = KindSpec(
    name="cylinder",
    code=CYLINDER,
    fields=("center", "radius", "height"),
    oriented=True,
    read_scene=lambda f: read_round(f, "height"),
    write_scene=lambda p, R, t: write_round(p, R, t, "height"),
    read_urdf=read_round_urdf,
    thickness=lambda p: float(2.0 * min(p[0], p[1])),
    half_extents=lambda p: np.array([p[0], p[0], p[1]]),
    extreme_points=axis_ends,
    faces=_faces,
)
