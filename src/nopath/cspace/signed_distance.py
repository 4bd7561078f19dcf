"""The configuration-space signed distance ``sdf(q)`` of a robot among named obstacles.

``sdf(q) = min`` over the *collision pairs* of the model of
:func:`nopath.geometry.pair_separation`, with the argmin pair's name (``docs/architecture.md`` §2).
C_obs = {q : sdf(q) <= 0}. The sign is exact (it is the sign of the closest pair, and every
pair's sign is exact); the value is the exact minimum of the pair values, which for pairs with
a closed form is the Euclidean distance and for box-box pairs a lower bound of it outside
contact.

The collision model (what a certificate is about):

* every (robot primitive, obstacle) pair, except the ``allowed`` (link, obstacle) contacts (a
  base standing on its table) and obstacles removed with :meth:`SignedDistance.without`;
* with ``self_collision`` (the default), every pair of primitives on two links that are not
  adjacent (:meth:`nopath.model.robot.Robot.adjacent_links`: same rigid body, or parent and child of
  one moving joint) and not ``allowed`` (e.g. an SRDF's ``disable_collisions``); its name is
  ``self:<link_a>/<link_b>`` (links in file order), so it can be a culprit like an obstacle.

The names that ids index are :attr:`SignedDistance.obstacle_names`: the scene's obstacles in
order, then the self-collision link pairs.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from nopath.cspace._kernels import pair_values, sdf_kernel, sdf_kernel_serial
from nopath.errors import InputError
from nopath.geometry import BOX, CONVEX, HALFSPACE, bounding_radius
from nopath.geometry.pairs import needs_gjk
from nopath.model.kinds import spec as kind_spec
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.tolerances import CULL_RADIUS_ABS_M, CULL_RADIUS_REL

#: Configurations per parallel work item: big enough to amortise the per-block scratch arrays
#: and scheduling, small enough to balance load over cores for batches of a few thousand.
DEFAULT_BLOCK = 64

#: Batches smaller than this run on the calling thread,
#: :func:`~nopath.cspace._kernels.sdf_kernel_serial` (the same loop built without the parallel
#: launch): waking the thread pool costs far more than a few hundred configurations (measured
#: 8 ms per call on a loaded 2-core machine), and a planner's motion check evaluates a few at a
#: time. The tracer's batches trace as fast either way (4dof-link3, scara-big: 1.00x and 0.99x
#: against the parallel build on one thread, medians of 4 traces).
SERIAL_MAX = 2048

#: The kernel bounds self pairs by the ball about each link's solids first (one bound per link
#: pair) when there are at least this many primitive pairs per link pair on average (the
#: Panda's sphere models: 12.6), else each pair by its own bound (the UR5-class arms: 1.85).
SELF_GROUP_MIN_PAIRS = 3

#: Prefix of self-collision pair names.
SELF_PREFIX = "self:"


def self_pair_name(robot: Robot, a: int, b: int) -> str:
    """Name of the self-collision pair of links ``a`` and ``b`` (file order)."""
    a, b = min(a, b), max(a, b)
    return f"{SELF_PREFIX}{robot.link_names[a]}/{robot.link_names[b]}"


@dataclass(frozen=True)
class CollidingPair:
    """One pair of solids in contact or interpenetrating at a configuration (diagnostics)."""

    link: str
    """Robot link of side A."""
    other: str
    """Obstacle name, or the other robot link (self-collision)."""
    value: float
    """Pair separation (<= 0)."""
    self_collision: bool
    """True when ``other`` is a robot link."""
    static: bool
    """True when the pair's relative pose does not depend on the configuration (it collides
    in every configuration)."""


@dataclass(frozen=True)
class SignedDistance:
    """``sdf(Q) -> (values, ids)`` for one robot in one scene; callable as ``fn(Q)``."""

    robot: Robot
    """The robot (kinematics and primitive geometry)."""
    scene: Scene
    """The named obstacles."""
    block: int = DEFAULT_BLOCK
    """Configurations per parallel work item of the kernel."""
    self_collision: bool = True
    """Check pairs of non-adjacent robot links (names ``self:<link_a>/<link_b>``)."""
    allowed: frozenset[tuple[str, str]] = field(default_factory=frozenset)
    """Pairs never checked: ``(link, obstacle)`` or ``(link, link)`` by name (either order)."""
    removed: frozenset[str] = field(default_factory=frozenset)
    """Obstacles left out of the model (see :meth:`without`); their ids stay reserved."""
    padding: float = 0.0
    """A safety margin in metres (MoveIt's padding; ``--clearance``): every value is the pair
    value minus ``padding``, so "collision" means closer than ``padding``. A verified path then
    keeps at least ``padding`` from everything. For two boxes the pair value is a
    separating-axis gap, at most their distance, so a padded box pair counts as colliding
    slightly early: the padded model is, if anything, stricter than the stated margin."""

    def __post_init__(self) -> None:
        if not isinstance(self.robot, Robot):
            raise InputError(f"robot must be a Robot, got {type(self.robot).__name__}")
        if not isinstance(self.scene, Scene):
            raise InputError(f"scene must be a Scene, got {type(self.scene).__name__}")
        if not isinstance(self.block, int) or self.block < 1:
            raise InputError(f"block must be a positive int, got {self.block!r}")
        object.__setattr__(self, "self_collision", bool(self.self_collision))
        pad = self.padding
        if isinstance(pad, bool) or not isinstance(pad, int | float | np.floating | np.integer):
            raise InputError(f"clearance (padding) must be a number of metres, got {pad!r}")
        if not (math.isfinite(float(pad)) and 0.0 <= float(pad) < 1e3):
            raise InputError(f"clearance (padding) must be >= 0 metres and finite, got {pad!r}")
        object.__setattr__(self, "padding", float(pad))
        object.__setattr__(self, "allowed", frozenset(_pair_key(p) for p in self.allowed))
        object.__setattr__(self, "removed", frozenset(self.removed))
        links = set(self.robot.link_names)
        obstacles = set(self.scene.names)
        for a, b in self.allowed:
            for x in (a, b):
                if x not in links and x not in obstacles:
                    raise InputError(
                        f"allowed collision [{a}, {b}]: {x!r} is neither a link of "
                        f"{self.robot.name} ({', '.join(self.robot.link_names)}) nor an obstacle"
                    )
            if a not in links and b not in links:
                raise InputError(f"allowed collision [{a}, {b}]: one side must be a robot link")
        unknown = sorted(self.removed - obstacles)
        if unknown:
            raise InputError(f"cannot remove unknown obstacle(s): {', '.join(unknown)}")
        _ = self._tables  # build (and validate) eagerly

    def without(self, names: Iterable[str]) -> SignedDistance:
        """The same model with the named obstacles removed (no recompilation, ids unchanged)."""
        return SignedDistance(
            self.robot,
            self.scene,
            block=self.block,
            self_collision=self.self_collision,
            allowed=self.allowed,
            removed=self.removed | frozenset(names),
            padding=self.padding,
        )

    # ------------------------------------------------------------------ properties

    @property
    def dof(self) -> int:
        """Dimension of the configuration space."""
        return self.robot.dof

    @property
    def lower(self) -> np.ndarray:
        """Lower corner (dof,) of the C-space box (joint limits; -pi for continuous joints)."""
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper corner (dof,) of the C-space box (joint limits; +pi for continuous joints)."""
        return self.robot.upper

    @property
    def periodic(self) -> np.ndarray:
        """(dof,) bool: coordinates that wrap (continuous joints)."""
        return self.robot.periodic

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """Names that ``ids`` index: the scene's obstacles, then the self-collision pairs."""
        return self._tables["names"]

    @cached_property
    def speed_bound(self) -> float:
        """Bound on ``||d x / d q||_2`` for every robot geometry point (see Robot.speed_bound)."""
        return self.robot.speed_bound()

    @cached_property
    def lipschitz(self) -> float:
        """Lipschitz bound of :meth:`clearance_bound` in ``q`` (Euclidean norm), for path checks.

        A pair's distance changes no faster than the relative speed of its two solids: at most
        ``s_a`` against an obstacle and ``s_a + s_b`` between two robot links, with ``s`` the
        per-primitive bounds of :meth:`nopath.model.robot.Robot.primitive_speed_bounds`. The maximum
        over the model's pairs is returned (0 when nothing moves).
        """
        return self._tables["lipschitz"]

    @property
    def rho_min(self) -> float:
        """Thinnest obstacle width (smallest full extent / diameter; inf for halfspaces only)."""
        return self.scene.rho_min

    @property
    def model(self) -> dict:
        """The collision model, as reported in certificates."""
        t = self._tables
        robot = self.robot
        out = {
            "self_collision": self.self_collision,
            "self_pairs": len(t["names"]) - len(self.scene),
            "allowed": sorted([list(p) for p in self.allowed]),
            "removed": sorted(self.removed),
        }
        hulls = sorted({robot.link_names[p.link] for p in robot.primitives if p.kind == CONVEX})
        if hulls and robot.mesh_decomposition is None:
            # a hull contains its mesh: free for the hull is free for the link, not conversely
            # (the key set is as before the decomposition option: proof digests of hull
            # models, which hash this dict, are unchanged)
            out["hull_links"] = hulls
        elif hulls:
            # convex pieces approximate the mesh: neither verdict transfers to the real link
            out["decomposed_links"] = hulls
            out["meshes"] = robot.mesh_decomposition.describe()
        if robot.locked:
            out["locked"] = dict(robot.locked)
        if robot.mimic_joints:
            out["mimic_joints"] = [j.name for j in robot.mimic_joints]
        if self.padding > 0:  # absent at 0: the proof digests of unpadded models are unchanged
            out["clearance"] = self.padding
        return out

    # ------------------------------------------------------------------ evaluation

    def sdf(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance of configurations ``Q`` (N, dof).

        Returns:
            ``(values (N,) float64, ids (N,) int32)``: the minimum pair separation (> 0 free,
            <= 0 in C_obs) and the index in :attr:`obstacle_names` of the pair achieving it (-1
            when the model has no pair; the value is then +inf).
        """
        return self._evaluate(Q, cull=True, clearance=False)

    __call__ = sdf

    def clearance_bound(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`sdf`, but every positive value is a guaranteed lower bound of the
        distance between the closest pair (:func:`nopath.geometry.pair_clearance`), as the
        witness path re-check needs. The sign can only differ from :meth:`sdf` inside the
        geometry kernels' undecided band (toward "in collision")."""
        return self._evaluate(Q, cull=True, clearance=True)

    def sdf_with_pairs(self, Q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sdf` and the argmin pair's index per configuration ((N,) int64: a row of
        :attr:`pair_reach`; -1 when the closest pair does not depend on q)."""
        return self._evaluate(Q, cull=True, clearance=False, pairs=True)

    @cached_property
    def dynamic_pairs(self) -> tuple[tuple[int, int, bool], ...]:
        """The q-dependent pairs in :meth:`sdf_with_pairs` order: ``(a, b, is_self)`` with ``a``
        an index in ``robot.primitives`` and ``b`` one in ``scene.obstacles`` (obstacle pairs,
        first) or in ``robot.primitives`` (self pairs)."""
        dyn = [(a, b, s) for a, b, s, st in self._tables["all_pairs"] if not st]
        return tuple([p for p in dyn if not p[2]] + [p for p in dyn if p[2]])

    @cached_property
    def pair_reach(self) -> np.ndarray:
        """(J, dof) per q-dependent pair (obstacle pairs, then self pairs, as
        :meth:`sdf_with_pairs` numbers them): how fast the pair's distance can change per unit
        motion of each joint alone (:meth:`nopath.model.Robot.primitive_reach` of its robot
        primitive, summed over both primitives of a self pair). A pair's signed distance changes
        by at most ``sum_j reach[j] |dq_j|`` between two configurations of the box."""
        t = self._tables
        reach = self.robot.primitive_reach()
        used = t["used"]
        rows = [reach[used[a]] for a in t["op_a"]]
        rows += [reach[used[a]] + reach[used[b]] for a, b in zip(t["sp_a"], t["sp_b"], strict=True)]
        return np.array(rows, dtype=np.float64).reshape(-1, self.dof)

    def _evaluate(self, Q, cull: bool, clearance: bool = False, pairs: bool = False):
        Q_arr = np.asarray(Q, dtype=np.float64)
        if Q_arr.ndim != 2 or Q_arr.shape[1] != self.dof:
            raise InputError(f"sdf: Q must have shape (N, {self.dof}), got {np.shape(Q)}")
        if not np.all(np.isfinite(Q_arr)):
            raise InputError("sdf: Q contains non-finite values")
        Q_arr = np.ascontiguousarray(Q_arr)
        N = Q_arr.shape[0]
        values = np.empty(N, dtype=np.float64)
        ids = np.empty(N, dtype=np.int32)
        pair = np.empty(N, dtype=np.int64)
        if N == 0:
            return (values, ids, pair) if pairs else (values, ids)
        t = self._tables
        k = self.robot._tables
        static = t["static_clear"] if clearance else t["static"]
        Q_arr = np.ascontiguousarray(self.robot._expand(Q_arr))  # mimic joints' values
        kernel = sdf_kernel_serial if N < SERIAL_MAX else sdf_kernel
        self._kernel(kernel, Q_arr, k, t, static, cull, clearance, values, ids, pair)
        if self.padding > 0:
            values -= self.padding
        return (values, ids, pair) if pairs else (values, ids)

    def _kernel(self, kernel, Q_arr, k, t, static, cull, clearance, values, ids, pair) -> None:
        kernel(Q_arr, *self._kernel_tables(k, t, static, cull, clearance), values, ids, pair)

    def _kernel_tables(self, k, t, static, cull, clearance) -> tuple:
        """The model kernels' arguments between ``Q`` and the outputs."""
        return (
            k.order, k.parent, k.jtype, k.qidx, k.origin_R, k.origin_t, k.axis,
            t["r_link"], t["r_kind"], t["r_params"], t["r_R"], t["r_t"], t["r_c"], t["r_e"],
            t["r_rad"], k.verts, t["o_kind"], t["o_params"], t["o_R"], t["o_t"], t["o_c"],
            t["o_e"], t["o_rad"], t["o_n"], t["o_off"], t["o_verts"], t["frames"], t["o_frame"],
            t["o_cf"], t["op_a"], t["op_b"], t["op_id"], t["sp_a"], t["sp_b"], t["sp_id"],
            t["sp_g"], t["g_a"], t["g_b"], t["g_ok"], t["lk_c"], t["lk_r"],
            static[0], static[1], self.block, cull, clearance, self._gjk,
        )  # fmt: skip

    def walk_tables(self, clearance: bool) -> tuple:
        """What the compiled motion walk (:func:`nopath.evidence._walk.walk_kernel`) needs to
        evaluate :meth:`clearance_bound` (``clearance`` True) or :meth:`sdf` itself:
        ``(tables, mim_c (M,) int64, mim_mult (M,), mim_off (M,), padding)``: the kernel's
        table arguments, each mimic joint's master coordinate, multiplier and offset (in
        ``Robot.mimic_joints`` order), and the padding subtracted from every value."""
        t = self._tables
        static = t["static_clear"] if clearance else t["static"]
        tables = self._kernel_tables(self.robot._tables, t, static, True, clearance)
        mim = self.robot.mimic_coupling
        mim_c = np.array([c for c, _, _ in mim], dtype=np.int64)
        mim_mult = np.array([m for _, m, _ in mim], dtype=np.float64)
        mim_off = np.array([o for _, _, o in mim], dtype=np.float64)
        return tables, mim_c, mim_mult, mim_off, float(self.padding)

    @cached_property
    def _gjk(self):
        """True when some q-dependent pair is decided by GJK/EPA, else None: the kernel for
        None is compiled without them (a first run of a model of primitives compiles in a
        fraction of the time)."""
        t = self._tables
        kinds_a = np.concatenate([t["r_kind"][t["op_a"]], t["r_kind"][t["sp_a"]]])
        kinds_b = np.concatenate([t["o_kind"][t["op_b"]], t["r_kind"][t["sp_b"]]])
        return True if needs_gjk(kinds_a, kinds_b) else None

    def colliding_pairs(self, q) -> list[CollidingPair]:
        """Every pair of the model in contact or interpenetrating at ``q`` (dof,), closest
        first (a diagnostic for start/goal configurations; evaluated pair by pair)."""
        q = np.asarray(q, dtype=np.float64).reshape(1, self.dof)
        t = self._tables
        k = self.robot._tables
        prims = self.robot.primitives
        T = self.robot.fk(q)[0]
        wR = np.array([T[p.link, :3, :3] @ p.pose[:3, :3] for p in prims]).reshape(-1, 3, 3)
        wt = np.array([T[p.link, :3, :3] @ p.pose[:3, 3] + T[p.link, :3, 3] for p in prims])
        wt = wt.reshape(-1, 3)
        rows = []
        for a, b, is_self, static in t["all_pairs"]:
            if is_self:
                kb, pb, Rb, tb = k.prim_kind[b], k.prim_params[b], wR[b], wt[b]
                vb = k.verts
            else:
                kb, pb, Rb, tb = t["o_kind"][b], t["o_params"][b], t["o_R"][b], t["o_t"][b]
                vb = t["o_verts"]
            out = np.empty(1)
            pair_values(
                k.prim_kind[a : a + 1], k.prim_params[a : a + 1], wR[a : a + 1], wt[a : a + 1],
                k.verts, np.array([kb]), pb[None], Rb[None], tb[None], vb, False,
                True if needs_gjk(k.prim_kind[a : a + 1], [kb]) else None, out,
            )  # fmt: skip
            v = float(out[0]) - self.padding
            if v <= 0:
                link = self.robot.link_names[prims[a].link]
                other = self.robot.link_names[prims[b].link] if is_self else self.scene.names[b]
                rows.append(CollidingPair(link, other, v, bool(is_self), static))
        rows.sort(key=lambda r: r.value)
        seen, out_rows = set(), []
        for r in rows:  # one row per (link, other)
            if (r.link, r.other) not in seen:
                seen.add((r.link, r.other))
                out_rows.append(r)
        return out_rows

    # ------------------------------------------------------------------ tables

    @cached_property
    def _tables(self) -> dict:
        """Solid tables, the pair lists of the model and the precomputed fixed-pair minimum."""
        robot = self.robot
        k = robot._tables
        obs = _obstacle_tables(self.scene)
        pairs, names, pid = self._model_pairs()
        dyn = [(a, b, s) for a, b, s, st in pairs if not st]
        fixed = [(a, b, s) for a, b, s, st in pairs if st]
        # Robot primitives used by the q-dependent pairs, re-indexed densely.
        used = sorted({a for a, _, _ in dyn} | {b for _, b, s in dyn if s})
        ridx = {p: i for i, p in enumerate(used)}

        def lists(self_pairs: bool):
            sel = [(a, b, si) for a, b, si in dyn if si == self_pairs]
            J = len(sel)
            pa = np.array([ridx[a] for a, _, _ in sel], dtype=np.int64).reshape(J)
            pb = np.array([ridx[b] if si else b for _, b, si in sel], dtype=np.int64).reshape(J)
            ids = np.array([pid(a, b, si) for a, b, si in sel], dtype=np.int64).reshape(J)
            return pa, pb, ids

        speed = robot.primitive_speed_bounds()
        lip = max((speed[a] + (speed[b] if s else 0.0) for a, b, s in dyn), default=0.0)
        u = np.array(used, dtype=np.int64)

        def rows(a):
            return np.ascontiguousarray(a[u]) if u.size else np.ascontiguousarray(a[:0])

        centre, half, radius = _enclosures(robot)

        tables = {
            "names": tuple(names),
            "all_pairs": tuple(pairs),
            "used": u,
            "r_link": rows(k.prim_link),
            "r_kind": rows(k.prim_kind),
            "r_params": rows(k.prim_params),
            "r_R": rows(k.prim_R),
            "r_t": rows(k.prim_t),
            "r_c": rows(centre),
            "r_e": rows(half),
            "r_rad": rows(radius * (1.0 + CULL_RADIUS_REL) + CULL_RADIUS_ABS_M),
            **obs,
            "lipschitz": float(lip),
        }
        for key, lst in (("op", lists(False)), ("sp", lists(True))):
            tables[f"{key}_a"], tables[f"{key}_b"], tables[f"{key}_id"] = lst
        tables.update(_link_balls(robot, u, centre, radius, tables["sp_a"], tables["sp_b"]))
        tables["static"], tables["static_clear"] = self._fixed_minimum(fixed, obs, pid)
        return tables

    def _model_pairs(self):
        """The model's pairs ``(a, b, is_self, static)``, the names and the name of a pair.

        Obstacle pairs first, in (primitive, obstacle) order, then self pairs in (primitive,
        primitive) order; ``static`` when the pair's relative pose never changes.
        """
        robot, obs = self.robot, self.scene.obstacles
        prims = robot.primitives
        moving = np.asarray(robot._tables.prim_moving, dtype=bool)
        lname = robot.link_names
        names = list(self.scene.names)
        pairs: list[tuple[int, int, bool, bool]] = []
        for a, pa in enumerate(prims):
            for b, ob in enumerate(obs):
                if ob.name in self.removed or _pair_key((lname[pa.link], ob.name)) in self.allowed:
                    continue
                pairs.append((a, b, False, not moving[a]))
        self_ids: dict[tuple[int, int], int] = {}
        if self.self_collision:
            for a, b, key in self._self_prim_pairs():
                self_ids.setdefault(key, -1)
                pairs.append((a, b, True, not (moving[a] or moving[b])))
            for key in sorted(self_ids):
                self_ids[key] = len(names)
                names.append(self_pair_name(robot, *key))

        def pid(a, b, is_self):
            if not is_self:
                return b
            la, lb = prims[a].link, prims[b].link
            return self_ids[(min(la, lb), max(la, lb))]

        return pairs, names, pid

    def _self_prim_pairs(self):
        """Primitive pairs ``(a, b, (link_a, link_b))`` on links checked for self-collision."""
        robot = self.robot
        prims = robot.primitives
        group = robot.rigid_groups
        adjacent = robot.adjacent_links()
        lname = robot.link_names
        for a, pa in enumerate(prims):
            for b in range(a + 1, len(prims)):
                la, lb = pa.link, prims[b].link
                key = (min(la, lb), max(la, lb))
                if la == lb or key in adjacent or group[la] == group[lb]:
                    continue
                if _pair_key((lname[la], lname[lb])) in self.allowed:
                    continue
                yield a, b, key

    def _fixed_minimum(self, fixed, obs: dict, pid):
        """``((value, id), (clearance, id))`` of the minimum over the pairs that do not depend
        on q (``(inf, -1)`` when there are none), evaluated once here."""
        if not fixed:
            return (math.inf, -1), (math.inf, -1)
        robot = self.robot
        k = robot._tables
        prims = robot.primitives
        T = robot.fk(np.zeros((1, robot.dof)))[0]
        wR = np.array([T[p.link, :3, :3] @ p.pose[:3, :3] for p in prims])
        wt = np.array([T[p.link, :3, :3] @ p.pose[:3, 3] + T[p.link, :3, 3] for p in prims])
        fa = np.array([a for a, _, _ in fixed], dtype=np.int64)
        side_b = [
            (k.prim_kind[b], k.prim_params[b], wR[b], wt[b])
            if s
            else (obs["o_kind"][b], obs["o_params"][b], obs["o_R"][b], obs["o_t"][b])
            for _, b, s in fixed
        ]
        is_self = np.array([s for _, _, s in fixed], dtype=bool)
        out = []
        for clear in (False, True):
            vals = np.empty(len(fixed))
            # self pairs read side B's hulls from the robot's vertex table, the others from the
            # obstacles'
            for sel, vb in ((is_self, k.verts), (~is_self, obs["o_verts"])):
                idx = np.flatnonzero(sel)
                if len(idx) == 0:
                    continue
                part = np.empty(len(idx))
                kinds_b = np.array([side_b[i][0] for i in idx], dtype=np.int64)
                pair_values(
                    np.ascontiguousarray(k.prim_kind[fa[idx]]),
                    np.ascontiguousarray(k.prim_params[fa[idx]]),
                    np.ascontiguousarray(wR[fa[idx]]),
                    np.ascontiguousarray(wt[fa[idx]]),
                    k.verts,
                    kinds_b,
                    np.array([side_b[i][1] for i in idx], dtype=np.float64),
                    np.array([side_b[i][2] for i in idx], dtype=np.float64),
                    np.array([side_b[i][3] for i in idx], dtype=np.float64),
                    vb,
                    clear,
                    True if needs_gjk(k.prim_kind[fa[idx]], kinds_b) else None,
                    part,
                )
                vals[idx] = part
            j = int(np.argmin(vals))
            out.append((float(vals[j]), int(pid(*fixed[j]))))
        return out[0], out[1]


def _obstacle_tables(scene: Scene) -> dict:
    """Structure-of-arrays tables of the obstacles (cull radii inflated, halfspace planes)."""
    obs = scene.obstacles
    O = len(obs)
    o_kind = np.array([o.kind for o in obs], dtype=np.int64).reshape(O)
    o_params = np.array([o.params for o in obs], dtype=np.float64).reshape(O, 4)
    o_R = np.array([o.R for o in obs], dtype=np.float64).reshape(O, 3, 3)
    o_t = np.array([o.t for o in obs], dtype=np.float64).reshape(O, 3)
    o_rad = np.array([bounding_radius(o.kind, o.params) for o in obs], dtype=np.float64)
    o_rad = o_rad.reshape(O) * (1.0 + CULL_RADIUS_REL) + CULL_RADIUS_ABS_M
    o_n = np.ascontiguousarray(o_R[:, :, 2])
    o_off = np.einsum("oi,oi->o", o_n, o_t)
    o_off[o_kind != HALFSPACE] = 0.0
    o_e = np.array([_primitive_half_extents(o.kind, o.params) for o in obs]).reshape(O, 3)
    # the distinct orientations of the boxes (frames), each box's frame and its centre in it
    frames: list[np.ndarray] = []
    o_frame = np.full(O, -1, dtype=np.int64)
    o_cf = np.zeros((O, 3))
    for n in np.flatnonzero(o_kind == BOX):
        same = [f for f, F in enumerate(frames) if np.array_equal(F, o_R[n])]
        if not same:
            same = [len(frames)]
            frames.append(o_R[n].copy())
        o_frame[n] = same[0]
        o_cf[n] = o_R[n].T @ o_t[n]
    return {
        "o_verts": np.empty((0, 3)),  # obstacles are primitives (no hulls yet)
        "o_kind": o_kind,
        "o_params": o_params,
        "o_R": o_R,
        "o_t": o_t,
        "o_c": o_t.copy(),  # bound centres (world): the primitives' origins
        "o_e": o_e,
        "frames": np.array(frames, dtype=np.float64).reshape(len(frames), 3, 3),
        "o_frame": o_frame,
        "o_cf": o_cf,
        "o_rad": o_rad,
        "o_n": o_n,
        "o_off": o_off,
    }


def _primitive_half_extents(kind: int, params) -> np.ndarray:
    """Half extents (3,) of a box about a primitive's origin, axes its own, that contains it
    (zeros for a halfspace; the kernel reads it for boxes and convex hulls only)."""
    return kind_spec(kind).half_extents(np.asarray(params, dtype=np.float64))


def _enclosures(robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per robot primitive (P rows): bound centre (P, 3) in the primitive's frame, half extents
    (P, 3) of a box about it (the primitive's axes) that contains the solid, and the radius (P,)
    of a ball about it that contains the solid (not yet inflated for the kernel's rounding).

    Primitive kinds: their origin and bounding radius. A convex hull: the centre of its
    vertices' bounding box in its frame, that box (rounded outward), and the largest vertex
    distance from the centre; both contain the hull far more tightly than a ball about the link
    origin when the mesh sits off it.
    """
    P = len(robot.primitives)
    centre = np.zeros((P, 3))
    half = np.zeros((P, 3))
    radius = np.array([p.bounding_radius for p in robot.primitives], dtype=np.float64).reshape(P)
    for n, p in enumerate(robot.primitives):
        if p.kind != CONVEX:
            half[n] = _primitive_half_extents(p.kind, p.params)
            continue
        V = np.asarray(p.vertices, dtype=np.float64).reshape(-1, 3)
        lo, hi = V.min(axis=0), V.max(axis=0)
        c = 0.5 * (lo + hi)
        e = np.maximum(hi - c, c - lo)
        # outward by a few units of rounding: every vertex inside in exact arithmetic
        e = np.nextafter(np.nextafter(e * (1.0 + 1e-12), np.inf), np.inf)
        centre[n] = c
        half[n] = e
        r = float(np.sqrt(np.max(np.einsum("ij,ij->i", V - c, V - c))))
        radius[n] = min(r * (1.0 + 1e-12) + 1e-15, radius[n] + float(np.linalg.norm(c)))
    return centre, half, radius


def _link_balls(robot: Robot, used, centre, radius, sp_a, sp_b) -> dict:
    """The self pairs' link-pair groups (the kernel's coarse self-pair bounds).

    ``sp_g[j]``: the group of self pair ``j`` (its two links ``g_a``/``g_b``, in order of
    first appearance); ``g_ok``: False for a group holding a box-box pair (a ball bound is no
    lower bound of a SAT value); per link (all links, unused ones unread) a ball centre
    ``lk_c`` in the link frame and radius ``lk_r`` (inflated as the cull radii) containing
    the bounding ball of each of its primitives in some self pair.
    """
    k = robot._tables
    L = len(robot.link_names)
    link = k.prim_link[used] if len(used) else np.zeros(0, dtype=np.int64)
    # each primitive's bound centre in its link's frame, and its ball radius about it
    pc = np.array([k.prim_R[p] @ centre[p] + k.prim_t[p] for p in used]).reshape(-1, 3)
    pr = radius[used] if len(used) else np.zeros(0)
    members: dict[int, set[int]] = {}
    groups: dict[tuple[int, int], int] = {}
    sp_g = np.empty(len(sp_a), dtype=np.int64)
    box_box: set[int] = set()
    for j, (a, b) in enumerate(zip(sp_a, sp_b, strict=True)):
        key = (int(link[a]), int(link[b]))
        g = groups.setdefault(key, len(groups))
        sp_g[j] = g
        members.setdefault(key[0], set()).add(int(a))
        members.setdefault(key[1], set()).add(int(b))
        if k.prim_kind[used[a]] == BOX and k.prim_kind[used[b]] == BOX:
            box_box.add(g)
    lk_c = np.zeros((L, 3))
    lk_r = np.zeros(L)
    for lnk, ps in members.items():
        idx = np.array(sorted(ps))
        lo = np.min(pc[idx] - pr[idx, None], axis=0)
        hi = np.max(pc[idx] + pr[idx, None], axis=0)
        c = 0.5 * (lo + hi)
        r = float(np.max(np.linalg.norm(pc[idx] - c, axis=1) + pr[idx]))
        lk_c[lnk] = c
        lk_r[lnk] = r * (1.0 + CULL_RADIUS_REL) + CULL_RADIUS_ABS_M
    G = len(groups)
    keys = sorted(groups, key=groups.get)
    if len(sp_a) < SELF_GROUP_MIN_PAIRS * G:
        # few pairs per link pair: one group whose ball bound is never used (-inf), so that
        # the kernel bounds every self pair up front (the coarse pass would not pay)
        return {
            "sp_g": np.zeros(len(sp_a), dtype=np.int64),
            "g_a": np.zeros(min(G, 1), dtype=np.int64),
            "g_b": np.zeros(min(G, 1), dtype=np.int64),
            "g_ok": np.zeros(min(G, 1), dtype=np.bool_),
            "lk_c": lk_c,
            "lk_r": lk_r,
        }
    return {
        "sp_g": sp_g,
        "g_a": np.array([a for a, _ in keys], dtype=np.int64).reshape(G),
        "g_b": np.array([b for _, b in keys], dtype=np.int64).reshape(G),
        "g_ok": np.array([g not in box_box for g in range(G)], dtype=np.bool_).reshape(G),
        "lk_c": lk_c,
        "lk_r": lk_r,
    }


def _pair_key(p) -> tuple[str, str]:
    """An unordered name pair as a sorted tuple (validated to be two strings)."""
    try:
        a, b = p
    except (TypeError, ValueError):
        raise InputError(f"an allowed collision must be a pair [a, b], got {p!r}") from None
    if not (isinstance(a, str) and isinstance(b, str) and a and b):
        raise InputError(f"an allowed collision must be two names, got {p!r}")
    return (a, b) if a <= b else (b, a)
