"""The halfspace: ``params [0, 0, 0, 0]``, the solid ``{local z <= 0}`` (outward normal local
+z); a scene gives it as ``{x : normal . x <= offset}``. An obstacle only."""

from __future__ import annotations

import numpy as np

from nopath.geometry.kinds import HALFSPACE
from nopath.model.kinds.spec import KindSpec


def _read_scene(f):
    from nopath.model.transforms import frame_with_z_axis

    n = f.vector("normal", 3)
    nrm = float(np.linalg.norm(n))
    if nrm < 1e-12:
        raise f.error("normal", f"must be nonzero, got {f.fmt('normal')}")
    offset = f.scalar("offset", positive=False)
    n_hat = n / nrm
    return np.zeros(4), frame_with_z_axis(n_hat), n_hat * (offset / nrm)


def _write_scene(p, R, t) -> dict:
    n = R[:, 2]
    return {"normal": [float(v) for v in n], "offset": float(n @ t)}


SPEC = KindSpec(
    name="halfspace",
    code=HALFSPACE,
    label="half-space",
    fields=("normal", "offset"),
    on_robot=False,
    plane=True,
    read_scene=_read_scene,
    write_scene=_write_scene,
)
