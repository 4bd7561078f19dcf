"""Named obstacle regions given as functions: their union as one ``fn`` that can drop members.

For problems that are not robot scenarios (analytic C-space obstacles, a planner's own
collision function per object): each member maps configurations (N, d) to values (N,) with
``value <= 0`` inside; the union is their minimum, with the argmin as obstacle id. Removing
members (``without``) is what the removal sets of :mod:`nopath.removal` need.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from nopath.cspace.problem import Problem
from nopath.errors import InputError


@dataclass(frozen=True, eq=False)
class ObstacleUnion:
    """``fn(Q) -> (values, ids)``: the minimum over named member functions."""

    members: tuple[tuple[str, Callable[[np.ndarray], np.ndarray]], ...]
    """(name, fn) pairs; ``fn(Q (N, d)) -> (N,)``, ``<= 0`` inside the member."""
    removed: frozenset[str] = frozenset()
    """Members left out (their ids stay reserved)."""

    def __post_init__(self) -> None:
        names = [n for n, _ in self.members]
        if len(set(names)) != len(names):
            raise InputError(f"obstacle names must be unique, got {names}")
        for n, f in self.members:
            if not isinstance(n, str) or not n or not callable(f):
                raise InputError(f"a member must be a (name, function) pair, got {(n, f)!r}")
        unknown = sorted(set(self.removed) - set(names))
        if unknown:
            raise InputError(f"cannot remove unknown obstacle(s): {', '.join(unknown)}")

    @classmethod
    def of(cls, members: Sequence[tuple[str, Callable]] | dict) -> ObstacleUnion:
        """From a list of (name, fn) pairs or a dict name -> fn (in order)."""
        items = list(members.items()) if isinstance(members, dict) else list(members)
        return cls(tuple((str(n), f) for n, f in items))

    @property
    def names(self) -> tuple[str, ...]:
        """Every member's name; ids index this tuple."""
        return tuple(n for n, _ in self.members)

    def without(self, names: Iterable[str]) -> ObstacleUnion:
        """The union without the named members."""
        return ObstacleUnion(self.members, self.removed | frozenset(names))

    def __call__(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Q = np.asarray(Q, dtype=np.float64)
        vals = np.full((len(self.members), Q.shape[0]), np.inf)
        for i, (n, f) in enumerate(self.members):
            if n not in self.removed:
                vals[i] = np.asarray(f(Q), dtype=np.float64).reshape(-1)
        if not len(self.members):
            return np.full(Q.shape[0], np.inf), np.full(Q.shape[0], -1, np.int64)
        ids = np.argmin(vals, axis=0)
        return vals[ids, np.arange(Q.shape[0])], ids.astype(np.int64)

    def problem(self, lower, upper, start, goal, **kwargs) -> Problem:
        """A removable :class:`Problem` of this union (``kwargs`` as in
        :meth:`Problem.from_function`; ``names`` are the members')."""
        kwargs = {k: v for k, v in kwargs.items() if k not in ("names", "without", "model")}

        def build(union: ObstacleUnion) -> Problem:
            return Problem.from_function(
                union,
                lower,
                upper,
                start,
                goal,
                names=self.names,
                without=lambda removed: build(union.without(removed)),
                model={"obstacles": list(self.names), "removed": sorted(union.removed)},
                **kwargs,
            )

        return build(self)
