"""The robot and its world: URDF kinematic trees with primitive solids, named obstacles, poses.

No configuration space here: :mod:`nopath.cspace` turns a robot among obstacles into a function
of the joint vector.
"""

from nopath.model.robot import Joint, Primitive, Robot
from nopath.model.scene import Obstacle, Scene

__all__ = ["Joint", "Obstacle", "Primitive", "Robot", "Scene"]
