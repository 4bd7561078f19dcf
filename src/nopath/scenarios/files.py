"""Scenario files: a robot, a scene, a collision model, a start and a goal.

A scenario file (YAML or JSON) reads::

    name: planar-2dof
    description: Two-link planar arm; the goal lies behind two disks.
    robot:
      urdf: planar_2dof.urdf        # relative to the scenario file, or a package:// URI
      geometry: collision           # or "visual" (first <visual> of each link)
      base_xyz: [0, 0, 0]           # optional base pose
      base_rpy: [0, 0, 0]
      srdf: planar_2dof.srdf        # optional: its <disable_collisions> pairs are not checked
      package_paths: [../meshes]    # optional: where package:// mesh URIs are looked for first
      mesh_decomposition: {threshold: 0.05}   # optional: meshes as convex pieces, not hulls
    scene: obstacles.yaml           # a scene file (nopath's or a MoveIt planning scene),
                                    # {obstacles: [...]}, or {moveit: FILE, offset: POSE}
    group: arm                      # optional: an SRDF planning group's joints are the coordinates,
    robot_state: {finger: 0.02}     # the others locked here (a map, or an SRDF group_state name)
    self_collision: true            # default true; false is the paper's model
    allowed_collisions:             # optional: pairs never checked (link, obstacle or link)
      - [base_link, table]
    joint_limits:                   # optional overrides; a continuous joint becomes bounded
      shoulder: [-1.0, 1.0]
    locked:                         # optional: joints held fixed at a value (not coordinates)
      wrist: 0.0
    attached:                       # optional: solids the robot holds, fixed to a link
      - {name: part, link: tool0, type: sphere, center: [0, 0, 0.1], radius: 0.05}
    start: [0.0, 0.0]               # radians / metres, one entry per moving joint ...
    goal: {shoulder: 1.2, elbow: 0.4}   # ... or a map by joint name (every moving joint),
                                        # or an SRDF group_state name (``start: ready``)
    resolution: 0.1                 # optional defaults for certify
    rays: 100

Continuous joints (no limits in the URDF, none in ``joint_limits``) wrap: their coordinate is an
angle, start and goal are taken modulo 2 pi into [-pi, pi), and certificates account for paths
that go round (see :mod:`nopath.certificate`).

``locked`` joints become fixed joints at their value (exactly as if the URDF said ``type="fixed"``
with that pose; ``joint_limits`` apply first, and the value must lie within the limits); start and
goal then list the remaining joints only. Mimic joints of the URDF follow their master and are never
listed. ``attached`` solids (a held part or tool, as MoveIt's attached collision objects) take an
obstacle entry's fields plus ``link``; ``center`` and ``rpy`` / ``quaternion`` are in that link's
frame. Each becomes part of its link: checked against every obstacle, and against the links its link
is checked against. Mesh links (``<mesh>``, read with the optional extra ``mesh``) become their
convex hulls, which over-approximate them (see :mod:`nopath.model.meshes`); ``package://`` URIs are
resolved against ``robot.package_paths`` (relative to this file), then ``ROS_PACKAGE_PATH``,
``AMENT_PREFIX_PATH`` and installed Python packages (e.g. ``pip install example-robot-data``). With
``robot.mesh_decomposition`` (a mapping of :class:`nopath.model.meshes.MeshDecomposition`'s fields
-- ``threshold``, ``max_pieces``, ``resolution``, ``mcts_iterations``, ``preprocess``, ``seed`` --
or ``{}`` / ``true`` for the defaults; the extra ``decompose``) each mesh becomes CoACD's convex
pieces instead: they approximate the mesh within the concavity threshold but need not contain it, so
a ``feasible`` path is then not automatically safe for the real link.

A MoveIt planning scene (:mod:`nopath.model.moveit`: PlanningScene YAML as MotionBenchMaker
writes it or ``ros2 topic echo`` prints it, or RViz's ``.scene`` text) gives the obstacles in the
robot's base frame; ``offset`` (``{position: [x, y, z], orientation: [x, y, z, w]}``, a
MotionBenchMaker problem's ``base_offset``) moves them into it. ``group`` needs ``robot.srdf``.

Built-in scenarios ship inside this package (``nopath/scenarios/*.yaml``); ``load_scenario``
accepts a built-in name or a path.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from nopath._validate import finite_number, read_mapping_file
from nopath.errors import InputError
from nopath.model.kinds import SCENE_TYPES
from nopath.model.meshes import MeshDecomposition, resolve_mesh_uri
from nopath.model.moveit import offset_pose
from nopath.model.parts import Primitive
from nopath.model.robot import Robot
from nopath.model.scene import Scene, solid_from_mapping
from nopath.model.srdf import read_srdf_disabled, read_srdf_groups, read_srdf_states
from nopath.model.transforms import make_pose
from nopath.notes import Note
from nopath.scenarios.scenario import Scenario

SCENARIO_DIR = Path(__file__).resolve().parent

_TOP_FIELDS = {
    "name",
    "description",
    "robot",
    "scene",
    "start",
    "goal",
    "resolution",
    "rays",
    "self_collision",
    "clearance",
    "cost",
    "allowed_collisions",
    "joint_limits",
    "locked",
    "attached",
    "group",
    "robot_state",
}
_ROBOT_FIELDS = {
    "urdf",
    "geometry",
    "base_xyz",
    "base_rpy",
    "srdf",
    "package_paths",
    "mesh_decomposition",
}


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with nopath."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def _err(source: str, where: str, msg: str) -> InputError:
    return InputError(f"{source}: {where}: {msg}")


def _read_mapping(path: Path) -> dict:
    data = read_mapping_file(path, "scenario")
    if not isinstance(data, dict):
        raise InputError(f"{path}: top level must be a mapping")
    return data


def _numbers(source: str, where: str, v, n: int | None = None) -> np.ndarray:
    ok = isinstance(v, list) and all(
        isinstance(x, int | float) and not isinstance(x, bool) for x in v
    )
    if not ok or (n is not None and len(v) != n):
        want = f"{n} numbers" if n is not None else "a list of numbers"
        raise _err(source, where, f"must be {want}, got {v!r}")
    if not all(finite_number(x) for x in v):
        raise _err(source, where, f"must be finite, got {v!r}")
    return np.asarray(v, dtype=np.float64)


def scenario_from_file(path: str | Path, name: str | None = None) -> Scenario:
    """Read a scenario file (see the module docstring); raises InputError naming file and field."""
    path = Path(path)
    src = str(path)
    data = _read_mapping(path)
    extra = sorted(set(data) - _TOP_FIELDS)
    if extra:
        raise InputError(f"{src}: unknown field(s): {', '.join(map(str, extra))}")
    for key in ("robot", "scene", "start", "goal"):
        if key not in data:
            raise _err(src, key, "missing")
    robot, geometry, allowed, notes, srdf = _robot_section(src, path, data)
    scene = _scene_section(src, path, data["scene"], robot, notes)
    clash = sorted({p.name for p in robot.primitives if p.name} & set(scene.names))
    if clash:
        raise _err(src, "attached", f"name(s) also used by an obstacle: {', '.join(clash)}")
    allowed |= _allowed_collisions(src, data.get("allowed_collisions", []), robot, scene)
    self_collision = data.get("self_collision", True)
    if not isinstance(self_collision, bool):
        raise _err(src, "self_collision", f"must be true or false, got {self_collision!r}")
    clearance = data.get("clearance", 0.0)
    if (
        isinstance(clearance, bool)
        or not isinstance(clearance, int | float)
        or not (finite_number(clearance) and clearance >= 0)
    ):
        raise _err(src, "clearance", f"must be a number of metres >= 0, got {clearance!r}")
    start = _endpoint(src, "start", _named_state(src, "start", data["start"], robot, srdf), robot)
    goal = _endpoint(src, "goal", _named_state(src, "goal", data["goal"], robot, srdf), robot)
    resolution, rays, desc, nm = _defaults(src, data, name or path.stem)
    return Scenario(
        name=name or nm,
        robot=robot,
        scene=scene,
        start=start,
        goal=goal,
        description=" ".join(desc.split()),
        resolution=resolution,
        rays=rays,
        source=src,
        self_collision=self_collision,
        allowed=frozenset(allowed),
        notes=tuple(notes),
        robot_geometry=geometry,
        clearance=float(clearance),
        cost=" ".join(str(data.get("cost", "")).split()),
    )


def _robot_section(src: str, path: Path, data: dict):
    """(robot with the scenario's joint limits, geometry, SRDF pairs, notes)."""
    rob = data["robot"]
    if not isinstance(rob, dict):
        raise _err(src, "robot", "must be a mapping with 'urdf'")
    extra = sorted(set(rob) - _ROBOT_FIELDS)
    if extra:
        raise _err(src, "robot", f"unknown field(s): {', '.join(map(str, extra))}")
    if not isinstance(rob.get("urdf"), str):
        raise _err(src, "robot.urdf", "missing or not a path string")
    geometry = rob.get("geometry", "collision")
    if geometry not in ("collision", "visual"):
        raise _err(src, "robot.geometry", f"must be 'collision' or 'visual', got {geometry!r}")
    xyz = _numbers(src, "robot.base_xyz", rob.get("base_xyz", [0.0, 0.0, 0.0]), 3)
    rpy = _numbers(src, "robot.base_rpy", rob.get("base_rpy", [0.0, 0.0, 0.0]), 3)
    pkg = rob.get("package_paths", [])
    if not (isinstance(pkg, list) and all(isinstance(x, str) and x for x in pkg)):
        raise _err(src, "robot.package_paths", f"must be a list of directories, got {pkg!r}")
    pkg_dirs = [(path.parent / x).resolve() for x in pkg]
    for d, x in zip(pkg_dirs, pkg, strict=True):
        if not d.is_dir():
            raise _err(src, "robot.package_paths", f"not a directory: {x!r} ({d})")
    decomposition = None
    dec = rob.get("mesh_decomposition")
    if dec is not None and dec is not False:
        try:
            decomposition = MeshDecomposition.from_dict(dec, "robot.mesh_decomposition")
        except InputError as exc:
            raise InputError(f"{src}: {exc}") from None
    urdf = _robot_file(src, path, "robot.urdf", rob["urdf"], pkg_dirs)
    robot = Robot.from_urdf(
        urdf,
        geometry=geometry,
        base_pose=(xyz, rpy),
        package_paths=pkg_dirs,
        mesh_decomposition=decomposition,
    )
    notes: list[Note] = []
    limits = _joint_limits(src, data.get("joint_limits", {}), robot)
    if limits:
        for jname, (lo, hi) in limits.items():
            if next(j for j in robot.joints if j.name == jname).periodic:
                notes.append(
                    Note(
                        "continuous_joint_bounded",
                        f"continuous joint {jname} is bounded to [{lo:g}, {hi:g}] by the "
                        "scenario's joint_limits: its coordinate does not wrap",
                    )
                )
        robot = robot.with_joint_limits(limits)
    srdf = None
    if "srdf" in rob:
        if not isinstance(rob["srdf"], str):
            raise _err(src, "robot.srdf", "must be a path string")
        srdf = _robot_file(src, path, "robot.srdf", rob["srdf"], pkg_dirs)
    locked = _locked(src, data.get("locked", {}), robot)
    locked = _group_locks(src, data, robot, srdf, locked, notes)
    if locked:
        robot = robot.with_locked(locked)
    solids = _attached(src, data.get("attached", []), robot)
    if solids:
        robot = robot.with_attached(solids)
        for p in solids:
            notes.append(
                Note(
                    "attached_solid",
                    f"{p.kind_name} {p.name!r} attached to link {robot.link_names[p.link]}: "
                    "part of the robot's collision model",
                )
            )
    allowed: set[tuple[str, str]] = set()
    if srdf is not None:
        allowed |= read_srdf_disabled(srdf, robot)
    return robot, geometry, allowed, notes, srdf


def _robot_file(src: str, path: Path, where: str, name: str, pkg_dirs) -> Path:
    """A robot file named in the scenario: relative to the scenario file, or a ``package://``
    URI resolved like mesh URIs (robot.package_paths first)."""
    if name.startswith("package://"):
        try:
            return resolve_mesh_uri(name, path, pkg_dirs, where).resolve()
        except InputError as exc:
            raise InputError(str(exc).replace("mesh file not found", "file not found")) from None
    f = (path.parent / name).resolve()
    if not f.is_file():
        raise _err(src, where, f"file not found: {f}")
    return f


def _scene_section(src: str, path: Path, sc, robot: Robot, notes: list) -> Scene:
    if isinstance(sc, str):
        scene_path = (path.parent / sc).resolve()
        if not scene_path.is_file():
            raise _err(src, "scene", f"file not found: {scene_path}")
        return read_scene_file(scene_path, robot, notes=notes)
    if isinstance(sc, dict) and "moveit" in sc:
        extra = sorted(set(sc) - {"moveit", "offset", "frames"})
        if extra:
            raise _err(src, "scene", f"unknown field(s) beside 'moveit': {', '.join(extra)}")
        if not isinstance(sc["moveit"], str):
            raise _err(src, "scene.moveit", "must be the path of a MoveIt planning scene file")
        f = _robot_file(src, path, "scene.moveit", sc["moveit"], [])
        frames = sc.get("frames", [])
        if not (isinstance(frames, list) and all(isinstance(x, str) for x in frames)):
            raise _err(src, "scene.frames", f"must be a list of frame names, got {frames!r}")
        offset = offset_pose(sc["offset"], f"{src}: scene.offset") if "offset" in sc else None
        return read_scene_file(f, robot, offset=offset, frames=frames, notes=notes, moveit=True)
    if isinstance(sc, dict):
        return Scene.from_dict(sc, source=f"{src}: scene")
    raise _err(
        src, "scene", "must be a scene file path, {moveit: FILE} or a mapping with 'obstacles'"
    )


def _is_moveit(path: Path) -> bool:
    """A MoveIt planning scene file: ``.scene`` text, or YAML with ``world`` or
    ``collision_objects`` at the top."""
    if path.suffix.lower() == ".scene":
        return True
    if path.suffix.lower() not in (".yaml", ".yml", ".json"):
        return False
    try:
        head = path.read_text(errors="replace")
    except OSError:
        return False
    return any(
        line.startswith(("world:", "collision_objects:", '"world"', '{"world"'))
        for line in head.splitlines()
    )


def read_scene_file(
    path, robot: Robot | None = None, *, offset=None, frames=(), notes=None, moveit=None
) -> Scene:
    """A scene file: nopath's own (``obstacles:``) or a MoveIt planning scene (YAML or
    ``.scene``, see :mod:`nopath.model.moveit`), told apart by its content unless ``moveit``
    says. A MoveIt scene's objects must be in the robot's base frame (``frames`` and the
    robot's root link name it too), moved by ``offset`` (4, 4); what it ignores is appended
    to ``notes`` as one note."""
    from nopath.model.moveit import read_moveit_scene

    p = Path(path)
    if moveit is None:
        moveit = _is_moveit(p)
    if not moveit:
        if offset is not None:
            raise InputError(f"{p}: an offset applies to MoveIt planning scenes only")
        return Scene.from_file(p)
    names = list(frames or [])
    if robot is not None:
        names.append(robot.link_names[robot.root_link])
    ms = read_moveit_scene(p, offset=offset, frames=names)
    if notes is not None:
        msg = f"obstacles read from the MoveIt planning scene {p.name} ({len(ms.scene)} solids)"
        if ms.ignored:
            shown = "; ".join(ms.ignored[:6]) + ("; ..." if len(ms.ignored) > 6 else "")
            msg += f"; ignored: {shown}"
        notes.append(Note("moveit_scene", msg))
    return ms.scene


def _group_locks(src: str, data: dict, robot: Robot, srdf, locked: dict, notes: list) -> dict:
    """``group: NAME``: every moving joint outside the SRDF group is locked at its value in
    ``robot_state`` (a map {joint: value} or a group_state name), or ``locked``."""
    if "robot_state" in data and "group" not in data:
        raise _err(src, "robot_state", "goes with 'group' (the joints outside it are locked)")
    if "group" not in data:
        return locked
    group = data["group"]
    if not isinstance(group, str) or not group:
        raise _err(src, "group", f"must be the name of an SRDF group, got {group!r}")
    if srdf is None:
        raise _err(src, "group", "needs robot.srdf (the file that defines the group)")
    groups = read_srdf_groups(srdf, robot)
    if group not in groups:
        raise _err(src, "group", f"no group {group!r} in {srdf.name}; groups: {', '.join(groups)}")
    state = data.get("robot_state", {})
    if isinstance(state, str):
        states = read_srdf_states(srdf)
        if state not in states:
            raise _err(
                src,
                "robot_state",
                f"no group_state {state!r} in {srdf.name}; states: {', '.join(states) or 'none'}",
            )
        state = states[state][1]
    if not isinstance(state, dict):
        raise _err(src, "robot_state", "must be a map {joint: value} or a group_state name")
    members = set(groups[group])
    out = dict(locked)
    for j in robot.joints:
        if not j.moving or j.mimic is not None or j.name in members or j.name in out:
            continue
        if j.name not in state:
            raise _err(
                src,
                "robot_state",
                f"joint {j.name} is outside group {group}: give its value in robot_state or locked",
            )
        v = state[j.name]
        if not finite_number(v):
            raise _err(src, f"robot_state.{j.name}", f"must be a finite number, got {v!r}")
        out[j.name] = float(v)
    both = sorted(members & set(locked))
    if both:
        raise _err(src, "locked", f"joint(s) {', '.join(both)} are in group {group}; unlock them")
    notes.append(
        Note(
            "planning_group",
            f"planning group {group}: {len(members)} joint(s) move, "
            f"{len(out) - len(locked)} more locked at the robot state",
        )
    )
    return _locked(src, out, robot)


def _named_state(src: str, key: str, v, robot: Robot, srdf):
    """A start/goal given as an SRDF group_state name: its values for the coordinates."""
    if not isinstance(v, str):
        return v
    if srdf is None:
        raise _err(src, key, f"{v!r} names a group_state, which needs robot.srdf")
    states = read_srdf_states(srdf)
    if v not in states:
        raise _err(src, key, f"no group_state {v!r} in {srdf.name}; states: {', '.join(states)}")
    vals = states[v][1]
    missing = [n for n in robot.joint_names if n not in vals]
    if missing:
        raise _err(src, key, f"group_state {v!r} gives no value for joint(s) {', '.join(missing)}")
    return {n: vals[n] for n in robot.joint_names}


def _allowed_collisions(src: str, ac, robot: Robot, scene: Scene) -> set[tuple[str, str]]:
    names_now = set(robot.link_names) | set(scene.names)
    if not isinstance(ac, list):
        raise _err(src, "allowed_collisions", "must be a list of [link, obstacle_or_link] pairs")
    out = set()
    for i, pair in enumerate(ac):
        ok = (
            isinstance(pair, list)
            and len(pair) == 2
            and all(isinstance(x, str) and x for x in pair)
        )
        if not ok:
            raise _err(src, f"allowed_collisions[{i}]", f"must be [link, name], got {pair!r}")
        for x in pair:
            if x not in names_now:
                raise _err(
                    src,
                    f"allowed_collisions[{i}]",
                    f"{x!r} is neither a link ({', '.join(robot.link_names)}) nor an obstacle",
                )
        if not any(x in robot.link_names for x in pair):
            raise _err(src, f"allowed_collisions[{i}]", "one of the two must be a robot link")
        out.add((pair[0], pair[1]))
    return out


def read_configuration(source: str, where: str, value, robot: Robot) -> np.ndarray:
    """A configuration as scenario files write it: a list (joint order) or a map by joint name
    (every moving joint), continuous joints wrapped into [-pi, pi), inside the joint limits.
    InputError ``"<source>: <where>: ..."`` otherwise (batch query files use it per line)."""
    return _endpoint(source, where, value, robot)


def _endpoint(src: str, key: str, v, robot: Robot) -> np.ndarray:
    """A start/goal: list or joint map, continuous coordinates wrapped, inside the limits."""
    q = _configuration(src, key, v, robot)
    per = robot.periodic
    q[per] = wrap_angles(q[per])
    bad = np.nonzero((q < robot.lower) | (q > robot.upper))[0]
    if len(bad):
        i = int(bad[0])
        raise _err(
            src,
            f"{key}[{i}]",
            f"{q[i]} is outside the joint limits [{robot.lower[i]}, {robot.upper[i]}] "
            f"of joint {robot.joint_names[i]}",
        )
    return q


def _defaults(src: str, data: dict, default_name: str):
    """(resolution, rays, description, name) of a scenario file."""
    resolution = data.get("resolution", 0.1)
    if not (isinstance(resolution, int | float) and not isinstance(resolution, bool)) or not (
        finite_number(resolution) and resolution > 0
    ):
        raise _err(src, "resolution", f"must be a number > 0, got {resolution!r}")
    rays = data.get("rays", 100)
    if not isinstance(rays, int) or isinstance(rays, bool) or rays < 0:
        raise _err(src, "rays", f"must be an integer >= 0, got {rays!r}")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise _err(src, "description", "must be a string")
    nm = data.get("name", default_name)
    if not isinstance(nm, str) or not nm:
        raise _err(src, "name", "must be a non-empty string")
    if not isinstance(data.get("cost", ""), str):
        raise _err(src, "cost", "must be a string (what a run costs, for 'nopath scenarios')")
    return float(resolution), int(rays), desc, nm


def wrap_angles(x: np.ndarray) -> np.ndarray:
    """Angles taken modulo 2 pi into [-pi, pi)."""
    return (np.asarray(x, dtype=np.float64) + math.pi) % (2.0 * math.pi) - math.pi


def _configuration(source: str, where: str, v, robot: Robot) -> np.ndarray:
    """A start/goal given as a list (configuration order) or a map by joint name."""
    if isinstance(v, dict):
        names = robot.joint_names
        unknown = sorted(str(k) for k in v if k not in names)
        if unknown:
            raise _err(
                source,
                where,
                f"unknown joint(s) {', '.join(unknown)}; moving joints: {', '.join(names)}",
            )
        missing = [n for n in names if n not in v]
        if missing:
            raise _err(source, where, f"missing joint(s) {', '.join(missing)}")
        v = [v[n] for n in names]
        for n, x in zip(names, v, strict=True):
            if not (isinstance(x, int | float) and not isinstance(x, bool)):
                raise _err(source, f"{where}.{n}", f"must be a number, got {x!r}")
    return _numbers(source, where, v, robot.dof).copy()


def _joint_limits(source: str, v, robot: Robot) -> dict[str, tuple[float, float]]:
    if not isinstance(v, dict):
        raise _err(source, "joint_limits", "must be a map {joint_name: [lower, upper]}")
    out = {}
    for name, lim in v.items():
        arr = _numbers(source, f"joint_limits.{name}", lim, 2)
        if not arr[0] < arr[1]:
            raise _err(source, f"joint_limits.{name}", f"needs lower < upper, got {lim!r}")
        out[str(name)] = (float(arr[0]), float(arr[1]))
    known = {j.name: j for j in robot.joints}
    for name in out:
        if name not in known:
            raise _err(
                source,
                f"joint_limits.{name}",
                f"unknown joint; moving joints: {', '.join(robot.joint_names)}",
            )
        if not known[name].moving:
            raise _err(source, f"joint_limits.{name}", "is a fixed joint")
    return out


def _attached(source: str, v, robot: Robot) -> list[Primitive]:
    """The scenario's ``attached`` list: solids fixed to robot links (poses in the link frame)."""
    if not isinstance(v, list):
        raise _err(source, "attached", "must be a list of solids, each with a 'link'")
    out: list[Primitive] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(v):
        where = f"attached[{i}]"
        if not isinstance(item, dict):
            raise _err(source, where, f"must be a mapping, got {item!r}")
        link = item.get("link")
        if not isinstance(link, str) or link not in robot.link_names:
            raise _err(
                source,
                f"{where}.link",
                f"must name a robot link, got {link!r}; links: {', '.join(robot.link_names)}",
            )
        kind = SCENE_TYPES.get(item.get("type")) if isinstance(item.get("type"), str) else None
        if kind is not None and not kind.on_robot:
            raise _err(source, f"{where}.type", f"a {kind.readable} cannot be attached to a link")
        solid = solid_from_mapping(source, where, {k: x for k, x in item.items() if k != "link"})
        if solid.name in seen:
            also = f"also attached[{seen[solid.name]}]"
            raise _err(source, f"{where}.name", f"duplicate name {solid.name!r} ({also})")
        seen[solid.name] = i
        out.append(
            Primitive(
                robot.link_names.index(link),
                solid.kind,
                solid.params,
                make_pose(solid.R, solid.t),
                name=solid.name,
            )
        )
    return out


def _locked(source: str, v, robot: Robot) -> dict[str, float]:
    """The scenario's ``locked`` map {joint: value}, checked against the robot's joints."""
    if not isinstance(v, dict):
        raise _err(source, "locked", "must be a map {joint_name: value}")
    known = {j.name: j for j in robot.joints}
    out = {}
    for name, x in v.items():
        where = f"locked.{name}"
        if not finite_number(x):
            raise _err(source, where, f"must be a finite number, got {x!r}")
        j = known.get(name)
        if j is None or not j.moving:
            raise _err(
                source,
                where,
                f"{'unknown' if j is None else 'fixed'} joint; moving joints: "
                f"{', '.join(robot.joint_names)}",
            )
        if j.mimic is not None:
            raise _err(source, where, f"mimics {j.mimic.joint!r}: lock the master instead")
        if not j.periodic and not j.lower <= x <= j.upper:
            raise _err(source, where, f"{x} is outside the joint limits [{j.lower}, {j.upper}]")
        out[str(name)] = float(x)
    return out


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name (see :func:`builtin_names`) or a scenario file by path."""
    if isinstance(name_or_path, Scenario):
        return name_or_path
    key = str(name_or_path)
    builtin = SCENARIO_DIR / f"{key}.yaml"
    if "/" not in key and "\\" not in key and builtin.is_file():
        return scenario_from_file(builtin, name=key)
    p = Path(key)
    if p.is_file():
        return scenario_from_file(p)
    raise InputError(
        f"unknown scenario {key!r}: not a built-in name and no such file. "
        f"Built-in scenarios: {', '.join(builtin_names())}"
    )
