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
             path endpoints are the scenario's (with continuous joints the box may be turned
             by the file's ``cut``: then it is the scenario's plus ``cut``, bit for bit, and
             the path's ends are the endpoints a whole number of turns away, inside it).
``pairs``    the file's pairs are the model's q-dependent pairs, of kinds coal can evaluate.
``values``   each recorded vertex value is coal's signed distance of its recorded pair at the
             vertex (clipped into the box) within ``1e-6 (1 + |v|)`` m, or a bound of the same
             sign and at most its magnitude (nopath's box-box gaps, capsule-box depths): an
             integrity check, since the values only choose the surface.
``mixed``    every simplex of ``T`` has vertices of both labels, all in the vertex table.
``closure``  across every mixed facet of a simplex of ``T`` lies a simplex of ``T``, unless the
             facet lies beyond a bounded coordinate's face of the box; no vertex of ``T`` lies
             on or beyond a continuous coordinate's end of the box (the cut).
``parity``   the polyline ``path`` (inside the box) crosses ``S ∩ T`` an odd number of times,
             with no breakpoint on the surface.
``loops``    (continuous joints only) the loop through the path's start once round each
             continuous coordinate crosses ``S ∩ T`` an even number of times.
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

With continuous joints the configuration space is ``M = T^k x B``: the box with each
continuous coordinate's ends identified (the digest binds the joint types, and the box is one
turn wide). ``T`` stays off the cut, so ``S ∩ box`` is a mod-2 cycle of ``M`` relative to the
outside of ``B``. A path from start to goal followed by the polyline backwards is a closed loop
of ``M``, homologous mod 2 to a sum of the loops once round the continuous coordinates, since
``H_1(M; Z/2)`` is spanned by them (``B`` is convex). The number of crossings mod 2 with a
relative cycle depends only on that class, and each loop crosses ``S`` an even number of times
(loops), so the path, like the polyline, crosses ``S`` an odd number of times.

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
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
from numba import njit, prange

from nopath._optional import require
from nopath.errors import InputError
from nopath.proof.export import ARRAYS, FORMAT, VERSION, model_digest, read_proof

#: Kinds of primitives the verifier evaluates with coal.
KINDS = ("box", "sphere", "capsule", "cylinder", "convex")

#: Every cell of the cover must have a bound below ``-MARGIN`` m (or the file's margin, if
#: larger): the prover's margin, so the two demand the same.
MARGIN = 1e-4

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

#: Root simplices per chunk of the cover check: the vertex cache holds one chunk's cells.
_ROOTS = 20_000

#: A cover is split over several processes only when it has about this many cells (starting
#: a process costs 2-5 s; below this the cover takes about as long in one).
_CELLS_FOR_PROCESSES = 2_000_000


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


def _names_a_scenario(src: str) -> bool:
    """A proof file is untrusted: the scenario it names must be a built-in or a scenario file,
    so that verifying it reads nothing else."""
    from nopath.scenarios import builtin_names

    return src in builtin_names() or Path(src).suffix.lower() in (".yaml", ".yml", ".json")


def verify_proof(
    path_or_doc,
    scenario=None,
    *,
    progress: Callable[[str], None] | None = None,
    check_digest: bool = True,
    workers: int = 1,
) -> VerifyReport:
    """Re-check an exported proof from scratch (module docstring); returns a report.

    ``path_or_doc`` is a proof file or its document (:func:`~nopath.proof.export.read_proof`);
    ``scenario`` a :class:`~nopath.scenarios.Scenario`, a built-in name or a scenario file
    (default: the file's ``scenario.source``). ``check_digest=False`` skips the digest
    comparison (for tests that change the scene on purpose; the report then never holds).
    ``workers`` > 1 checks the cover in that many processes (spawned; the calling script needs
    the usual ``if __name__ == "__main__":`` guard).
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
        where = path_or_doc if isinstance(path_or_doc, str | Path) else "the proof"
        if not isinstance(src, str) or not src:
            raise InputError(
                f"{where}: the proof file names no scenario; give one (--scenario FILE)"
            )
        if not _names_a_scenario(src):
            raise InputError(
                f"{where}: the proof names {src!r} as its scenario, which is neither a built-in "
                "nor a scenario file (.yaml, .yml, .json); give one (--scenario FILE)"
            )
        scenario = src
    say("verify: loading the scenario")
    sc = load_scenario(scenario)
    sd = sc.sdf
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers must be an integer >= 1, got {workers!r}")
    run = _Run(doc, sc, sd, coal, say, check_digest)
    run.workers = workers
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
            doc["arrays"] = {k: np.asarray(v) for k, v in arrays.items()}
        return doc
    if isinstance(path_or_doc, str | Path):
        return read_proof(path_or_doc)
    raise InputError(f"verify_proof: expected a proof file or document, got {path_or_doc!r}")


# ---------------------------------------------------------------------- lattice helpers


def coxeter(dim: int) -> np.ndarray:
    """``M`` (d, d): upper triangular, ``Mᵀ M = 2 (I - J / (d + 1))``."""
    gram = 2.0 * (np.eye(dim) - np.full((dim, dim), 1.0 / (dim + 1)))
    return np.ascontiguousarray(np.linalg.cholesky(gram).T)


@cache
def permutations(dim: int) -> np.ndarray:
    """(d!, d) the permutations of ``0..d-1`` in ``itertools`` (lexicographic) order: a proof
    file names a simplex's permutation by its row here."""
    return np.array(list(itertools.permutations(range(dim))), dtype=np.int64).reshape(-1, dim)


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
        self.rate = self._couplings(robot)

    def _couplings(self, robot) -> dict:
        """Per moving joint name: ``(coordinate, multiplier, offset)``; a mimic joint's value is
        ``multiplier * q[coordinate] + offset`` (its master's, followed to a coordinate)."""
        by_name = {j.name: j for j in robot.joints}
        out = {}
        for j in robot.joints:
            if j.type == "fixed":
                continue
            mult, off, cur, seen = 1.0, 0.0, j, set()
            while cur.mimic is not None:
                if cur.name in seen or cur.mimic.joint not in by_name:
                    raise InputError(f"joint {j.name}: its mimic chain does not end at a joint")
                seen.add(cur.name)
                mult, off = mult * cur.mimic.multiplier, off + mult * cur.mimic.offset
                cur = by_name[cur.mimic.joint]
            if not 0 <= cur.q_index < self.dof:
                raise InputError(f"joint {j.name}: no coordinate moves it")
            out[j.name] = (int(cur.q_index), float(mult), float(off))
        return out

    def link_poses(self, Q: np.ndarray) -> np.ndarray:
        """(N, dof) -> (N, L, 4, 4) world poses of the links: a child's pose is the parent's
        times the joint origin times the joint motion (rotation about / translation along the
        axis, in the joint frame, by the joint's value: its coordinate, or for a mimic joint
        ``multiplier * coordinate + offset``)."""
        N = Q.shape[0]
        T = np.empty((N, self.nlinks, 4, 4))
        T[:, self.root] = self.base
        for k in self.order[1:]:
            j = self.parent_joint[k]
            F = T[:, j.parent] @ j.origin
            a = np.asarray(j.axis, dtype=np.float64)
            if j.type == "fixed":
                T[:, k] = F
                continue
            c, mult, off = self.rate[j.name]
            val = mult * Q[:, c] + off
            if j.type in ("revolute", "continuous"):
                cs, sn = np.cos(val), np.sin(val)
                K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
                R = (
                    cs[:, None, None] * np.eye(3)
                    + (1.0 - cs)[:, None, None] * np.outer(a, a)
                    + sn[:, None, None] * K
                )
                out = F.copy()
                out[:, :3, :3] = F[:, :3, :3] @ R
                T[:, k] = out
            elif j.type == "prismatic":
                out = F.copy()
                out[:, :3, 3] += val[:, None] * (F[:, :3, :3] @ a)
                T[:, k] = out
            else:
                raise InputError(f"joint {j.name}: the verifier cannot move a {j.type} joint")
        return T

    def chain(self, link: int) -> list:
        """Moving joints from ``link`` up to the root."""
        out = []
        while (j := self.parent_joint[link]) is not None:
            if j.type != "fixed":
                out.append(j)
            link = j.parent
        return out


def _extreme_points(kind: str, p: np.ndarray, vertices) -> tuple[np.ndarray, float]:
    """Points (m, 3) in the solid's frame and a radius ``r``: every point of the solid is
    within ``r`` of their convex hull, so its largest distance to any line is at most the
    largest of the points' plus ``r`` (distance to a line is convex)."""
    if kind == "box":
        c = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
        return c * p[:3], 0.0
    if kind in ("capsule", "cylinder"):
        return np.array([[0.0, 0.0, -p[1]], [0.0, 0.0, p[1]]]), float(p[0])
    if kind == "convex":  # the hull's own vertices: it is their convex hull
        return np.asarray(vertices, dtype=np.float64).reshape(-1, 3), 0.0
    return np.zeros((1, 3)), float(p[0])  # sphere


def _bounding_radius(kind: str, p: np.ndarray, vertices=None) -> float:
    """Radius of a ball about the solid's origin that contains it."""
    if kind == "box":
        return float(np.linalg.norm(p[:3]))
    if kind == "capsule":
        return float(p[0] + p[1])
    if kind == "cylinder":
        return float(math.hypot(p[0], p[1]))
    if kind == "convex":
        return float(np.max(np.linalg.norm(np.asarray(vertices, float).reshape(-1, 3), axis=1)))
    return float(p[0])


def _coal_shape(coal, kind: str, p: np.ndarray, vertices=None):
    """coal's solid for a primitive (nopath half sizes -> coal full sizes; a convex hull is
    coal's hull of the vertices the digest binds)."""
    if kind == "box":
        return coal.Box(2.0 * p[0], 2.0 * p[1], 2.0 * p[2])
    if kind == "sphere":
        return coal.Sphere(float(p[0]))
    if kind == "capsule":
        return coal.Capsule(float(p[0]), 2.0 * p[1])
    if kind == "convex":
        pts = coal.StdVec_Vec3s()
        for v in np.asarray(vertices, dtype=np.float64).reshape(-1, 3):
            pts.append(v)
        return coal.ConvexBase.convexHull(pts, False, "")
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
            [
                _bounding_radius(prims[p].kind_name, np.asarray(prims[p].params), prims[p].vertices)
                for p in used
            ]
        )
        # a hull's frame origin need not lie in the hull: a point of it is within its radius
        self.pad = np.where([prims[p].kind_name == "convex" for p in used], self.radius, 0.0)
        # lever-arm data per used primitive: extreme points in its link frame, slack, chain
        self.points, self.rest, self.chains = [], [], []
        for p in used:
            E, r = _extreme_points(
                prims[p].kind_name, np.asarray(prims[p].params), prims[p].vertices
            )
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
        self.res = coal.DistanceResult()
        self.tf_a, self.tf_b = coal.Transform3s(), coal.Transform3s()
        pshape = {
            p: _coal_shape(coal, prims[p].kind_name, np.asarray(prims[p].params), prims[p].vertices)
            for p in used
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
        self.calls = 0
        self._arm_tables()

    def poses(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World link poses (N, L, 4, 4) and used primitives' poses (N, P, 4, 4)."""
        T = self.kin.link_poses(X)
        return T, T[:, self.links] @ self.local

    def _arm_tables(self) -> None:
        """The lever-arm data as arrays for :func:`_arms_kernel`."""
        P = len(self.used)
        mmax = max([len(E) for E in self.points] + [1])
        C = max([len(c) for c in self.chains] + [1])
        self.apoints = np.zeros((P, mmax, 3))
        self.anpoints = np.array([len(E) for E in self.points], dtype=np.int64)
        self.arest = np.array(self.rest, dtype=np.float64)
        self.ach = np.zeros((P, C, 3), dtype=np.int64)
        self.achx = np.zeros((P, C, 4))
        self.anchain = np.array([len(c) for c in self.chains], dtype=np.int64)
        for i, (E, chain) in enumerate(zip(self.points, self.chains, strict=True)):
            self.apoints[i, : len(E)] = E
            for c, j in enumerate(chain):
                q, mult, _ = self.kin.rate[j.name]
                self.ach[i, c] = (j.child, q, j.type == "prismatic")
                self.achx[i, c, :3] = np.asarray(j.axis, dtype=np.float64)
                self.achx[i, c, 3] = mult

    def arms(self, T: np.ndarray, pair: np.ndarray) -> np.ndarray:
        """(N, L, 4, 4) link poses and (N,) pairs -> (N, dof) the pairs' lever arms: per
        coordinate, the sum over the joints of the primitives' chains that it moves of
        ``|rate|`` times the largest distance of a primitive's points to the joint's axis (1
        for a prismatic joint; ``rate`` 1, or a mimic joint's multiplier); NaN for -1."""
        return _arms_kernel(
            np.ascontiguousarray(T),
            self.a_slot,
            self.b_slot,
            np.asarray(pair, dtype=np.int64),
            self.links,
            self.apoints,
            self.anpoints,
            self.arest,
            self.ach,
            self.achx,
            self.anchain,
            self.kin.dof,
        )

    def values_of(self, Pw: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Poses (N, P, 4, 4) of the used primitives and candidate pairs (N, c) (-1: none) ->
        the least coal value over each row's candidates and its pair (NaN, -1 where none is
        usable). Any pair's value is an upper bound of the model's signed distance, which is
        the least over all pairs."""
        N = cand.shape[0]
        value = np.full(N, np.inf)
        pair = np.full(N, -1, dtype=np.int64)
        R = np.ascontiguousarray(Pw[:, :, :3, :3])
        t = np.ascontiguousarray(Pw[:, :, :3, 3])
        for k in np.unique(cand[cand >= 0]).tolist():
            rows = np.flatnonzero(np.any(cand == k, axis=1))
            a, b = int(self.a_slot[k]), int(self.b_slot[k])
            solver, fixed = self.solvers[k], self.fixed[k]
            vals = np.empty(len(rows))
            res, req = self.res, self.req
            ta = self.tf_a
            tb = fixed if b < 0 else self.tf_b
            for n, i in enumerate(rows.tolist()):
                ta.setTransform(R[i, a], t[i, a])
                if b >= 0:
                    tb.setTransform(R[i, b], t[i, b])
                res.clear()  # a result keeps the least distance it has seen: start afresh
                vals[n] = solver(ta, tb, req, res)
            self.calls += len(rows)
            bad = ~np.isfinite(vals) | (np.abs(vals) >= 1e300)
            self.failures += int(bad.sum())
            vals[bad] = np.nan
            better = vals < value[rows]  # NaN never wins
            value[rows[better]] = vals[better]
            pair[rows[better]] = k
        value[pair < 0] = np.nan
        return value, pair

    def culled_candidates(self, Pw: np.ndarray) -> np.ndarray:
        """(N, J) every pair, in order of its bounding-sphere lower bound; pairs whose lower
        bound is above the least upper bound (the nearest pair's centre distance plus radii)
        cannot be the minimum and are left out (-1)."""
        cen = Pw[:, :, :3, 3]  # (N, P, 3)
        ca = cen[:, self.a_slot]
        cb = np.where(
            (self.b_slot >= 0)[None, :, None], cen[:, np.maximum(self.b_slot, 0)], self.ocentre
        )
        rb = np.where(self.b_slot >= 0, self.radius[np.maximum(self.b_slot, 0)], self.orad)
        dist = np.linalg.norm(ca - cb, axis=2)
        lb = dist - self.radius[self.a_slot] - rb  # (N, J): no pair's value is below this
        # the distance of two points of the solids bounds the pair's value from above: the
        # centres (a hull's: within its radius of its frame's origin)
        pb = np.where(self.b_slot >= 0, self.pad[np.maximum(self.b_slot, 0)], 0.0)
        ub = dist + self.pad[self.a_slot] + pb
        best_ub = ub.min(axis=1, keepdims=True)
        cand = np.broadcast_to(np.arange(len(self.pairs)), lb.shape).copy()
        cand[lb > best_ub] = -1
        return cand

    def evaluate(self, X: np.ndarray, cand: np.ndarray | None = None):
        """(N, d) configurations (inside the box) -> ``(value, pair, rho)``: the least coal
        value over the candidate pairs (N, c) (default: every pair that can be the least),
        its pair (-1: no usable value; the value is then NaN) and its lever arms (N, d)."""
        T, Pw = self.poses(X)
        if cand is None:
            cand = self.culled_candidates(Pw)
        value, pair = self.values_of(Pw, cand)
        return value, pair, self.arms(T, pair)


# ---------------------------------------------------------------------- the checks


class _Run:
    """The checks of one proof against one scenario, in order (each appends to ``checks``)."""

    def __init__(self, doc, scenario, sd, coal, say, check_digest):
        self.doc, self.sc, self.sd, self.coal, self.say = doc, scenario, sd, coal, say
        self.check_digest = check_digest
        self.periodic = np.asarray(scenario.robot.periodic, dtype=bool)  # (d,) continuous joints
        self.checks: list[Check] = []
        self.cells = 0
        self.worst = math.nan
        self.workers = 1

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
        self.mixed()  # the vertex table and labels (a failure is reported, the rest goes on)
        if pairs_ok:
            self.dist = _Distances(self.coal, self.sc, self.sd.dynamic_pairs)
            self.say(f"verify: {len(self.vertices)} vertex values with coal")
            self.values()
        else:
            self.skip(["values"], "the pairs cannot be evaluated")
        self.say(f"verify: {len(self.base)} simplices (closure)")
        self.closure()
        self.say("verify: parity")
        self.parity()
        if np.any(self.periodic):
            self.loops()
        if pairs_ok and self.m0 is not None:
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
            self.margin = max(MARGIN, float(doc.get("margin", MARGIN)))
            self.lower = np.array(doc["lower"], dtype=np.float64).reshape(-1)
            self.upper = np.array(doc["upper"], dtype=np.float64).reshape(-1)
            self.start = np.array(doc["start"], dtype=np.float64).reshape(-1)
            self.goal = np.array(doc["goal"], dtype=np.float64).reshape(-1)
            self.path = np.array(doc["path"], dtype=np.float64).reshape(-1, d)
            self.cut = np.array(doc.get("cut", np.zeros(d)), dtype=np.float64).reshape(-1)
            arrays = doc["arrays"]
            A = {k: np.asarray(arrays[k]) for k in ARRAYS}
        except (KeyError, TypeError, ValueError) as e:
            raise _Failed(f"a field is missing or malformed ({e!r})") from None
        self.d = d
        if not (1 <= d <= 8) or d != self.sc.robot.dof:
            raise _Failed(f"lattice dimension {d}, the robot has {self.sc.robot.dof} joints")
        for name, v in (("lower", self.lower), ("upper", self.upper), ("start", self.start)):
            if v.shape != (d,):
                raise _Failed(f"{name} has {v.size} numbers, expected {d}")
        if self.goal.shape != (d,) or self.offset.shape != (d,) or self.cut.shape != (d,):
            raise _Failed(f"goal, cut and lattice offset must have {d} numbers")
        finite = [self.lam, self.eps, *self.offset, *self.lower, *self.upper, *self.cut]
        finite += [*self.path.ravel()]
        if not all(math.isfinite(x) for x in finite) or not self.lam > 0:
            raise _Failed("non-finite numbers, or a resolution <= 0")
        if not (math.isfinite(self.margin) and self.eps > 0):
            raise _Failed("the depth epsilon must be > 0 and the margin finite")
        if len(self.path) < 2:
            raise _Failed("the parity path needs at least two points")
        if doc.get("values_at") != "vertex clipped into [lower, upper]":
            raise _Failed(f"values_at {doc.get('values_at')!r}: unknown convention")
        ints = [k for k, v in A.items() if k != "values" and not np.issubdtype(v.dtype, np.integer)]
        if ints:
            raise _Failed(f"arrays {ints} must be integers")
        base, rank = A["simplex_base"], A["simplex_perm"]
        N = len(base)
        if base.shape != (N, d) or rank.shape != (N,):
            raise _Failed(
                f"simplex arrays have shapes {base.shape} and {rank.shape}, expected "
                f"({N}, {d}) and ({N},)"
            )
        if N == 0:
            raise _Failed("the proof has no simplices")
        perms = permutations(d)
        if rank.min() < 0 or rank.max() >= len(perms):
            raise _Failed(f"a simplex_perm rank is outside 0..{len(perms) - 1}")
        self.base = base.astype(np.int64)
        self.perm = perms[rank.astype(np.int64)]
        # the vertex table: the simplices' vertices in lexicographic order
        V = simplex_vertices(self.base, self.perm)  # (N, d+1, d)
        self.vertices, inv = np.unique(V.reshape(-1, d), axis=0, return_inverse=True)
        self.sidx = inv.reshape(N, d + 1)
        self.V = V
        values, vpair = A["values"], A["vertex_pair"]
        if values.shape != (len(self.vertices),) or vpair.shape != values.shape:
            raise _Failed(
                f"{values.size} values and {vpair.size} pairs for the simplices' "
                f"{len(self.vertices)} vertices"
            )
        self.values_rec = values.astype(np.float64)
        if not np.all(np.isfinite(self.values_rec)):
            raise _Failed("non-finite vertex values")
        self.vpair = vpair.astype(np.int64)
        self.splits = self._decode_splits(A["split_mask"], N, d)
        self.M = coxeter(d)
        self.m0 = None
        halved = sum(len(r) for r, _ in self.splits)
        self.add(
            "format",
            True,
            f"{FORMAT} v{VERSION}: {N} simplices, {len(self.vertices)} vertices, {halved} cells "
            f"halved to level {len(self.splits)}, d = {d}, λ = {self.lam:g}, "
            f"ε = {self.eps:.6g} m, margin {self.margin:g} m",
        )

    def _decode_splits(self, mask: np.ndarray, N: int, d: int) -> list:
        """The halved cells per level, ``[(roots, codes), ...]``, from the file's bit mask."""
        bits = np.unpackbits(np.asarray(mask, dtype=np.uint8))
        if len(bits) < N:
            raise _Failed(f"the refinement mask has {len(bits)} bits, fewer than {N} simplices")
        out = []
        root = np.flatnonzero(bits[:N]).astype(np.int64)
        code = np.zeros(len(root), dtype=np.int64)
        at = N
        level = 0
        while len(root):
            out.append((root, code))
            if level >= MAX_LEVEL:
                raise _Failed(f"cells halved beyond level {MAX_LEVEL}")
            want = len(root) * 2**d
            if at + want > len(bits):
                if np.any(bits[at:]):
                    raise _Failed("the refinement mask ends inside a level")
                break
            m = bits[at : at + want].reshape(len(root), 2**d)
            at += want
            rows, q = np.nonzero(m)
            root = root[rows]
            code = code[rows] | (q.astype(np.int64) << (CODE_BITS * level))
            level += 1
        if np.any(bits[at:]) or len(bits) - at >= 8:
            raise _Failed("the refinement mask has bits after its last level")
        return out

    def cartesian(self, Y: np.ndarray, level: int = 0) -> np.ndarray:
        """(..., d) integer lattice coordinates in level units -> Cartesian points
        ``λ M y + offset`` (the summation order of nopath's lattice, so recorded vertices map
        to the same floats)."""
        Y = np.asarray(Y, dtype=np.int64)
        shape = Y.shape
        Z = np.ascontiguousarray(Y.reshape(-1, 1, self.d)) if Y.ndim != 3 else Y
        out = _cartesian_kernel(Z, float(1 << level), self.M, self.lam, self.offset)
        return out.reshape(shape)

    def clip(self, X: np.ndarray) -> np.ndarray:
        return np.clip(X, self.lower, self.upper)

    # -- digest
    def same_point(self, q: np.ndarray, p: np.ndarray, per: np.ndarray) -> bool:
        """``q`` is ``p``: bounded coordinates equal bit for bit; a continuous one inside the
        file's box and a whole number of turns away, to 1e-12 rad. (That slack cannot change a
        count: the surface's points are in collision by the margin, and a free endpoint has a
        positive distance, so no point of the surface lies within 1e-12 rad of it.)"""
        if q.shape != p.shape or not np.array_equal(q[~per], p[~per]):
            return False
        qc, pc = q[per], p[per]
        turns = (qc - pc) / (2 * math.pi)
        inside = np.all((qc >= self.lower[per]) & (qc <= self.upper[per]))
        return bool(inside and np.all(np.abs(turns - np.round(turns)) * 2 * math.pi <= 1e-12))

    def digest(self) -> None:
        sc = self.sc
        robot = sc.robot
        problems = []
        per = np.asarray(robot.periodic, dtype=bool)
        continuous = [n for n, p in zip(robot.joint_names, per, strict=True) if p]
        if list(self.doc.get("continuous", [])) != continuous:
            problems.append(
                f"the file's continuous joints {self.doc.get('continuous', [])} are not the "
                f"scenario's {continuous}"
            )
        width = np.asarray(robot.upper, float)[per] - np.asarray(robot.lower, float)[per]
        if not np.allclose(width, 2 * math.pi, rtol=0, atol=1e-12):
            problems.append(
                f"a continuous joint's box is {width.tolist()} rad wide, not one turn (2 pi)"
            )
        # the scenario's Problem uses exactly these numbers (the robot's limits, the scenario's
        # endpoints); building a Problem would evaluate nopath's own distance at the endpoints
        lower = np.asarray(robot.lower, dtype=np.float64)
        upper = np.asarray(robot.upper, dtype=np.float64)
        start = np.asarray(sc.start, dtype=np.float64)
        goal = np.asarray(sc.goal, dtype=np.float64)
        # the box of the continuous coordinates may be turned (the torus cut open elsewhere):
        # the file's box is the scenario's plus the file's cut, bit for bit; the path's ends are
        # the scenario's endpoints, continuous coordinates taken into that box
        if np.any(self.cut[~per] != 0):
            problems.append("the file turns the box of a bounded joint (cut != 0)")
        for name, mine, theirs in (
            ("lower", self.lower, lower + self.cut),
            ("upper", self.upper, upper + self.cut),
            ("start", self.start, start),
            ("goal", self.goal, goal),
        ):
            if mine.shape != theirs.shape or not np.array_equal(mine, theirs):
                problems.append(
                    f"the file's {name} {np.round(mine, 6).tolist()} is not the "
                    f"scenario's {np.round(theirs, 6).tolist()}"
                )
        for name, mine, theirs in (
            ("path start", self.path[0], start),
            ("path end", self.path[-1], goal),
        ):
            if not self.same_point(mine, theirs, per):
                problems.append(
                    f"the file's {name} {np.round(mine, 6).tolist()} is not the scenario's "
                    f"{np.round(theirs, 6).tolist()} (continuous coordinates in the file's box)"
                )
        bounded = list(getattr(robot, "bounded_continuous", ()))
        if list(self.doc.get("bounded_continuous", [])) != bounded:
            problems.append(
                f"the file's bounded continuous joints {self.doc.get('bounded_continuous')} "
                f"are not the scenario's {bounded}"
            )
        if self.check_digest:
            mine = model_digest(self.sd, lower, upper, start, goal)
            if mine != self.doc.get("digest"):
                problems.insert(
                    0,
                    f"the file's digest {str(self.doc.get('digest'))[:16]}... is not the "
                    f"scenario's {mine[:16]}... (another robot, base pose, scene, collision "
                    "model, box or endpoints)",
                )
        if problems:
            self.add("digest", False, "; ".join(problems))
        elif not self.check_digest:
            self.add("digest", False, "not checked (check_digest=False); box and endpoints agree")
        else:
            note = ""
            if bounded:
                note = (
                    f"; continuous in the description, bounded by the scenario's joint_limits: "
                    f"{', '.join(bounded)} (the proof holds inside those limits only)"
                )
            if continuous:
                note += (
                    f"; continuous, turning freely: {', '.join(continuous)} (the proof holds on "
                    "the torus, for paths that go round them any number of times)"
                )
            self.add(
                "digest",
                True,
                f"{mine[:16]}... matches {sc.name} (robot, base pose, scene, model, box, start, "
                f"goal){note}",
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
        if len(model) == 0:
            return self.add("pairs", False, "the model has no configuration-dependent pair")
        mimic = [j.name for j in robot.joints if j.type != "fixed" and j.mimic is not None]
        hulls = sum(
            1
            for p in {a for a, _, _ in model} | {b for _, b, s in model if s}
            if robot.primitives[p].kind_name == "convex"
        )
        extra = []
        if hulls:
            extra.append(f"{hulls} convex hulls (coal's hulls of the digest's vertices)")
        if mimic:
            extra.append(f"mimic joints {', '.join(mimic)} (arms at |multiplier| times)")
        return self.add(
            "pairs",
            True,
            f"{len(model)} pairs, as in the collision model"
            + (f"; {'; '.join(extra)}" if extra else ""),
        )

    # -- values
    def values(self) -> None:
        X = self.clip(self.cartesian(self.vertices))
        vp = self.vpair
        bad_index = (vp < -1) | (vp >= len(self.dist.pairs))
        recorded = np.where(bad_index, -1, vp)
        # coal's value of each vertex's recorded pair: what the cover uses (any pair's value
        # bounds the least one from above); a vertex with none gets the least over all pairs
        req, _, rho_req = self.dist.evaluate(X, recorded[:, None])
        rec = self.values_rec
        static = vp == -1
        full = np.full(len(X), np.nan)
        m0, pair0, rho0 = req.copy(), recorded.copy(), rho_req
        if np.any(static | bad_index):
            sel = np.flatnonzero(static | bad_index)
            v, p, r = self.dist.evaluate(X[sel])
            full[sel] = v
            m0[sel], pair0[sel], rho0[sel] = v, p, r
        tol = VALUE_TOL * (1.0 + np.abs(rec))
        has = (vp >= 0) & ~bad_index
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
        wrong = has & (dev > tol)
        failed = has & np.isnan(req)
        # a vertex whose minimum is a pair that never moves (-1): its value cannot exceed the
        # q-dependent minimum
        wrong_static = static & ~(rec <= full + tol)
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
        if np.any(np.isnan(m0)):
            problems.append(f"no usable coal value at {int(np.isnan(m0).sum())} vertices")
        if problems:
            self.add("values", False, "; ".join(problems))
            return
        self.m0, self.pair0, self.rho0 = m0, pair0, rho0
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
        self.g = self.values_rec[self.sidx] + self.eps  # (N, d+1)
        inside = self.g <= 0
        notmixed = inside.all(axis=1) | (~inside).all(axis=1)
        # the simplices' table (padded for the neighbours the closure walk looks up)
        self.sindex = _Rows.of(np.concatenate([self.base, self.perm], axis=1), pad=1)
        dup = self.sindex.duplicates()
        problems = []
        if np.any(notmixed):
            s = int(np.flatnonzero(notmixed)[0])
            problems.append(
                f"{int(notmixed.sum())} simplices are not mixed at ε = {self.eps:.6g}, e.g. "
                f"simplex {s} (base {self.base[s].tolist()}, perm {self.perm[s].tolist()})"
            )
        if dup:
            problems.append(f"{dup} simplices appear twice")
        self.inside = inside
        if problems:
            return self.add("mixed", False, "; ".join(problems))
        return self.add("mixed", True, f"all {len(self.base)} simplices are mixed")

    # -- closure
    def closure(self) -> None:
        d = self.d
        sindex = self.sindex
        X = self.cartesian(self.V)  # (N, d+1, d)
        # only a bounded coordinate's faces bound the box; a continuous coordinate's two ends
        # are the cut, one set of points of the torus: the surface must stay off them
        per = self.periodic
        bounded = ~per
        Xp = X[..., per]
        on_cut = np.any((Xp <= self.lower[per]) | (Xp >= self.upper[per]), axis=(1, 2))
        if np.any(on_cut):
            s = int(np.flatnonzero(on_cut)[0])
            self.add(
                "closure",
                False,
                f"{int(on_cut.sum())} simplices reach the cut of a continuous joint (a vertex "
                f"at or beyond its end of the box, e.g. simplex {s}): the surface is not "
                "shown closed on the circle",
            )
            return
        open_, first, checked, outside_n = 0, None, 0, 0
        for f in range(d + 1):
            keep = np.arange(d + 1) != f
            li = self.inside[:, keep]
            mixed = li.any(axis=1) & ~li.all(axis=1)
            Xf = X[:, keep]
            outside = np.any(
                (np.all(Xf < self.lower, axis=1) | np.all(Xf > self.upper, axis=1)) & bounded,
                axis=1,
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
        got = self.crossings(path)
        if got is None:
            self.add("parity", False, "degenerate: the path passes through a vertex of S")
            return
        crossings, pieces, intree = got
        ok = crossings % 2 == 1
        self.add(
            "parity",
            ok,
            f"the path ({len(path) - 1} segment(s), {pieces} pieces, {intree} in the proof's "
            f"simplices) crosses the surface {crossings} times ({'odd' if ok else 'even'})",
        )

    def loops(self) -> None:
        """Each loop once round a continuous coordinate (from the start, that coordinate run
        from the box's lower to its upper end) crosses ``S ∩ T`` an even number of times."""
        names = [n for n, p in zip(self.sc.robot.joint_names, self.periodic, strict=True) if p]
        counts = []
        for i in np.flatnonzero(self.periodic):
            a, b = self.path[0].copy(), self.path[0].copy()
            a[i], b[i] = self.lower[i], self.upper[i]
            got = self.crossings(np.stack([a, b]))
            if got is None:
                self.add("loops", False, "degenerate: a loop passes through a vertex of S")
                return
            counts.append(got[0])
        odd = [f"{n} ({c})" for n, c in zip(names, counts, strict=True) if c % 2]
        said = ", ".join(f"{n}: {c}" for n, c in zip(names, counts, strict=True))
        if odd:
            self.add(
                "loops",
                False,
                f"the loop round {', '.join(odd)} crosses the surface an odd number of times: it "
                "does not bound a region of the torus (a path may go round)",
            )
        else:
            self.add("loops", True, f"each loop round a continuous joint crosses it evenly: {said}")

    def crossings(self, path: np.ndarray) -> tuple[int, int, int] | None:
        """(crossings of ``S ∩ T``, pieces, pieces in ``T``) along the polyline ``path``; None
        when a breakpoint lies on the surface (the count is undecidable)."""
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
                return None
            crossings += int(np.sum((e0 <= 0) != (e1 <= 0)))
        return crossings, pieces, intree

    # -- cover
    def cover(self) -> None:
        """Every cell that meets ``S`` inside the box and is not halved by the file has a
        bound below ``-margin``; a halved cell's halves that meet ``S`` are covered in turn.
        Root simplices are taken in chunks (memory bounded by a chunk's cells), by ``workers``
        processes when more than one."""
        lo, hi = self.lower, self.upper
        tol = SURFACE_TOL * max(1.0, float(np.max(np.abs(self.g))))
        roots = np.flatnonzero(_meets(self.g, self.cartesian(self.V), lo, hi, tol))
        # about as many cells as the roots and the halves of the halved cells: processes only
        # pay off on a large cover (starting one costs seconds: imports, scenario, meshes)
        work = len(roots) + sum(len(r) for r, _ in self.splits) * 2**self.d
        parts = 1 if work < _CELLS_FOR_PROCESSES else max(1, min(self.workers, len(roots)))
        if parts == 1:
            st, reached = self.cover_roots(roots, tol, self.say)
        else:
            # more pieces than processes, contiguous (the chunk caches stay local): a process
            # that finishes early takes the next piece
            st, reached = self._cover_in_processes(parts, np.array_split(roots, 4 * parts), tol)
        self.cells = st.cells
        self.worst = st.worst if st.cells else math.nan
        unused = int(sum(int((~r).sum()) for r in reached))
        note = ""
        if st.failures:
            note = f"; coal failed {st.failures} times (those pair values were not used)"
        if st.failing:
            b, lv, r, c = st.first_fail
            self.fail_cell = (r, lv, c)
            self.add(
                "cover",
                False,
                f"{st.failing} cells are not shown in collision (bound not below "
                f"-{self.margin:g} m); worst: simplex {r}, level {lv}, code {c}: bound "
                f"{b:+.6g} m with coal" + note,
            )
        else:
            self.add(
                "cover",
                True,
                f"{st.cells} cells cover the surface inside the box, worst bound "
                f"{st.worst:+.4g} m (needed below -{self.margin:g} m); {st.calls} coal calls"
                + (f" in {parts} processes" if parts > 1 else "")
                + (f"; {unused} halved cells of the file not needed" if unused else "")
                + note,
            )

    def _cover_in_processes(self, workers, pieces, tol):
        """:meth:`cover_roots` of each piece of the roots in ``workers`` processes (spawned:
        the parent's threads are not fork-safe; each gets the checks' state once); the
        outcomes merged."""
        import concurrent.futures as cf
        import multiprocessing as mp

        state = {k: getattr(self, k) for k in _WORKER_STATE}
        self.say(f"verify: cover in {workers} processes")
        out = _CoverState()
        reached = [np.zeros(len(r), dtype=bool) for r, _ in self.splits]
        pool = cf.ProcessPoolExecutor(
            workers,
            mp_context=mp.get_context("spawn"),
            initializer=_start_worker,
            initargs=(state, self.sc),
        )
        try:
            # the workers start with Ctrl-C blocked (the signal mask survives exec), so a
            # Ctrl-C reaches this process alone, which stops them: no worker prints a
            # traceback. Here it waits until the workers are started, then arrives.
            previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            try:
                jobs = [pool.submit(_cover_piece, piece, tol) for piece in pieces]
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, previous)
            for job in cf.as_completed(jobs):
                st, got = job.result()
                out.merge(st)
                for mine, theirs in zip(reached, got, strict=True):
                    mine |= theirs
        except BaseException:
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
        return out, reached

    def cover_roots(self, roots, tol, say):
        """Cover the cells below ``roots``; returns the outcome and, per level, which halved
        cells of the file were reached."""
        d = self.d
        K = len(self.splits)
        if getattr(self, "_tables", None) is None:  # once per run (a process covers pieces)
            self._tables = [_Rows.of(np.stack([r, c], axis=1)) for r, c in self.splits]
            self._X0 = self.cartesian(self.V)
        tables, X0 = self._tables, self._X0
        reached = [np.zeros(len(r), dtype=bool) for r, _ in self.splits]
        st = _CoverState()
        calls0, fail0 = self.dist.calls, self.dist.failures
        t_last = time.perf_counter()
        for s0 in range(0, len(roots), _ROOTS):
            chunk = roots[s0 : s0 + _ROOTS]
            Vc = self.V[chunk].reshape(-1, d)
            cache = _Cache(d, expect=len(Vc) * 8)
            sid = self.sidx[chunk].ravel()
            idx = cache.put(Vc << K)
            cache.value[idx], cache.rho[idx] = self.m0[sid], self.rho0[sid]
            level = 0
            cells = _Cells(
                chunk,
                np.zeros(len(chunk), dtype=np.int64),
                self.base[chunk],
                self.perm[chunk],
                self.V[chunk],
                self.g[chunk],
                X0[chunk],
            )
            while len(cells.root):
                if time.perf_counter() - t_last > 5.0:
                    t_last = time.perf_counter()
                    say(
                        f"verify: cover, {st.cells} cells checked, root simplices {s0}/{len(roots)}"
                    )
                if level < K:
                    hit = tables[level].find(np.stack([cells.root, cells.code], axis=1))
                    split = hit >= 0
                    reached[level][hit[split]] = True
                else:
                    split = np.zeros(len(cells.root), dtype=bool)
                leaf = np.flatnonzero(~split)
                for c0 in range(0, len(leaf), _CHUNK):
                    self.check_cells(level, cells.take(leaf[c0 : c0 + _CHUNK]), tol, K, cache, st)
                go = np.flatnonzero(split)
                if not len(go):
                    break
                step = max(1, _CHUNK // 2**d)
                parts = [
                    self.halves(level, cells.take(go[c0 : c0 + step]), tol)
                    for c0 in range(0, len(go), step)
                ]
                cells = _Cells.join(parts)
                level += 1
        st.calls = self.dist.calls - calls0
        st.failures = self.dist.failures - fail0
        return st, reached

    def check_cells(self, level, cells, tol, K, cache, st) -> None:
        """Bound the leaf cells; where a bound from the root's pairs is not enough, again with
        the least over all pairs at the cell's vertices; record the outcome in ``st``."""
        if not len(cells.root):
            return
        bound = self.bounds(level, cells, tol, K, cache, full=False)
        bad = np.flatnonzero(~(bound < -self.margin))
        if len(bad):
            bound[bad] = self.bounds(level, cells.take(bad), tol, K, cache, full=True)
        bound = np.where(np.isnan(bound), np.inf, bound)
        st.cells += len(cells.root)
        st.worst = max(st.worst, float(bound.max()))
        bad = ~(bound < -self.margin)
        if np.any(bad):
            st.failing += int(bad.sum())
            j = int(np.argmax(bound))
            if st.first_fail is None or bound[j] > st.first_fail[0]:
                st.first_fail = (float(bound[j]), level, int(cells.root[j]), int(cells.code[j]))

    def halves(self, level, cells, tol) -> _Cells:
        """The halves of ``cells`` that meet the surface inside the box (next level)."""
        d = self.d
        nkids = 2**d
        n = len(cells.root)
        off, tau = child_template(d)
        cb, cp, Yc = _halves_kernel(
            np.ascontiguousarray(cells.base), np.ascontiguousarray(cells.perm), off, tau
        )
        croot = np.repeat(cells.root, nkids)
        kid = np.tile(np.arange(nkids, dtype=np.int64), n)
        ccode = np.repeat(cells.code, nkids) | (kid << (CODE_BITS * level))
        ell = self.interpolate(croot, Yc, level + 1)
        Xc = self.cartesian(Yc, level + 1)
        keep = _meets(ell, Xc, self.lower, self.upper, tol)
        return _Cells(croot[keep], ccode[keep], cb[keep], cp[keep], Yc[keep], ell[keep], Xc[keep])

    def interpolate(self, root: np.ndarray, Y: np.ndarray, level: int) -> np.ndarray:
        """The interpolant of ``g`` over each root simplex at points ``Y`` (n, k, d) given in
        level units."""
        return _interpolate_kernel(
            np.ascontiguousarray(Y, dtype=np.int64),
            float(1 << level),
            self.base[root],
            self.perm[root],
            self.g[root],
        )

    def bounds(self, level, cells, tol, K, cache, full) -> np.ndarray:
        """Upper bound of the signed distance over ``S`` inside the box in each cell. Values
        at vertices the cache lacks come from the pairs recorded at the root simplex's
        vertices (``full``: from every pair that can be the least, for every vertex)."""
        d = self.d
        Y, X = cells.Y, cells.X
        n = len(cells.root)
        keys = (Y << (K - level)).reshape(-1, d)
        idx = cache.put(keys)
        need = np.isnan(cache.value[idx])
        if full:
            need |= ~cache.exact[idx]
        if np.any(need):
            sel = np.flatnonzero(need)
            u, first = np.unique(idx[sel], return_index=True)
            rows = sel[first]  # one evaluation per distinct vertex
            Xn = self.clip(X.reshape(-1, d)[rows])
            if full:
                v, _, r = self.dist.evaluate(Xn)
            else:
                # the pairs recorded at the root simplex's vertices (any pair's value bounds
                # the least from above; a cell they do not cover is retried with every pair)
                cand = self.pair0[self.sidx[np.repeat(cells.root, d + 1)[rows]]]
                v, _, r = self.dist.evaluate(Xn, cand)
            cache.value[u], cache.rho[u], cache.exact[u] = v, r, full
        m, rho = cache.value[idx], cache.rho[idx]
        m, rho = m.reshape(n, d + 1), rho.reshape(n, d + 1, d)
        return _bound_kernel(cells.ell, m, np.ascontiguousarray(rho), X, tol)


@dataclass
class _CoverState:
    cells: int = 0
    worst: float = -math.inf
    failing: int = 0
    first_fail: tuple | None = None
    calls: int = 0
    failures: int = 0

    def merge(self, o: _CoverState) -> None:
        self.cells += o.cells
        self.worst = max(self.worst, o.worst)
        self.failing += o.failing
        self.calls += o.calls
        self.failures += o.failures
        if o.first_fail is not None and (
            self.first_fail is None or o.first_fail[0] > self.first_fail[0]
        ):
            self.first_fail = o.first_fail


#: What a cover process needs of the checks before it (arrays and numbers, pickled).
_WORKER_STATE = (
    "d",
    "lam",
    "offset",
    "M",
    "lower",
    "upper",
    "margin",
    "splits",
    "base",
    "perm",
    "V",
    "sidx",
    "g",
    "m0",
    "rho0",
    "pair0",
)


_WORKER: list = []  # in a cover process: its _Run


def _start_worker(state: dict, scenario) -> None:
    """A cover process's start: the checks' state and its own coal solvers."""
    import numba

    numba.set_num_threads(1)
    run = _Run.__new__(_Run)
    run.__dict__.update(state)
    run.dist = _Distances(_import_coal(), scenario, scenario.sdf.dynamic_pairs)
    _WORKER.append(run)


def _cover_piece(roots, tol):
    """One piece of the cover in a cover process (:meth:`_Run.cover_roots`)."""
    return _WORKER[0].cover_roots(roots, tol, lambda s: None)


@dataclass
class _Cells:
    """Cells of one level: root simplex, code, base and perm (level units), vertices Y
    (n, d+1, d), the interpolated ``g`` there (n, d+1) and their points X (n, d+1, d)."""

    root: np.ndarray
    code: np.ndarray
    base: np.ndarray
    perm: np.ndarray
    Y: np.ndarray
    ell: np.ndarray
    X: np.ndarray

    def take(self, i) -> _Cells:
        return _Cells(*(getattr(self, f)[i] for f in _CELL_FIELDS))

    @staticmethod
    def join(parts) -> _Cells:
        return _Cells(*(np.concatenate([getattr(p, f) for p in parts]) for f in _CELL_FIELDS))


_CELL_FIELDS = ("root", "code", "base", "perm", "Y", "ell", "X")


@njit(cache=True, parallel=True)
def _cartesian_kernel(Y, scale, M, lam, offset):
    """(n, k, d) integer points in units of ``1 / scale`` -> ``λ M y + offset``, summing the
    columns of ``M`` in order (as nopath's lattice does, so a vertex maps to the same
    floats)."""
    n, k, d = Y.shape
    out = np.empty((n, k, d))
    for i in prange(n):
        for v in range(k):
            for r in range(d):
                acc = 0.0
                for j in range(d):
                    acc += (Y[i, v, j] / scale) * M[r, j]
                out[i, v, r] = acc * lam + offset[r]
    return out


@njit(cache=True, parallel=True)
def _meets_kernel(ell, X, lo, hi, tol):
    """(n,) cells whose values (n, k) are not all above ``tol`` nor all below ``-tol`` and
    whose vertices (n, k, d) are not all beyond one face of the box."""
    n, k = ell.shape
    d = X.shape[2]
    out = np.zeros(n, dtype=np.bool_)
    for i in prange(n):
        emin, emax = ell[i, 0], ell[i, 0]
        for v in range(1, k):
            emin = min(emin, ell[i, v])
            emax = max(emax, ell[i, v])
        if emin > tol or emax < -tol:
            continue
        ok = True
        for j in range(d):
            below, above = True, True
            for v in range(k):
                below = below and X[i, v, j] < lo[j]
                above = above and X[i, v, j] > hi[j]
            if below or above:
                ok = False
        out[i] = ok
    return out


@njit(cache=True, parallel=True)
def _interpolate_kernel(Y, scale, base, perm, g):
    """(n, k) the linear interpolant of ``g`` (n, d+1) over the simplices ``(base, perm)``
    (n, d) at the points ``Y / scale`` (n, k, d): barycentric coordinates from the sorted
    fractional parts (``barycentric``)."""
    n, k, d = Y.shape
    out = np.empty((n, k))
    for i in prange(n):
        for v in range(k):
            prev = 1.0
            acc = 0.0
            for j in range(d):
                f = Y[i, v, perm[i, j]] / scale - base[i, perm[i, j]]
                acc += (prev - f) * g[i, j]
                prev = f
            out[i, v] = acc + prev * g[i, d]
    return out


@njit(cache=True, parallel=True)
def _bound_kernel(ell, m, rho, X, tol):
    """(n,) per cell: the largest interpolated ``m`` on ``{ell = 0}`` (points on edges whose
    ends have strictly opposite ``ell``, and vertices with ``|ell| <= tol``) plus
    ``sum_j max_v rho[v, j] * (extent_j / 2)``, or where smaller the bound of one vertex alone
    over the cell, ``min_v (m[v] + sum_j rho[v, j] * max_u |X[u, j] - X[v, j]|)``; NaN where
    a value or an arm is NaN."""
    n, k = ell.shape
    d = X.shape[2]
    out = np.empty(n)
    for i in prange(n):
        top = -np.inf
        bad = False
        for a in range(k):
            ea = ell[i, a]
            if m[i, a] != m[i, a]:
                bad = True
            if abs(ea) <= tol and m[i, a] > top:
                top = m[i, a]
            for b in range(a + 1, k):
                eb = ell[i, b]
                if (ea < 0.0 < eb) or (eb < 0.0 < ea):
                    val = m[i, a] + (ea / (ea - eb)) * (m[i, b] - m[i, a])
                    if val > top:
                        top = val
        slack = 0.0
        for j in range(d):
            lo, hi, arm = X[i, 0, j], X[i, 0, j], 0.0
            for v in range(k):
                lo = min(lo, X[i, v, j])
                hi = max(hi, X[i, v, j])
                r = rho[i, v, j]
                if r != r:
                    bad = True
                arm = max(arm, r)
            slack += arm * (hi - lo) / 2.0
        # or one vertex alone, over the whole cell: m_v + sum_j rho[v, j] * (largest |x_j - v_j|)
        alone = np.inf
        for v in range(k):
            s = m[i, v]
            for j in range(d):
                e = 0.0
                for u in range(k):
                    e = max(e, abs(X[i, u, j] - X[i, v, j]))
                s += rho[i, v, j] * e
            alone = min(alone, s)
        out[i] = np.nan if bad else min(top + slack, alone)
    return out


def _meets(ell: np.ndarray, X: np.ndarray, lo, hi, tol) -> np.ndarray:
    """(n,) cells whose ``g`` values (n, k) are not all above ``tol`` nor all below ``-tol``
    and whose vertices (n, k, d) are not all beyond one face of the box."""
    return _meets_kernel(
        np.ascontiguousarray(ell, dtype=np.float64),
        np.ascontiguousarray(X, dtype=np.float64),
        np.asarray(lo, dtype=np.float64),
        np.asarray(hi, dtype=np.float64),
        float(tol),
    )


class _Cache:
    """Coal values and lever arms at vertices (integer coordinates in the finest units) of one
    chunk of root simplices, in an open-addressing table; ``exact`` marks values that are the
    least over all pairs."""

    def __init__(self, d: int, expect: int = 1024):
        self.d = d
        self.n = 0
        self._alloc(max(16, 1 << int(2 * expect - 1).bit_length()))

    def _alloc(self, cap: int) -> None:
        old = (self.n, getattr(self, "rows", None))
        self.slots = np.full(cap, -1, dtype=np.int64)
        self.mask = cap - 1
        room = cap // 2
        rows = np.empty((room, self.d), dtype=np.int64)
        value = np.full(room, np.nan)
        rho = np.full((room, self.d), np.nan)
        exact = np.zeros(room, dtype=bool)
        n, prev = old
        if prev is not None and n:
            rows[:n], value[:n], rho[:n], exact[:n] = (
                prev[:n],
                self.value[:n],
                self.rho[:n],
                self.exact[:n],
            )
            _table_put(self.slots, self.mask, rows, 0, prev[:n].copy())
        self.rows, self.value, self.rho, self.exact = rows, value, rho, exact

    def put(self, keys) -> np.ndarray:
        """Indices of ``keys`` (m, d), entering the absent ones (values NaN until set)."""
        while self.n + len(keys) > len(self.rows):
            self._alloc(2 * len(self.slots))
        idx, self.n = _table_put(
            self.slots, self.mask, self.rows, self.n, np.ascontiguousarray(keys)
        )
        return idx


# ---------------------------------------------------------------------- compiled array work
# (the verifier's own: nothing here is shared with the prover)


@njit(cache=True, parallel=True)
def _halves_kernel(base, perm, off, tau):
    """Children of the simplices ``(base, perm)`` (n, d) (child ``q`` of template ``(off, tau)``:
    base ``2 b + o'`` with ``o'[perm[i]] = off[q, i]``, perm ``perm[tau[q, k]]``) and their
    vertices: bases, perms (n * c, d) and vertices (n * c, d + 1, d), in next-level units."""
    n, d = base.shape
    c = off.shape[0]
    cb = np.empty((n * c, d), dtype=np.int64)
    cp = np.empty((n * c, d), dtype=np.int64)
    Y = np.empty((n * c, d + 1, d), dtype=np.int64)
    for i in prange(n):
        for q in range(c):
            r = i * c + q
            for j in range(d):
                cb[r, j] = 2 * base[i, j]
            for j in range(d):
                cb[r, perm[i, j]] += off[q, j]
            for k in range(d):
                cp[r, k] = perm[i, tau[q, k]]
            for j in range(d):
                Y[r, 0, j] = cb[r, j]
            for v in range(1, d + 1):
                for j in range(d):
                    Y[r, v, j] = Y[r, v - 1, j]
                Y[r, v, cp[r, v - 1]] += 1
    return cb, cp, Y


@njit(cache=True)
def _row_hash(row):
    h = np.uint64(1469598103934665603)
    for x in row:
        h = (h ^ np.uint64(x & 0xFFFFFFFFFFFF)) * np.uint64(1099511628211)
        h ^= h >> np.uint64(29)
    return h


@njit(cache=True)
def _same_row(rows, r, key):
    for j in range(key.shape[0]):
        if rows[r, j] != key[j]:
            return False
    return True


@njit(cache=True)
def _table_put(slots, mask, rows, n, keys):
    """Index of each of ``keys`` (m, d) in ``rows``, entering the absent ones at ``n``, ``n +
    1``, ...; returns the indices and the new count (the caller leaves room: ``rows`` has
    ``n + m`` rows at least and the table stays at most half full)."""
    m = keys.shape[0]
    out = np.empty(m, dtype=np.int64)
    for i in range(m):
        s = np.int64(_row_hash(keys[i]) & np.uint64(mask))
        while True:
            r = slots[s]
            if r < 0:
                rows[n] = keys[i]
                slots[s] = n
                out[i] = n
                n += 1
                break
            if _same_row(rows, r, keys[i]):
                out[i] = r
                break
            s = (s + 1) & mask
    return out, n


@njit(cache=True, parallel=True)
def _arms_kernel(T, a_slot, b_slot, pair, links, points, npoints, rest, ch, ch_axis, nchain, dof):
    """(n, dof) per configuration: the lever arms of the pair ``pair[i]`` (its robot
    primitive's, plus the other primitive's for a self pair; NaN for -1). A primitive ``p``'s
    arm for coordinate ``q`` adds, per joint of its chain moved by ``q`` (``ch[p, c]``: child
    link, coordinate, prismatic flag; ``ch_axis[p, c]``: axis in the child frame and rate),
    ``|rate|`` times the largest distance of its ``npoints[p]`` points (link frame) to the
    joint's axis, plus ``rest[p]`` (1 for a prismatic joint)."""
    n = T.shape[0]
    out = np.zeros((n, dof))
    for i in prange(n):
        k = pair[i]
        if k < 0:
            for q in range(dof):
                out[i, q] = np.nan
            continue
        for side in range(2):
            p = a_slot[k] if side == 0 else b_slot[k]
            if p < 0:
                continue
            L = links[p]
            for c in range(nchain[p]):
                J, q, prism = ch[p, c, 0], ch[p, c, 1], ch[p, c, 2]
                rate = abs(ch_axis[p, c, 3])
                if prism:
                    out[i, q] += rate
                    continue
                a0 = T[i, J, 0, 0] * ch_axis[p, c, 0] + T[i, J, 0, 1] * ch_axis[p, c, 1]
                a0 += T[i, J, 0, 2] * ch_axis[p, c, 2]
                a1 = T[i, J, 1, 0] * ch_axis[p, c, 0] + T[i, J, 1, 1] * ch_axis[p, c, 1]
                a1 += T[i, J, 1, 2] * ch_axis[p, c, 2]
                a2 = T[i, J, 2, 0] * ch_axis[p, c, 0] + T[i, J, 2, 1] * ch_axis[p, c, 1]
                a2 += T[i, J, 2, 2] * ch_axis[p, c, 2]
                best = 0.0
                for m in range(npoints[p]):
                    w0 = T[i, L, 0, 3] - T[i, J, 0, 3]
                    w1 = T[i, L, 1, 3] - T[i, J, 1, 3]
                    w2 = T[i, L, 2, 3] - T[i, J, 2, 3]
                    x, y, z = points[p, m, 0], points[p, m, 1], points[p, m, 2]
                    w0 += T[i, L, 0, 0] * x + T[i, L, 0, 1] * y + T[i, L, 0, 2] * z
                    w1 += T[i, L, 1, 0] * x + T[i, L, 1, 1] * y + T[i, L, 1, 2] * z
                    w2 += T[i, L, 2, 0] * x + T[i, L, 2, 1] * y + T[i, L, 2, 2] * z
                    along = w0 * a0 + w1 * a1 + w2 * a2
                    e0, e1, e2 = w0 - along * a0, w1 - along * a1, w2 - along * a2
                    best = max(best, e0 * e0 + e1 * e1 + e2 * e2)
                out[i, q] += rate * (np.sqrt(best) + rest[p])
    return out
