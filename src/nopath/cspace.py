"""The configuration-space signed distance ``sdf(q)`` of a robot among named obstacles.

``sdf(q) = min`` over (robot primitive, obstacle) of :func:`nopath.geometry.pair_separation`,
with the argmin obstacle's index (DESIGN §1, §6). C_obs = {q : sdf(q) <= 0}. The sign is exact
(it is the sign of the closest pair, and every pair's sign is exact); the value is the exact
minimum of the pair values, which for pairs with a closed form is the Euclidean distance and for
box-box pairs a lower bound of it outside contact.

Self-collision is not modelled (the paper's convention).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from nopath._cspace_kernels import sdf_kernel, sdf_kernel_serial, static_min
from nopath.errors import InputError
from nopath.robot import Robot
from nopath.scene import Scene

#: Configurations per parallel work item: big enough to amortise the per-block scratch arrays
#: and scheduling, small enough to balance load over cores for batches of a few thousand.
DEFAULT_BLOCK = 64

#: The kernel's cull bounds use bounding radii inflated by this factor (and CULL_RADIUS_ABS_M):
#: a bound computed in floating point must not exceed the exact pair value through rounding in
#: its few products, or a pair slightly below the minimum could be skipped (a sign error when
#: both are next to zero). Inflating a radius only weakens the bound (more pairs evaluated).
CULL_RADIUS_REL = 1e-9
#: Absolute part of the inflation (metres); covers rounding at poses up to ~1 km from the origin.
CULL_RADIUS_ABS_M = 1e-12

#: Batches smaller than this run on the calling thread: waking the thread pool costs far more
#: than a few hundred configurations (measured 8 ms per call on a loaded 2-core machine).
SERIAL_MAX = 8192


@dataclass(frozen=True)
class SignedDistance:
    """``sdf(Q) -> (values, obstacle_ids)`` for one robot in one scene; callable as ``fn(Q)``."""

    robot: Robot
    """The robot (kinematics and primitive geometry)."""
    scene: Scene
    """The named obstacles; obstacle ids index :attr:`Scene.obstacles`."""
    block: int = DEFAULT_BLOCK
    """Configurations per parallel work item of the kernel."""

    def __post_init__(self) -> None:
        if not isinstance(self.robot, Robot):
            raise InputError(f"robot must be a Robot, got {type(self.robot).__name__}")
        if not isinstance(self.scene, Scene):
            raise InputError(f"scene must be a Scene, got {type(self.scene).__name__}")
        if not isinstance(self.block, int) or self.block < 1:
            raise InputError(f"block must be a positive int, got {self.block!r}")
        _ = self._tables  # build (and validate) eagerly

    # ------------------------------------------------------------------ properties

    @property
    def dof(self) -> int:
        """Dimension of the configuration space."""
        return self.robot.dof

    @property
    def lower(self) -> np.ndarray:
        """Lower corner (dof,) of the C-space box (joint limits)."""
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper corner (dof,) of the C-space box (joint limits)."""
        return self.robot.upper

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """Obstacle names; ``obstacle_ids`` returned by :meth:`sdf` index this tuple."""
        return self.scene.names

    @cached_property
    def sigma_max(self) -> float:
        """Bound on ``||d x / d q||_2`` for every robot geometry point (see Robot.sigma_max)."""
        return self.robot.sigma_max()

    @property
    def rho_min(self) -> float:
        """Thinnest obstacle width (smallest full extent / diameter; inf for halfspaces only)."""
        return self.scene.rho_min

    # ------------------------------------------------------------------ evaluation

    def sdf(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance of configurations ``Q`` (N, dof).

        Returns:
            ``(values (N,) float64, obstacle_ids (N,) int32)``: the minimum pair separation
            (> 0 free, <= 0 in C_obs) and the index of the obstacle achieving it (-1 when the
            scene is empty or the robot has no geometry; the value is then +inf).
        """
        return self._evaluate(Q, cull=True)

    __call__ = sdf

    def _evaluate(self, Q, cull: bool) -> tuple[np.ndarray, np.ndarray]:
        Q_arr = np.asarray(Q, dtype=np.float64)
        if Q_arr.ndim != 2 or Q_arr.shape[1] != self.dof:
            raise InputError(f"sdf: Q must have shape (N, {self.dof}), got {np.shape(Q)}")
        if not np.all(np.isfinite(Q_arr)):
            raise InputError("sdf: Q contains non-finite values")
        Q_arr = np.ascontiguousarray(Q_arr)
        N = Q_arr.shape[0]
        values = np.empty(N, dtype=np.float64)
        ids = np.empty(N, dtype=np.int32)
        if N == 0:
            return values, ids
        t = self._tables
        k = self.robot._tables
        kernel = sdf_kernel if N >= SERIAL_MAX else sdf_kernel_serial
        kernel(
            Q_arr,
            k.order,
            k.parent,
            k.jtype,
            k.qidx,
            k.origin_R,
            k.origin_t,
            k.axis,
            t["m_link"],
            t["m_kind"],
            t["m_params"],
            t["m_R"],
            t["m_t"],
            t["m_rad"],
            t["o_kind"],
            t["o_params"],
            t["o_R"],
            t["o_t"],
            t["o_rad"],
            t["o_n"],
            t["o_off"],
            t["static_val"],
            t["static_id"],
            self.block,
            cull,
            values,
            ids,
        )
        return values, ids

    @cached_property
    def _tables(self) -> dict:
        """Obstacle and moving-primitive tables, and the precomputed fixed-geometry minimum."""
        from nopath.geometry import HALFSPACE, bounding_radius

        k = self.robot._tables
        obs = self.scene.obstacles
        O = len(obs)
        o_kind = np.array([o.kind for o in obs], dtype=np.int64).reshape(O)
        o_params = np.array([o.params for o in obs], dtype=np.float64).reshape(O, 4)
        o_R = np.array([o.R for o in obs], dtype=np.float64).reshape(O, 3, 3)
        o_t = np.array([o.t for o in obs], dtype=np.float64).reshape(O, 3)
        o_rad = np.array(
            [bounding_radius(o.kind, o.params) for o in obs], dtype=np.float64
        ).reshape(O)
        o_rad = o_rad * (1.0 + CULL_RADIUS_REL) + CULL_RADIUS_ABS_M
        o_n = np.ascontiguousarray(o_R[:, :, 2])
        o_off = np.einsum("oi,oi->o", o_n, o_t)
        o_off[o_kind != HALFSPACE] = 0.0

        moving = k.prim_moving
        static = ~moving
        # Fixed primitives: their world pose does not depend on q (any q gives it).
        s_idx = np.flatnonzero(static)
        static_val, static_id = math.inf, -1
        if s_idx.size and O:
            T = self.robot.fk(np.zeros((1, self.dof)))[0]
            links = k.prim_link[s_idx]
            s_R = np.einsum("sij,sjk->sik", T[links, :3, :3], k.prim_R[s_idx])
            s_t = np.einsum("sij,sj->si", T[links, :3, :3], k.prim_t[s_idx]) + T[links, :3, 3]
            static_val, static_id = static_min(
                k.prim_kind[s_idx],
                np.ascontiguousarray(k.prim_params[s_idx]),
                np.ascontiguousarray(s_R),
                np.ascontiguousarray(s_t),
                o_kind,
                o_params,
                o_R,
                o_t,
            )
        m_idx = np.flatnonzero(moving) if O else np.zeros(0, dtype=np.int64)
        return {
            "m_link": np.ascontiguousarray(k.prim_link[m_idx]),
            "m_kind": np.ascontiguousarray(k.prim_kind[m_idx]),
            "m_params": np.ascontiguousarray(k.prim_params[m_idx]),
            "m_R": np.ascontiguousarray(k.prim_R[m_idx]),
            "m_t": np.ascontiguousarray(k.prim_t[m_idx]),
            "m_rad": np.ascontiguousarray(
                k.prim_radius[m_idx] * (1.0 + CULL_RADIUS_REL) + CULL_RADIUS_ABS_M
            ),
            "o_kind": o_kind,
            "o_params": o_params,
            "o_R": o_R,
            "o_t": o_t,
            "o_rad": o_rad,
            "o_n": o_n,
            "o_off": o_off,
            "static_val": float(static_val),
            "static_id": int(static_id),
        }
