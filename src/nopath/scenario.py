"""Scenarios: a robot, a scene, a start and a goal — and ``certify`` for them.

A scenario file (YAML or JSON) reads::

    name: planar-2dof
    description: Two-link planar arm; the goal lies behind two disks.
    robot:
      urdf: planar_2dof.urdf        # relative to the scenario file
      geometry: collision           # or "visual" (first <visual> of each link)
      base_xyz: [0, 0, 0]           # optional base pose
      base_rpy: [0, 0, 0]
    scene: obstacles.yaml           # a scene file, or inline: {obstacles: [...]}
    start: [0.0, 0.0]               # radians / metres, one entry per moving joint
    goal: [1.2, 0.4]
    resolution: 0.1                 # optional defaults for certify
    rays: 100

Built-in scenarios ship inside the package (``nopath/scenarios/``) and are looked up by name
through :data:`BUILTIN`; ``load_scenario`` accepts a built-in name or a path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nopath._validate import read_mapping_file
from nopath.certificate import Certificate, CertifyConfig, certify_function
from nopath.cspace import SignedDistance
from nopath.errors import InputError
from nopath.robot import Robot
from nopath.scene import Scene

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"

_TOP_FIELDS = {"name", "description", "robot", "scene", "start", "goal", "resolution", "rays"}
_ROBOT_FIELDS = {"urdf", "geometry", "base_xyz", "base_rpy"}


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
    def sdf(self) -> SignedDistance:
        """The batched signed distance ``sdf(Q) -> (values, obstacle_ids)`` (built once)."""
        if not self._sdf:
            self._sdf.append(SignedDistance(self.robot, self.scene))
        return self._sdf[0]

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

    start = _numbers(src, "start", data["start"], robot.dof)
    goal = _numbers(src, "goal", data["goal"], robot.dof)
    for key, q in (("start", start), ("goal", goal)):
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
    )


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
    return certify_function(
        sc.sdf,
        sc.lower,
        sc.upper,
        sc.start,
        sc.goal,
        resolution=sc.resolution if resolution is None else resolution,
        rays=sc.rays if rays is None else rays,
        seed=seed,
        obstacle_names=list(sc.scene.names),
        config=config,
        lambda_max=sc.lambda_max(),
        sigma_max=float(sc.robot.sigma_max()),
    )
