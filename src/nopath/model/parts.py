"""The pieces of a robot: joints (the transform from a parent link to a child) and the
solids attached to links (primitives, and the convex hulls of mesh links)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nopath.errors import InputError
from nopath.geometry import bounding_radius
from nopath.model.kinds import ROBOT_KINDS

#: Joint type codes used in the kinematic tables.
JOINT_FIXED, JOINT_REVOLUTE, JOINT_PRISMATIC = 0, 1, 2

_JOINT_CODES = {
    "fixed": JOINT_FIXED,
    "revolute": JOINT_REVOLUTE,
    "continuous": JOINT_REVOLUTE,
    "prismatic": JOINT_PRISMATIC,
}
_UNSUPPORTED_JOINTS = ("floating", "planar")


@dataclass(frozen=True)
class Mimic:
    """A URDF ``<mimic>``: the joint's value is ``multiplier * master + offset``."""

    joint: str
    """Name of the master joint (another moving joint of the robot)."""
    multiplier: float = 1.0
    """Factor on the master's value."""
    offset: float = 0.0
    """Added to the product (rad or m)."""


@dataclass(frozen=True)
class Joint:
    """One URDF joint: the rigid transform from its parent link to its child link."""

    name: str
    """Joint name from the file."""
    type: str
    """``"revolute"``, ``"continuous"``, ``"prismatic"`` or ``"fixed"``."""
    parent: int
    """Index of the parent link in :attr:`Robot.link_names`."""
    child: int
    """Index of the child link in :attr:`Robot.link_names`."""
    origin: np.ndarray
    """Pose (4, 4) of the joint frame in the parent link frame (URDF ``<origin>``)."""
    axis: np.ndarray
    """Unit motion axis (3,) in the joint frame (URDF ``<axis>``, default x)."""
    lower: float
    """Lower joint limit (rad or m); 0 for fixed joints."""
    upper: float
    """Upper joint limit (rad or m); 0 for fixed joints."""
    q_index: int
    """Position of this joint in the configuration vector, or -1 for a fixed or mimic joint."""
    mimic: Mimic | None = None
    """For a mimic joint, the master it follows; it is then not a configuration coordinate."""

    def __post_init__(self) -> None:
        if self.type not in _JOINT_CODES:
            raise InputError(f"joint {self.name}: unknown type {self.type!r}")
        origin = np.asarray(self.origin, dtype=np.float64)
        axis = np.asarray(self.axis, dtype=np.float64)
        if origin.shape != (4, 4) or not np.all(np.isfinite(origin)):
            raise InputError(f"joint {self.name}: origin must be a finite (4, 4) pose")
        if axis.shape != (3,) or abs(np.linalg.norm(axis) - 1.0) > 1e-9:
            raise InputError(f"joint {self.name}: axis must be a unit 3-vector, got {axis}")
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)) or self.lower > self.upper:
            raise InputError(
                f"joint {self.name}: limits must be finite with lower <= upper, "
                f"got [{self.lower}, {self.upper}]"
            )
        if self.mimic is not None:
            if self.type == "fixed":
                raise InputError(f"joint {self.name}: a fixed joint cannot mimic another")
            m = self.mimic
            if not (math.isfinite(m.multiplier) and math.isfinite(m.offset)):
                raise InputError(f"joint {self.name}: mimic multiplier/offset must be finite")
            if m.joint == self.name:
                raise InputError(f"joint {self.name}: a joint cannot mimic itself")
            if self.q_index != -1:
                raise InputError(f"joint {self.name}: a mimic joint has no configuration index")
        origin.setflags(write=False)
        axis.setflags(write=False)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "axis", axis)

    @property
    def moving(self) -> bool:
        """True for revolute, continuous and prismatic joints (mimic joints included)."""
        return self.type != "fixed"

    @property
    def independent(self) -> bool:
        """True for a moving joint that is a configuration coordinate (not a mimic joint)."""
        return self.type != "fixed" and self.mimic is None

    def motion(self, value: float) -> np.ndarray:
        """The joint's own transform (4, 4) at ``value`` (rotation about or translation along
        the axis; identity for a fixed joint): child pose = parent pose @ origin @ motion."""
        from nopath.model.transforms import axis_angle_to_matrix

        T = np.eye(4)
        if self.type in ("revolute", "continuous"):
            T[:3, :3] = axis_angle_to_matrix(self.axis, float(value))
        elif self.type == "prismatic":
            T[:3, 3] = float(value) * self.axis
        return T

    @property
    def periodic(self) -> bool:
        """True for a continuous joint: its coordinate lives on a circle (period 2 pi)."""
        return self.type == "continuous"


@dataclass(frozen=True)
class Primitive:
    """One solid attached to a robot link: a primitive, or the convex hull of a mesh."""

    link: int
    """Index of the link (in :attr:`Robot.link_names`) that carries the solid."""
    kind: int
    """Kind code from :mod:`nopath.geometry` (SPHERE, CAPSULE, BOX, CYLINDER, CONVEX)."""
    params: np.ndarray
    """Shape parameters (4,) in the :mod:`nopath.geometry` convention (box: half extents;
    CONVEX: ``[0, count, radius, 0]``, set from :attr:`vertices`)."""
    pose: np.ndarray
    """Pose (4, 4) of the solid in its link frame (URDF element ``<origin>``; a hull's frame is
    moved to the centre of its bounding box)."""
    vertices: np.ndarray | None = None
    """CONVEX only: (n, 3) hull vertices in the solid's frame (the vertices of the mesh's
    convex hull, scaled); None for the primitive kinds."""
    source: str = ""
    """CONVEX only: the mesh file the hull was computed from (for reports)."""
    name: str = ""
    """A solid attached by the scenario (:meth:`Robot.with_attached`): its name, for reports;
    empty for the solids of the robot description."""

    def __post_init__(self) -> None:
        spec = ROBOT_KINDS.get(self.kind)
        if spec is None:
            raise InputError(f"primitive on link {self.link}: unsupported kind {self.kind}")
        if spec.hull != (self.vertices is not None):
            raise InputError(
                f"primitive on link {self.link}: vertices go with the convex kind, and only it"
            )
        if spec.hull:
            V = np.array(self.vertices, dtype=np.float64).reshape(-1, 3)
            if len(V) == 0 or not np.all(np.isfinite(V)):
                raise InputError(f"hull on link {self.link}: needs finite vertices (n >= 1, 3)")
            V.setflags(write=False)
            object.__setattr__(self, "vertices", V)
            # the largest vertex norm, rounded up: a radius of a ball that holds the hull
            r = float(np.sqrt(np.max(np.einsum("ij,ij->i", V, V))))
            object.__setattr__(self, "params", np.array([0.0, len(V), r * (1 + 1e-15), 0.0]))
        params = np.asarray(self.params, dtype=np.float64)
        pose = np.asarray(self.pose, dtype=np.float64)
        if params.shape != (4,) or not np.all(np.isfinite(params)) or np.any(params < 0):
            raise InputError(f"primitive on link {self.link}: bad params {params}")
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise InputError(f"primitive on link {self.link}: pose must be a finite (4, 4)")
        params.setflags(write=False)
        pose.setflags(write=False)
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "pose", pose)

    @property
    def kind_name(self) -> str:
        """Readable kind (``"box"``, ``"sphere"``, ...)."""
        return ROBOT_KINDS[self.kind].name

    @property
    def bounding_radius(self) -> float:
        """Radius of a ball about the solid's local origin that contains it."""
        return float(bounding_radius(self.kind, self.params))
