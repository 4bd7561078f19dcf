"""MoveIt planning scenes as nopath scenes: :func:`read_moveit_scene`.

Two formats are read:

* **PlanningScene YAML** (``moveit_msgs/PlanningScene`` as MotionBenchMaker writes it, or as
  ``ros2 topic echo /monitored_planning_scene`` prints it): ``world.collision_objects``, each
  with an ``id``, an optional object ``pose``, ``primitives`` (``type`` ``box`` / ``sphere`` /
  ``cylinder``, or MoveIt's numbers 1 / 2 / 3; ``dimensions`` as MoveIt's ``SolidPrimitive``:
  box ``[x, y, z]`` full sizes, sphere ``[radius]``, cylinder ``[height, radius]``) and
  ``primitive_poses`` (``position`` and ``orientation`` as lists ``[x, y, z]`` / ``[x, y, z, w]``
  or as mappings ``{x: , y: , z: , w: }``). A top-level ``collision_objects`` list (a
  ``PlanningSceneWorld``) is read the same way.
* **The ``.scene`` text format** that RViz's Motion Planning panel saves: a name line, then per
  object ``* id``, the object pose (two lines, newer files only), the shape count, and per
  shape its type and sizes (``box x y z``, ``sphere r``, ``cylinder r l``), its pose (two lines:
  ``x y z`` and ``qx qy qz qw``) and a colour line; newer files then list subframes. A ``.``
  ends the file.

Every object's pose is its object pose times its primitive pose, then the ``offset`` (the
problem's ``base_offset``: the scene is moved by it into the robot's base frame). An object
with one primitive keeps its id as the obstacle name; one with several gives ``id#0``,
``id#1``, ... . Objects whose ``header.frame_id`` is not one of ``frames`` are refused (nopath
does not move objects with a robot state); fields nopath does not use (colours, types,
subframes, operations other than add) are ignored, each with a note. Cones, planes, meshes and
octomaps are refused by name: nopath's obstacles are boxes, spheres, cylinders, capsules and
half-spaces, and a stand-in that is bigger or smaller would change answers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nopath._validate import finite_number
from nopath.errors import InputError
from nopath.geometry.kinds import BOX, CYLINDER, SPHERE
from nopath.model.scene import Obstacle, Scene
from nopath.model.transforms import quaternion_to_matrix

#: Frames taken to be the robot's base frame (besides the robot's root link, passed by callers).
BASE_FRAMES = ("", "world", "base_link", "base", "map", "odom")

#: MoveIt's SolidPrimitive type numbers.
_TYPE_CODES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}

#: Fields of a CollisionObject nopath reads, and those it knowingly ignores.
_READ = {"id", "header", "pose", "primitives", "primitive_poses", "operation"}
_IGNORED = {"type", "subframe_names", "subframe_poses", "object_colors", "pose_type"}
_REFUSED = {"meshes": "mesh_poses", "planes": "plane_poses"}


@dataclass(frozen=True)
class MoveItScene:
    """What :func:`read_moveit_scene` read."""

    scene: Scene
    """The obstacles, in the robot's base frame."""
    ignored: tuple[str, ...]
    """One line per field or value read but not used (for a note)."""
    name: str = ""
    """The scene's own name (``name`` of the YAML, first line of a ``.scene`` file)."""


def _pose(source: str, where: str, d) -> np.ndarray:
    """A pose (4, 4) from a MoveIt pose mapping (``position``, ``orientation`` x y z w)."""
    T = np.eye(4)
    if d is None:
        return T
    if not isinstance(d, dict):
        raise InputError(f"{source}: {where}: must be a mapping with position and orientation")
    T[:3, 3] = _numbers(source, f"{where}.position", d.get("position", [0, 0, 0]), "xyz")
    xyzw = _numbers(source, f"{where}.orientation", d.get("orientation", [0, 0, 0, 1]), "xyzw")
    T[:3, :3] = _rotation(source, f"{where}.orientation", xyzw)
    return T


def _rotation(source: str, where: str, xyzw: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(xyzw))
    if not n > 1e-9:
        raise InputError(f"{source}: {where}: the quaternion [x, y, z, w] is zero")
    if abs(n - 1.0) > 1e-3:
        raise InputError(f"{source}: {where}: not a unit quaternion [x, y, z, w] (norm {n:.6g})")
    x, y, z, w = xyzw / n
    return quaternion_to_matrix(np.array([w, x, y, z]))


def _numbers(source: str, where: str, v, keys: str) -> np.ndarray:
    """``len(keys)`` finite numbers, from a list or a mapping with those keys."""
    if isinstance(v, dict):
        missing = [k for k in keys if k not in v]
        if missing:
            raise InputError(f"{source}: {where}: missing {', '.join(missing)}")
        v = [v[k] for k in keys]
    if not isinstance(v, list | tuple) or len(v) != len(keys):
        raise InputError(f"{source}: {where}: must be {len(keys)} numbers ({', '.join(keys)})")
    out = []
    for x in v:
        if not finite_number(x):
            raise InputError(f"{source}: {where}: must be finite numbers, got {x!r}")
        out.append(float(x))
    return np.array(out)


def _solid(source: str, where: str, prim) -> tuple[int, np.ndarray]:
    """(kind, params) of one SolidPrimitive."""
    if not isinstance(prim, dict):
        raise InputError(f"{source}: {where}: must be a mapping with type and dimensions")
    typ = prim.get("type")
    if isinstance(typ, int) and not isinstance(typ, bool):
        typ = _TYPE_CODES.get(typ, typ)
    if isinstance(typ, str):
        typ = typ.strip().lower()
    dims = prim.get("dimensions")
    if typ == "cone":
        raise InputError(
            f"{source}: {where}.type: cones are not supported (nopath's obstacles are boxes, "
            "spheres, cylinders, capsules and half-spaces); model it with one of those"
        )
    n = {"box": 3, "sphere": 1, "cylinder": 2}.get(typ)  # type: ignore[arg-type]
    if n is None:
        raise InputError(
            f"{source}: {where}.type: unknown primitive {prim.get('type')!r} "
            "(box, sphere, cylinder; or MoveIt's 1, 2, 3)"
        )
    vals = _numbers(source, f"{where}.dimensions", dims, "xyz"[:n] if typ == "box" else "ab"[:n])
    if np.any(vals <= 0):
        raise InputError(f"{source}: {where}.dimensions: must be > 0, got {vals.tolist()}")
    p = np.zeros(4)
    if typ == "box":
        p[:3] = vals / 2
        return BOX, p
    if typ == "sphere":
        p[0] = vals[0]
        return SPHERE, p
    p[0], p[1] = vals[1], vals[0] / 2  # MoveIt: [height, radius]
    return CYLINDER, p


def _objects(source: str, objs, frames, offset: np.ndarray, ignored: list[str]):
    if objs is None:
        return []
    if not isinstance(objs, list):
        raise InputError(f"{source}: collision_objects: must be a list")
    out: list[Obstacle] = []
    for i, ob in enumerate(objs):
        where = f"collision_objects[{i}]"
        if not isinstance(ob, dict):
            raise InputError(f"{source}: {where}: must be a mapping")
        oid = ob.get("id")
        if not isinstance(oid, str) or not oid.strip():
            raise InputError(f"{source}: {where}.id: must be a non-empty string, got {oid!r}")
        oid = oid.strip()
        where = f"collision_objects[{i}] ({oid})"
        for key, poses in _REFUSED.items():
            if ob.get(key):
                raise InputError(
                    f"{source}: {where}.{key}: {key} are not supported as obstacles yet "
                    "(nopath's obstacles are primitives); replace them by boxes, spheres or "
                    f"cylinders that contain them ({poses} too)"
                )
        op = ob.get("operation", 0)
        if op not in (0, "0", "ADD", "add", b"\x00", None):
            ignored.append(f"{oid}: operation {op!r} (read as an add)")
        header = ob.get("header") or {}
        frame = str(header.get("frame_id", "") if isinstance(header, dict) else "").lstrip("/")
        if frame not in frames:
            raise InputError(
                f"{source}: {where}.header.frame_id: {frame!r} is not the robot's base frame "
                f"({', '.join(repr(f) for f in sorted(frames) if f)}); give objects in it"
            )
        for key in sorted(set(ob) - _READ):
            if key not in _REFUSED:
                ignored.append(f"{oid}: field {key!r}" + ("" if key in _IGNORED else " (unknown)"))
        prims = ob.get("primitives") or []
        poses = ob.get("primitive_poses") or []
        if not isinstance(prims, list) or not isinstance(poses, list):
            raise InputError(f"{source}: {where}: primitives and primitive_poses must be lists")
        if len(prims) != len(poses):
            raise InputError(
                f"{source}: {where}: {len(prims)} primitives but {len(poses)} primitive_poses"
            )
        if not prims:
            ignored.append(f"{oid}: no primitives (nothing to check against)")
        T_obj = offset @ _pose(source, f"{where}.pose", ob.get("pose"))
        for k, (prim, pose) in enumerate(zip(prims, poses, strict=True)):
            kind, params = _solid(source, f"{where}.primitives[{k}]", prim)
            T = T_obj @ _pose(source, f"{where}.primitive_poses[{k}]", pose)
            name = oid if len(prims) == 1 else f"{oid}#{k}"
            out.append(Obstacle(name, kind, params, T[:3, :3], T[:3, 3]))
    return out


def moveit_scene_from_dict(d, source: str = "<dict>", *, offset=None, frames=None) -> MoveItScene:
    """A PlanningScene (or PlanningSceneWorld) mapping as a nopath scene (module docstring).

    Args:
        d: the parsed YAML.
        source: for messages.
        offset: (4, 4) pose applied to every object (the problem's ``base_offset``), or None.
        frames: accepted ``header.frame_id`` values besides :data:`BASE_FRAMES`.
    """
    if not isinstance(d, dict):
        raise InputError(f"{source}: a planning scene must be a mapping (world.collision_objects)")
    ok = set(BASE_FRAMES) | {str(f).lstrip("/") for f in (frames or ())}
    T = np.eye(4) if offset is None else np.asarray(offset, dtype=np.float64)
    ignored: list[str] = []
    if "world" in d:
        world = d["world"]
        if not isinstance(world, dict):
            raise InputError(f"{source}: world: must be a mapping with collision_objects")
        if (world.get("octomap") or {}).get("octomap", {}).get("data"):
            raise InputError(f"{source}: world.octomap: octomaps are not supported")
        objs = world.get("collision_objects")
        used = {"world"}
    elif "collision_objects" in d:
        objs, used = d["collision_objects"], {"collision_objects"}
    else:
        raise InputError(f"{source}: no world.collision_objects (a MoveIt PlanningScene)")
    for key in sorted(set(d) - used - {"name", "is_diff"}):
        ignored.append(f"top-level field {key!r}")
    obstacles = _objects(source, objs, ok, T, ignored)
    names = [o.name for o in obstacles]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{source}: duplicate collision object id(s): {', '.join(dup)}")
    return MoveItScene(
        Scene(tuple(obstacles), source=source), tuple(ignored), str(d.get("name") or "")
    )


def _scene_text(path: Path, text: str, offset: np.ndarray) -> MoveItScene:
    """The ``.scene`` text format (module docstring)."""
    src = str(path)
    lines = text.splitlines()
    name = lines[0].strip() if lines else ""
    tokens: list[tuple[str, int]] = []  # (token, line number)
    ids: dict[int, str] = {}
    for n, line in enumerate(lines[1:], start=2):
        s = line.strip()
        if s.startswith("*"):
            ids[len(tokens)] = s[1:].strip()
            tokens.append(("*", n))
            continue
        tokens += [(t, n) for t in s.split()]
    # new format: the line after "* id" holds the object pose (has spaces)
    filled = [ln.strip() for ln in lines[1:] if ln.strip()]
    star = next((k for k, ln in enumerate(filled) if ln.startswith("*")), None)
    new = star is not None and star + 1 < len(filled) and " " in filled[star + 1]
    pos = 0
    obstacles: list[Obstacle] = []
    ignored: list[str] = []

    def take(what: str) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(tokens):
            raise InputError(f"{src}: ends early: expected {what}")
        tok = tokens[pos]
        pos += 1
        return tok

    def num(what: str) -> float:
        tok, line = take(what)
        try:
            v = float(tok)
        except ValueError:
            raise InputError(f"{src}: line {line}: expected {what}, got {tok!r}") from None
        if not math.isfinite(v):
            raise InputError(f"{src}: line {line}: {what} must be finite, got {tok!r}")
        return v

    def pose(what: str) -> np.ndarray:
        T = np.eye(4)
        T[:3, 3] = [num(f"{what} position") for _ in range(3)]
        q = np.array([num(f"{what} quaternion") for _ in range(4)])
        T[:3, :3] = _rotation(src, f"{what} (line {tokens[pos - 1][1]})", q)
        return T

    while True:
        tok, line = take("'*' (an object) or '.' (the end)")
        if tok == ".":
            break
        if tok != "*":
            raise InputError(f"{src}: line {line}: expected '*' or '.', got {tok!r}")
        oid = ids.get(pos - 1, "")
        if not oid:
            raise InputError(f"{src}: line {line}: an object needs a name after '*'")
        T_obj = offset @ (pose(f"object {oid}") if new else np.eye(4))
        count_tok, cl = take(f"the shape count of {oid}")
        if not count_tok.isdigit():
            raise InputError(
                f"{src}: line {cl}: expected the shape count of {oid}, got {count_tok!r}"
            )
        count = int(count_tok)
        for k in range(count):
            typ, tl = take(f"shape {k} of {oid}")
            typ = typ.lower()
            if typ == "box":
                dims = [num(f"{oid} box size") for _ in range(3)]
                prim = {"type": "box", "dimensions": dims}
            elif typ == "sphere":
                prim = {"type": "sphere", "dimensions": [num(f"{oid} sphere radius")]}
            elif typ == "cylinder":
                r, length = num(f"{oid} cylinder radius"), num(f"{oid} cylinder length")
                prim = {"type": "cylinder", "dimensions": [length, r]}
            else:
                what = {"cone": "cones", "mesh": "meshes", "plane": "planes"}.get(typ)
                if what:
                    raise InputError(
                        f"{src}: line {tl}: {oid}: {what} are not supported as obstacles yet "
                        "(nopath's obstacles are primitives); use boxes, spheres or cylinders "
                        "that contain them"
                    )
                raise InputError(f"{src}: line {tl}: {oid}: unknown shape {typ!r}")
            kind, params = _solid(src, f"line {tl} ({oid})", prim)
            T = T_obj @ pose(f"{oid} shape {k}")
            for _ in range(4):
                num(f"{oid} colour")
            nm = oid if count == 1 else f"{oid}#{k}"
            obstacles.append(Obstacle(nm, kind, params, T[:3, :3], T[:3, 3]))
        if new:
            sub_tok, sl = take(f"the subframe count of {oid}")
            if not sub_tok.isdigit():
                raise InputError(f"{src}: line {sl}: expected the subframe count of {oid}")
            for _ in range(int(sub_tok)):
                take(f"a subframe name of {oid}")
                pose(f"{oid} subframe")
            if int(sub_tok):
                ignored.append(f"{oid}: {sub_tok} subframe(s)")
    names = [o.name for o in obstacles]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{src}: duplicate object name(s): {', '.join(dup)}")
    return MoveItScene(Scene(tuple(obstacles), source=src), tuple(ignored), name)


def offset_pose(d, source: str = "<offset>") -> np.ndarray:
    """A MotionBenchMaker ``base_offset`` (``position``, ``orientation`` x y z w) as (4, 4)."""
    return _pose(source, "base_offset", d)


def read_moveit_scene(path, *, offset=None, frames=None) -> MoveItScene:
    """Read a MoveIt planning scene file: ``.scene`` text, else PlanningScene YAML.

    Args:
        path: the file.
        offset: (4, 4) pose applied to every object (a problem's ``base_offset``), or None.
        frames: ``header.frame_id`` values that name the robot's base frame, besides
            :data:`BASE_FRAMES` (the robot's root link, say).

    Raises:
        InputError: a missing or malformed file, naming the object and the field.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"MoveIt scene {p}: no such file")
    T = np.eye(4) if offset is None else np.asarray(offset, dtype=np.float64)
    if p.suffix.lower() == ".scene":
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"{p}: cannot read ({exc})") from None
        return _scene_text(p, text, T)
    from nopath._validate import read_mapping_file

    return moveit_scene_from_dict(
        read_mapping_file(p, "planning scene"), str(p), offset=T, frames=frames
    )
