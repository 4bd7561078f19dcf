"""Scenarios: a robot, a scene, a start and a goal — and ``certify`` for them.

A scenario file (YAML or JSON) reads::

    name: planar-2dof
    description: Two-link planar arm; the goal lies behind two disks.
    robot:
      urdf: planar_2dof.urdf        # relative to the scenario file
      geometry: collision           # or "visual" (first <visual> of each link)
      base_xyz: [0, 0, 0]           # optional base pose
      base_rpy: [0, 0, 0]
      srdf: planar_2dof.srdf        # optional: its <disable_collisions> pairs are not checked
    scene: obstacles.yaml           # a scene file, or inline: {obstacles: [...]}
    self_collision: true            # default true; false is the paper's model
    allowed_collisions:             # optional: pairs never checked (link, obstacle or link)
      - [base_link, table]
    joint_limits:                   # optional overrides; a continuous joint becomes bounded
      shoulder: [-1.0, 1.0]
    start: [0.0, 0.0]               # radians / metres, one entry per moving joint ...
    goal: {shoulder: 1.2, elbow: 0.4}   # ... or a map by joint name (every moving joint)
    resolution: 0.1                 # optional defaults for certify
    rays: 100

Continuous joints (no limits in the URDF, none in ``joint_limits``) wrap: their coordinate is an
angle, start and goal are taken modulo 2 pi into [-pi, pi), and certificates account for paths
that go round (see :mod:`nopath.certificate`).

Built-in scenarios ship inside the package (``nopath/scenarios/``) and are looked up by name
through :data:`BUILTIN`; ``load_scenario`` accepts a built-in name or a path.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nopath._validate import read_mapping_file
from nopath.certificate import Certificate, CertifyConfig, certify_function
from nopath.cspace import SignedDistance
from nopath.errors import InputError
from nopath.notes import Note
from nopath.robot import Robot
from nopath.scene import Scene

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"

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
    "allowed_collisions",
    "joint_limits",
}
_ROBOT_FIELDS = {"urdf", "geometry", "base_xyz", "base_rpy", "srdf"}


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with nopath."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


@dataclass(frozen=True)
class Scenario:
    """A certification problem: robot, named obstacles, start and goal."""

    name: str
    """Scenario name (the built-in name, or the file's ``name`` field)."""
    robot: Robot
    """The robot (kinematic tree with primitive solids)."""
    scene: Scene
    """The named obstacles."""
    start: np.ndarray
    """(dof,) start configuration."""
    goal: np.ndarray
    """(dof,) goal configuration."""
    description: str = ""
    """One-paragraph description for humans."""
    resolution: float = 0.1
    """Default lattice resolution λ for :func:`certify`."""
    rays: int = 100
    """Default number of rays per inside midpoint for :func:`certify`."""
    source: str = "<scenario>"
    """Where the scenario came from."""
    self_collision: bool = True
    """Check pairs of non-adjacent robot links (see :mod:`nopath.cspace`)."""
    allowed: frozenset[tuple[str, str]] = field(default_factory=frozenset)
    """Pairs never checked: the scenario's ``allowed_collisions`` and the SRDF's
    ``disable_collisions``, by name."""
    notes: tuple[Note, ...] = ()
    """Remarks on how the file was read (e.g. a continuous joint bounded by ``joint_limits``)."""
    robot_geometry: str = "collision"
    """Which URDF geometry was read: ``"collision"`` or ``"visual"`` (first visual)."""
    _sdf: list = field(default_factory=list, repr=False, compare=False)

    @property
    def dof(self) -> int:
        return self.robot.dof

    @property
    def lower(self) -> np.ndarray:
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        return self.robot.upper

    @property
    def periodic(self) -> np.ndarray:
        """(dof,) bool: continuous joints, whose coordinate wraps."""
        return self.robot.periodic

    @property
    def sdf(self) -> SignedDistance:
        """The batched signed distance ``sdf(Q) -> (values, ids)`` of the model (built once)."""
        if not self._sdf:
            self._sdf.append(
                SignedDistance(
                    self.robot, self.scene, self_collision=self.self_collision, allowed=self.allowed
                )
            )
        return self._sdf[0]

    def with_model(self, self_collision: bool | None = None, allowed=None) -> Scenario:
        """This scenario with another collision model (self-collision on/off, allowed pairs)."""
        return dataclasses.replace(
            self,
            self_collision=self.self_collision if self_collision is None else bool(self_collision),
            allowed=self.allowed if allowed is None else frozenset(map(tuple, allowed)),
            _sdf=[],
        )

    def check_endpoints(self) -> None:
        """Raise InputError when the start or the goal is in collision, naming the pairs.

        When a link that never moves touches an obstacle (a base on its table) every
        configuration collides; the message then suggests the ``allowed_collisions`` entry.
        """
        for which, q in (("start", self.start), ("goal", self.goal)):
            pairs = self.sdf.colliding_pairs(q)
            if not pairs:
                continue
            desc = "; ".join(
                f"{p.link} and {'link ' if p.self_collision else ''}{p.other} "
                f"({'touching' if p.value == 0 else f'{-p.value:.3g} m deep'})"
                for p in pairs[:4]
            )
            more = f" and {len(pairs) - 4} more" if len(pairs) > 4 else ""
            msg = f"{self.source}: {which} is in collision: {desc}{more}"
            static = [p for p in pairs if p.static]
            if static:
                entries = ", ".join(f"[{p.link}, {p.other}]" for p in static)
                msg += (
                    f". {', '.join(sorted({p.link for p in static}))} never moves, so every "
                    "configuration collides; if this contact is intended (a base on its "
                    f"mounting surface), add  allowed_collisions: [{entries}]"
                )
            elif any(p.self_collision for p in pairs):
                msg += (
                    ". If those links may touch, list them in allowed_collisions or the "
                    "robot's SRDF (disable_collisions)"
                )
            raise InputError(msg)

    def lambda_max(self) -> float:
        """Heuristic largest safe resolution ρ_min / (c σ_max) (paper §VI-A, DESIGN §5).

        ρ_min is the thinnest obstacle width, σ_max a bound on the speed of any robot point per
        unit joint motion, c = R/λ the circumradius factor of the lattice.
        """
        d = self.dof
        c = math.sqrt(d * (d + 2) / (6.0 * (d + 1)))
        sigma = float(self.robot.sigma_max())
        rho = float(self.scene.rho_min)
        if not math.isfinite(rho) or sigma <= 0:
            return math.inf
        return rho / (c * sigma)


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
    arr = np.asarray(v, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise _err(source, where, f"must be finite, got {v!r}")
    return arr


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
    urdf = (path.parent / rob["urdf"]).resolve()
    if not urdf.is_file():
        raise _err(src, "robot.urdf", f"file not found: {urdf}")
    robot = Robot.from_urdf(urdf, geometry=geometry, base_pose=(xyz, rpy))
    notes: list[Note] = []
    limits = _joint_limits(src, data.get("joint_limits", {}), robot)
    if limits:
        for name in limits:
            if robot.joints[[j.name for j in robot.joints].index(name)].periodic:
                lo, hi = limits[name]
                notes.append(
                    Note(
                        "continuous_joint_bounded",
                        f"continuous joint {name} is bounded to [{lo:g}, {hi:g}] by the "
                        "scenario's joint_limits: its coordinate does not wrap",
                    )
                )
        robot = robot.with_joint_limits(limits)
    allowed: set[tuple[str, str]] = set()
    if "srdf" in rob:
        if not isinstance(rob["srdf"], str):
            raise _err(src, "robot.srdf", "must be a path string")
        srdf = (path.parent / rob["srdf"]).resolve()
        if not srdf.is_file():
            raise _err(src, "robot.srdf", f"file not found: {srdf}")
        allowed |= read_srdf_disabled(srdf, robot)

    sc = data["scene"]
    if isinstance(sc, str):
        scene_path = (path.parent / sc).resolve()
        if not scene_path.is_file():
            raise _err(src, "scene", f"file not found: {scene_path}")
        scene = Scene.from_file(scene_path)
    elif isinstance(sc, dict):
        scene = Scene.from_dict(sc, source=f"{src}: scene")
    else:
        raise _err(src, "scene", "must be a scene file path or a mapping with 'obstacles'")

    names_now = set(robot.link_names) | set(scene.names)
    ac = data.get("allowed_collisions", [])
    if not isinstance(ac, list):
        raise _err(src, "allowed_collisions", "must be a list of [link, obstacle_or_link] pairs")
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
        allowed.add((pair[0], pair[1]))
    self_collision = data.get("self_collision", True)
    if not isinstance(self_collision, bool):
        raise _err(src, "self_collision", f"must be true or false, got {self_collision!r}")

    start = _configuration(src, "start", data["start"], robot)
    goal = _configuration(src, "goal", data["goal"], robot)
    per = robot.periodic
    for key, q in (("start", start), ("goal", goal)):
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
    resolution = data.get("resolution", 0.1)
    if not (isinstance(resolution, int | float) and not isinstance(resolution, bool)) or not (
        math.isfinite(resolution) and resolution > 0
    ):
        raise _err(src, "resolution", f"must be a number > 0, got {resolution!r}")
    rays = data.get("rays", 100)
    if not isinstance(rays, int) or isinstance(rays, bool) or rays < 0:
        raise _err(src, "rays", f"must be an integer >= 0, got {rays!r}")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise _err(src, "description", "must be a string")
    nm = data.get("name", name or path.stem)
    if not isinstance(nm, str) or not nm:
        raise _err(src, "name", "must be a non-empty string")
    return Scenario(
        name=name or nm,
        robot=robot,
        scene=scene,
        start=start,
        goal=goal,
        description=" ".join(desc.split()),
        resolution=float(resolution),
        rays=int(rays),
        source=src,
        self_collision=self_collision,
        allowed=frozenset(allowed),
        notes=tuple(notes),
        robot_geometry=geometry,
    )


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


def read_srdf_disabled(path: Path, robot: Robot) -> set[tuple[str, str]]:
    """The ``<disable_collisions link1= link2=>`` pairs of an SRDF file (names checked)."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"{path}: cannot read SRDF file ({exc.strerror or exc})") from None
    except ET.ParseError as exc:
        raise InputError(f"{path}: XML syntax error: {exc}") from None
    if root.tag != "robot":
        raise InputError(f"{path}: root element must be <robot>, got <{root.tag}>")
    out = set()
    for i, e in enumerate(root.iter("disable_collisions")):
        a, b = e.get("link1"), e.get("link2")
        if not a or not b:
            raise InputError(f"{path}: <disable_collisions> #{i}: needs link1 and link2")
        for x in (a, b):
            if x not in robot.link_names:
                raise InputError(
                    f"{path}: <disable_collisions> #{i}: unknown link {x!r} of {robot.name}"
                )
        out.add((a, b))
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


def certify(
    scenario: Scenario | str | Path,
    resolution: float | None = None,
    rays: int | None = None,
    seed: int = 0,
    config: CertifyConfig | None = None,
) -> Certificate:
    """Certify a scenario: is its goal separated from its start, and by which obstacles?

    ``resolution`` and ``rays`` default to the scenario's own defaults. See
    :func:`nopath.certificate.certify_function` for the verdicts.
    """
    sc = load_scenario(scenario)
    sc.check_endpoints()
    sd = sc.sdf
    cert = certify_function(
        sd,
        sc.lower,
        sc.upper,
        sc.start,
        sc.goal,
        resolution=sc.resolution if resolution is None else resolution,
        rays=sc.rays if rays is None else rays,
        seed=seed,
        obstacle_names=list(sd.obstacle_names),
        config=config,
        lambda_max=sc.lambda_max(),
        lipschitz=float(sd.lipschitz),
        periodic=sc.periodic,
        clearance=sd.clearance,
    )
    model = dict(
        sd.model,
        geometry=sc.robot_geometry,
        continuous_joints=[n for n, p in zip(sc.robot.joint_names, sc.periodic, strict=True) if p],
    )
    notes = list(sc.notes) + list(cert.notes)
    if not sc.self_collision:
        notes.insert(
            0,
            Note(
                "self_collision_off", "self-collision was not checked (the scenario turns it off)"
            ),
        )
    return dataclasses.replace(cert, model=model, notes=notes)
