"""Displacement bounds for proofs: how far a robot primitive can move per unit joint motion.

A proof covers a surface of configurations by small cells and needs, per cell, an upper bound on
how much a pair's signed distance can change inside it. For convex solids the signed distance
(penetration depth included) is 1-Lipschitz in the Hausdorff distance of the moved solids, so it
changes by at most the sum of the two solids' largest point displacements; moving the joints
one at a time, a point of a primitive moves at most ``sum_j r_j |dq_j|`` with the per-joint
*reach* ``r_j`` computed here.

``r_j`` bounds, over every configuration, the distance of the primitive's points to joint
``j``'s axis (revolute) or is 1 (prismatic). Walking from the primitive up to the root, the part
of a point's offset that is fixed in the current link frame is kept exact (its component across
the axis is what counts), the rest is bounded by its length: rotations about an axis keep the
axial component and the length of the rest. This is tighter than
:meth:`nopath.model.Robot.primitive_reach` (which bounds distance to the joint origin, not to
the axis): 0.51 against 1.06 m for the base yaw of the 4-DOF arm's upper arm.
"""

from __future__ import annotations

import numpy as np

from nopath.cspace.signed_distance import SignedDistance
from nopath.model.kinds import spec as kind_spec
from nopath.model.robot import Robot


def _extreme_points(prim) -> tuple[np.ndarray, float]:
    """Points ``E`` (m, 3) in the link frame and a radius ``rho``: every point of the primitive
    is within ``rho`` of the convex hull of ``E`` (box corners; a capsule's or cylinder's axis
    ends; a sphere's centre; a convex hull's bounding box corners in its own frame, the box
    holding every vertex and so the hull; otherwise the centre and the bounding radius)."""
    R, t = prim.pose[:3, :3], prim.pose[:3, 3]
    points = kind_spec(prim.kind).extreme_points
    out = None if points is None else points(prim.params, prim.vertices, R, t)
    if out is not None:
        return out
    return t[None, :].copy(), float(prim.bounding_radius)


def _coupling(robot: Robot) -> list[tuple[int, float]]:
    """Per joint of ``robot.joints``: the coordinate that moves it and the rate (1 for a
    coordinate joint, the resolved multiplier for a mimic joint; ``(-1, 0)`` when fixed).

    Moving the joints one at a time (module docstring) works joint by joint, not coordinate by
    coordinate: a mimic joint turns by ``|m|`` times its coordinate's change, so its arm counts
    ``|m|`` times in that coordinate's column, beside the master's own."""
    out = []
    for j, (c, mult, _) in zip(robot.joints, robot._coupling, strict=True):
        if j.moving and not 0 <= c < robot.dof:
            raise ValueError(f"lever arms: joint {j.name} has no coordinate")
        out.append((int(c), float(mult)) if j.moving else (-1, 0.0))
    return out


def primitive_axis_reach(robot: Robot) -> np.ndarray:
    """(P, dof) per primitive and coordinate: the reach ``r_j`` (module docstring; a mimic
    joint adds ``|m|`` times its own to its coordinate's)."""
    coupling = _coupling(robot)
    lo, hi = robot.lower, robot.upper
    out = np.zeros((len(robot.primitives), robot.dof))
    parent_joint = robot._parent_joint
    for n, prim in enumerate(robot.primitives):
        exact, rest = _extreme_points(prim)  # fixed in the current link frame; slack
        link = prim.link
        while (k := parent_joint[link]) >= 0:
            j = robot.joints[k]
            q, rate = coupling[k]
            R, t = j.origin[:3, :3], j.origin[:3, 3]
            a = np.asarray(j.axis, dtype=np.float64)
            if j.type == "prismatic":
                out[n, q] += abs(rate)
                if j.mimic is None:
                    travel = (j.lower, j.upper)
                else:  # the mimic joint's travel over its coordinate's range
                    off = robot._coupling[k][2]
                    travel = sorted((rate * lo[q] + off, rate * hi[q] + off))
                mid = 0.5 * (travel[0] + travel[1])
                exact = t + (exact + mid * a) @ R.T
                rest += 0.5 * abs(travel[1] - travel[0])
            elif j.moving:
                axial = exact @ a
                across = exact - axial[:, None] * a
                out[n, q] += abs(rate) * (float(np.max(np.linalg.norm(across, axis=1))) + rest)
                # after the rotation only the distance to a point of the axis is known
                c = 0.5 * (axial.min() + axial.max())
                rest += float(np.max(np.linalg.norm(exact - c * a, axis=1)))
                exact = (t + R @ (c * a))[None, :]
            else:  # fixed: the points stay exact
                exact = t + exact @ R.T
            link = j.parent
    return out


def pair_reach(sd: SignedDistance) -> np.ndarray:
    """(J, dof) per q-dependent pair of ``sd`` (:attr:`SignedDistance.dynamic_pairs` order): a
    pair's signed distance changes by at most ``sum_j reach[j] |dq_j|`` between two
    configurations (robot primitive's reach; both primitives' for a self pair)."""
    r = primitive_axis_reach(sd.robot)
    rows = [r[a] + (r[b] if is_self else 0.0) for a, b, is_self in sd.dynamic_pairs]
    return np.array(rows, dtype=np.float64).reshape(-1, sd.robot.dof)


class LocalReach:
    """Per-pair reach at a configuration: the exact lever arms of the pair's primitives at ``c``.

    Moving the joints from ``c`` to ``x`` one at a time, root first, a joint turns while every
    joint after it is still at ``c``; a point's distance to that joint's axis depends only on
    those later joints, so it is the distance at ``c``. Hence a point moves at most
    ``sum_j rho_j(c) |x_j - c_j|`` with ``rho_j(c)`` the largest distance of the primitive's
    points to joint ``j``'s axis at ``c`` (1 for a prismatic joint), for every ``x``: no second-
    order term, no worst case over the box.
    """

    def __init__(self, sd: SignedDistance):
        robot = sd.robot
        coupling = _coupling(robot)
        self.robot = robot
        self.pairs = sd.dynamic_pairs
        self.dof = robot.dof
        prims = sorted({a for a, _, _ in self.pairs} | {b for _, b, s in self.pairs if s})
        self.prims = prims
        self.index = {p: i for i, p in enumerate(prims)}
        pts, rest, links = [], [], []
        for p in prims:
            prim = robot.primitives[p]
            E, rho = _extreme_points(prim)
            # back into the primitive's frame-free link coordinates (already link frame)
            pad = np.repeat(E[-1:], 8 - len(E), axis=0) if len(E) < 8 else E[:0]
            pts.append(np.concatenate([E, pad]))
            rest.append(rho)
            links.append(prim.link)
        self.points = np.array(pts).reshape(len(prims), 8, 3)  # link frame
        self.rest = np.array(rest)
        self.links = np.array(links, dtype=np.int64)
        # ancestor moving joints of each primitive's link: (joint index, q index, prismatic)
        self.ancestors = []
        for p in prims:
            link, chain = robot.primitives[p].link, []
            while (k := robot._parent_joint[link]) >= 0:
                j = robot.joints[k]
                if j.moving:
                    q, rate = coupling[k]
                    chain.append((j.child, q, j.type == "prismatic", np.asarray(j.axis), rate))
                link = j.parent
            self.ancestors.append(chain)
        self.npoints = np.array(
            [len(_extreme_points(robot.primitives[p])[0]) for p in prims], dtype=np.int64
        )
        C = max([len(c) for c in self.ancestors] + [1])
        P = len(prims)
        ch_link = np.zeros((P, C), np.int64)
        ch_q = np.zeros((P, C), np.int64)
        ch_prism = np.zeros((P, C), np.bool_)
        ch_axis = np.zeros((P, C, 3))
        ch_mult = np.zeros((P, C))
        for i, chain in enumerate(self.ancestors):
            for c, (child, q, prism, axis, rate) in enumerate(chain):
                ch_link[i, c], ch_q[i, c], ch_prism[i, c], ch_axis[i, c] = child, q, prism, axis
                ch_mult[i, c] = rate
        nchain = np.array([len(c) for c in self.ancestors], dtype=np.int64)
        self.chain = (ch_link, ch_q, ch_prism, ch_axis, ch_mult, nchain)

    def prim_reach(self, C: np.ndarray, chunk: int = 100_000) -> np.ndarray:
        """(N, dof) configurations -> (N, P_used, dof) lever arms ``rho_j(c)``."""
        from nopath.proof._kernels import lever_arms

        N = C.shape[0]
        out = np.zeros((N, len(self.prims), self.dof))
        for s in range(0, N, chunk):
            T = self.robot.fk(C[s : s + chunk])  # (n, L, 4, 4)
            lever_arms(
                T, self.links, self.points, self.npoints, self.rest, *self.chain, out[s : s + chunk]
            )
        return out

    def pair_reach(self, C: np.ndarray, pair: np.ndarray) -> np.ndarray:
        """(N, dof) configurations and (N,) pair indices (-1: none) -> (N, dof) reach rows."""
        R = self.prim_reach(C)
        rows = np.arange(len(C))
        out = np.zeros((len(C), self.dof))
        ok = pair >= 0
        a = np.array([self.index[x] for x, _, _ in self.pairs] + [0], dtype=np.int64)
        b = np.array([self.index[y] if s else -1 for _, y, s in self.pairs] + [-1], dtype=np.int64)
        pa, pb = a[np.where(ok, pair, -1)], b[np.where(ok, pair, -1)]
        out[ok] = R[rows[ok], pa[ok]]
        sel = ok & (pb >= 0)
        out[sel] += R[rows[sel], pb[sel]]
        return out
