"""What one primitive kind is to the plain-Python side of nopath: :class:`KindSpec`.

A spec names the kind (scene ``type``, URDF tag, :attr:`nopath.model.Primitive.kind_name`),
carries its code (:mod:`nopath.geometry.kinds`, where the compiled distance dispatch lives) and
the few functions every room needs: reading its parameters from a scene entry or a URDF shape,
writing them back, its thickness, an enclosing box, the extreme points of its lever arms and
its polygons for pictures. The registry (:mod:`nopath.model.kinds`) lists the specs; rooms look
a kind up there instead of branching on it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class SceneFields(Protocol):
    """The checked reader of one scene entry that :attr:`KindSpec.read_scene` gets (errors name
    the file and the field path)."""

    def vector(self, key: str, n: int, positive: bool = False) -> np.ndarray: ...
    def scalar(self, key: str, positive: bool = True) -> float: ...
    def orientation(self) -> np.ndarray: ...
    def error(self, key: str, msg: str) -> Exception: ...
    def fmt(self, key: str) -> str: ...


class UrdfFields(Protocol):
    """The checked reader of one URDF shape element that :attr:`KindSpec.read_urdf` gets."""

    def floats(self, attr: str, n: int) -> np.ndarray: ...
    def size(self, attr: str) -> float: ...
    def raw(self, attr: str) -> str | None: ...
    def error(self, attr: str, msg: str) -> Exception: ...


def _no_thickness(p: np.ndarray) -> float:
    return math.inf


def _no_extents(p: np.ndarray) -> np.ndarray:
    return np.zeros(3)


@dataclass(frozen=True)
class KindSpec:
    """One primitive kind: its name, code and plain-Python behaviour (every array is float64;
    ``params`` (4,) in the :mod:`nopath.geometry` convention, poses ``R`` (3, 3), ``t`` (3,))."""

    name: str
    """Scene ``type``, URDF tag and ``kind_name`` (``"box"``); ``KIND_NAMES[code]``."""
    code: int
    """Kind code of :mod:`nopath.geometry.kinds` (what the compiled kernels dispatch on)."""
    label: str = ""
    """Readable name for messages (``"half-space"``); empty: :attr:`name`."""
    fields: tuple[str, ...] = ()
    """Required fields of a scene entry beyond ``name`` and ``type``, in reading order."""
    oriented: bool = False
    """A scene entry may give ``rpy`` or ``quaternion``."""
    on_robot: bool = True
    """The kind may be a solid of a link (a URDF shape, an attached solid, a mesh hull)."""
    hull: bool = False
    """The solid is the convex hull of vertices (a :class:`~nopath.model.Primitive`'s
    ``vertices`` (n, 3)), its params set from them."""
    plane: bool = False
    """The solid is the halfspace ``{local z <= 0}`` (unbounded: drawn as a patch of its plane,
    no top-view shadow)."""
    read_scene: Callable[[SceneFields], tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None
    """Scene entry -> ``(params, R, t)``; None: not an obstacle kind."""
    write_scene: Callable[[np.ndarray, np.ndarray, np.ndarray], dict] | None = None
    """``(params, R, t)`` -> the entry's fields after ``name`` and ``type`` (inverse of
    :attr:`read_scene` up to rounding)."""
    read_urdf: Callable[[UrdfFields], np.ndarray] | None = None
    """URDF shape element (tag :attr:`name`) -> params; None: no URDF shape of this kind."""
    thickness: Callable[[np.ndarray], float] = _no_thickness
    """params -> smallest full extent or diameter (inf for an unbounded solid)."""
    half_extents: Callable[[np.ndarray], np.ndarray] = _no_extents
    """params -> half extents (3,) of a box about the origin, the solid's axes, that holds
    it (zeros when the kernels do not read it: halfspace, hull)."""
    extreme_points: Callable[..., tuple[np.ndarray, float] | None] | None = None
    """``(params, vertices, R, t)`` -> points ``E`` (m, 3) in the link frame (pose ``R``,
    ``t``) and ``rho``: every point of the solid is within ``rho`` of the hull of ``E``.
    None (or a None result): the centre and the bounding radius."""
    faces: Callable[[np.ndarray, int], list[np.ndarray]] | None = None
    """``(params, n_around)`` -> polygons (each (k, 3)) of the surface in the solid's frame,
    coarse; None: not drawable as a solid."""

    @property
    def readable(self) -> str:
        """:attr:`label`, or :attr:`name` when it has none."""
        return self.label or self.name


# ------------------------------------------------------------------ helpers of the specs


def read_round(f: SceneFields, length_key: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A round kind's scene entry (capsule, cylinder): ``params [radius, length / 2, 0, 0]``
    from ``radius`` and ``length_key``, with its placement."""
    t = f.vector("center", 3)
    params = np.zeros(4)
    params[0] = f.scalar("radius")
    params[1] = 0.5 * f.scalar(length_key)
    return params, f.orientation(), t


def write_round(p: np.ndarray, R: np.ndarray, t: np.ndarray, length_key: str) -> dict:
    """Inverse of :func:`read_round`."""
    fields = {"radius": float(p[0]), length_key: float(2.0 * p[1])}
    return placed_entry(R, t, fields, oriented=True)


def read_round_urdf(f: UrdfFields) -> np.ndarray:
    """A URDF ``<cylinder>`` / ``<capsule>`` shape: ``radius`` and ``length`` (full)."""
    params = np.zeros(4)
    params[0] = f.size("radius")
    params[1] = 0.5 * f.size("length")
    return params


def placed_entry(R: np.ndarray, t: np.ndarray, fields: dict, oriented: bool) -> dict:
    """A bounded solid's scene fields: ``center``, its own ``fields``, then ``rpy`` when
    oriented (the matrix_to_rpy of ``R``)."""
    from nopath.model.transforms import matrix_to_rpy

    d: dict = {"center": [float(v) for v in t], **fields}
    if oriented:
        d["rpy"] = [float(v) + 0.0 for v in matrix_to_rpy(R)]
    return d


def box_faces(h) -> list[np.ndarray]:
    """The six quads (4, 3) of the box with half extents ``h`` (3,) about the origin."""
    hx, hy, hz = h
    c = np.array(
        [[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    )
    quads = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))
    return [c[list(q)] for q in quads]


def lathe_faces(profile: np.ndarray, n_around: int = 18) -> list[np.ndarray]:
    """Quads of the surface of revolution about local z of a (K, 2) profile of (radius, z)."""
    phi = np.linspace(0.0, 2.0 * np.pi, n_around + 1)
    cos, sin = np.cos(phi), np.sin(phi)
    faces = []
    for (r0, z0), (r1, z1) in itertools.pairwise(profile):
        for k in range(n_around):
            faces.append(
                np.array(
                    [
                        [r0 * cos[k], r0 * sin[k], z0],
                        [r0 * cos[k + 1], r0 * sin[k + 1], z0],
                        [r1 * cos[k + 1], r1 * sin[k + 1], z1],
                        [r1 * cos[k], r1 * sin[k], z1],
                    ]
                )
            )
    return faces


def axis_ends(p: np.ndarray, vertices, R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, float]:
    """Extreme points of a solid of revolution about local z of radius ``p[0]`` and half
    length ``p[1]`` (capsule, cylinder): its axis ends, and its radius."""
    ends = np.array([[0.0, 0.0, -p[1]], [0.0, 0.0, p[1]]])
    return t + ends @ R.T, float(p[0])
