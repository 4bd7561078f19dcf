"""Robot kinematics and primitive geometry read from a URDF file.

The URDF is read with the standard library's ``xml.etree.ElementTree``. We looked for a URDF
parser to depend on instead; the maintained ones (urdfpy's successors, yourdfpy, pinocchio's
reader) pull in mesh, scene-graph or C++ stacks for features we do not use, while nopath needs
only joints, links and primitive shapes. Parsing those ~200 lines ourselves keeps the dependency
list short and lets every error name the file and the element at fault. Pinocchio is used in the
tests as an independent forward-kinematics oracle.

Conventions (the paper's, see ``reference/paper_scenes/NOTES.md``):

* Joints: ``revolute``, ``continuous``, ``prismatic`` and ``fixed``; the links form a kinematic
  tree (branching allowed) whose root is the one link that is never a child. A continuous joint
  has no limits (as in the URDF specification; a ``<limit>``'s lower/upper are ignored): its
  coordinate is an angle on a circle, stored in the cut interval [-pi, pi] with the two ends
  identified (:attr:`Robot.periodic`). :meth:`Robot.with_joint_limits` turns it into a bounded
  revolute joint when a scenario gives it limits.
* The configuration lists the moving joints in **file order**.
* Geometry comes from every ``<collision>`` element of a link (default) or, with
  ``geometry="visual"``, from each link's **first** ``<visual>`` only (the paper's convention).
  Primitives: box (full extents in the file, half extents stored), cylinder and capsule (axis
  local z; capsule ``length`` is the cylinder part), sphere. Zero sizes are accepted (the paper's
  files use zero-size boxes and spheres as placeholders on dummy links); they are kept as
  degenerate solids (points, segments), which is the literal reading of those files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from numba import njit, prange

from nopath.errors import InputError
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
        P = len(robot.primitives)
        self.prim_link = np.array([p.link for p in robot.primitives], dtype=np.int64).reshape(P)
        self.prim_kind = np.array([p.kind for p in robot.primitives], dtype=np.int64).reshape(P)
        self.prim_params = np.array([p.params for p in robot.primitives]).reshape(P, 4)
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
        q_idx = [j.q_index for j in self.joints if j.moving]
        if q_idx != list(range(len(q_idx))):
            raise InputError(f"{self.source}: moving joints must be numbered 0.. in file order")
        for p in self.primitives:
            if not 0 <= p.link < L:
                raise InputError(f"{self.source}: primitive refers to unknown link {p.link}")
        _ = self._tree_order  # validates the tree (one root, no cycles)

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        geometry: str = "collision",
        base_pose=None,
    ) -> Robot:
        """Read a robot from a URDF file.

        Args:
            path: URDF file.
            geometry: ``"collision"`` (every ``<collision>`` of each link) or ``"visual"`` (the
                first ``<visual>`` of each link, the paper's convention).
            base_pose: pose of the root link in the world: ``None`` (identity), a (4, 4)
                matrix, or a pair ``(xyz (3,), rpy (3,))``.

        Raises:
            InputError: unreadable file, XML error, unsupported or malformed element; the
                message names the file and the joint, link or element.
        """
        name, source, links, joints, prims = parse_urdf(Path(path), geometry)
        return cls(
            name=name,
            source=source,
            link_names=links,
            joints=joints,
            primitives=prims,
            base_pose=base_pose_arg(base_pose),
        )

    # ------------------------------------------------------------------ properties

    @property
    def dof(self) -> int:
        """Number of moving joints (length of a configuration vector)."""
        return sum(1 for j in self.joints if j.moving)

    @property
    def moving_joints(self) -> tuple[Joint, ...]:
        """Moving joints in configuration order (= file order)."""
        return tuple(j for j in self.joints if j.moving)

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
        """(dof,) bool: True for continuous joints (their coordinate wraps at -pi / pi)."""
        return np.array([j.periodic for j in self.moving_joints], dtype=bool)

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
    def rigid_groups(self) -> tuple[int, ...]:
        """Per link, the index of its rigid body: links joined by fixed joints share one.

        Groups are numbered in tree order (the root's group is 0).
        """
        group = [-1] * len(self.link_names)
        n = 0
        for i in self._tree_order:
            k = self._parent_joint[i]
            if k >= 0 and not self.joints[k].moving:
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
        """
        group = self.rigid_groups
        joined = set()
        for j in self.joints:
            if j.moving:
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
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(
                    f"{self.source}: joint {name!r}: limits must be finite with lower < upper, "
                    f"got [{lo}, {hi}]"
                )
        joints = []
        for j in self.joints:
            if j.name in limits:
                lo, hi = limits[j.name]
                jtype = "revolute" if j.type == "continuous" else j.type
                j = Joint(j.name, jtype, j.parent, j.child, j.origin, j.axis, lo, hi, j.q_index)
            joints.append(j)
        return Robot(
            name=self.name,
            source=self.source,
            link_names=self.link_names,
            joints=tuple(joints),
            primitives=self.primitives,
            base_pose=self.base_pose,
        )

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
            np.ascontiguousarray(Q_arr),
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

    def sigma_max(self, lower=None, upper=None) -> float:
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
        """
        lo = self.lower if lower is None else np.asarray(lower, dtype=np.float64)
        hi = self.upper if upper is None else np.asarray(upper, dtype=np.float64)
        if lo.shape != (self.dof,) or hi.shape != (self.dof,):
            raise InputError(f"sigma_max: lower/upper must have shape ({self.dof},)")
        out = np.zeros((len(self.primitives), self.dof))
        for n, prim in enumerate(self.primitives):
            # Walk from the primitive's link up to the root, accumulating the distance bound.
            reach = float(np.linalg.norm(prim.pose[:3, 3])) + prim.bounding_radius
            link = prim.link
            while (k := self._parent_joint[link]) >= 0:
                j = self.joints[k]
                if j.type == "prismatic":
                    out[n, j.q_index] = 1.0
                    reach += max(abs(lo[j.q_index]), abs(hi[j.q_index]))
                elif j.moving:
                    out[n, j.q_index] = reach
                # The joint frame sits at its origin translation in the parent frame.
                reach += float(np.linalg.norm(j.origin[:3, 3]))
                link = j.parent
        return out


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
