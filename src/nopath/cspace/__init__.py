"""The configuration space: the signed distance of a robot among obstacles as a function of the
joint vector, and :class:`Problem`, the validated question every later stage answers."""

from nopath.cspace.evaluate import evaluate
from nopath.cspace.problem import Problem
from nopath.cspace.signed_distance import CollidingPair, SignedDistance
from nopath.cspace.union import ObstacleUnion

__all__ = ["CollidingPair", "ObstacleUnion", "Problem", "SignedDistance", "evaluate"]
