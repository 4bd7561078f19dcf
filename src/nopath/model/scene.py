"""Named obstacles: nopath's scene file format (YAML or JSON, chosen by the file extension).

A scene is a list of named primitive solids in the world frame (metres, radians)::

    obstacles:
      - name: table_top
        type: box
        center: [0.5, 0.0, 0.4]
        size: [1.0, 0.6, 0.05]        # FULL extents
        rpy: [0, 0, 0]                # optional; or quaternion: [w, x, y, z] (not both)
      - {name: ball, type: sphere, center: [0.3, 0.2, 0.5], radius: 0.1}
      - {name: post, type: cylinder, center: [0, 0, 0.5], radius: 0.05, height: 1.0}  # axis z
      - {name: rail, type: capsule, center: [0, 0, 0.5], radius: 0.05, length: 1.0}  # cyl. part
      - {name: floor, type: halfspace, normal: [0, 0, 1], offset: 0.0}  # solid {x : n.x <= offset}

Validation is strict: every field is checked and every error names the file and the field path,
e.g. ``scene.yaml: obstacles[2].size: must be 3 positive numbers, got [1, -2, 3]``. Names are the
user's handle on the answer ("these obstacles block the goal"), so they must be unique.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nopath._validate import read_mapping_file
from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CYLINDER, HALFSPACE, SPHERE
from nopath.model.transforms import (
    frame_with_z_axis,
    matrix_to_rpy,
    quaternion_to_matrix,
    rpy_to_matrix,
)
from nopath.tolerances import QUATERNION_NORM_TOL

_KIND_BY_TYPE = {
    "box": BOX,
    "sphere": SPHERE,
    "cylinder": CYLINDER,
    "capsule": CAPSULE,
    "halfspace": HALFSPACE,
}
_TYPE_BY_KIND = {v: k for k, v in _KIND_BY_TYPE.items()}

#: Required fields per type (beyond name and type), and the optional orientation fields.
_REQUIRED = {
    "box": ("center", "size"),
    "sphere": ("center", "radius"),
    "cylinder": ("center", "radius", "height"),
    "capsule": ("center", "radius", "length"),
    "halfspace": ("normal", "offset"),
}
_ORIENTED = ("box", "cylinder", "capsule")


@dataclass(frozen=True)
class Obstacle:
    """One named obstacle: a primitive solid placed in the world frame."""

    name: str
    """Unique, non-empty name (reported to the user as a culprit)."""
    kind: int
    """Primitive kind code from :mod:`nopath.geometry`."""
    params: np.ndarray
    """Shape parameters (4,) in the :mod:`nopath.geometry` convention (box: half extents)."""
    R: np.ndarray
    """Rotation (3, 3) of the solid's local frame in the world (halfspace: column 2 = normal)."""
    t: np.ndarray
    """Origin (3,) of the solid's local frame in the world (centre; halfspace: a plane point)."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"obstacle name must be a non-empty string, got {self.name!r}")
        if self.kind not in _TYPE_BY_KIND:
            raise InputError(f"obstacle {self.name}: unknown kind {self.kind}")
        params = np.array(self.params, dtype=np.float64)
        R = np.array(self.R, dtype=np.float64)
        t = np.array(self.t, dtype=np.float64)
        if params.shape != (4,) or not np.all(np.isfinite(params)):
            raise InputError(f"obstacle {self.name}: params must be 4 finite numbers")
        if R.shape != (3, 3) or np.max(np.abs(R.T @ R - np.eye(3))) > 1e-6:
            raise InputError(f"obstacle {self.name}: R must be a (3, 3) rotation")
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"obstacle {self.name}: t must be 3 finite numbers")
        for a in (params, R, t):
            a.setflags(write=False)
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "t", t)

    @property
    def type(self) -> str:
        """Readable type: box, sphere, cylinder, capsule or halfspace."""
        return _TYPE_BY_KIND[self.kind]

    @property
    def thickness(self) -> float:
        """Smallest full extent (box) or diameter (sphere, capsule, cylinder); inf for a halfspace.

        The thinnest obstacle sets how fine the lattice must be (``rho_min``, reported as
        the heuristic lambda_max beside every certificate).
        """
        p = self.params
        if self.kind == BOX:
            return float(2.0 * min(p[0], p[1], p[2]))
        if self.kind in (SPHERE, CAPSULE):
            return float(2.0 * p[0])
        if self.kind == CYLINDER:
            return float(2.0 * min(p[0], p[1]))
        return math.inf

    def to_dict(self) -> dict:
        """This obstacle as a scene-file entry (inverse of the reader, up to rounding)."""
        d: dict = {"name": self.name, "type": self.type}
        if self.kind == HALFSPACE:
            n = self.R[:, 2]
            d["normal"] = [float(v) for v in n]
            d["offset"] = float(n @ self.t)
            return d
        d["center"] = [float(v) for v in self.t]
        p = self.params
        if self.kind == BOX:
            d["size"] = [float(2.0 * v) for v in p[:3]]
        elif self.kind == SPHERE:
            d["radius"] = float(p[0])
        elif self.kind == CYLINDER:
            d["radius"] = float(p[0])
            d["height"] = float(2.0 * p[1])
        elif self.kind == CAPSULE:
            d["radius"] = float(p[0])
            d["length"] = float(2.0 * p[1])
        if self.kind != SPHERE:
            d["rpy"] = [float(v) + 0.0 for v in matrix_to_rpy(self.R)]
        return d


@dataclass(frozen=True)
class Scene:
    """An ordered collection of named obstacles; obstacle ids are indices into :attr:`obstacles`."""

    obstacles: tuple[Obstacle, ...]
    """The obstacles, in file order."""
    source: str = "<scene>"
    """Where the scene came from (file path or ``"<dict>"``), for messages."""

    def __post_init__(self) -> None:
        obs = tuple(self.obstacles)
        for o in obs:
            if not isinstance(o, Obstacle):
                raise InputError(f"{self.source}: obstacles must be Obstacle values, got {o!r}")
        names = [o.name for o in obs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"{self.source}: duplicate obstacle names: {', '.join(dup)}")
        object.__setattr__(self, "obstacles", obs)

    @property
    def names(self) -> tuple[str, ...]:
        """Obstacle names in id order."""
        return tuple(o.name for o in self.obstacles)

    @property
    def rho_min(self) -> float:
        """Thinnest obstacle width: min of :attr:`Obstacle.thickness` (inf if none is finite)."""
        return min((o.thickness for o in self.obstacles), default=math.inf)

    def __len__(self) -> int:
        return len(self.obstacles)

    @classmethod
    def from_file(cls, path: str | Path) -> Scene:
        """Read a scene from a ``.yaml``/``.yml`` or ``.json`` file (see the module docstring)."""
        data = read_mapping_file(path, "scene")
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, d, source: str = "<dict>") -> Scene:
        """Build a scene from the parsed file content ``{"obstacles": [...]}``."""
        if not isinstance(d, dict):
            raise InputError(f"{source}: top level must be a mapping with 'obstacles'")
        extra = sorted(set(d) - {"obstacles"})
        if extra:
            raise InputError(f"{source}: unknown top-level field(s): {', '.join(map(str, extra))}")
        if "obstacles" not in d:
            raise InputError(f"{source}: obstacles: missing")
        items = d["obstacles"]
        if items is None:
            items = []
        if not isinstance(items, list):
            raise InputError(f"{source}: obstacles: must be a list")
        obstacles = []
        seen: dict[str, int] = {}
        for i, item in enumerate(items):
            o = _obstacle(source, f"obstacles[{i}]", item)
            if o.name in seen:
                raise InputError(
                    f"{source}: obstacles[{i}].name: duplicate name {o.name!r} "
                    f"(also obstacles[{seen[o.name]}])"
                )
            seen[o.name] = i
            obstacles.append(o)
        return cls(tuple(obstacles), source=source)

    def to_dict(self) -> dict:
        """The scene as ``{"obstacles": [...]}``; ``Scene.from_dict(s.to_dict())`` reproduces it."""
        return {"obstacles": [o.to_dict() for o in self.obstacles]}


# ---------------------------------------------------------------------- validation helpers


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _fmt(v) -> str:
    return json.dumps(v) if isinstance(v, list | dict | str | int | float | bool) else repr(v)


def _vector(source: str, where: str, v, n: int, what: str = "numbers", positive=False):
    ok = isinstance(v, list | tuple) and len(v) == n and all(_is_number(x) for x in v)
    if ok:
        arr = np.array(v, dtype=np.float64)
        ok = bool(np.all(np.isfinite(arr))) and (not positive or bool(np.all(arr > 0)))
    if not ok:
        kind = f"positive {what}" if positive else f"finite {what}"
        raise InputError(f"{source}: {where}: must be {n} {kind}, got {_fmt(v)}")
    return arr


def _scalar(source: str, where: str, v, positive=True) -> float:
    ok = _is_number(v) and math.isfinite(float(v)) and (not positive or float(v) > 0)
    if not ok:
        kind = "a positive number" if positive else "a finite number"
        raise InputError(f"{source}: {where}: must be {kind}, got {_fmt(v)}")
    return float(v)


def solid_from_mapping(source: str, where: str, item) -> Obstacle:
    """One solid from its mapping (the fields of a scene's obstacle entry), checked; errors
    name ``source`` and the entry ``where`` (e.g. ``attached[0]``)."""
    return _obstacle(source, where, item)


def _obstacle(source: str, where: str, item) -> Obstacle:
    if not isinstance(item, dict):
        raise InputError(f"{source}: {where}: must be a mapping, got {_fmt(item)}")
    name = item.get("name")
    if "name" not in item:
        raise InputError(f"{source}: {where}.name: missing")
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{source}: {where}.name: must be a non-empty string, got {_fmt(name)}")
    if "type" not in item:
        raise InputError(f"{source}: {where}.type: missing")
    typ = item["type"]
    if typ not in _KIND_BY_TYPE:
        valid = ", ".join(_KIND_BY_TYPE)
        raise InputError(f"{source}: {where}.type: unknown type {_fmt(typ)} (valid: {valid})")
    allowed = {"name", "type", *_REQUIRED[typ]}
    if typ in _ORIENTED:
        allowed |= {"rpy", "quaternion"}
    for key in item:
        if key not in allowed:
            raise InputError(f"{source}: {where}.{key}: unknown field for type {typ}")
    for key in _REQUIRED[typ]:
        if key not in item:
            raise InputError(f"{source}: {where}.{key}: missing (required for type {typ})")

    def at(key: str) -> str:
        return f"{where}.{key}"

    params = np.zeros(4)
    R = np.eye(3)
    if typ == "halfspace":
        n = _vector(source, at("normal"), item["normal"], 3)
        nrm = float(np.linalg.norm(n))
        if nrm < 1e-12:
            raise InputError(
                f"{source}: {at('normal')}: must be nonzero, got {_fmt(item['normal'])}"
            )
        offset = _scalar(source, at("offset"), item["offset"], positive=False)
        n_hat = n / nrm
        R = frame_with_z_axis(n_hat)
        return Obstacle(name, HALFSPACE, params, R, n_hat * (offset / nrm))

    center = _vector(source, at("center"), item["center"], 3)
    if typ == "box":
        params[:3] = 0.5 * _vector(source, at("size"), item["size"], 3, positive=True)
    elif typ == "sphere":
        params[0] = _scalar(source, at("radius"), item["radius"])
    elif typ == "cylinder":
        params[0] = _scalar(source, at("radius"), item["radius"])
        params[1] = 0.5 * _scalar(source, at("height"), item["height"])
    elif typ == "capsule":
        params[0] = _scalar(source, at("radius"), item["radius"])
        params[1] = 0.5 * _scalar(source, at("length"), item["length"])
    if "rpy" in item and "quaternion" in item:
        raise InputError(f"{source}: {where}: give rpy or quaternion, not both")
    if "rpy" in item:
        R = rpy_to_matrix(_vector(source, at("rpy"), item["rpy"], 3))
    elif "quaternion" in item:
        q = _vector(source, at("quaternion"), item["quaternion"], 4)
        nq = float(np.linalg.norm(q))
        if abs(nq - 1.0) > QUATERNION_NORM_TOL:
            raise InputError(
                f"{source}: {at('quaternion')}: must be a unit quaternion [w, x, y, z], "
                f"got norm {nq:.6g}"
            )
        R = quaternion_to_matrix(q)
    return Obstacle(name, _KIND_BY_TYPE[typ], params, R, center)
