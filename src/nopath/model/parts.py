"""The pieces of a robot: joints (the transform from a parent link to a child) and the
primitive solids attached to links."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CYLINDER, SPHERE, bounding_radius

#: Joint type codes used in the kinematic tables.
JOINT_FIXED, JOINT_REVOLUTE, JOINT_PRISMATIC = 0, 1, 2

_JOINT_CODES = {
    "fixed": JOINT_FIXED,
    "revolute": JOINT_REVOLUTE,
    "continuous": JOINT_REVOLUTE,
    "prismatic": JOINT_PRISMATIC,
}
_UNSUPPORTED_JOINTS = ("floating", "planar")
_KIND_NAMES = {SPHERE: "sphere", CAPSULE: "capsule", BOX: "box", CYLINDER: "cylinder"}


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
    """Position of this joint in the configuration vector, or -1 for a fixed joint."""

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
        origin.setflags(write=False)
        axis.setflags(write=False)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "axis", axis)

    @property
    def moving(self) -> bool:
        """True for revolute, continuous and prismatic joints."""
        return self.type != "fixed"

    @property
    def periodic(self) -> bool:
        """True for a continuous joint: its coordinate lives on a circle (period 2 pi)."""
        return self.type == "continuous"


@dataclass(frozen=True)
class Primitive:
    """One primitive solid attached to a robot link."""

    link: int
    """Index of the link (in :attr:`Robot.link_names`) that carries the solid."""
    kind: int
    """Primitive kind code from :mod:`nopath.geometry` (SPHERE, CAPSULE, BOX, CYLINDER)."""
    params: np.ndarray
    """Shape parameters (4,) in the :mod:`nopath.geometry` convention (box: half extents)."""
    pose: np.ndarray
    """Pose (4, 4) of the solid in its link frame (URDF element ``<origin>``)."""

    def __post_init__(self) -> None:
        if self.kind not in _KIND_NAMES:
            raise InputError(f"primitive on link {self.link}: unsupported kind {self.kind}")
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
        return _KIND_NAMES[self.kind]

    @property
    def bounding_radius(self) -> float:
        """Radius of a ball about the solid's local origin that contains it."""
        return float(bounding_radius(self.kind, self.params))
