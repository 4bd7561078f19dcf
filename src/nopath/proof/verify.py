"""The independent verifier of exported infeasibility proofs (``nopath verify PROOF.json``).

A proof file (:mod:`nopath.proof.export`) claims that no continuous path from start to goal
inside the joint-limit box avoids collision. This module re-checks that claim from the file
and the scenario alone. It shares with nopath only what names the question: the scenario
parser (robot joints and primitives, obstacles, start, goal and limits as *data*), the
collision model's pair list (``SignedDistance.dynamic_pairs``, ``.model``) and the digest
function. Everything that decides the answer is written here again: the lattice and its
Freudenthal simplices, the refinement of a simplex into its halves, forward kinematics, lever
arms, the closure and parity walks, and every distance, which comes from coal (not from
nopath's geometry kernels).

What is checked (each a :class:`Check` of the report):

``format``   the file's format, version, fields and array shapes.
``digest``   the file's digest equals :func:`~nopath.proof.export.model_digest` of the scenario
             (robot, obstacles, pairs, box, endpoints), and the file's box, start, goal and
             path endpoints are the scenario's.
``pairs``    the file's pairs are the model's q-dependent pairs, of kinds coal can evaluate.
``values``   each recorded vertex value is coal's signed distance of its recorded pair at the
             vertex (clipped into the box) within ``1e-6 (1 + |v|)`` m, or a bound of the same
             sign and at most its magnitude (nopath's box-box gaps, capsule-box depths): an
             integrity check, since the values only choose the surface.
``mixed``    every simplex of ``T`` has vertices of both labels, all in the vertex table.
``closure``  across every mixed facet of a simplex of ``T`` lies a simplex of ``T``, unless the
             facet lies outside the box.
``parity``   the polyline ``path`` (inside the box) crosses ``S ∩ T`` an odd number of times,
             with no breakpoint on the surface.
``cover``    every cell that meets ``S`` inside the box is a leaf of the file's refinement, or
             its halves that do are covered in turn; every leaf so reached has bound ``< 0``.

Why it is a proof. Write ``g = value + epsilon`` at the lattice vertices; a vertex is *inside*
when ``g <= 0``. ``S`` is the zero set of the piecewise-linear interpolant of ``g`` on the
simplices of ``T`` (to break ties, read ``g`` at an inside vertex as ``g - δ`` for a tiny
``δ > 0``; every test below has room for it). Each simplex's piece of ``S`` has its boundary in
the simplex's mixed facets. By closure each mixed facet inside the box is shared by two
simplices of ``T``, so mod 2 the pieces' boundaries cancel there: ``S ∩ box`` is a mod-2 cycle
relative to the outside of the box. A path from start to goal inside the box, followed by the
polyline backwards, is a loop in the (convex, hence contractible) box, so it meets ``S`` an
even number of times; the polyline meets it an odd number of times (parity), so the path meets
``S`` inside the box.

Every point of ``S`` inside the box is in collision (cover). Take a cell (a simplex of ``T`` or
one of its iterated halves) with vertices ``v_i``, ``c_i = clip(v_i)`` into the box, ``p_i`` a
model pair with coal's value ``m_i = sd_p(c_i)`` and ``rho_ij`` the lever arms of ``p_i``'s
robot primitive(s) at ``c_i``. Move the joints from ``c_i`` to ``x`` one at a time from the
root of the primitive's chain outward: while joint ``j`` turns, the joints after it are still at
``c_i``, and a point's distance to joint ``j``'s axis depends only on those, so it is the
distance at ``c_i``; a point of the primitive therefore moves at most ``sum_j rho_ij |x_j -
c_ij|`` (``rho = 1`` for a prismatic joint, ``0`` for a joint that does not move the primitive;
for a self pair both primitives' arms add up). The signed distance of two convex solids (depth
included) changes by at most the largest point displacement (it is ``max_u -h(u)`` of their
Minkowski difference, and support functions move by at most that much), and the model's
signed distance is the minimum over pairs, so ``sd(x) <= m_i + sum_j rho_ij |x_j - c_ij|`` for
every ``i``. For ``x`` in the box, ``|x_j - c_ij| <= |x_j - v_ij|`` (clipping moves ``c_i``
toward ``x``). With ``x = sum_i b_i v_i`` (barycentric ``b``), averaging the ``d + 1`` bounds
with weights ``b_i`` gives ``sd(x) <= m_PL(x) + sum_j max_i rho_ij · sum_i b_i |x_j - v_ij|``,
and the mean absolute deviation ``sum_i b_i |x_j - v_ij|`` of numbers spread over ``w_j`` (the
cell's extent in coordinate ``j``) is at most ``w_j / 2``. The interpolant ``m_PL`` of the
``m_i`` is linear on the cell, and ``S ∩ cell`` is the polytope cut from the cell by the linear
interpolant of ``g`` on the root simplex, whose vertices lie on the cell's edges with strictly
opposite ``g`` (or at cell vertices with ``g ≈ 0``); so its largest value on ``S ∩ cell`` is
the largest at those points. Hence the bound; it is negative on every covered cell, so
``sd < 0`` there. A cell whose vertices all lie beyond one face of the box misses the box, and
one whose ``g`` values are all above a tolerance (or all below minus it) misses ``S``; only
those are skipped.

What is trusted: coal's signed distances (requested at GJK/EPA tolerance ``1e-9``; an EPA
failure, ``-DBL_MAX`` or non-finite, is never used as a value), floating-point rounding
(negligible beside the prover's ``1e-4`` m margin), and that the scenario file is the question
the user means (the digest ties the proof to it).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from nopath._optional import require
from nopath.errors import InputError
from nopath.proof.export import FORMAT, VERSION, model_digest, read_proof, unpack

#: Kinds of primitives the verifier evaluates with coal.
KINDS = ("box", "sphere", "capsule", "cylinder")

#: Deepest refinement level a leaf may have (7 bits per level in an int64 code).
MAX_LEVEL = 8

#: Bits per refinement level in a leaf code.
CODE_BITS = 7

#: A recorded vertex value must agree with coal's value of its pair within
#: ``VALUE_TOL * (1 + |value|)`` m (coal runs at 1e-9; nopath's kernels are exact or tighter).
VALUE_TOL = 1e-6

#: A cell meets ``S`` unless all its interpolated ``g`` values are above ``+tol`` or all below
#: ``-tol``, with ``tol = SURFACE_TOL * max(1, max |g|)``; vertices with ``|g| <= tol`` count as
#: points of ``S`` in the bound. A larger value only makes the check demand more.
SURFACE_TOL = 1e-9

#: A parity breakpoint inside ``T`` with ``|g| < DEGENERATE_TOL * max(1, max |g|)`` makes the
#: crossing count undecidable: the check fails.
DEGENERATE_TOL = 1e-12

#: coal's GJK/EPA tolerances and iteration limits.
COAL_TOL = 1e-9
COAL_MAX_ITER = 2000

#: Cells per batch of the cover check.
_CHUNK = 100_000

#: Most cells halved by the cover check without a leaf of the file below them (cells whose
#: surface part lies outside the box need this; a file missing cells makes it grow).
_ORPHANS = 2_000_000


@dataclass(frozen=True)
class Check:
    """One step of the verification."""

    name: str
    ok: bool
    detail: str

    def to_dict(self) -> dict:
        return {"name": self.name, "ok": self.ok, "detail": self.detail}


@dataclass(frozen=True)
class VerifyReport:
    """What :func:`verify_proof` found; ``ok`` only when every check passed."""

    ok: bool
    checks: tuple[Check, ...]
    cells: int = 0
    """Cells whose bound was checked (leaves of the refinement reached by the cover)."""
    worst_bound: float = math.nan
    """Largest upper bound of the signed distance over a checked cell (m; < 0 when proven)."""
    seconds: float = 0.0
    coal_version: str = ""
    scenario: str = ""
    """The scenario's name."""
    model: dict = field(default_factory=dict)
    """The collision model the proof is about (the scenario's ``SignedDistance.model``)."""
    pairs: int = 0
    """Pairs of the collision model that depend on the configuration."""

    @property
    def failed(self) -> Check | None:
        """The first failed check (None when the proof holds)."""
        return next((c for c in self.checks if not c.ok), None)

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "checks": [c.to_dict() for c in self.checks],
            "cells": self.cells,
            "worst_bound": None if math.isnan(self.worst_bound) else self.worst_bound,
            "seconds": round(self.seconds, 3),
            "coal_version": self.coal_version,
            "scenario": self.scenario,
            "model": dict(self.model),
            "pairs": self.pairs,
        }


class _Failed(Exception):
    """A check failed in a way that stops the checks that depend on it."""


# ---------------------------------------------------------------------- the entry point


def verify_proof(
    path_or_doc,
    scenario=None,
    *,
    progress: Callable[[str], None] | None = None,
    check_digest: bool = True,
) -> VerifyReport:
    """Re-check an exported proof from scratch (module docstring); returns a report.

    ``path_or_doc`` is a proof file or its document (:func:`~nopath.proof.export.read_proof`);
    ``scenario`` a :class:`~nopath.scenarios.Scenario`, a built-in name or a scenario file
    (default: the file's ``scenario.source``). ``check_digest=False`` skips the digest
    comparison (for tests that change the scene on purpose; the report then never holds).
    Raises :class:`~nopath.errors.InputError` for an unreadable file, an unknown scenario or a
    missing coal.
    """
    t0 = time.perf_counter()
    say = progress or (lambda s: None)
    coal = _import_coal()
    doc = _load(path_or_doc)
    from nopath.scenarios import load_scenario

    if scenario is None:
        src = (doc.get("scenario") or {}).get("source")
        if not isinstance(src, str) or not src:
            raise InputError("the proof file names no scenario; give one (--scenario FILE)")
        scenario = src
    say("verify: loading the scenario")
    sc = load_scenario(scenario)
    sd = sc.sdf
    run = _Run(doc, sc, sd, coal, say, check_digest)
    run.all()
    checks = tuple(run.checks)
    return VerifyReport(
        ok=all(c.ok for c in checks),
        checks=checks,
        cells=run.cells,
        worst_bound=run.worst,
        seconds=time.perf_counter() - t0,
        coal_version=str(getattr(coal, "__version__", "?")),
        scenario=sc.name,
        model=dict(sd.model),
        pairs=len(sd.dynamic_pairs),
    )


def _import_coal():
    return require("coal", "verify", "nopath verify")


def _load(path_or_doc) -> dict:
    if isinstance(path_or_doc, dict):
        doc = dict(path_or_doc)
        arrays = doc.get("arrays")
        if isinstance(arrays, dict):
            doc["arrays"] = {
                k: unpack(v) if isinstance(v, dict) else np.asarray(v) for k, v in arrays.items()
            }
        return doc
    if isinstance(path_or_doc, str | Path):
        return read_proof(path_or_doc)
    raise InputError(f"verify_proof: expected a proof file or document, got {path_or_doc!r}")


# ---------------------------------------------------------------------- lattice helpers


def coxeter(dim: int) -> np.ndarray:
    """``M`` (d, d): upper triangular, ``Mᵀ M = 2 (I - J / (d + 1))``."""
    gram = 2.0 * (np.eye(dim) - np.full((dim, dim), 1.0 / (dim + 1)))
    return np.ascontiguousarray(np.linalg.cholesky(gram).T)


def simplex_vertices(base: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """(n, d) bases, (n, d) perms -> (n, d+1, d) vertices ``v_0 = base``,
    ``v_k = v_{k-1} + e_{perm[k-1]}``."""
    n, d = base.shape
    steps = np.zeros((n, d + 1, d), dtype=np.int64)
    rows = np.arange(n)[:, None]
    steps[rows, np.arange(1, d + 1)[None, :], perm] = 1
    return base[:, None, :].astype(np.int64) + np.cumsum(steps, axis=1)


def barycentric(f: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """Fractional parts ``f = y - base`` (..., d) in simplices with perms (..., d) ->
    barycentric coordinates (..., d+1)."""
    fp = np.take_along_axis(f, perm, axis=-1)
    d = f.shape[-1]
    out = np.empty((*f.shape[:-1], d + 1))
    out[..., 0] = 1.0 - fp[..., 0]
    out[..., 1:d] = fp[..., :-1] - fp[..., 1:]
    out[..., d] = fp[..., d - 1]
    return out


def neighbours(base: np.ndarray, perm: np.ndarray, facet: int) -> tuple[np.ndarray, np.ndarray]:
    """The simplices across the facet opposite vertex ``facet`` of each simplex."""
    n, d = base.shape
    nb, npm = base.copy(), perm.copy()
    rows = np.arange(n)
    if facet == 0:
        nb[rows, perm[:, 0]] += 1
        npm = np.roll(perm, -1, axis=1)
    elif facet == d:
        nb[rows, perm[:, d - 1]] -= 1
        npm = np.roll(perm, 1, axis=1)
    else:
        npm[:, facet - 1], npm[:, facet] = perm[:, facet], perm[:, facet - 1]
    return nb, npm


@cache
def child_template(dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``2^d`` children ``(o, τ)`` of the simplex ``(0, identity)`` in doubled coordinates,
    numbered in ``itertools`` order: offsets (2^d, d) and perms (2^d, d)."""
    offs, taus = [], []
    for o in itertools.product((0, 1), repeat=dim):
        for tau in itertools.permutations(range(dim)):
            v = simplex_vertices(np.array([o]), np.array([tau]))[0]
            c = v.mean(axis=0) / 2.0
            if c[0] < 1.0 and c[-1] > 0.0 and np.all(c[:-1] > c[1:]):
                offs.append(o)
                taus.append(tau)
    if len(offs) != 2**dim:  # pragma: no cover - a property of the Freudenthal triangulation
        raise AssertionError(f"{len(offs)} children in dimension {dim}")
    return np.array(offs, dtype=np.int64), np.array(taus, dtype=np.int64)


def children(base: np.ndarray, perm: np.ndarray, which=None) -> tuple[np.ndarray, np.ndarray]:
    """Children of each simplex ``(base, perm)`` (level units) in the next level's units:
    bases and perms (n, c, d) for the child numbers ``which`` (default all ``2^d``). Child
    ``q`` is the image of template child ``q``: base ``2 b + o'`` with ``o'[π[i]] = o[i]``,
    perm ``π[τ[k]]``."""
    n, d = base.shape
    off, tau = child_template(d)
    if which is not None:
        off, tau = off[which], tau[which]
    c = len(off)
    shifted = np.zeros((n, c, d), dtype=np.int64)
    cols = np.broadcast_to(perm[:, None, :], (n, c, d))
    np.put_along_axis(shifted, cols, np.broadcast_to(off[None], (n, c, d)), axis=2)
    cb = 2 * base[:, None, :].astype(np.int64) + shifted
    cp = np.take_along_axis(np.broadcast_to(perm[:, None, :], (n, c, d)), tau[None], axis=2)
    return cb, cp


def leaf_simplex(base, perm, level: int, code: int) -> tuple[np.ndarray, np.ndarray]:
    """The cell ``(level, code)`` of the simplex ``(base, perm)``: its base and perm in level
    units (``code`` holds one child number per level, first level in the lowest bits)."""
    b = np.asarray(base, dtype=np.int64)[None]
    p = np.asarray(perm, dtype=np.int64)[None]
    for k in range(level):
        q = (int(code) >> (CODE_BITS * k)) & ((1 << CODE_BITS) - 1)
        b, p = children(b, p, [q])
        b, p = b[:, 0], p[:, 0]
    return b[0], p[0]


def segment_breakpoints(Ya: np.ndarray, Yb: np.ndarray) -> np.ndarray:
    """``0 = t_0 < ... < t_m = 1``: where the segment ``Ya -> Yb`` (lattice coordinates) meets
    a hyperplane ``y_i ∈ Z`` or ``y_i - y_j ∈ Z``."""
    d = len(Ya)
    rows = [np.eye(d)[i] for i in range(d)]
    rows += [np.eye(d)[i] - np.eye(d)[j] for i in range(d) for j in range(i + 1, d)]
    ts = [np.array([0.0, 1.0])]
    for a in rows:
        z0, z1 = float(a @ Ya), float(a @ Yb)
        if z0 == z1:
            continue
        ks = np.arange(math.ceil(min(z0, z1)), math.floor(max(z0, z1)) + 1)
        ts.append((ks - z0) / (z1 - z0))
    return np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))


class _Rows:
    """Exact lookup of integer rows (n, w) in a sorted table (one int64 key per row when the
    ranges fit in 62 bits, else the rows' bytes)."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray):
        self.lo = np.asarray(lo, dtype=np.int64)
        self.hi = np.asarray(hi, dtype=np.int64)
        span = self.hi - self.lo + 1
        self.bits = np.array([max(1, int(s - 1).bit_length()) for s in span], dtype=np.int64)
        self.packed = int(self.bits.sum()) <= 62
        self.shift = np.concatenate([[0], np.cumsum(self.bits)[:-1]]).astype(np.int64)
        self.sorted = self.key(np.zeros((0, len(self.lo)), np.int64))[0]
        self.order = np.zeros(0, np.int64)

    def key(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keys of ``rows`` and a mask of the rows inside the table's range."""
        rows = np.asarray(rows, dtype=np.int64)
        inside = np.all((rows >= self.lo) & (rows <= self.hi), axis=-1)
        if self.packed:
            z = np.where(inside[..., None], rows - self.lo, 0)
            return np.sum(z << self.shift, axis=-1), inside
        z = np.ascontiguousarray(np.where(inside[..., None], rows, 0))
        return z.view(np.dtype((np.void, 8 * z.shape[-1]))).reshape(z.shape[:-1]), inside

    @classmethod
    def of(cls, rows: np.ndarray, pad: int = 0) -> _Rows:
        """A table holding ``rows`` (their index is what :meth:`find` returns)."""
        rows = np.asarray(rows, dtype=np.int64)
        if len(rows):
            lo, hi = rows.min(axis=0) - pad, rows.max(axis=0) + pad
        else:
            lo = hi = np.zeros(rows.shape[1], np.int64)
        t = cls(lo, hi)
        k, _ = t.key(rows)
        t.order = np.argsort(k, kind="stable")
        t.sorted = k[t.order]
        return t

    def duplicates(self) -> int:
        return int(np.sum(self.sorted[1:] == self.sorted[:-1])) if len(self.sorted) else 0

    def find(self, rows: np.ndarray) -> np.ndarray:
        """Index (into the rows the table was made of) of each row, -1 where absent."""
        k, inside = self.key(rows)
        if len(self.sorted) == 0:
            return np.full(k.shape, -1, dtype=np.int64)
        pos = np.minimum(np.searchsorted(self.sorted, k), len(self.sorted) - 1)
        hit = inside & (self.sorted[pos] == k)
        return np.where(hit, self.order[pos], -1)


# ---------------------------------------------------------------------- robot geometry


class _Robot:
    """Forward kinematics, primitive poses and lever arms in NumPy, from the robot's data."""

    def __init__(self, robot):
        self.dof = int(robot.dof)
        L = len(robot.link_names)
        is_child = [False] * L
        kids: list[list[int]] = [[] for _ in range(L)]
        self.parent_joint = [None] * L
        for j in robot.joints:
            is_child[j.child] = True
            kids[j.parent].append(j.child)
            self.parent_joint[j.child] = j
        roots = [i for i in range(L) if not is_child[i]]
        if len(roots) != 1:
            raise InputError(f"{robot.source}: the robot must have one root link")
        order = [roots[0]]
        for i in order:
            order.extend(kids[i])
        self.order = order
        self.root = roots[0]
        self.base = np.asarray(robot.base_pose, dtype=np.float64)
        self.nlinks = L
        self.prims = robot.primitives

    def link_poses(self, Q: np.ndarray) -> np.ndarray:
        """(N, dof) -> (N, L, 4, 4) world poses of the links: a child's pose is the parent's
        times the joint origin times the joint motion (rotation about / translation along the
        axis, in the joint frame)."""
        N = Q.shape[0]
        T = np.empty((N, self.nlinks, 4, 4))
        T[:, self.root] = self.base
        for k in self.order[1:]:
            j = self.parent_joint[k]
            if j.type != "fixed" and not 0 <= j.q_index < self.dof:
                raise InputError(f"joint {j.name}: the verifier moves coordinate joints only")
            F = T[:, j.parent] @ j.origin
            a = np.asarray(j.axis, dtype=np.float64)
            if j.type in ("revolute", "continuous"):
                th = Q[:, j.q_index]
                c, s = np.cos(th), np.sin(th)
                K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
                R = (
                    c[:, None, None] * np.eye(3)
                    + (1.0 - c)[:, None, None] * np.outer(a, a)
                    + s[:, None, None] * K
                )
                out = F.copy()
                out[:, :3, :3] = F[:, :3, :3] @ R
                T[:, k] = out
            elif j.type == "prismatic":
                out = F.copy()
                out[:, :3, 3] += Q[:, j.q_index, None] * (F[:, :3, :3] @ a)
                T[:, k] = out
            elif j.type == "fixed":
                T[:, k] = F
            else:
                raise InputError(f"joint {j.name}: the verifier cannot move a {j.type} joint")
        return T

    def chain(self, link: int) -> list:
        """Moving joints from ``link`` up to the root: ``(joint, child link)``."""
        out = []
        while (j := self.parent_joint[link]) is not None:
            if j.type != "fixed":
                out.append(j)
            link = j.parent
        return out


def _extreme_points(kind: str, p: np.ndarray) -> tuple[np.ndarray, float]:
    """Points (m, 3) in the solid's frame and a radius ``r``: every point of the solid is
    within ``r`` of their convex hull, so its largest distance to any line is at most the
    largest of the points' plus ``r`` (distance to a line is convex)."""
    if kind == "box":
        c = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
        return c * p[:3], 0.0
    if kind in ("capsule", "cylinder"):
        return np.array([[0.0, 0.0, -p[1]], [0.0, 0.0, p[1]]]), float(p[0])
    return np.zeros((1, 3)), float(p[0])  # sphere


def _bounding_radius(kind: str, p: np.ndarray) -> float:
    """Radius of a ball about the solid's origin that contains it."""
    if kind == "box":
        return float(np.linalg.norm(p[:3]))
    if kind == "capsule":
        return float(p[0] + p[1])
    if kind == "cylinder":
        return float(math.hypot(p[0], p[1]))
    return float(p[0])


def _coal_shape(coal, kind: str, p: np.ndarray):
    """coal's solid for a primitive (nopath half sizes -> coal full sizes)."""
    if kind == "box":
        return coal.Box(2.0 * p[0], 2.0 * p[1], 2.0 * p[2])
    if kind == "sphere":
        return coal.Sphere(float(p[0]))
    if kind == "capsule":
        return coal.Capsule(float(p[0]), 2.0 * p[1])
    return coal.Cylinder(float(p[0]), 2.0 * p[1])


class _Distances:
    """Signed distances of the model's pairs with coal, and the lever arms of the pair used."""

    def __init__(self, coal, scenario, pairs):
        robot, scene = scenario.robot, scenario.scene
        self.coal = coal
        self.kin = _Robot(robot)
        self.pairs = [(int(a), int(b), bool(s)) for a, b, s in pairs]
        used = sorted({a for a, _, _ in self.pairs} | {b for _, b, s in self.pairs if s})
        self.used = used
        self.slot = {p: i for i, p in enumerate(used)}
        prims = robot.primitives
        self.links = np.array([prims[p].link for p in used], dtype=np.int64)
        self.local = np.array([prims[p].pose for p in used]).reshape(-1, 4, 4)
        self.radius = np.array(
            [_bounding_radius(prims[p].kind_name, prims[p].params) for p in used]
        )
        # lever-arm data per used primitive: extreme points in its link frame, slack, chain
        self.points, self.rest, self.chains = [], [], []
        for p in used:
            E, r = _extreme_points(prims[p].kind_name, np.asarray(prims[p].params))
            pose = np.asarray(prims[p].pose)
            self.points.append(E @ pose[:3, :3].T + pose[:3, 3])
            self.rest.append(r)
            self.chains.append(self.kin.chain(prims[p].link))
        obs = scene.obstacles
        req = coal.DistanceRequest()
        req.enable_signed_distance = True
        req.gjk_tolerance = COAL_TOL
        req.epa_tolerance = COAL_TOL
        req.gjk_max_iterations = COAL_MAX_ITER
        req.epa_max_iterations = COAL_MAX_ITER
        self.req = req
        pshape = {
            p: _coal_shape(coal, prims[p].kind_name, np.asarray(prims[p].params)) for p in used
        }
        self.keep = list(pshape.values())
        self.solvers, self.fixed, self.other_slot = [], [], []
        ocentre, orad = [], []
        for a, b, s in self.pairs:
            if s:
                self.solvers.append(coal.ComputeDistance(pshape[a], pshape[b]))
                self.fixed.append(None)
                self.other_slot.append(self.slot[b])
                ocentre.append(np.zeros(3))
                orad.append(0.0)
            else:
                o = obs[b]
                shape = _coal_shape(coal, o.type, np.asarray(o.params))
                self.keep.append(shape)  # coal's solver holds a raw pointer to it
                self.solvers.append(coal.ComputeDistance(pshape[a], shape))
                self.fixed.append(coal.Transform3s(np.asarray(o.R, float), np.asarray(o.t, float)))
                self.other_slot.append(-1)
                ocentre.append(np.asarray(o.t, float))
                orad.append(_bounding_radius(o.type, np.asarray(o.params)))
        self.a_slot = np.array([self.slot[a] for a, _, _ in self.pairs], dtype=np.int64)
        self.b_slot = np.array(self.other_slot, dtype=np.int64)
        self.ocentre = np.array(ocentre).reshape(-1, 3)
        self.orad = np.array(orad)
        self.failures = 0  # coal answers that were unusable (EPA failures)

    def poses(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World link poses (N, L, 4, 4) and used primitives' poses (N, P, 4, 4)."""
        T = self.kin.link_poses(X)
        return T, T[:, self.links] @ self.local

    def lever_arms(self, T: np.ndarray) -> np.ndarray:
        """(N, L, 4, 4) link poses -> (N, P, dof): per used primitive and joint, the largest
        distance of the primitive's points to the joint's axis (1: prismatic; 0: the joint
        does not move it)."""
        N = T.shape[0]
        out = np.zeros((N, len(self.used), self.kin.dof))
        for i, (E, r, chain) in enumerate(zip(self.points, self.rest, self.chains, strict=True)):
            link = self.links[i]
            W = np.einsum("nab,mb->nma", T[:, link, :3, :3], E) + T[:, link, None, :3, 3]
            for j in chain:
                if j.type == "prismatic":
                    out[:, i, j.q_index] = 1.0
                    continue
                a = T[:, j.child, :3, :3] @ np.asarray(j.axis, dtype=np.float64)  # (N, 3)
                w = W - T[:, j.child, None, :3, 3]
                across = w - np.sum(w * a[:, None, :], axis=2)[..., None] * a[:, None, :]
                out[:, i, j.q_index] = np.sqrt(np.max(np.sum(across**2, axis=2), axis=1)) + r
        return out

    def _transform(self, P: np.ndarray):
        return self.coal.Transform3s(P[:3, :3], P[:3, 3])

    def pair_value(self, k: int, tfs: list, Pi: np.ndarray) -> float:
        """coal's signed distance of pair ``k`` (NaN when coal failed)."""
        a, b = self.a_slot[k], self.b_slot[k]
        if tfs[a] is None:
            tfs[a] = self._transform(Pi[a])
        if b >= 0:
            if tfs[b] is None:
                tfs[b] = self._transform(Pi[b])
            tb = tfs[b]
        else:
            tb = self.fixed[k]
        res = self.coal.DistanceResult()
        v = float(self.solvers[k](tfs[a], tb, self.req, res))
        if not math.isfinite(v) or abs(v) >= 1e300:
            self.failures += 1
            return math.nan
        return v

    def evaluate(self, X: np.ndarray, required: np.ndarray | None = None):
        """(N, d) configurations (inside the box) -> ``(value, pair, rho, required_value)``: the
        least coal value over the pairs (pairs in order of their bounding-sphere lower bound,
        stopping when that bound passes the best value), its pair (-1: no usable value; the
        value is then NaN), its lever arms (N, d) and the value of pair ``required[i]`` (NaN
        where not asked or coal failed)."""
        N = X.shape[0]
        T, Pw = self.poses(X)
        cen = Pw[:, :, :3, 3]  # (N, P, 3)
        ca = cen[:, self.a_slot]
        cb = np.where(
            (self.b_slot >= 0)[None, :, None], cen[:, np.maximum(self.b_slot, 0)], self.ocentre
        )
        rb = np.where(self.b_slot >= 0, self.radius[np.maximum(self.b_slot, 0)], self.orad)
        lb = np.linalg.norm(ca - cb, axis=2) - self.radius[self.a_slot] - rb  # (N, J)
        order = np.argsort(lb, axis=1, kind="stable")
        lbs = np.take_along_axis(lb, order, axis=1)
        value = np.full(N, np.nan)
        pair = np.full(N, -1, dtype=np.int64)
        req_value = np.full(N, np.nan)
        nP = len(self.used)
        order_l, lbs_l = order.tolist(), lbs.tolist()
        req_l = [-1] * N if required is None else np.asarray(required).tolist()
        for i in range(N):
            tfs = [None] * nP
            Pi = Pw[i]
            best, arg = math.inf, -1
            r = req_l[i]
            if 0 <= r < len(self.pairs):
                v = self.pair_value(r, tfs, Pi)
                req_value[i] = v
                if v == v:
                    best, arg = v, r
            for k, bound in zip(order_l[i], lbs_l[i], strict=True):
                if bound > best:
                    break
                if k == r:
                    continue
                v = self.pair_value(k, tfs, Pi)
                if v < best:  # NaN never wins
                    best, arg = v, k
            if arg >= 0:
                value[i], pair[i] = best, arg
        arms = self.lever_arms(T)  # (N, P, d)
        ok = pair >= 0
        rows = np.arange(N)
        pa = self.a_slot[np.maximum(pair, 0)]
        pb = self.b_slot[np.maximum(pair, 0)]
        rho = arms[rows, pa] + np.where((pb >= 0)[:, None], arms[rows, np.maximum(pb, 0)], 0.0)
        rho[~ok] = np.nan
        return value, pair, rho, req_value


# ---------------------------------------------------------------------- the checks


class _Run:
    """The checks of one proof against one scenario, in order (each appends to ``checks``)."""

    def __init__(self, doc, scenario, sd, coal, say, check_digest):
        self.doc, self.sc, self.sd, self.coal, self.say = doc, scenario, sd, coal, say
        self.check_digest = check_digest
        self.checks: list[Check] = []
        self.cells = 0
        self.worst = math.nan

    def add(self, name: str, ok: bool, detail: str) -> bool:
        self.checks.append(Check(name, bool(ok), detail))
        return bool(ok)

    def skip(self, names, why: str) -> None:
        for n in names:
            self.add(n, False, f"not checked: {why}")

    def all(self) -> None:
        order = ("format", "digest", "pairs", "values", "mixed", "closure", "parity", "cover")
        try:
            self.format()
        except _Failed as e:
            self.add("format", False, str(e))
            self.skip(order[1:], "the file is not a well-formed proof")
            return
        self.say("verify: digest")
        self.digest()
        self.say("verify: pairs")
        pairs_ok = self.pairs()
        if pairs_ok:
            self.dist = _Distances(self.coal, self.sc, self.sd.dynamic_pairs)
            self.say(f"verify: {len(self.vertices)} vertex values with coal")
            self.values()
        else:
            self.skip(["values"], "the pairs cannot be evaluated")
        self.say(f"verify: {len(self.base)} simplices (mixed, closure)")
        if not self.mixed():
            self.skip(["closure", "parity", "cover"], "simplices refer to missing vertices")
            return
        self.closure()
        self.say("verify: parity")
        self.parity()
        if pairs_ok:
            self.cover()
        else:
            self.skip(["cover"], "the pairs cannot be evaluated")

    # -- format
    def format(self) -> None:
        doc = self.doc
        if doc.get("format") != FORMAT or doc.get("version") != VERSION:
            raise _Failed(
                f"format {doc.get('format')!r} version {doc.get('version')!r}, expected "
                f"{FORMAT!r} version {VERSION}"
            )
        try:
            lat = doc["lattice"]
            d = int(lat["dim"])
            self.lam = float(lat["resolution"])
            self.offset = np.array(lat["offset"], dtype=np.float64).reshape(-1)
            self.eps = float(doc["epsilon"])
            self.lower = np.array(doc["lower"], dtype=np.float64).reshape(-1)
            self.upper = np.array(doc["upper"], dtype=np.float64).reshape(-1)
            self.start = np.array(doc["start"], dtype=np.float64).reshape(-1)
            self.goal = np.array(doc["goal"], dtype=np.float64).reshape(-1)
            self.path = np.array(doc["path"], dtype=np.float64).reshape(-1, d)
            arrays = doc["arrays"]
            A = {
                k: np.asarray(arrays[k])
                for k in (
                    "simplex_base",
                    "simplex_perm",
                    "vertices",
                    "values",
                    "vertex_pair",
                    "leaf_simplex",
                    "leaf_level",
                    "leaf_code",
                )
            }
        except (KeyError, TypeError, ValueError) as e:
            raise _Failed(f"a field is missing or malformed ({e!r})") from None
        self.d = d
        if not (1 <= d <= 8) or d != self.sc.robot.dof:
            raise _Failed(f"lattice dimension {d}, the robot has {self.sc.robot.dof} joints")
        for name, v in (("lower", self.lower), ("upper", self.upper), ("start", self.start)):
            if v.shape != (d,):
                raise _Failed(f"{name} has {v.size} numbers, expected {d}")
        if self.goal.shape != (d,) or self.offset.shape != (d,):
            raise _Failed(f"goal and lattice offset must have {d} numbers")
        finite = [self.lam, self.eps, *self.offset, *self.lower, *self.upper, *self.path.ravel()]
        if not all(math.isfinite(x) for x in finite) or not self.lam > 0:
            raise _Failed("non-finite numbers, or a resolution <= 0")
        if len(self.path) < 2:
            raise _Failed("the parity path needs at least two points")
        if doc.get("values_at") != "vertex clipped into [lower, upper]":
            raise _Failed(f"values_at {doc.get('values_at')!r}: unknown convention")
        ints = [k for k, v in A.items() if k != "values" and not np.issubdtype(v.dtype, np.integer)]
        if ints:
            raise _Failed(f"arrays {ints} must be integers")
        N, V, Mleaf = len(A["simplex_base"]), len(A["vertices"]), len(A["leaf_simplex"])
        shapes = {
            "simplex_base": (N, d),
            "simplex_perm": (N, d),
            "vertices": (V, d),
            "values": (V,),
            "vertex_pair": (V,),
            "leaf_simplex": (Mleaf,),
            "leaf_level": (Mleaf,),
            "leaf_code": (Mleaf,),
        }
        for k, shp in shapes.items():
            if A[k].shape != shp:
                raise _Failed(f"array {k} has shape {A[k].shape}, expected {shp}")
        if N == 0:
            raise _Failed("the proof has no simplices")
        self.base = A["simplex_base"].astype(np.int64)
        self.perm = A["simplex_perm"].astype(np.int64)
        if not np.array_equal(np.sort(self.perm, axis=1), np.broadcast_to(np.arange(d), (N, d))):
            raise _Failed("a simplex_perm row is not a permutation of 0..d-1")
        self.vertices = A["vertices"].astype(np.int64)
        self.values_rec = A["values"].astype(np.float64)
        if not np.all(np.isfinite(self.values_rec)):
            raise _Failed("non-finite vertex values")
        self.vpair = A["vertex_pair"].astype(np.int64)
        self.leaf_simplex = A["leaf_simplex"].astype(np.int64)
        self.leaf_level = A["leaf_level"].astype(np.int64)
        self.leaf_code = A["leaf_code"].astype(np.int64)
        if Mleaf and (self.leaf_simplex.min() < 0 or self.leaf_simplex.max() >= N):
            raise _Failed("a leaf refers to a simplex that is not in the proof")
        if Mleaf and (self.leaf_level.min() < 0 or self.leaf_level.max() > MAX_LEVEL):
            raise _Failed(f"leaf levels must be 0..{MAX_LEVEL}")
        if Mleaf and self.leaf_code.min() < 0:
            raise _Failed("negative leaf codes")
        self.leaf_bound = np.asarray(arrays.get("leaf_bound", np.full(Mleaf, np.nan)), float)
        if self.leaf_bound.shape != (Mleaf,):
            self.leaf_bound = np.full(Mleaf, np.nan)
        self.M = coxeter(d)
        self.vindex = _Rows.of(self.vertices)
        if self.vindex.duplicates():
            raise _Failed(f"{self.vindex.duplicates()} vertices appear twice in the table")
        self.add(
            "format",
            True,
            f"{FORMAT} v{VERSION}: {N} simplices, {V} vertices, {Mleaf} cells, d = {d}, "
            f"λ = {self.lam:g}, ε = {self.eps:.6g} m",
        )

    def cartesian(self, Y: np.ndarray) -> np.ndarray:
        """(..., d) lattice coordinates -> Cartesian points ``λ M y + offset`` (the summation
        order of nopath's lattice, so recorded vertices map to the same floats)."""
        Y = np.asarray(Y, dtype=np.float64)
        acc = np.zeros(Y.shape)
        for j in range(self.d):
            acc += Y[..., j : j + 1] * self.M[:, j]
        return acc * self.lam + self.offset

    def clip(self, X: np.ndarray) -> np.ndarray:
        return np.clip(X, self.lower, self.upper)

    # -- digest
    def digest(self) -> None:
        sc = self.sc
        robot = sc.robot
        problems = []
        per = np.asarray(robot.periodic, dtype=bool)
        if np.any(per):
            problems.append(
                "the scenario has continuous joints (the proof's box argument needs bounded ones)"
            )
        # the scenario's Problem uses exactly these numbers (the robot's limits, the scenario's
        # endpoints); building a Problem would evaluate nopath's own distance at the endpoints
        lower = np.asarray(robot.lower, dtype=np.float64)
        upper = np.asarray(robot.upper, dtype=np.float64)
        start = np.asarray(sc.start, dtype=np.float64)
        goal = np.asarray(sc.goal, dtype=np.float64)
        for name, mine, theirs in (
            ("lower", self.lower, lower),
            ("upper", self.upper, upper),
            ("start", self.start, start),
            ("goal", self.goal, goal),
            ("path start", self.path[0], start),
            ("path end", self.path[-1], goal),
        ):
            if mine.shape != theirs.shape or not np.array_equal(mine, theirs):
                problems.append(
                    f"the file's {name} {np.round(mine, 6).tolist()} is not the "
                    f"scenario's {np.round(theirs, 6).tolist()}"
                )
        if self.check_digest:
            mine = model_digest(self.sd, lower, upper, start, goal)
            if mine != self.doc.get("digest"):
                problems.insert(
                    0,
                    f"the file's digest {str(self.doc.get('digest'))[:16]}... is not the "
                    f"scenario's {mine[:16]}... (another robot, scene, collision model, box or "
                    "endpoints)",
                )
        if problems:
            self.add("digest", False, "; ".join(problems))
        elif not self.check_digest:
            self.add("digest", False, "not checked (check_digest=False); box and endpoints agree")
        else:
            self.add(
                "digest",
                True,
                f"{mine[:16]}... matches {sc.name} (robot, scene, model, box, start, goal)",
            )

    # -- pairs
    def pairs(self) -> bool:
        model = [(int(a), int(b), bool(s)) for a, b, s in self.sd.dynamic_pairs]
        try:
            filed = [
                (int(p["robot_primitive"]), int(p["other"]), bool(p["self"]))
                for p in self.doc["pairs"]
            ]
        except (KeyError, TypeError, ValueError) as e:
            return self.add("pairs", False, f"malformed pair list ({e!r})")
        if filed != model:
            return self.add(
                "pairs",
                False,
                f"the file lists {len(filed)} pairs, the model has {len(model)} other ones",
            )
        robot, obs = self.sc.robot, self.sc.scene.obstacles
        bad = []
        for a, b, s in model:
            sides = [("a robot primitive", robot.primitives[a].kind_name)]
            if s:
                sides.append(("a robot primitive", robot.primitives[b].kind_name))
            else:
                sides.append((f"obstacle {obs[b].name}", obs[b].type))
            bad += [f"{what} is a {k}" for what, k in sides if k not in KINDS]
        if bad:
            return self.add(
                "pairs",
                False,
                f"the verifier evaluates {', '.join(KINDS)} only: {'; '.join(sorted(set(bad)))}",
            )
        mimic = [j.name for j in robot.joints if j.moving and (j.mimic or j.q_index < 0)]
        if mimic:
            return self.add(
                "pairs",
                False,
                f"the verifier moves coordinate joints only: mimic joints {', '.join(mimic)}",
            )
        if len(model) == 0:
            return self.add("pairs", False, "the model has no configuration-dependent pair")
        return self.add("pairs", True, f"{len(model)} pairs, as in the collision model")

    # -- values
    def values(self) -> None:
        X = self.clip(self.cartesian(self.vertices))
        vp = self.vpair
        bad_index = (vp < -1) | (vp >= len(self.dist.pairs))
        value, pair, rho, req = self.dist.evaluate(X, np.where(bad_index, -1, vp))
        K = self.kmax = int(self.leaf_level.max()) if len(self.leaf_level) else 0
        # the vertex cache of the cover: level-K units
        lo = self.vertices.min(axis=0) << K
        hi = self.vertices.max(axis=0) << K
        self.cache = _Cache(lo, hi, self.d)
        self.cache.insert(self.vertices << K, value, rho, pair)
        rec = self.values_rec
        tol = VALUE_TOL * (1.0 + np.abs(rec))
        has = vp >= 0
        dev = np.abs(req - rec)
        # Some of nopath's values are bounds, not coal's figure: two boxes apart give a
        # separating-axis gap in (0, distance]; an overlapping capsule and box give the depth of
        # the segment's deepest point plus the radius, at most the penetration depth. The values
        # only choose the surface S (the cover uses coal's), so a value of coal's sign and at
        # most coal's magnitude passes: a flipped sign or a larger magnitude does not.
        gap = (
            has & (np.sign(rec) == np.sign(req)) & (np.abs(rec) <= np.abs(req) + tol) & (dev > tol)
        )
        dev = np.where(gap, 0.0, dev)
        wrong = has & ~bad_index & (dev > tol)
        failed = has & ~bad_index & np.isnan(req)
        # a vertex whose minimum is a pair that never moves (-1): its value cannot exceed the
        # q-dependent minimum
        static = vp == -1
        wrong_static = static & ~(rec <= value + tol)
        problems = []
        if np.any(bad_index):
            problems.append(f"{int(bad_index.sum())} vertices name a pair that does not exist")
        if np.any(wrong):
            i = int(np.flatnonzero(wrong)[np.argmax(dev[wrong])])
            problems.append(
                f"{int(wrong.sum())} values disagree with coal, e.g. vertex {i} "
                f"{self.vertices[i].tolist()} pair {vp[i]} ({self._pair_name(vp[i])}): file "
                f"{rec[i]:+.9f} m, coal {req[i]:+.9f} m"
            )
        if np.any(failed):
            problems.append(f"coal failed (EPA) on {int(failed.sum())} recorded pairs")
        if np.any(wrong_static):
            problems.append(f"{int(wrong_static.sum())} values above every moving pair's")
        if np.any(np.isnan(value)):
            problems.append(f"no usable coal value at {int(np.isnan(value).sum())} vertices")
        if problems:
            self.add("values", False, "; ".join(problems))
            return
        worst = float(np.max(dev[has])) if np.any(has) else 0.0
        self.add(
            "values",
            True,
            f"{len(rec)} vertex values agree with coal (largest difference {worst:.2g} m; "
            f"{int(gap.sum())} bounds of coal's sign and at most its magnitude"
            + (f"; {int(static.sum())} fixed-pair minima not above coal's" if static.any() else "")
            + ")",
        )

    def _pair_name(self, k: int) -> str:
        try:
            p = self.doc["pairs"][int(k)]
            return f"{p['link']} / {p['other_name']}"
        except (KeyError, IndexError, TypeError):
            return "?"

    # -- mixed
    def mixed(self) -> bool:
        V = simplex_vertices(self.base, self.perm)  # (N, d+1, d)
        idx = self.vindex.find(V)
        missing = idx < 0
        problems = []
        if np.any(missing):
            s = int(np.flatnonzero(missing.any(axis=1))[0])
            problems.append(
                f"{int(missing.any(axis=1).sum())} simplices have vertices missing from the "
                f"table, e.g. simplex {s}"
            )
            self.add("mixed", False, "; ".join(problems))
            return False
        self.sidx = idx
        self.g = self.values_rec[idx] + self.eps  # (N, d+1)
        inside = self.g <= 0
        notmixed = inside.all(axis=1) | (~inside).all(axis=1)
        dup = _Rows.of(np.concatenate([self.base, self.perm], axis=1)).duplicates()
        if np.any(notmixed):
            s = int(np.flatnonzero(notmixed)[0])
            problems.append(
                f"{int(notmixed.sum())} simplices are not mixed at ε = {self.eps:.6g}, e.g. "
                f"simplex {s} (base {self.base[s].tolist()}, perm {self.perm[s].tolist()})"
            )
        if dup:
            problems.append(f"{dup} simplices appear twice")
        self.inside = inside
        self.V = V
        if problems:
            self.add("mixed", False, "; ".join(problems))
        else:
            self.add("mixed", True, f"all {len(self.base)} simplices are mixed, vertices present")
        return True

    # -- closure
    def closure(self) -> None:
        d = self.d
        sindex = _Rows.of(np.concatenate([self.base, self.perm], axis=1), pad=1)
        self.sindex = sindex
        X = self.cartesian(self.V)  # (N, d+1, d)
        open_, first, checked, outside_n = 0, None, 0, 0
        for f in range(d + 1):
            keep = np.arange(d + 1) != f
            li = self.inside[:, keep]
            mixed = li.any(axis=1) & ~li.all(axis=1)
            Xf = X[:, keep]
            outside = np.any(
                np.all(Xf < self.lower, axis=1) | np.all(Xf > self.upper, axis=1), axis=1
            )
            sel = np.flatnonzero(mixed & ~outside)
            outside_n += int(np.sum(mixed & outside))
            nb, npm = neighbours(self.base[sel], self.perm[sel], f)
            found = sindex.find(np.concatenate([nb, npm], axis=1)) >= 0
            checked += len(sel)
            if not np.all(found):
                open_ += int(np.sum(~found))
                if first is None:
                    s = int(sel[np.flatnonzero(~found)[0]])
                    first = f"simplex {s} facet {f}"
        if open_:
            self.add(
                "closure",
                False,
                f"{open_} mixed facets inside the box have no neighbour in the proof "
                f"(e.g. {first}): the surface has a boundary in the box",
            )
        else:
            self.add(
                "closure",
                True,
                f"{checked} mixed facets inside the box each have their neighbour "
                f"({outside_n} lie outside the box)",
            )

    # -- parity
    def parity(self) -> None:
        path = self.path
        if np.any(path < self.lower) or np.any(path > self.upper):
            self.add("parity", False, "the path leaves the joint-limit box")
            return
        Minv = np.linalg.inv(self.M)
        scale = max(1.0, float(np.max(np.abs(self.g))))
        crossings, pieces, intree = 0, 0, 0
        for a, b in itertools.pairwise(path):
            Ya, Yb = ((np.stack([a, b]) - self.offset) / self.lam) @ Minv.T
            t = segment_breakpoints(Ya, Yb)
            mids = 0.5 * (t[:-1] + t[1:])
            Ym = Ya + mids[:, None] * (Yb - Ya)
            base = np.floor(Ym).astype(np.int64)
            perm = np.argsort(-(Ym - base), axis=1, kind="stable").astype(np.int64)
            s = self.sindex.find(np.concatenate([base, perm], axis=1))
            pieces += len(s)
            inT = s >= 0
            intree += int(inT.sum())
            if not np.any(inT):
                continue
            g = self.g[s[inT]]  # (n, d+1)
            bT, pT = base[inT], perm[inT]
            e = []
            for end in (t[:-1][inT], t[1:][inT]):
                Y = Ya + end[:, None] * (Yb - Ya)
                e.append(np.sum(barycentric(Y - bT, pT) * g, axis=1))
            e0, e1 = e
            if np.any(np.abs(e0) < DEGENERATE_TOL * scale) or np.any(
                np.abs(e1) < DEGENERATE_TOL * scale
            ):
                self.add("parity", False, "degenerate: the path passes through a vertex of S")
                return
            crossings += int(np.sum((e0 <= 0) != (e1 <= 0)))
        ok = crossings % 2 == 1
        self.add(
            "parity",
            ok,
            f"the path ({len(path) - 1} segment(s), {pieces} pieces, {intree} in the proof's "
            f"simplices) crosses the surface {crossings} times ({'odd' if ok else 'even'})",
        )

    # -- cover
    def cover(self) -> None:
        d = self.d
        K = self.kmax
        lo, hi = self.lower, self.upper
        tol = SURFACE_TOL * max(1.0, float(np.max(np.abs(self.g))))
        nkids = 2**d
        # per level: the file's leaves, and the prefixes of deeper leaves (the cells it halved)
        leaf_rows = np.stack([self.leaf_simplex, self.leaf_code], axis=1)
        leaves, below = [], []
        for k in range(K + 1):
            at = np.flatnonzero(self.leaf_level == k)
            leaves.append((_Rows.of(leaf_rows[at]), at))
            deeper = self.leaf_level > k
            prefix = self.leaf_code[deeper] & ((1 << (CODE_BITS * k)) - 1)
            below.append(_Rows.of(np.stack([self.leaf_simplex[deeper], prefix], axis=1)))
        # level 0: the simplices of T that meet S inside the box
        roots = np.flatnonzero(_meets(self.g, self.cartesian(self.V), lo, hi, tol))
        stack = [(0, roots, np.zeros(len(roots), np.int64), self.base[roots], self.perm[roots])]
        checked, failing, missing, orphans = 0, 0, 0, 0
        worst = -math.inf
        first_fail, first_missing = None, None
        used = np.zeros(len(self.leaf_simplex), dtype=bool)
        t_last = time.perf_counter()
        while stack:
            level, root, code, base, perm = stack.pop()
            if len(root) > _CHUNK:
                for s0 in range(0, len(root), _CHUNK):
                    sl = slice(s0, s0 + _CHUNK)
                    stack.append((level, root[sl], code[sl], base[sl], perm[sl]))
                continue
            if len(root) == 0:
                continue
            if time.perf_counter() - t_last > 5.0:
                t_last = time.perf_counter()
                self.say(f"verify: cover, {checked} cells checked")
            rows = np.stack([root, code], axis=1)
            table, at = leaves[level]
            li = table.find(rows)
            sel = np.flatnonzero(li >= 0)
            if len(sel):
                used[at[li[sel]]] = True
                bound = self.bounds(level, root[sel], base[sel], perm[sel], tol)
                checked += len(sel)
                bound = np.where(np.isnan(bound), np.inf, bound)
                worst = max(worst, float(bound.max()))
                bad = ~(bound < 0)
                if np.any(bad):
                    failing += int(bad.sum())
                    j = int(np.argmax(bound))
                    if first_fail is None or bound[j] > first_fail[0]:
                        s = sel[j]
                        first_fail = (
                            float(bound[j]),
                            level,
                            int(root[s]),
                            int(code[s]),
                            int(at[li[s]]),
                        )
            rest = np.flatnonzero(li < 0)
            if len(rest) == 0:
                continue
            # a cell that is not a leaf must be halved: its halves that meet the surface inside
            # the box are covered in turn (the file halved it when deeper leaves start with its
            # code; otherwise only halves that miss the surface are acceptable)
            if level >= K:
                missing += len(rest)
                if first_missing is None:
                    first_missing = (level, int(root[rest[0]]), int(code[rest[0]]))
                continue
            orphans += int(np.sum(below[level].find(rows[rest]) < 0))
            if orphans > _ORPHANS:
                missing += len(rest)
                first_missing = first_missing or (level, int(root[rest[0]]), int(code[rest[0]]))
                break
            step = max(1, _CHUNK // nkids)
            for s0 in range(0, len(rest), step):
                stack.append(self.halves(level, root, code, base, perm, rest[s0 : s0 + step], tol))
        self.cells = checked
        self.worst = worst if checked else math.nan
        problems = []
        if missing:
            lv, r, c = first_missing
            problems.append(
                f"{missing} cells that meet the surface inside the box are neither checked nor "
                f"halved in the file (e.g. simplex {r}, level {lv}, code {c})"
            )
        if failing:
            b, lv, r, c, li = first_fail
            problems.append(
                f"{failing} cells are not shown in collision; worst: simplex {r}, level {lv}, "
                f"code {c}: bound {b:+.6g} m with coal (the file's {self.leaf_bound[li]:+.6g} m)"
            )
            self.fail_cell = (r, lv, c)
        note = ""
        if self.dist.failures:
            note = f"; coal failed {self.dist.failures} times (those pair values were not used)"
        unused = int(np.sum(~used))
        if problems:
            self.add("cover", False, "; ".join(problems) + note)
        else:
            self.add(
                "cover",
                True,
                f"{checked} cells cover the surface inside the box, worst bound {worst:+.4g} m"
                + (f"; {unused} cells of the file not needed" if unused else "")
                + note,
            )

    def halves(self, level, root, code, base, perm, go, tol):
        """The halves of cells ``go`` that meet the surface inside the box (next level)."""
        d = self.d
        nkids = 2**d
        cb, cp = children(base[go], perm[go])  # (n, 2^d, d)
        cb, cp = cb.reshape(-1, d), cp.reshape(-1, d)
        croot = np.repeat(root[go], nkids)
        kid = np.tile(np.arange(nkids, dtype=np.int64), len(go))
        ccode = np.repeat(code[go], nkids) | (kid << (CODE_BITS * level))
        Yc = simplex_vertices(cb, cp)
        ell = self.interpolate(croot, Yc, level + 1)
        Xc = self.cartesian(Yc / float(1 << (level + 1)))
        keep = _meets(ell, Xc, self.lower, self.upper, tol)
        return level + 1, croot[keep], ccode[keep], cb[keep], cp[keep]

    def interpolate(self, root: np.ndarray, Y: np.ndarray, level: int) -> np.ndarray:
        """The interpolant of ``g`` over each root simplex at points ``Y`` (n, k, d) given in
        level units."""
        y = Y / float(1 << level)
        f = y - self.base[root][:, None, :]
        pr = np.broadcast_to(self.perm[root][:, None, :], f.shape)
        return np.einsum("nkv,nv->nk", barycentric(f, pr), self.g[root])

    def bounds(self, level, root, base, perm, tol) -> np.ndarray:
        """Upper bound of the signed distance over ``S`` inside the box in each cell."""
        d = self.d
        Y = simplex_vertices(base, perm)  # (n, d+1, d) level units
        n = len(root)
        X = self.cartesian(Y / float(1 << level))
        ell = self.interpolate(root, Y, level)
        keys = (Y << (self.kmax - level)).reshape(-1, d)
        m, rho = self.cache.get(keys, self.clip(X.reshape(-1, d)), self.dist)
        m, rho = m.reshape(n, d + 1), rho.reshape(n, d + 1, d)
        top = np.full(n, -np.inf)
        for a in range(d + 1):
            ea = ell[:, a]
            top = np.where(np.abs(ea) <= tol, np.maximum(top, m[:, a]), top)
            for b in range(a + 1, d + 1):
                eb = ell[:, b]
                cross = ((ea < 0) & (eb > 0)) | ((ea > 0) & (eb < 0))
                with np.errstate(invalid="ignore", divide="ignore"):
                    t = ea / (ea - eb)
                    v = m[:, a] + t * (m[:, b] - m[:, a])
                top = np.where(cross, np.maximum(top, v), top)
        w = X.max(axis=1) - X.min(axis=1)  # (n, d)
        slack = np.sum(rho.max(axis=1) * w / 2.0, axis=1)
        out = top + slack
        out[np.isnan(m).any(axis=1) | np.isnan(rho).any(axis=(1, 2))] = np.nan
        return out


def _meets(ell: np.ndarray, X: np.ndarray, lo, hi, tol) -> np.ndarray:
    """(n,) cells whose ``g`` values (n, k) are not all above ``tol`` nor all below ``-tol``
    and whose vertices (n, k, d) are not all beyond one face of the box."""
    straddle = (ell.min(axis=1) <= tol) & (ell.max(axis=1) >= -tol)
    outside = np.any(np.all(X < lo, axis=1) | np.all(X > hi, axis=1), axis=1)
    return straddle & ~outside


class _Cache:
    """Coal values, pairs and lever arms at vertices, by integer coordinates (finest units)."""

    def __init__(self, lo, hi, d):
        self.rows = _Rows(lo, hi)
        self.keys = self.rows.key(np.zeros((0, d), np.int64))[0]
        self.value = np.zeros(0)
        self.pair = np.zeros(0, np.int64)
        self.rho = np.zeros((0, d))
        self.d = d

    def insert(self, rows, value, rho, pair) -> None:
        k, inside = self.rows.key(rows)
        if not np.all(inside):  # pragma: no cover - cell vertices lie in the root simplices
            raise AssertionError("a vertex outside the cache's range")
        keys = np.concatenate([self.keys, k])
        order = np.argsort(keys, kind="stable")
        self.keys = keys[order]
        self.value = np.concatenate([self.value, value])[order]
        self.pair = np.concatenate([self.pair, pair])[order]
        self.rho = np.concatenate([self.rho, rho])[order]

    def get(self, rows, Xclipped, dist: _Distances):
        k, inside = self.rows.key(rows)
        if not np.all(inside):  # pragma: no cover
            raise AssertionError("a vertex outside the cache's range")
        uk, first, inv = np.unique(k, return_index=True, return_inverse=True)
        pos = np.minimum(np.searchsorted(self.keys, uk), max(len(self.keys) - 1, 0))
        known = (self.keys[pos] == uk) if len(self.keys) else np.zeros(len(uk), bool)
        if not np.all(known):
            new = np.flatnonzero(~known)
            value, pair, rho, _ = dist.evaluate(Xclipped[first[new]])
            self.insert(rows[first[new]], value, rho, pair)
        pos = np.searchsorted(self.keys, uk)[inv]
        return self.value[pos], self.rho[pos]
