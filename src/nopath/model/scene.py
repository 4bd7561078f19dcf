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

from nopath._validate import finite_number, read_mapping_file
from nopath.errors import InputError
from nopath.model.kinds import SCENE_TYPES
from nopath.model.kinds import spec as kind_spec
from nopath.model.transforms import quaternion_to_matrix, rpy_to_matrix
from nopath.tolerances import QUATERNION_NORM_TOL

#: Obstacle kinds by code (the registry's kinds that have a scene entry).
_SCENE_KINDS = {s.code: s for s in SCENE_TYPES.values()}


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
        if self.kind not in _SCENE_KINDS:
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
        return _SCENE_KINDS[self.kind].name

    @property
    def thickness(self) -> float:
        """Smallest full extent (box) or diameter (sphere, capsule, cylinder); inf for a halfspace.

        The thinnest obstacle sets how fine the lattice must be (``rho_min``, reported as
        the heuristic lambda_max beside every certificate).
        """
        return kind_spec(self.kind).thickness(self.params)

    def to_dict(self) -> dict:
        """This obstacle as a scene-file entry (inverse of the reader, up to rounding)."""
        d: dict = {"name": self.name, "type": self.type}
        d.update(kind_spec(self.kind).write_scene(self.params, self.R, self.t))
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
    ok = isinstance(v, list | tuple) and len(v) == n and all(finite_number(x) for x in v)
    if ok:
        arr = np.array(v, dtype=np.float64)
        ok = bool(np.all(np.isfinite(arr))) and (not positive or bool(np.all(arr > 0)))
    if not ok:
        kind = f"positive {what}" if positive else f"finite {what}"
        raise InputError(f"{source}: {where}: must be {n} {kind}, got {_fmt(v)}")
    return arr


def _scalar(source: str, where: str, v, positive=True) -> float:
    ok = _is_number(v) and finite_number(v) and (not positive or float(v) > 0)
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
    if not isinstance(typ, str) or typ not in SCENE_TYPES:
        valid = ", ".join(SCENE_TYPES)
        raise InputError(f"{source}: {where}.type: unknown type {_fmt(typ)} (valid: {valid})")
    spec = SCENE_TYPES[typ]
    allowed = {"name", "type", *spec.fields}
    if spec.oriented:
        allowed |= {"rpy", "quaternion"}
    for key in item:
        if key not in allowed:
            raise InputError(f"{source}: {where}.{key}: unknown field for type {typ}")
    for key in spec.fields:
        if key not in item:
            raise InputError(f"{source}: {where}.{key}: missing (required for type {typ})")
    params, R, t = spec.read_scene(_Fields(source, where, item))
    return Obstacle(name, spec.code, params, R, t)


class _Fields:
    """The checked reader of one scene entry (``source``: the file, ``where``: the entry) that
    a kind's :attr:`~nopath.model.kinds.spec.KindSpec.read_scene` reads its fields with."""

    def __init__(self, source: str, where: str, item: dict) -> None:
        self.source = source
        self.where = where
        self.item = item

    def at(self, key: str) -> str:
        return f"{self.where}.{key}"

    def vector(self, key: str, n: int, positive: bool = False) -> np.ndarray:
        """Field ``key`` as n finite (or positive) numbers, (n,) float64."""
        return _vector(self.source, self.at(key), self.item[key], n, positive=positive)

    def scalar(self, key: str, positive: bool = True) -> float:
        """Field ``key`` as a positive (or finite) number."""
        return _scalar(self.source, self.at(key), self.item[key], positive=positive)

    def fmt(self, key: str) -> str:
        """Field ``key`` as the user wrote it, for messages."""
        return _fmt(self.item[key])

    def error(self, key: str, msg: str) -> InputError:
        """An error about field ``key``."""
        return InputError(f"{self.source}: {self.at(key)}: {msg}")

    def orientation(self) -> np.ndarray:
        """Rotation (3, 3) from the optional ``rpy`` or ``quaternion`` (identity without)."""
        source, where, item, at = self.source, self.where, self.item, self.at
        if "rpy" in item and "quaternion" in item:
            raise InputError(f"{source}: {where}: give rpy or quaternion, not both")
        if "rpy" in item:
            return rpy_to_matrix(_vector(source, at("rpy"), item["rpy"], 3))
        if "quaternion" in item:
            q = _vector(source, at("quaternion"), item["quaternion"], 4)
            nq = float(np.linalg.norm(q))
            if abs(nq - 1.0) > QUATERNION_NORM_TOL:
                raise InputError(
                    f"{source}: {at('quaternion')}: must be a unit quaternion [w, x, y, z], "
                    f"got norm {nq:.6g}"
                )
            return quaternion_to_matrix(q)
        return np.eye(3)
