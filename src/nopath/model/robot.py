"""Robot kinematics and link geometry read from a URDF file.

The URDF is read with the standard library's ``xml.etree.ElementTree``. We looked for a URDF
parser to depend on instead; the maintained ones (urdfpy's successors, yourdfpy, pinocchio's
reader) pull in scene-graph or C++ stacks for features we do not use, while nopath needs only
joints, links and their shapes. Parsing those ~250 lines ourselves keeps the dependency list
short and lets every error name the file and the element at fault. Meshes are read by trimesh
(the optional extra ``mesh``, :mod:`nopath.model.meshes`). Pinocchio is used in the tests as an
independent forward-kinematics oracle.

Conventions (the paper's, see ``reference/paper_scenes/NOTES.md``):

* Joints: ``revolute``, ``continuous``, ``prismatic`` and ``fixed``; the links form a kinematic
  tree (branching allowed) whose root is the one link that is never a child. A continuous joint
  has no limits (as in the URDF specification; a ``<limit>``'s lower/upper are ignored): its
  coordinate is an angle on a circle, stored in the cut interval [-pi, pi] with the two ends
  identified (:attr:`Robot.periodic`). :meth:`Robot.with_joint_limits` turns it into a bounded
  revolute joint when a scenario gives it limits.
* The configuration lists the moving joints in **file order**, except mimic joints.
* Mimic joints (``<mimic joint= multiplier= offset=>``) follow their master: value =
  multiplier x master + offset (chains resolved to the coordinate at their end). They are not
  configuration coordinates; their own limits are not enforced (the master's are).
* Locked joints (:meth:`Robot.with_locked`, a scenario's ``locked``) become fixed joints at the
  given value (the kinematics of ``type="fixed"`` with that pose); mimic joints of a locked
  master are fixed with it. Self-collision keeps the unlocked robot's pairs: the locked robot
  is the slice of the unlocked one at those values.
* Geometry comes from every ``<collision>`` element of a link (default) or, with
  ``geometry="visual"``, from each link's **first** ``<visual>`` only (the paper's convention).
  Primitives: box (full extents in the file, half extents stored), cylinder and capsule (axis
  local z; capsule ``length`` is the cylinder part), sphere. Zero sizes are accepted (the paper's
  files use zero-size boxes and spheres as placeholders on dummy links); they are kept as
  degenerate solids (points, segments), which is the literal reading of those files. A
  ``<mesh>`` becomes its convex hull (kind CONVEX), which over-approximates the link
  (:mod:`nopath.model.meshes`); with ``mesh_decomposition`` it becomes one CONVEX primitive per
  convex piece of CoACD's decomposition, which approximates the link (it neither contains nor
  is contained in it).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from numba import njit, prange

from nopath.errors import InputError
from nopath.geometry import CAPSULE, CONVEX, CYLINDER, SPHERE
from nopath.model.meshes import MeshDecomposition
from nopath.model.parts import _JOINT_CODES, Joint, Primitive
from nopath.model.urdf import base_pose_arg, parse_urdf
from nopath.tolerances import ROTATION_ORTHONORMAL_TOL


class _Tables:
    """Structure-of-arrays kinematic tables for the compiled kernels (links in tree order)."""

    def __init__(self, robot: Robot) -> None:
        L = len(robot.link_names)
        self.order = np.asarray(robot._tree_order, dtype=np.int64)
        self.parent = np.full(L, -1, dtype=np.int64)
        self.jtype = np.zeros(L, dtype=np.int64)
        self.qidx = np.full(L, -1, dtype=np.int64)
        self.origin_R = np.zeros((L, 3, 3))
        self.origin_t = np.zeros((L, 3))
        self.axis = np.zeros((L, 3))
        root = robot.root_link
        self.origin_R[root] = robot.base_pose[:3, :3]
        self.origin_t[root] = robot.base_pose[:3, 3]
        for j in robot.joints:
            c = j.child
            self.parent[c] = j.parent
            self.jtype[c] = _JOINT_CODES[j.type]
            self.qidx[c] = j.q_index
            self.origin_R[c] = j.origin[:3, :3]
            self.origin_t[c] = j.origin[:3, 3]
            self.axis[c] = j.axis
        # mimic joints read their value from a column after the coordinates (Robot._expand)
        for m, j in enumerate(robot.mimic_joints):
            self.qidx[j.child] = robot.dof + m
        P = len(robot.primitives)
        self.prim_link = np.array([p.link for p in robot.primitives], dtype=np.int64).reshape(P)
        self.prim_kind = np.array([p.kind for p in robot.primitives], dtype=np.int64).reshape(P)
        self.prim_params = np.array([p.params for p in robot.primitives]).reshape(P, 4)
        # one vertex table for every hull; a hull's params[0] is its first row
        rows = []
        for n, p in enumerate(robot.primitives):
            if p.kind == CONVEX:
                self.prim_params[n, 0] = sum(len(r) for r in rows)
                rows.append(p.vertices)
        self.verts = np.ascontiguousarray(np.concatenate(rows) if rows else np.empty((0, 3)))
        self.prim_R = np.array([p.pose[:3, :3] for p in robot.primitives]).reshape(P, 3, 3)
        self.prim_t = np.array([p.pose[:3, 3] for p in robot.primitives]).reshape(P, 3)
        self.prim_radius = np.array([p.bounding_radius for p in robot.primitives]).reshape(P)
        moving = robot.link_moves
        self.prim_moving = np.array([moving[p.link] for p in robot.primitives], dtype=np.bool_)
        self.prim_moving = self.prim_moving.reshape(P)


@dataclass(frozen=True)
class Robot:
    """A kinematic tree of links with primitive solids; build it with :meth:`from_urdf`."""

    name: str
    """Robot name from the URDF ``<robot name>``."""
    source: str
    """Where the robot came from (file path), for messages."""
    link_names: tuple[str, ...]
    """Link names in file order; link indices refer to this tuple."""
    joints: tuple[Joint, ...]
    """All joints (moving and fixed) in file order."""
    primitives: tuple[Primitive, ...]
    """Primitive solids of all links, in link file order then element order."""
    base_pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    """Pose (4, 4) of the root link in the world frame."""
    locked: tuple[tuple[str, float], ...] = ()
    """Joints locked by :meth:`with_locked` (now fixed joints), with their values, for reports."""
    frozen: tuple[str, ...] = ()
    """Every joint :meth:`with_locked` fixed (the locked ones and the mimic joints that follow
    them): still joints for :meth:`adjacent_links`, so locking keeps the robot's self-collision
    pairs."""
    bounded_continuous: tuple[str, ...] = ()
    """Continuous joints of the description that :meth:`with_joint_limits` turned into bounded
    revolute joints (a proof records them: it holds within those limits only)."""
    description_limits: tuple[tuple[str, float, float], ...] = ()
    """The robot description's own limits (name, lower, upper) of the joints
    :meth:`with_joint_limits` changed (a continuous joint: -inf, inf): the hard bounds a
    joint-limit culprit can be widened to."""
    mesh_decomposition: MeshDecomposition | None = None
    """How the mesh links' CONVEX primitives were made: None, each mesh is its convex hull; else
    the CoACD options its convex pieces came from (:mod:`nopath.model.meshes`), for reports."""

    def __post_init__(self) -> None:
        base = np.asarray(self.base_pose, dtype=np.float64)
        if base.shape != (4, 4) or not np.all(np.isfinite(base)):
            raise InputError(f"{self.source}: base_pose must be a finite (4, 4) matrix")
        R = base[:3, :3]
        if np.max(np.abs(R.T @ R - np.eye(3))) > ROTATION_ORTHONORMAL_TOL or np.linalg.det(R) < 0:
            raise InputError(f"{self.source}: base_pose rotation is not a proper rotation")
        if np.any(base[3] != (0.0, 0.0, 0.0, 1.0)):
            raise InputError(f"{self.source}: base_pose last row must be [0, 0, 0, 1]")
        base.setflags(write=False)
        object.__setattr__(self, "base_pose", base)
        L = len(self.link_names)
        if len(set(self.link_names)) != L:
            raise InputError(f"{self.source}: duplicate link names")
        children = [j.child for j in self.joints]
        if len(set(children)) != len(children):
            raise InputError(f"{self.source}: a link is the child of several joints")
        for j in self.joints:
            if not (0 <= j.parent < L and 0 <= j.child < L):
                raise InputError(f"{self.source}: joint {j.name} refers to an unknown link")
        q_idx = [j.q_index for j in self.joints if j.independent]
        if q_idx != list(range(len(q_idx))):
            raise InputError(f"{self.source}: moving joints must be numbered 0.. in file order")
        _ = self._coupling  # validates the mimic joints' masters
        for p in self.primitives:
            if not 0 <= p.link < L:
                raise InputError(f"{self.source}: primitive refers to unknown link {p.link}")
        _ = self._tree_order  # validates the tree (one root, no cycles)
        if self.mesh_decomposition is not None and not isinstance(
            self.mesh_decomposition, MeshDecomposition
        ):
            raise InputError(f"{self.source}: mesh_decomposition must be a MeshDecomposition")

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        geometry: str = "collision",
        base_pose=None,
        package_paths=(),
        mesh_decomposition: MeshDecomposition | dict | None = None,
    ) -> Robot:
        """Read a robot from a URDF file.

        Args:
            path: URDF file.
            geometry: ``"collision"`` (every ``<collision>`` of each link) or ``"visual"`` (the
                first ``<visual>`` of each link, the paper's convention).
            base_pose: pose of the root link in the world: ``None`` (identity), a (4, 4)
                matrix, or a pair ``(xyz (3,), rpy (3,))``.
            package_paths: directories searched first for ``package://`` mesh URIs (see
                :func:`nopath.model.meshes.package_search_path`).
            mesh_decomposition: None (default): each ``<mesh>`` is its convex hull, which
                contains the mesh. A :class:`~nopath.model.meshes.MeshDecomposition` (or a
                mapping of its fields): each mesh is split by CoACD (extra ``decompose``) into
                convex pieces, one CONVEX primitive each on the same link. The pieces only
                approximate the mesh (CoACD's concavity threshold): they need not contain it,
                so a ``feasible`` path is not automatically safe for the real link.

        Raises:
            InputError: unreadable file, XML error, unsupported or malformed element, a mesh
                file not found (naming the link and the path), trimesh missing, or coacd missing
                when a mesh is to be decomposed; the message names the file and the joint, link
                or element.
        """
        if isinstance(mesh_decomposition, dict):
            mesh_decomposition = MeshDecomposition.from_dict(mesh_decomposition)
        elif mesh_decomposition is not None and not isinstance(
            mesh_decomposition, MeshDecomposition
        ):
            raise InputError(
                f"mesh_decomposition: must be None, a MeshDecomposition or a mapping, got "
                f"{mesh_decomposition!r}"
            )
        try:
            name, source, links, joints, prims = parse_urdf(
                Path(path), geometry, package_paths, mesh_decomposition
            )
        except InputError as exc:  # every message names the file
            if str(path) in str(exc) or Path(path).name in str(exc):
                raise
            raise InputError(f"{path}: {exc}") from None
        return cls(
            name=name,
            source=source,
            link_names=links,
            joints=joints,
            primitives=prims,
            base_pose=base_pose_arg(base_pose),
            mesh_decomposition=mesh_decomposition,
        )

    # ------------------------------------------------------------------ properties

    @property
    def dof(self) -> int:
        """Number of configuration coordinates: moving joints that are not mimic joints."""
        return sum(1 for j in self.joints if j.independent)

    @property
    def moving_joints(self) -> tuple[Joint, ...]:
        """The configuration's joints in configuration order (= file order; mimic joints,
        which follow them, are :attr:`mimic_joints`)."""
        return tuple(j for j in self.joints if j.independent)

    @property
    def mimic_joints(self) -> tuple[Joint, ...]:
        """Mimic joints in file order (not configuration coordinates)."""
        return tuple(j for j in self.joints if j.moving and j.mimic is not None)

    @cached_property
    def _coupling(self) -> tuple[tuple[int, float, float], ...]:
        """Per joint (in :attr:`joints` order): ``(coordinate, multiplier, offset)`` with the
        joint's value ``multiplier * q[coordinate] + offset``; ``(-1, 0, 0)`` for fixed joints.
        Mimic chains are resolved to the coordinate at their end."""
        by_name = {j.name: k for k, j in enumerate(self.joints)}
        out: list[tuple[int, float, float]] = []
        for j in self.joints:
            if not j.moving:
                out.append((-1, 0.0, 0.0))
                continue
            mult, off, cur, seen = 1.0, 0.0, j, {j.name}
            while cur.mimic is not None:
                k = by_name.get(cur.mimic.joint)
                if k is None or not self.joints[k].moving:
                    raise InputError(
                        f"{self.source}: joint {cur.name} mimics {cur.mimic.joint!r}, which is "
                        "not a moving joint of the robot"
                    )
                # value(cur) = m * value(master) + o, and value(master) = mult' q + off'
                mult, off = mult * cur.mimic.multiplier, off + mult * cur.mimic.offset
                cur = self.joints[k]
                if cur.name in seen:
                    raise InputError(f"{self.source}: mimic joints form a cycle at {cur.name}")
                seen.add(cur.name)
            out.append((cur.q_index, mult, off))
        return tuple(out)

    def _expand(self, Q: np.ndarray) -> np.ndarray:
        """The kernels' joint vector (N, dof + mimic joints): the configuration, then the value
        of each mimic joint (Q itself when there are none)."""
        mimic = self.mimic_coupling
        if not mimic:
            return Q
        out = np.empty((Q.shape[0], self.dof + len(mimic)))
        out[:, : self.dof] = Q
        for m, (c, mult, off) in enumerate(mimic):
            out[:, self.dof + m] = mult * Q[:, c] + off
        return out

    @cached_property
    def mimic_coupling(self) -> tuple[tuple[int, float, float], ...]:
        """Per mimic joint (in :attr:`mimic_joints` order): ``(coordinate, multiplier,
        offset)``, its value being ``multiplier * q[coordinate] + offset``."""
        coupling = dict(zip((j.name for j in self.joints), self._coupling, strict=True))
        return tuple(coupling[j.name] for j in self.mimic_joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the moving joints in configuration order."""
        return tuple(j.name for j in self.moving_joints)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (dof,)."""
        return np.array([j.lower for j in self.moving_joints], dtype=np.float64)

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (dof,)."""
        return np.array([j.upper for j in self.moving_joints], dtype=np.float64)

    @property
    def periodic(self) -> np.ndarray:
        """(dof,) bool: True for continuous joints (their coordinate wraps at -pi / pi).

        InputError when a mimic joint makes the pose not 2 pi-periodic in a continuous joint's
        coordinate (a prismatic follower, or a multiplier that is not an integer): wrapping it
        would identify different poses, so the joint must be given limits."""
        _ = self._wraps_once_round
        return np.array([j.periodic for j in self.moving_joints], dtype=bool)

    @cached_property
    def _wraps_once_round(self) -> bool:
        """True, or InputError naming the continuous joint whose mimic follower does not come
        back to its pose after one turn (checked once per robot; see :attr:`periodic`)."""
        for j, (c, mult, _) in zip(self.mimic_joints, self.mimic_coupling, strict=True):
            if c < 0 or not self.moving_joints[c].periodic:
                continue
            if j.type == "prismatic" or mult != round(mult):
                master = self.moving_joints[c].name
                how = "a prismatic joint" if j.type == "prismatic" else f"multiplier {mult:g}"
                raise InputError(
                    f"{self.source}: joint {j.name} mimics the continuous joint {master} "
                    f"({how}), so the robot's pose does not repeat when {master} turns "
                    f"once round and {master} cannot wrap; give {master} limits in the "
                    "scenario's joint_limits"
                )
        return True

    @property
    def root_link(self) -> int:
        """Index of the root link (the one that is never a child)."""
        return self._tree_order[0]

    @cached_property
    def _parent_joint(self) -> tuple[int, ...]:
        """Per link, the index in :attr:`joints` of the joint whose child it is (-1 for root)."""
        pj = [-1] * len(self.link_names)
        for k, j in enumerate(self.joints):
            pj[j.child] = k
        return tuple(pj)

    @cached_property
    def _tree_order(self) -> tuple[int, ...]:
        """Link indices with every parent before its children (root first)."""
        L = len(self.link_names)
        is_child = [False] * L
        kids: list[list[int]] = [[] for _ in range(L)]
        for j in self.joints:
            is_child[j.child] = True
            kids[j.parent].append(j.child)
        roots = [i for i in range(L) if not is_child[i]]
        if len(roots) == 0:
            raise InputError(f"{self.source}: the joints form a cycle (no root link)")
        if len(roots) > 1:
            names = ", ".join(self.link_names[i] for i in roots)
            raise InputError(f"{self.source}: several root links (never a child): {names}")
        order = [roots[0]]
        k = 0
        while k < len(order):
            order.extend(kids[order[k]])
            k += 1
        if len(order) != L:
            cyc = sorted(set(range(L)) - set(order))
            names = ", ".join(self.link_names[i] for i in cyc)
            raise InputError(f"{self.source}: the joints form a cycle through links {names}")
        return tuple(order)

    @cached_property
    def link_moves(self) -> tuple[bool, ...]:
        """Per link: True when some moving joint lies on its path from the root."""
        moves = [False] * len(self.link_names)
        for i in self._tree_order:
            k = self._parent_joint[i]
            if k >= 0:
                j = self.joints[k]
                moves[i] = moves[j.parent] or j.moving
        return tuple(moves)

    @cached_property
    def inert_coordinates(self) -> tuple[int, ...]:
        """Coordinates whose value moves no solid *as a set*: the obstacle region, and every
        collision question, does not depend on them.

        A coordinate is inert when its joint is revolute or continuous, no other joint follows
        it (mimic), no moving joint lies below it, and every solid it carries is a sphere
        centred on its axis or a capsule or cylinder along its axis: a rotation about that line
        leaves each such solid the same set (a tool spinning on the last joint, a disc on the
        flange). Decided from the forward kinematics at one configuration and a turn of 1 rad:
        a turn of 1 rad about a line fixes a point only on the line and a direction (either
        sense) only along it, so the test holds for every configuration (within 1 nm and 1e-9
        rad). A joint that carries no solid at all is inert too.
        """
        coupling = self._coupling
        kids: list[list[int]] = [[] for _ in self.link_names]
        for j in self.joints:
            kids[j.parent].append(j.child)
        mid = 0.5 * (self.lower + self.upper)
        out = []
        for k, j in enumerate(self.joints):
            if not j.independent or j.type not in ("revolute", "continuous"):
                continue
            i = j.q_index
            if any(c == i for kk, (c, _, _) in enumerate(coupling) if kk != k):
                continue  # a mimic joint follows it
            below, stack = set(), [j.child]
            while stack:
                link = stack.pop()
                below.add(link)
                stack.extend(kids[link])
            if any(jj.moving and jj.parent in below for jj in self.joints):
                continue
            q1 = mid.copy()
            q1[i] += 1.0
            P = self.primitive_poses(np.stack([mid, q1]))
            if all(
                _unchanged(prim.kind, P[0, p], P[1, p])
                for p, prim in enumerate(self.primitives)
                if prim.link in below
            ):
                out.append(i)
        return tuple(out)

    @cached_property
    def rigid_groups(self) -> tuple[int, ...]:
        """Per link, the index of its rigid body: links joined by fixed joints share one.

        Groups are numbered in tree order (the root's group is 0). A locked joint
        (:attr:`frozen`) still separates two bodies: locking fixes a joint's value, it does not
        weld the links for self-collision.
        """
        group = [-1] * len(self.link_names)
        n = 0
        for i in self._tree_order:
            k = self._parent_joint[i]
            if k >= 0 and not self._articulated(self.joints[k]):
                group[i] = group[self.joints[k].parent]
            else:
                group[i] = n
                n += 1
        return tuple(group)

    def adjacent_links(self) -> frozenset[tuple[int, int]]:
        """Link pairs ``(a, b)``, ``a < b``, excluded from self-collision by default.

        Two links are adjacent when they belong to the same rigid body (fixed joints between
        them: their relative pose never changes) or to two rigid bodies joined by one moving
        joint (parent and child). Every other pair of links is checked for self-collision.
        Locked joints (:attr:`frozen`) count as the joints they were, so a locked robot checks
        the pairs the unlocked robot checks (a pair across locked joints only is then static:
        evaluated once).
        """
        group = self.rigid_groups
        joined = set()
        for j in self.joints:
            if self._articulated(j):
                a, b = group[j.parent], group[j.child]
                joined.add((min(a, b), max(a, b)))
        out = set()
        L = len(self.link_names)
        for a in range(L):
            for b in range(a + 1, L):
                ga, gb = group[a], group[b]
                if ga == gb or (min(ga, gb), max(ga, gb)) in joined:
                    out.add((a, b))
        return frozenset(out)

    def _articulated(self, j: Joint) -> bool:
        """A moving joint, or one that :meth:`with_locked` fixed."""
        return j.moving or j.name in self.frozen

    def link_index(self, name: str, what: str = "link") -> int:
        """Index of the link called ``name``; InputError listing the valid names otherwise."""
        try:
            return self.link_names.index(name)
        except ValueError:
            raise InputError(
                f"{self.source}: unknown {what} {name!r}; links: {', '.join(self.link_names)}"
            ) from None

    def with_joint_limits(self, limits: dict[str, tuple[float, float]]) -> Robot:
        """This robot with the limits of the named moving joints replaced by ``[lo, hi]``.

        A continuous joint given limits becomes a bounded revolute joint (its coordinate no
        longer wraps). Raises InputError for an unknown or fixed joint or ``lo >= hi``.
        """
        names = {j.name: j for j in self.joints}
        for name, (lo, hi) in limits.items():
            if name not in names:
                movable = ", ".join(self.joint_names)
                raise InputError(f"{self.source}: unknown joint {name!r}; moving joints: {movable}")
            if not names[name].moving:
                raise InputError(f"{self.source}: joint {name!r} is fixed; it has no limits")
            if names[name].mimic is not None:
                raise InputError(
                    f"{self.source}: joint {name!r} mimics {names[name].mimic.joint!r}; limit "
                    "the master instead"
                )
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(
                    f"{self.source}: joint {name!r}: limits must be finite with lower < upper, "
                    f"got [{lo}, {hi}]"
                )
        joints = []
        bounded = list(self.bounded_continuous)
        known = {n for n, _, _ in self.description_limits}
        described = list(self.description_limits)
        for j in self.joints:
            if j.name in limits:
                if j.name not in known:
                    own = (-math.inf, math.inf) if j.type == "continuous" else (j.lower, j.upper)
                    described.append((j.name, float(own[0]), float(own[1])))
                lo, hi = limits[j.name]
                if j.type == "continuous":
                    bounded.append(j.name)
                jtype = "revolute" if j.type == "continuous" else j.type
                j = dataclasses.replace(j, type=jtype, lower=lo, upper=hi)
            joints.append(j)
        return dataclasses.replace(
            self,
            joints=tuple(joints),
            bounded_continuous=tuple(dict.fromkeys(bounded)),
            description_limits=tuple(described),
        )

    def with_locked(self, values: dict[str, float]) -> Robot:
        """This robot with the named configuration joints locked at ``values`` (rad or m).

        A locked joint becomes a fixed joint whose origin includes its motion at the value, so
        the kinematics are exactly those of the URDF with ``type="fixed"`` there; mimic joints
        whose master is locked are fixed at their own value. Unlike a fixed joint of the URDF,
        a locked joint does not weld its links into one body for self-collision (see
        :attr:`frozen`): the locked robot checks every pair the unlocked robot checks, so its
        obstacle region is exactly the slice of the unlocked robot's at the locked values. The
        configuration keeps the other joints, in file order. Raises InputError for an unknown,
        fixed or mimic joint, or a value outside the joint's limits.
        """
        by_name = {j.name: j for j in self.joints}
        vals: dict[str, float] = {}
        for name, v in values.items():
            j = by_name.get(name)
            if j is None or not j.moving:
                movable = ", ".join(self.joint_names)
                what = "unknown" if j is None else "fixed"
                raise InputError(
                    f"{self.source}: cannot lock {what} joint {name!r}; moving joints: {movable}"
                )
            if j.mimic is not None:
                raise InputError(
                    f"{self.source}: joint {name!r} mimics {j.mimic.joint!r}; lock the master"
                )
            v = float(v)
            if not math.isfinite(v) or (not j.periodic and not j.lower <= v <= j.upper):
                raise InputError(
                    f"{self.source}: locked joint {name!r}: {v} is outside its limits "
                    f"[{j.lower}, {j.upper}]"
                )
            vals[name] = v
        coupling = dict(zip((j.name for j in self.joints), self._coupling, strict=True))
        coord_name = {j.q_index: j.name for j in self.moving_joints}
        joints, q, frozen = [], 0, []
        for j in self.joints:
            fixed_at = None
            if j.name in vals:
                fixed_at = vals[j.name]
            elif j.moving and j.mimic is not None:
                c, mult, off = coupling[j.name]
                if coord_name[c] in vals:
                    fixed_at = mult * vals[coord_name[c]] + off
            if fixed_at is not None:
                frozen.append(j.name)
                origin = j.origin @ j.motion(fixed_at)
                j = Joint(j.name, "fixed", j.parent, j.child, origin, j.axis, 0.0, 0.0, -1)
            elif j.independent:
                j = dataclasses.replace(j, q_index=q)
                q += 1
            joints.append(j)
        return dataclasses.replace(
            self,
            joints=tuple(joints),
            locked=self.locked + tuple(sorted(vals.items())),
            frozen=self.frozen + tuple(frozen),
        )

    def with_attached(self, solids: Sequence[Primitive]) -> Robot:
        """This robot carrying extra solids (a held tool or part, MoveIt's attached collision
        objects), each fixed to its :attr:`Primitive.link`.

        An attached solid is part of its link: it moves with it, is checked against every
        obstacle, and for self-collision it is checked against exactly the links its own link
        is checked against. Each solid goes after its link's own solids, so
        :attr:`primitives` stays in link order. Raises InputError for an unknown link, a
        half-space, or a name used twice.
        """
        extra = tuple(solids)
        names = [p.name for p in self.primitives if p.name] + [p.name for p in extra]
        for p in extra:
            if not isinstance(p, Primitive) or not 0 <= p.link < len(self.link_names):
                raise InputError(f"{self.source}: attached solid {p!r} is not on a robot link")
            if not p.name:
                raise InputError(f"{self.source}: an attached solid needs a name")
            if names.count(p.name) > 1:
                raise InputError(f"{self.source}: attached solid name {p.name!r} is used twice")
        rows = [(float(n), p) for n, p in enumerate(self.primitives)]
        for m, p in enumerate(extra):
            # after the last solid of a link at or before this one in file order
            before = [n for n, q in enumerate(self.primitives) if q.link <= p.link]
            rows.append(((before[-1] if before else -1) + 0.5 + m * 1e-6, p))
        rows.sort(key=lambda row: row[0])
        return dataclasses.replace(self, primitives=tuple(p for _, p in rows))

    @cached_property
    def _tables(self) -> _Tables:
        return _Tables(self)

    # ------------------------------------------------------------------ kinematics

    def fk(self, Q) -> np.ndarray:
        """World poses of all links for a batch of configurations.

        Args:
            Q: configurations (N, dof) (a single (dof,) vector is accepted too).

        Returns:
            Link poses (N, L, 4, 4) in :attr:`link_names` order ((L, 4, 4) for a single vector).
        """
        Q_arr = np.asarray(Q, dtype=np.float64)
        single = Q_arr.ndim == 1
        if single:
            Q_arr = Q_arr[None, :]
        if Q_arr.ndim != 2 or Q_arr.shape[1] != self.dof:
            raise InputError(f"fk: Q must have shape (N, {self.dof}), got {np.shape(Q)}")
        if not np.all(np.isfinite(Q_arr)):
            raise InputError("fk: Q contains non-finite values")
        t = self._tables
        out = np.empty((Q_arr.shape[0], len(self.link_names), 4, 4))
        _fk_batch(
            np.ascontiguousarray(self._expand(Q_arr)),
            t.order,
            t.parent,
            t.jtype,
            t.qidx,
            t.origin_R,
            t.origin_t,
            t.axis,
            out,
        )
        return out[0] if single else out

    def primitive_poses(self, Q) -> np.ndarray:
        """World poses (N, P, 4, 4) of all primitives for configurations Q (N, dof)."""
        T = self.fk(np.atleast_2d(np.asarray(Q, dtype=np.float64)))
        links = np.array([p.link for p in self.primitives], dtype=np.int64)
        local = np.array([p.pose for p in self.primitives]).reshape(-1, 4, 4)
        return np.einsum("nkij,kjl->nkil", T[:, links], local)

    def speed_bound(self, lower=None, upper=None) -> float:
        """Upper bound on the speed of any robot geometry point per unit joint motion.

        Returns ``B >= max ||J_p(q)||_2`` over every point ``p`` of every primitive and every ``q``
        in the box ``[lower, upper]`` (default: the joint limits), where ``J_p`` (3, dof) is the
        position Jacobian of ``p``: the largest of :meth:`primitive_speed_bounds`; 0 for a robot
        whose geometry does not move.
        """
        bounds = self.primitive_speed_bounds(lower, upper)
        return float(bounds.max()) if bounds.size else 0.0

    def primitive_speed_bounds(self, lower=None, upper=None) -> np.ndarray:
        """(P,) per primitive: a bound on ``||J_p(q)||_2`` over its points and the box ``q``.

        For a point ``p`` on a link, column ``j`` of ``J_p`` is ``a_j x (p - o_j)`` for a
        revolute ancestor joint ``j`` (unit axis ``a_j`` through the joint origin ``o_j``),
        ``a_j`` for a prismatic ancestor, and 0 otherwise. Hence ``||J_p||_2 <= ||J_p||_F =
        sqrt(sum_j |col_j|^2) <= sqrt(sum_j r_j^2)`` with ``r_j = 1`` for prismatic joints and,
        for revolute joints, ``r_j`` an upper bound on ``|p - o_j|`` that holds for every
        configuration: the sum, over the joints after ``j`` on the path to the primitive's link,
        of ``|origin translation|`` plus the largest prismatic travel ``max(|lower|, |upper|)``,
        plus the primitive's centre offset ``|t_prim|`` and its bounding radius (triangle
        inequality; rotations preserve length). Primitives on links that do not move get 0.
        """
        reach = self.primitive_reach(lower, upper)
        return np.sqrt(np.sum(reach * reach, axis=1))

    def primitive_reach(self, lower=None, upper=None) -> np.ndarray:
        """(P, dof) per primitive and joint: how far any point of the primitive moves per unit
        motion of that joint alone, for every configuration in the box (default: the limits).

        ``r_j = 1`` for a prismatic ancestor joint ``j``; for a revolute ancestor, an upper bound
        on the point's distance to the joint's axis (see :meth:`primitive_speed_bounds`); 0 for
        joints that do not move the primitive. Moving the joints one at a time (triangle
        inequality), a point moves at most ``sum_j r_j |dq_j|`` between two configurations of
        the box: the displacement bound of certified proofs.

        A mimic ancestor joint (value ``m q_c + o``) moves with coordinate ``c`` at ``|m|``
        times its own rate: it adds ``|m| r`` to column ``c`` (a coordinate may so collect the
        motion of several joints), and a prismatic mimic joint's travel over the box is
        ``max(|m lo_c + o|, |m hi_c + o|)``.
        """
        lo = self.lower if lower is None else np.asarray(lower, dtype=np.float64)
        hi = self.upper if upper is None else np.asarray(upper, dtype=np.float64)
        if lo.shape != (self.dof,) or hi.shape != (self.dof,):
            raise InputError(f"lower/upper must have shape ({self.dof},)")
        out = np.zeros((len(self.primitives), self.dof))
        coupling = self._coupling
        for n, prim in enumerate(self.primitives):
            # Walk from the primitive's link up to the root, accumulating the distance bound.
            reach = float(np.linalg.norm(prim.pose[:3, 3])) + prim.bounding_radius
            link = prim.link
            while (k := self._parent_joint[link]) >= 0:
                j = self.joints[k]
                c, mult, off = coupling[k]
                if j.type == "prismatic":
                    out[n, c] += abs(mult)
                    reach += max(abs(mult * lo[c] + off), abs(mult * hi[c] + off))
                elif j.moving:
                    out[n, c] += abs(mult) * reach
                # The joint frame sits at its origin translation in the parent frame.
                reach += float(np.linalg.norm(j.origin[:3, 3]))
                link = j.parent
        return out


def _unchanged(kind: int, A: np.ndarray, B: np.ndarray) -> bool:
    """Whether a solid of ``kind`` at pose ``A`` (4, 4) is the same set at pose ``B`` (the
    same centre; for capsules and cylinders also the same axis line, either sense)."""
    if np.linalg.norm(A[:3, 3] - B[:3, 3]) > 1e-9 * (1.0 + np.linalg.norm(A[:3, 3])):
        return False
    if kind == SPHERE:
        return True
    if kind in (CAPSULE, CYLINDER):
        return bool(np.linalg.norm(np.cross(A[:3, 2], B[:3, 2])) <= 1e-9)
    return False


# ---------------------------------------------------------------------- compiled FK


@njit(cache=True, inline="always")
def _fk_into(Q, i, order, parent, jtype, qidx, origin_R, origin_t, axis, R, t):
    """World rotations R (L, 3, 3) and translations t (L, 3) of all links for config Q[i].

    Takes the batch and a row index rather than a row view: a view costs an atomic reference
    count on Q, contended when several threads run this.
    """
    for n in range(order.shape[0]):
        k = order[n]
        p = parent[k]
        if p < 0:
            for a in range(3):
                t[k, a] = origin_t[k, a]
                for b in range(3):
                    R[k, a, b] = origin_R[k, a, b]
            continue
        # Joint frame: parent @ origin.
        for a in range(3):
            s = t[p, a]
            for c in range(3):
                s += R[p, a, c] * origin_t[k, c]
            t[k, a] = s
            for b in range(3):
                s = 0.0
                for c in range(3):
                    s += R[p, a, c] * origin_R[k, c, b]
                R[k, a, b] = s
        jt = jtype[k]
        if jt == 1:
            th = Q[i, qidx[k]]
            co = math.cos(th)
            si = math.sin(th)
            ux = axis[k, 0]
            uy = axis[k, 1]
            uz = axis[k, 2]
            omc = 1.0 - co
            m00 = co + ux * ux * omc
            m01 = ux * uy * omc - uz * si
            m02 = ux * uz * omc + uy * si
            m10 = uy * ux * omc + uz * si
            m11 = co + uy * uy * omc
            m12 = uy * uz * omc - ux * si
            m20 = uz * ux * omc - uy * si
            m21 = uz * uy * omc + ux * si
            m22 = co + uz * uz * omc
            for a in range(3):
                r0 = R[k, a, 0]
                r1 = R[k, a, 1]
                r2 = R[k, a, 2]
                R[k, a, 0] = r0 * m00 + r1 * m10 + r2 * m20
                R[k, a, 1] = r0 * m01 + r1 * m11 + r2 * m21
                R[k, a, 2] = r0 * m02 + r1 * m12 + r2 * m22
        elif jt == 2:
            d = Q[i, qidx[k]]
            for a in range(3):
                t[k, a] += d * (
                    R[k, a, 0] * axis[k, 0] + R[k, a, 1] * axis[k, 1] + R[k, a, 2] * axis[k, 2]
                )


@njit(cache=True, parallel=True)
def _fk_batch(Q, order, parent, jtype, qidx, origin_R, origin_t, axis, out):
    """Link poses out (N, L, 4, 4) for configurations Q (N, dof)."""
    N = Q.shape[0]
    L = order.shape[0]
    for i in prange(N):
        R = np.empty((L, 3, 3))
        t = np.empty((L, 3))
        _fk_into(Q, i, order, parent, jtype, qidx, origin_R, origin_t, axis, R, t)
        for k in range(L):
            for a in range(3):
                for b in range(3):
                    out[i, k, a, b] = R[k, a, b]
                out[i, k, a, 3] = t[k, a]
                out[i, k, 3, a] = 0.0
            out[i, k, 3, 3] = 1.0
