"""Proofs of infeasibility that hold for the collision model itself, at every resolution.

The construction (``docs/proofs.md`` explains it at length):

1. Shift the signed distance by a depth ``eps > 0``: ``g = fn + eps``. Its PL interpolant on a
   Coxeter lattice at ``λ`` has a zero set ``S``: a piecewise-linear hypersurface made of one
   flat piece per simplex with mixed vertex signs.
2. Collect one connected component ``T`` of such simplices, by facet adjacency, starting where
   the straight segment from start to goal crosses ``S``. Stop only at facets that lie outside
   the joint-limit box, so the part of ``S`` inside the box has no boundary there (*closure*).
3. Count the segment's crossings with ``S ∩ T``. When odd (*parity*), every path from start to
   goal inside the box meets ``S``: the segment and the path form a loop, the loop bounds a
   disc inside the (convex) box, and the disc never meets the boundary of ``S``, so the loop
   meets ``S`` an even number of times.
4. Show that every point of ``S`` in the box is in collision (*cover*): per simplex, an upper
   bound of the signed distance over the simplex, ``sd_p(c) + sum_j r_pj · h_j`` for a pair
   ``p`` evaluated at the centre ``c`` of the simplex's bounding box with half-widths ``h``
   (:mod:`nopath.proof.bounds`). Where the bound is not negative, the simplex is split into its
   ``2^d`` halves (:func:`nopath.proof.simplices.children`) and only the halves that meet ``S``
   are checked again, down to a depth limit.

Nothing here depends on the lattice being fine: if the cover closes, no continuous collision-
free path exists, whatever the resolution. ``S`` is defined by the recorded vertex values; they
only choose the surface, the cover checks it.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from nopath.cspace.problem import Problem
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.geometry import BOX
from nopath.proof import _kernels as _k
from nopath.proof import simplices as sx
from nopath.proof.bounds import LocalReach, pair_reach
from nopath.triangulation.lattice import Lattice, LatticeBox
from nopath.triangulation.trace import TraceConfig, trace_components

#: How the prover works, as reported in ``Proof.method``.
METHOD = "level set fn = -eps, closed odd-parity component, Lipschitz cover with halving"


@dataclass(frozen=True)
class ProofConfig:
    """What the prover may spend and how hard it tries."""

    resolution: float | None = None
    """Lattice resolution λ of the proof surface (None: the certificate's resolution)."""
    epsilons: tuple[float, ...] | None = None
    """Depths ``eps`` (m) to try, in order (None: fractions of the deepest penetration found
    along the segment from start to goal, deepest first)."""
    max_depth: int = 4
    """Most halvings of one simplex (each level has ``2^d`` children)."""
    time_budget: float = 60.0
    """Seconds for the whole proof search; past it the proof ends unproven ("budget")."""
    max_simplices: int = 4_000_000
    """Most simplices in one surface component."""
    max_leaves: int = 20_000_000
    """Most cells checked in one attempt."""
    max_edges: int = 20_000_000
    """Most crossing edges traced for one surface."""
    settle: bool = True
    """Trace the proof surface focused on the components crossed an odd number of times, and
    stop once one of them is whole (off: trace every component from the crossings fully)."""
    margin: float = 1e-4
    """A cell counts as in collision when its bound is below ``-margin`` (m), the margin the
    verifier demands too (it is written in the proof file; the prover keeps a further 1e-6 m
    for coal's distances, which differ from nopath's in the last digits)."""

    def __post_init__(self) -> None:
        if self.resolution is not None and not (
            math.isfinite(self.resolution) and self.resolution > 0
        ):
            raise InputError(f"proof resolution must be > 0, got {self.resolution!r}")
        if self.epsilons is not None:
            eps = tuple(float(e) for e in self.epsilons)
            if not eps or not all(math.isfinite(e) and e > 0 for e in eps):
                raise InputError(f"proof epsilons must be numbers > 0, got {self.epsilons!r}")
            object.__setattr__(self, "epsilons", eps)
        for name in ("max_depth", "max_simplices", "max_leaves", "max_edges"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise InputError(f"proof {name} must be an integer >= 0, got {v!r}")
        if not (self.time_budget > 0):
            raise InputError(f"proof time_budget must be > 0, got {self.time_budget!r}")
        if not (math.isfinite(self.margin) and self.margin >= 0):
            raise InputError(f"proof margin must be >= 0, got {self.margin!r}")


@dataclass(frozen=True, eq=False)
class ProofData:
    """The arrays of a proof, for export and independent checking (``nopath verify``)."""

    lattice: Lattice
    epsilon: float
    lower: np.ndarray  # (d,)
    upper: np.ndarray  # (d,)
    path: np.ndarray  # (k, d) the parity polyline, start first, goal last
    bases: np.ndarray  # (N, d) int64 simplex bases (lattice coordinates)
    perms: np.ndarray  # (N, d) int64 simplex permutations
    vertices: np.ndarray  # (V, d) int64 the simplices' vertices
    values: np.ndarray  # (V,) float64 fn(clip(x)) at each vertex (not shifted)
    vertex_pairs: np.ndarray  # (V,) int64 argmin pair per vertex (-1: none / not a robot)
    split_simplex: np.ndarray  # (H,) int64 index into bases: the cells the cover halved
    split_level: np.ndarray  # (H,) int64 their level (halvings above them)
    split_code: np.ndarray  # (H,) int64 child numbers, 7 bits per level, first level lowest
    leaves: int = 0  # cells accepted (every cell reached and not halved)
    margin: float = 1e-4  # the bound every leaf is below, negated (m)
    pairs: tuple[tuple[int, int, bool], ...] = ()  # robot pairs (a, b, is_self)
    reach: np.ndarray | None = None  # (J, d) per-pair reach
    lipschitz: float | None = None  # the global bound for non-robot problems
    cut: np.ndarray | None = None  # (d,) how far the continuous coordinates' box was turned


@dataclass(frozen=True)
class Proof:
    """Outcome of the proof search; ``proven`` is True only when every step closed."""

    proven: bool
    """No collision-free path exists in the model, at any resolution (see ``docs/proofs.md``)."""
    method: str
    """The construction used."""
    failed: str
    """What did not close (empty when proven): a code and a sentence."""
    epsilon: float | None = None
    """Depth of the level set used (m), or None."""
    resolution: float | None = None
    """Lattice resolution λ of the surface."""
    simplices: int = 0
    """Simplices of the surface component."""
    leaves: int = 0
    """Cells whose bound was checked (simplices and halves, the halved ones included); the proof
    file keeps only the cells it halved (``data.split_*``); ``data.leaves`` were accepted."""
    depth: int = 0
    """Deepest halving used."""
    worst_margin: float | None = None
    """Largest upper bound of fn over a cell (m): negative when proven."""
    attempts: tuple[dict, ...] = ()
    """One entry per depth tried: eps, simplices, parity, leaves, worst, outcome."""
    seconds: float = 0.0
    """Wall time of the search."""
    data: ProofData | None = field(default=None, repr=False, compare=False)
    """The proof's arrays (None when not proven)."""

    def to_dict(self) -> dict:
        """JSON-ready summary (the arrays are exported by :func:`nopath.proof.write_proof`)."""
        return {
            "proven": self.proven,
            "method": self.method,
            "failed": self.failed,
            "epsilon": self.epsilon,
            "resolution": self.resolution,
            "simplices": self.simplices,
            "leaves": self.leaves,
            "depth": self.depth,
            "worst_margin": self.worst_margin,
            "attempts": [dict(a) for a in self.attempts],
            "seconds": round(self.seconds, 3),
        }


def not_proven(reason: str, **kw) -> Proof:
    return Proof(proven=False, method=METHOD, failed=reason, **kw)


# ---------------------------------------------------------------------- evaluation


class _Oracle:
    """``fn`` at lattice vertices (clipped to the box) and the cell bound of one problem."""

    def __init__(self, problem: Problem):
        self.problem = problem
        fn = problem.fn
        if isinstance(fn, SignedDistance):
            # every model nopath builds is covered: locked joints are fixed joints, a mimic
            # joint's arm counts |multiplier| times in its coordinate's column, hulls are bounded
            # through their bounding box's corners (nopath.proof.bounds)
            self.sd = fn
            self.reach = pair_reach(fn)
            self.pairs = fn.dynamic_pairs
            self.local = LocalReach(fn)
            self.lipschitz = None
            self.box_pairs = _box_box_pairs(fn)
        elif problem.lipschitz is not None and problem.clearance_bound is None:
            self.sd = None
            self.reach = None
            self.pairs = ()
            self.lipschitz = float(problem.lipschitz)
        else:
            raise _Refused(
                "no_bound: the problem has no proven bound on how fast fn changes "
                "(robots bring one; Problem.from_function needs lipschitz=...)"
            )

    def values(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, d) points -> (values (N,), argmin pair (N,) or -1)."""
        if self.sd is not None:
            v, _, pair = self.sd.sdf_with_pairs(X)
            return v, pair
        v, _ = self.problem.fn(X)
        return np.asarray(v, dtype=np.float64), np.full(len(X), -1, dtype=np.int64)

    def above(self, X: np.ndarray, v: np.ndarray, pair: np.ndarray) -> np.ndarray:
        """Values ``v`` (N,) of the pairs ``pair`` at ``X`` (N, d), made upper bounds of the
        pairs' signed distances: nopath's box-box value is a separating-axis gap, a *lower*
        bound of the distance when positive, so there it is replaced by the distance of two
        points of the boxes (:func:`_k.box_box_distance_above`). The cover needs upper bounds
        (``sd(x) <= m_i + ...``); every other value is exact, or an upper bound (a GJK pair's
        depth is at most the true depth), or within GJK's converged gap of exact."""
        if self.sd is None or not len(self.box_pairs):
            return v
        sel = np.flatnonzero((v > 0) & np.isin(pair, self.box_pairs))
        if not len(sel):
            return v
        sd = self.sd
        robot, obs = sd.robot, sd.scene.obstacles
        T = robot.fk(X[sel])  # (n, L, 4, 4)
        out = v.copy()
        for k in np.unique(pair[sel]):
            rows = np.flatnonzero(pair[sel] == k)
            a, b, is_self = sd.dynamic_pairs[int(k)]
            pa = robot.primitives[a]
            PA = T[rows, pa.link] @ pa.pose
            if is_self:
                pb = robot.primitives[b]
                PB = T[rows, pb.link] @ pb.pose
                hB = np.broadcast_to(np.asarray(pb.params[:3], float), (len(rows), 3))
            else:
                o = obs[b]
                PB = np.broadcast_to(np.eye(4), (len(rows), 4, 4)).copy()
                PB[:, :3, :3], PB[:, :3, 3] = o.R, o.t
                hB = np.broadcast_to(np.asarray(o.params[:3], float), (len(rows), 3))
            hA = np.broadcast_to(np.asarray(pa.params[:3], float), (len(rows), 3))
            up = _k.box_box_distance_above(
                np.ascontiguousarray(PA[:, :3, :3]),
                np.ascontiguousarray(PA[:, :3, 3]),
                np.ascontiguousarray(hA),
                np.ascontiguousarray(PB[:, :3, :3]),
                np.ascontiguousarray(PB[:, :3, 3]),
                np.ascontiguousarray(hB),
                _BOX_ROUNDS,
            )
            out[sel[rows]] = np.maximum(v[sel[rows]], up)
        return out

    def rates(self, X: np.ndarray, pair: np.ndarray) -> np.ndarray:
        """(N, d) base points and their pairs -> (N, d) per-coordinate rates: ``fn`` moves by at
        most ``sum_j R[j] |x_j - X_j|`` away from ``X`` (robots: :class:`LocalReach`). For a
        plain Lipschitz function the rows are all ``L`` (used through the Euclidean norm)."""
        if self.sd is not None:
            return self.local.pair_reach(X, pair)
        return np.full(X.shape, self.lipschitz)


def _odd_sets(roots: np.ndarray) -> np.ndarray | None:
    """Per set (by root), whether it holds an odd number of the crossing seeds; None while a
    seed has no edge yet."""
    r = np.asarray(roots, dtype=np.int64)
    if len(r) == 0 or np.any(r < 0):
        return None
    return np.bincount(r) % 2 == 1


def _closed_odd(roots: np.ndarray, is_open: np.ndarray) -> str | None:
    """Stop the proof surface's trace once a set crossed an odd number of times by the segment
    is whole (no edge left to expand): it is the candidate surface; the rest cannot change it."""
    odd = _odd_sets(roots)
    if odd is None:
        return None
    r = np.asarray(roots, dtype=np.int64)
    return "odd_component_whole" if np.any(odd[r] & ~np.asarray(is_open, bool)) else None


def _odd_seeds(roots: np.ndarray) -> np.ndarray:
    """Focus: the crossing seeds whose set is crossed an odd number of times."""
    odd = _odd_sets(roots)
    if odd is None:
        return np.zeros(0, np.int64)
    return np.flatnonzero(odd[np.asarray(roots, dtype=np.int64)])


def _box_box_pairs(sd: SignedDistance) -> np.ndarray:
    """Indices of ``sd``'s q-dependent pairs that are box against box."""
    robot, obs = sd.robot, sd.scene.obstacles
    out = []
    for k, (a, b, is_self) in enumerate(sd.dynamic_pairs):
        kb = robot.primitives[b].kind if is_self else obs[b].kind
        if robot.primitives[a].kind == BOX and kb == BOX:
            out.append(k)
    return np.array(out, dtype=np.int64)


#: Rounds of alternating projections for a box-box distance bound (each round cannot increase
#: it; the bound holds after any number).
_BOX_ROUNDS = 24


class _Refused(Exception):
    pass


class _Budget(Exception):
    pass


# ---------------------------------------------------------------------- the prover


def prove(
    problem: Problem,
    resolution: float,
    seed: int = 0,
    config: ProofConfig | None = None,
    progress: Callable[[str], None] | None = None,
) -> Proof:
    """Search for a resolution-free proof that ``problem`` has no collision-free path.

    Returns a :class:`Proof`; ``proven`` is False (with ``failed`` saying why) when the search
    did not close within ``config``'s budgets. A proof is never claimed for a problem with a
    path: every step is a sufficient condition (module docstring).
    """
    cfg = config or ProofConfig()
    t0 = time.perf_counter()
    lam = float(cfg.resolution or resolution)
    say = progress or (lambda s: None)
    if (problem.model or {}).get("clearance"):
        return not_proven(
            "clearance: a proof is about contact (a clearance of 0), and the verifier checks "
            "distances, not padded ones; run without --clearance to prove",
            resolution=lam,
        )
    try:
        oracle = _Oracle(problem)
    except _Refused as e:
        return not_proven(str(e), resolution=lam)
    lattice = Lattice.create(problem.dim, lam, seed)
    torus = bool(np.any(problem.periodic))
    attempts: list[dict] = []
    best: Proof | None = None
    # continuous coordinates: a surface that reaches the cut is refused; the box is then turned
    # round those coordinates (a quarter or a half turn) and the search runs again
    for turn in (0.0, math.pi, 0.5 * math.pi, 1.5 * math.pi) if torus else (0.0,):
        cut = np.where(problem.periodic, turn, 0.0)
        prob = problem if not turn else _turned(problem, cut)
        search = _Search(prob, oracle if not turn else _Oracle(prob), lattice, cfg, t0, say)
        search.cut = cut
        first = len(attempts)
        try:
            eps_list = cfg.epsilons or search.default_epsilons()
        except _Refused as e:
            return not_proven(str(e), resolution=lam, seconds=time.perf_counter() - t0)
        result, done = _depths(search, eps_list, attempts, torus, lam, t0)
        if turn:
            for a in attempts[first:]:
                a["cut_turned"] = round(turn, 6)
        if done is not None:
            return done
        best = _better(result, best)
        if not search.reached_cut:
            break
        say("proof: a surface reaches the cut of a continuous joint; turning the box round it")
    reason = "no_cover: " + (
        best.failed if best is not None else "no odd-parity surface component at any depth tried"
    )
    return not_proven(
        reason,
        resolution=lam,
        epsilon=None if best is None else best.epsilon,
        worst_margin=None if best is None else best.worst_margin,
        attempts=tuple(attempts),
        seconds=time.perf_counter() - t0,
    )


def _turned(problem: Problem, cut: np.ndarray) -> Problem:
    """``problem`` with the box of its continuous coordinates turned by ``cut`` (d,) rad: the
    same torus cut open elsewhere. The endpoints are taken into the new box; a plain function
    is evaluated at its points taken back into the old one (a robot's distance is periodic)."""
    fn = problem.fn
    if not isinstance(fn, SignedDistance):

        def fn(Q):
            return problem.fn(problem.wrap(np.asarray(Q, dtype=np.float64)))

    turned = problem.replace(fn=fn, lower=problem.lower + cut, upper=problem.upper + cut)
    return turned.replace(start=turned.wrap(problem.start), goal=turned.wrap(problem.goal))


def _better(result: Proof | None, best: Proof | None) -> Proof | None:
    """The unproven result with the smaller worst cell bound (None counts as none)."""
    if result is not None and (
        best is None or (result.worst_margin or -np.inf) < (best.worst_margin or np.inf)
    ):
        return result
    return best


def _depths(search, eps_list, attempts, torus, lam, t0):
    """Every depth of one search: (the best unproven result or None, a final Proof or None)."""
    best = None
    # first the odd-parity components at every depth; then the even ones, which may still
    # split into odd pieces inside the box (rarer, and their closure check is the costly part)
    # (continuous coordinates: one pass per depth over every closed piece, docs/proofs.md)
    plan = [(e, False) for e in eps_list] + ([] if torus else [(e, True) for e in eps_list])
    for eps, even in plan:
        if even and eps not in search.even_depths:
            continue
        try:
            if torus:
                result = search.attempt_torus(eps, attempts)
            else:
                result = search.attempt(eps, attempts, even, settle=search.cfg.settle and not even)
            if search.left_open and not (result is not None and result.proven):
                # the first whole odd component did not close: trace the rest too
                result = search.attempt(eps, attempts, even, settle=False)
        except _Budget as e:
            attempts.append({"epsilon": eps, "outcome": f"budget: {e}"})
            done = not_proven(
                f"budget: {e}",
                resolution=lam,
                attempts=tuple(attempts),
                seconds=time.perf_counter() - t0,
            )
            return None, done
        if result is not None and result.proven:
            full = {**result.__dict__, "attempts": tuple(attempts)}
            return None, Proof(**{**full, "seconds": time.perf_counter() - t0})
        best = _better(result, best)
    return best, None


class _Search:
    """State of one proof search: the lattice, the vertex values (shared across depths)."""

    def __init__(self, problem, oracle, lattice, cfg, t0, say):
        self.even_depths: set[float] = set()  # depths with an even-parity component
        self.cut = np.zeros(problem.dim)  # (d,) how far the continuous box was turned
        self.reached_cut = False  # a traced component reached the cut of a continuous coordinate
        self.left_open = False  # the last attempt's trace left odd components unfinished
        self.tried: set[tuple] = set()  # pieces whose cover was checked: (eps, size, a key)
        self.p, self.oracle, self.lat, self.cfg, self.t0, self.say = (
            problem,
            oracle,
            lattice,
            cfg,
            t0,
            say,
        )
        d = problem.dim
        self.d = d
        # vertex keys: lattice coordinates offset into a box covering the joint box and a margin
        pairs = zip(problem.lower, problem.upper, strict=True)
        corners = np.array(np.meshgrid(*pairs)).reshape(d, -1).T
        Yc = lattice.to_lattice(corners)
        self.kmin = np.floor(Yc.min(axis=0)).astype(np.int64) - 4
        span = np.ceil(Yc.max(axis=0)).astype(np.int64) + 4 - self.kmin + 1
        self.bits = np.ceil(np.log2(span + 1)).astype(np.int64)
        nperm = math.factorial(d)
        if int(self.bits.sum()) + math.ceil(math.log2(nperm)) > 62:
            raise InputError(
                f"proof lattice too fine for the box at resolution {lattice.resolution}"
            )
        self.shift = np.concatenate([[0], np.cumsum(self.bits)[:-1]])
        self.nperm = nperm
        self.keys = np.zeros(0, dtype=np.int64)  # sorted vertex keys
        self.vals = np.zeros(0)
        self.vpair = np.zeros(0, dtype=np.int64)

    # -- budgets
    def check_time(self, what: str) -> None:
        if time.perf_counter() - self.t0 > self.cfg.time_budget:
            raise _Budget(f"{self.cfg.time_budget:g} s spent ({what})")

    # -- vertex values
    def vkey(self, Y: np.ndarray) -> np.ndarray:
        Z = Y - self.kmin
        inside = np.all((Z >= 0) & (Z < (1 << self.bits)), axis=-1)
        Z = np.where(inside[..., None], Z, 0)
        k = np.sum(Z << self.shift, axis=-1)
        return np.where(inside, k, -1 - np.arange(k.size).reshape(k.shape))

    def lookup(self, Y: np.ndarray) -> np.ndarray:
        """(..., d) integer vertices -> raw fn values (evaluating the ones not seen yet)."""
        shape = Y.shape[:-1]
        Yf = Y.reshape(-1, self.d)
        k = self.vkey(Yf)
        if np.any(k < 0):
            raise _Budget("the surface left the proof lattice's key range")
        uk, inv = np.unique(k, return_inverse=True)
        pos = np.searchsorted(self.keys, uk)
        pos_c = np.minimum(pos, max(len(self.keys) - 1, 0))
        known = (
            (len(self.keys) > 0) & (self.keys[pos_c] == uk)
            if len(self.keys)
            else np.zeros(len(uk), bool)
        )
        if not np.all(known):
            new = uk[~known]
            # one representative vertex per new key
            first = np.full(len(uk), -1)
            first[inv[::-1]] = np.arange(len(inv))[::-1]
            Ynew = Yf[first[~known]]
            X = np.clip(self.lat.to_cartesian(Ynew), self.p.lower, self.p.upper)
            v, pair = self.oracle.values(X)
            ins = np.searchsorted(self.keys, new)
            self.keys = np.insert(self.keys, ins, new)
            self.vals = np.insert(self.vals, ins, v)
            self.vpair = np.insert(self.vpair, ins, pair)
        return self.vals[np.searchsorted(self.keys, uk)][inv].reshape(shape)

    def skey(self, base: np.ndarray, perm: np.ndarray) -> np.ndarray:
        return self.vkey(base) * self.nperm + sx.perm_index(perm)

    # -- depths
    def default_epsilons(self) -> tuple[float, ...]:
        t = np.linspace(0.0, 1.0, 4001)
        Q = self.p.start + t[:, None] * (self.p.goal - self.p.start)
        v, _ = self.oracle.values(Q)
        deepest = -float(np.min(v))
        if deepest <= 0:
            raise _Refused(
                "segment_free: the straight segment from start to goal is collision-free at "
                "4001 samples (a path likely exists)"
            )
        return tuple(deepest * f for f in _DEPTH_FRACTIONS)

    # -- one depth
    def attempt(
        self, eps: float, attempts: list, even: bool = False, settle: bool = False
    ) -> Proof | None:
        """One depth: the odd-parity traced components (``even``: the even ones instead)."""
        path = np.stack([self.p.start, self.p.goal])
        crossings = self.segment_crossings(path, eps)
        if crossings is None:
            attempts.append({"epsilon": eps, "outcome": "degenerate parity path"})
            return None
        if not crossings:
            attempts.append({"epsilon": eps, "outcome": "the segment does not cross the level set"})
            return None
        self.left_open = False
        traced = self.trace(eps, np.array([x for _, _, x in crossings]), settle)
        if traced is None:
            attempts.append({"epsilon": eps, "outcome": "level set not traced completely"})
            return None
        if isinstance(traced, str):
            attempts.append(
                {"epsilon": eps, "outcome": "every component from the crossings has even parity"}
            )
            return None
        box, keys, comp, complete = traced
        # the component of each crossing: one of its simplex's crossing edges
        cid = np.array(
            [self.crossing_component(b, p_, eps, box, keys, comp) for b, p_, _ in crossings]
        )
        if np.any(cid < 0):
            attempts.append({"epsilon": eps, "outcome": "a crossing outside the traced set"})
            return None
        # A traced component may join surface pieces outside the box (the trace runs in a grown
        # box): split it into the pieces joined by mixed facets inside the box. Each piece is
        # closed in the box when the component is, and parity is counted per piece.
        xkeys = np.array([int(self.skey(b[None], p_[None])[0]) for b, p_, _ in crossings])
        # odd components first (smallest first): one of their pieces is odd; an even component
        # can still split into two odd pieces, so those come after, if time allows
        # (a trace that stopped once one odd component was whole leaves the others open: only
        # whole ones can close)
        odd_open = [c for c in np.unique(cid) if int(np.sum(cid == c)) % 2 and not complete[c]]
        self.left_open = bool(odd_open)
        order = sorted(
            (c for c in np.unique(cid) if (int(np.sum(cid == c)) % 2 == 0) == even and complete[c]),
            key=lambda c: int(np.sum(comp == c)),
        )
        if not even:
            for c in np.unique(cid):
                if int(np.sum(cid == c)) % 2 == 0:
                    self.even_depths.add(eps)
                    attempts.append(
                        {
                            "epsilon": eps,
                            "component_edges": int(np.sum(comp == c)),
                            "parity": int(np.sum(cid == c)),
                            "outcome": "even parity (its pieces in the box are tried later)",
                        }
                    )
        result = None
        for c in order:
            self.check_time("collecting the proof surface's simplices")
            T_base, T_perm = self.simplices_of(keys[comp == c], box)
            entry = {"epsilon": eps, "component_edges": int(np.sum(comp == c))}
            if len(T_base) > self.cfg.max_simplices:
                attempts.append({**entry, "outcome": f"over {self.cfg.max_simplices} simplices"})
                continue
            gap, label = self.closure(T_base, T_perm, eps)
            if gap:
                attempts.append({**entry, "outcome": f"not closed: {gap} open facets in the box"})
                continue
            tkeys = self.skey(T_base, T_perm)
            pos = np.minimum(np.searchsorted(tkeys, xkeys[cid == c]), len(tkeys) - 1)
            if np.any(tkeys[pos] != xkeys[cid == c]):
                attempts.append({**entry, "outcome": "a crossing simplex outside its component"})
                continue
            lab = label[pos]
            pieces = []
            for piece in np.unique(lab):
                parity = int(np.sum(lab == piece))
                sel = label == piece
                e = {**entry, "simplices": int(sel.sum()), "parity": parity}
                if parity % 2 == 0:
                    attempts.append({**e, "outcome": "even parity (does not separate)"})
                else:
                    pieces.append((int(sel.sum()), T_base[sel], T_perm[sel], e))
            for _, pb, pp, e in sorted(pieces, key=lambda t: t[0]):
                seen = (eps, len(pb), int(self.skey(pb[:1], pp[:1])[0]))
                if seen in self.tried:  # covered (and failed) in a focused trace of this depth
                    continue
                self.tried.add(seen)
                self.check_time("checking the cover")
                self.say(f"proof: depth {eps:.4g} m, {len(pb)} simplices, checking the cover")
                result = self.cover(pb, pp, eps, path, e, attempts)
                if result.proven:
                    return result
        return result

    def loops(self) -> list[np.ndarray]:
        """One loop per continuous coordinate, each a (2, d) polyline: the start with that
        coordinate run once from the box's lower to its upper end (one point on the circle)."""
        out = []
        for i in np.flatnonzero(self.p.periodic):
            a, b = self.p.start.copy(), self.p.start.copy()
            a[i], b[i] = self.p.lower[i], self.p.upper[i]
            out.append(np.stack([a, b]))
        return out

    def on_cut(self, T_base: np.ndarray, T_perm: np.ndarray) -> np.ndarray:
        """(N,) bool: simplices with a vertex on or beyond a continuous coordinate's end of
        the box (the cut, where the circle was opened)."""
        per = np.asarray(self.p.periodic, dtype=bool)
        V = sx.vertices(T_base, T_perm)
        X = self.lat.to_cartesian(V.reshape(-1, self.d)).reshape(V.shape)[..., per]
        return np.any((X <= self.p.lower[per]) | (X >= self.p.upper[per]), axis=(1, 2))

    def attempt_torus(self, eps: float, attempts: list) -> Proof | None:
        """One depth when some coordinates are continuous (``docs/proofs.md``, "On the torus").

        The surface is a set of closed pieces that stay off the cut: the segment crosses it an
        odd number of times and every loop round a continuous coordinate an even number (then
        it bounds a region of the torus, and the start and the goal lie on different sides).
        The pieces come from the crossings of the segment and of the loops; the set is found by
        elimination over GF(2), smallest pieces first."""
        path = np.stack([self.p.start, self.p.goal])
        walks = [path, *self.loops()]
        found = [self.segment_crossings(w, eps) for w in walks]
        if any(f is None for f in found):
            attempts.append({"epsilon": eps, "outcome": "degenerate parity path"})
            return None
        if not found[0]:
            attempts.append({"epsilon": eps, "outcome": "the segment does not cross the level set"})
            return None
        cross = [(w, b, p_, x) for w, f in enumerate(found) for b, p_, x in f]
        traced = self.trace(eps, np.array([x for *_, x in cross]))
        if traced is None:
            attempts.append({"epsilon": eps, "outcome": "level set not traced completely"})
            return None
        box, keys, comp, complete = traced
        walk = np.array([w for w, *_ in cross])
        xkeys = np.array([int(self.skey(b[None], p_[None])[0]) for _, b, p_, _ in cross])
        cid = np.array(
            [self.crossing_component(b, p_, eps, box, keys, comp) for _, b, p_, _ in cross]
        )
        pieces = []  # (simplices, bases, perms, crossings per walk mod 2)
        for c in np.unique(cid[cid >= 0]):
            self.check_time("collecting the proof surface's simplices")
            entry = {"epsilon": eps, "component_edges": int(np.sum(comp == c))}
            if not complete[c]:
                attempts.append({**entry, "outcome": "not traced whole"})
                continue
            T_base, T_perm = self.simplices_of(keys[comp == c], box)
            if len(T_base) > self.cfg.max_simplices:
                attempts.append({**entry, "outcome": f"over {self.cfg.max_simplices} simplices"})
                continue
            gap, label = self.closure(T_base, T_perm, eps)
            cut = self.on_cut(T_base, T_perm)
            self.reached_cut |= bool(cut.any())
            if gap:
                where = " (it reaches the cut of a circle)" if cut.any() else ""
                attempts.append(
                    {**entry, "outcome": f"not closed: {gap} open facets in the box{where}"}
                )
                continue
            if cut.any():
                n_cut = len(np.unique(label[cut]))
                attempts.append({**entry, "outcome": f"{n_cut} piece(s) reach the cut of a circle"})
            tkeys = self.skey(T_base, T_perm)
            for piece in np.unique(label):
                sel = label == piece
                if cut[sel].any():
                    continue
                pk = tkeys[sel]  # sorted: tkeys is
                pos = np.minimum(np.searchsorted(pk, xkeys), len(pk) - 1)
                hits = pk[pos] == xkeys
                vec = np.bincount(walk[hits], minlength=len(walks)) % 2
                pieces.append((int(sel.sum()), T_base[sel], T_perm[sel], vec))
        pieces.sort(key=lambda t: t[0])
        target = np.zeros(len(walks), np.int64)
        target[0] = 1
        chosen = gf2_subset([p[3] for p in pieces], target)
        if chosen is None:
            attempts.append(
                {
                    "epsilon": eps,
                    "pieces": len(pieces),
                    "outcome": "no set of closed pieces off the cut that the segment crosses an "
                    "odd and every loop an even number of times",
                }
            )
            return None
        T_base = np.concatenate([pieces[i][1] for i in chosen])
        T_perm = np.concatenate([pieces[i][2] for i in chosen])
        order = np.argsort(self.skey(T_base, T_perm))
        e = {"epsilon": eps, "simplices": len(order), "pieces": len(chosen), "parity": 1}
        self.check_time("checking the cover")
        self.say(f"proof: depth {eps:.4g} m, {len(order)} simplices, checking the cover")
        return self.cover(T_base[order], T_perm[order], eps, path, e, attempts)

    def trace(self, eps: float, seeds: np.ndarray, settle: bool = False):
        """Trace the level set ``fn o clamp = -eps`` from ``seeds`` in the box grown by more than
        one simplex diameter; None when the trace is incomplete."""
        d, lat = self.d, self.lat
        lo, hi = self.p.lower, self.p.upper
        fn = self.p.fn

        def shifted(Q):
            v, ids = fn(np.clip(Q, lo, hi))
            return np.asarray(v, dtype=np.float64) + eps, ids

        longest = max(lat.edge_length(m) for m in range(1, d + 1))
        grow = _GROW * longest
        left = self.cfg.time_budget - (time.perf_counter() - self.t0)
        if left <= 0:
            raise _Budget(f"{self.cfg.time_budget:g} s spent (tracing the proof surface)")
        say, last = self.say, [0.0]

        def progress(tp) -> None:
            if tp.elapsed - last[0] >= 2.0:
                last[0] = tp.elapsed
                say(f"proof: depth {eps:.4g} m, tracing the surface ({tp.edges} edges)")

        def all_even(roots: np.ndarray) -> str | None:
            # sets only merge, and a union of even sets is even: no odd component at this depth
            odd = _odd_sets(roots)
            return None if odd is None or odd.any() else "all_even"

        res = trace_components(
            shifted,
            lat,
            lo - grow,
            hi + grow,
            seeds,
            TraceConfig(
                stream=True,
                max_seconds=left,
                max_edges=self.cfg.max_edges,
                stop=all_even if settle else None,
                settle=_closed_odd if settle else None,
                focus=_odd_seeds if settle else None,
                progress=progress,
            ),
        )
        if res.incomplete:
            if res.incomplete == "max_seconds":
                raise _Budget(f"{self.cfg.time_budget:g} s spent (tracing the proof surface)")
            return None
        if res.stopped == "all_even":
            self.even_depths.add(eps)
            return "all_even"
        box = LatticeBox.create(lat, lo - grow, hi + grow)
        order = np.argsort(res.edge_keys)
        complete = np.array([c.complete for c in res.components], dtype=bool)
        return box, res.edge_keys[order], res.edge_component[order], complete

    def crossing_component(self, base, perm, eps, box, keys, comp) -> int:
        """Component id of the crossing edges of one simplex (a consecutive pair of its chain)."""
        V = sx.vertices(base[None], perm[None])[0]
        inside = (self.lookup(V) + eps) <= 0
        i = int(np.flatnonzero(inside[:-1] != inside[1:])[0])
        key = box.pack_edges(V[i][None], np.array([1 << int(perm[i])], dtype=np.int64))[0]
        pos = np.searchsorted(keys, key)
        if pos < len(keys) and keys[pos] == key:
            return int(comp[pos])
        return -1

    def simplices_of(self, ekeys: np.ndarray, box) -> tuple[np.ndarray, np.ndarray]:
        """The simplices containing a crossing edge of one component.

        Every simplex with mixed signs has a crossing edge between consecutive vertices of its
        chain (a mask of one bit), so the simplices through the one-bit edges are all of them:
        for edge ``(u, {k})`` and each permutation ``π`` with ``π_i = k``, the simplex with base
        ``u - 1_{π_0..π_{i-1}}``.
        """
        d = self.d
        base, masks = box.unpack_edges(ekeys)
        one = (masks & (masks - 1)) == 0
        base, masks = base[one], masks[one]
        k = np.log2(masks).astype(np.int64)  # (E,)
        perms = sx.permutations(d)  # (P, d)
        P = len(perms)
        # pre[p, k, j]: 1 where j comes before k in perm p (the prefix that the base drops)
        pos = np.argsort(perms, axis=1)  # pos[p, k]: where k sits in perm p
        pre = (pos[:, None, :] < pos[:, :, None]).astype(np.int64)  # (P, k, j)
        step = max(1, _SIMPLEX_SLOTS // (P * d))  # edges per batch: bounded scratch memory
        keys, bases, ps = [], [], []
        for s0 in range(0, len(base), step):
            self.check_time("collecting the proof surface's simplices")
            b, kk = base[s0 : s0 + step], k[s0 : s0 + step]
            B = (b[:, None, :] - pre[np.arange(P)[None, :], kk[:, None]]).reshape(-1, d)
            Pm = np.broadcast_to(perms[None], (len(b), P, d)).reshape(-1, d)
            key, idx = np.unique(self.skey(B, Pm), return_index=True)
            keys.append(key)
            bases.append(B[idx])
            ps.append(np.ascontiguousarray(Pm[idx]))
            if sum(len(x) for x in keys) > 2 * self.cfg.max_simplices:
                # merge what is held: past the budget, the caller refuses the component anyway
                key, idx = np.unique(np.concatenate(keys), return_index=True)
                keys, bases, ps = [key], [np.concatenate(bases)[idx]], [np.concatenate(ps)[idx]]
                if len(key) > self.cfg.max_simplices:
                    break
        key, idx = np.unique(np.concatenate(keys), return_index=True)
        return np.concatenate(bases)[idx], np.concatenate(ps)[idx]

    def closure(self, T_base, T_perm, eps) -> tuple[int, np.ndarray]:
        """``(gaps, label)`` of a set ``T`` sorted by key: ``gaps`` counts the mixed facets not
        beyond a face of the box whose neighbour is not in ``T`` (0: the surface closes in the
        box); ``label`` (N,) joins simplices across the others (the pieces of ``T`` inside the
        box; each is closed when ``T`` is)."""
        d, lat = self.d, self.lat
        lo, hi = self.p.lower, self.p.upper
        tkeys = self.skey(T_base, T_perm)
        self.check_time("checking that the surface closes")
        V = sx.vertices(T_base, T_perm)
        inside = (self.lookup(V) + eps) <= 0
        self.check_time("checking that the surface closes")
        X = lat.to_cartesian(V.reshape(-1, d)).reshape(V.shape)
        # only a bounded coordinate's faces bound the box: a continuous one's are the cut
        bounded = ~np.asarray(self.p.periodic, dtype=bool)
        below = (X < lo) & bounded  # (N, d+1, d)
        above = (X > hi) & bounded
        gaps = 0
        a, b = [], []
        for f in range(d + 1):
            self.check_time("checking that the surface closes")
            keep = np.arange(d + 1) != f
            li = inside[:, keep]
            mixed = li.any(axis=1) & ~li.all(axis=1)
            outside = np.any(
                np.all(below[:, keep], axis=1) | np.all(above[:, keep], axis=1), axis=1
            )
            sel = np.flatnonzero(mixed & ~outside)
            nb, np_ = sx.neighbour(T_base[sel], T_perm[sel], f)
            k = self.skey(nb, np_)
            pos = np.minimum(np.searchsorted(tkeys, k), len(tkeys) - 1)
            found = tkeys[pos] == k
            gaps += int(np.sum(~found))
            a.append(sel[found])
            b.append(pos[found])
        label = _k.union_labels(len(T_base), np.concatenate(a), np.concatenate(b))
        return gaps, label

    def segment_crossings(self, path: np.ndarray, eps: float):
        """``(base, perm, point)`` per crossing of the polyline with the level set (the simplex
        of the piece and the crossing point), or None when a crossing lies on a piece boundary
        (degenerate)."""
        lat = self.lat
        out = []
        for a, b in itertools.pairwise(path):
            Ya, Yb = lat.to_lattice(np.stack([a, b]))
            t = sx.segment_pieces(Ya, Yb)
            mids = 0.5 * (t[:-1] + t[1:])
            base, perm = sx.locate(Ya + mids[:, None] * (Yb - Ya))
            V = sx.vertices(base, perm)
            vals = self.lookup(V) + eps
            scale = max(1.0, float(np.max(np.abs(vals))))
            e0, e1 = (
                np.sum(sx.barycentric(Ya + end[:, None] * (Yb - Ya), base, perm) * vals, axis=1)
                for end in (t[:-1], t[1:])
            )
            if np.any((np.abs(e0) < 1e-12 * scale) | (np.abs(e1) < 1e-12 * scale)):
                return None
            hit = (e0 <= 0) != (e1 <= 0)
            for i in np.flatnonzero(hit):
                tc = t[i] + (t[i + 1] - t[i]) * e0[i] / (e0[i] - e1[i])
                out.append((base[i], perm[i], a + tc * (b - a)))
        return out

    def cover(self, T_base, T_perm, eps, path, entry, attempts) -> Proof:
        """Check that every cell meeting the surface inside the box is in collision.

        A cell's bound (``docs/proofs.md``): with ``m_i = fn(v_i)`` at its vertices (clipped to
        the box), ``rho_i`` their per-coordinate rates and ``w`` the cell's coordinate extents,
        ``fn(x) <= sum_i b_i(x) (m_i + sum_j rho_ij |x_j - v_ij|) <= max_{S ∩ cell} m_PL +
        sum_j max_i rho_ij w_j / 2`` for ``x`` in the box (``b`` the barycentric coordinates:
        the weighted mean absolute deviation is at most half the range). On the unrefined
        simplices ``m_PL = -eps`` on ``S`` by construction.
        """
        V0 = sx.vertices(T_base, T_perm)
        c = self.refine_cells(V0, eps)
        entry = {**entry, "leaves": c.checked, "depth": c.deepest, "worst": c.worst}
        common = dict(
            resolution=self.lat.resolution,
            simplices=len(T_base),
            leaves=c.checked,
            depth=c.deepest,
            worst_margin=c.worst,
        )
        if c.failing:
            attempts.append({**entry, "outcome": "a cell not shown in collision"})
            return not_proven(
                f"cells of the surface at depth {eps:.4g} m are not shown in collision after "
                f"{c.deepest} halvings (worst bound {c.worst:+.3g} m)",
                epsilon=eps,
                **common,
            )
        attempts.append({**entry, "outcome": "proven"})
        data = self.proof_data(T_base, T_perm, V0, eps, path, c)
        return Proof(proven=True, method=METHOD, failed="", epsilon=float(eps), data=data, **common)

    def refine_cells(self, V0: np.ndarray, eps: float) -> _Cover:
        """Bound fn on every cell of the simplices with vertices ``V0`` (N, d+1, d) that meets
        the surface inside the box, halving the cells whose bound is not below ``-margin``
        until each is (or ``max_depth`` is reached: the cover then fails). Records the cells it
        halved (the proof file's refinement); the others reached are the leaves."""
        d, lat, cfg = self.d, self.lat, self.cfg
        lo, hi = self.p.lower, self.p.upper
        sval = self.lookup(V0) + eps  # (N, d+1) shifted values defining S
        scale = max(1.0, float(np.max(np.abs(sval))))
        # looser than the verifier's 1e-9: every cell it finds meeting S, the prover has too
        tol = _MEETS_TOL * scale
        euclid = self.oracle.sd is None
        caches = [_VertexCache(self, 0)]
        splits = {k: [] for k in ("simplex", "level", "code")}
        worst, checked, failing, deepest, leaves = -np.inf, 0, 0, 0, 0
        X0 = lat.to_cartesian(V0.reshape(-1, d)).reshape(V0.shape)
        keep = _k.meets_surface(sval, X0, lo, hi, tol)
        idx0 = np.flatnonzero(keep)
        stack = [(0, idx0, np.zeros(len(idx0), np.int64), V0[keep], sval[keep], X0[keep])]
        mid = np.ascontiguousarray(sx.child_vertex_parents(d))  # (2^d, d+1, 2)
        need = -(cfg.margin + _VERIFY_ROOM)
        chunk = max(1000, _CHUNK * 16 // 2**d)  # cells per batch: 200,000 in 4-D, half per dim
        while stack:
            self.check_time("checking the cover")
            level, root, code, Yi, ell, X = stack.pop()
            if len(root) > chunk:
                for s0 in range(0, len(root), chunk):
                    sl = slice(s0, s0 + chunk)
                    stack.append((level, root[sl], code[sl], Yi[sl], ell[sl], X[sl]))
                continue
            if len(root) == 0:
                continue
            deepest = max(deepest, level)
            checked += len(root)
            if checked > cfg.max_leaves:
                raise _Budget(f"cover over {cfg.max_leaves} cells")
            while len(caches) <= level:
                caches.append(_VertexCache(self, len(caches)))
            m, rho = caches[level].get(Yi, X)  # (n, d+1), (n, d+1, d)
            bound = _k.cell_bounds(ell, m, rho, X, tol, euclid)
            ok = bound < need
            leaves += int(ok.sum())
            if np.any(ok):
                worst = max(worst, float(bound[ok].max()))
            bad = ~ok
            if not np.any(bad):
                continue
            if level >= cfg.max_depth:  # one cell that cannot close fails the attempt
                failing += int(bad.sum())
                worst = max(worst, float(bound[bad].max()))
                break
            splits["simplex"].append(root[bad])
            splits["level"].append(np.full(int(bad.sum()), level))
            splits["code"].append(code[bad])
            # halve the failing cells (child vertices are midpoints of parent vertices) and
            # keep the halves that meet the surface inside the box
            bad = np.flatnonzero(bad)
            step = max(1, _CHILD_SLOTS // 2**d)
            for s0 in range(len(bad) - (len(bad) - 1) % step - 1, -1, -step):  # last batch first
                b = bad[s0 : s0 + step]
                par, kid, Yc, ec, Xc = _k.expand(
                    np.ascontiguousarray(Yi[b]),
                    np.ascontiguousarray(ell[b]),
                    np.ascontiguousarray(X[b]),
                    mid,
                    lo,
                    hi,
                    tol,
                )
                rb, cb_ = root[b][par], code[b][par]
                stack.append((level + 1, rb, cb_ | (kid << (_CODE_BITS * level)), Yc, ec, Xc))
        return _Cover(splits, leaves, worst, checked, failing, deepest)

    def proof_data(self, T_base, T_perm, V0, eps, path, c: _Cover) -> ProofData:
        """The proof file's content: the surface's simplices, their vertex values and pairs,
        and the cover's leaves."""
        Vf = V0.reshape(-1, self.d)
        uk, idx = np.unique(self.vkey(Vf), return_index=True)
        pos = np.searchsorted(self.keys, uk)
        return ProofData(
            lattice=self.lat,
            epsilon=float(eps),
            lower=np.array(self.p.lower),
            upper=np.array(self.p.upper),
            path=np.array(path),
            bases=T_base,
            perms=T_perm,
            vertices=Vf[idx],
            values=self.vals[pos],
            vertex_pairs=self.vpair[pos],
            split_simplex=np.concatenate([np.zeros(0, np.int64), *c.splits["simplex"]]),
            split_level=np.concatenate([np.zeros(0, np.int64), *c.splits["level"]]),
            split_code=np.concatenate([np.zeros(0, np.int64), *c.splits["code"]]),
            leaves=c.leaves,
            margin=float(self.cfg.margin),
            pairs=tuple(self.oracle.pairs),
            reach=self.oracle.reach,
            lipschitz=self.oracle.lipschitz,
            cut=np.array(self.cut),
        )


def gf2_subset(vectors: list[np.ndarray], target: np.ndarray) -> list[int] | None:
    """Indices of a subset of ``vectors`` (each (k,) of 0/1) whose sum mod 2 is ``target``,
    drawn from the shortest prefix of the list that has one (Gaussian elimination over GF(2),
    in list order); None when no subset does."""
    bits = [int(sum(int(b) << j for j, b in enumerate(v))) for v in vectors]
    goal = int(sum(int(b) << j for j, b in enumerate(target)))
    basis: dict[int, tuple[int, int]] = {}  # leading bit -> (vector, the indices it sums)
    for i, x in enumerate(bits):
        comb = 1 << i
        while x:
            top = x.bit_length() - 1
            if top not in basis:
                basis[top] = (x, comb)
                break
            x, comb = x ^ basis[top][0], comb ^ basis[top][1]
        y, c = goal, 0
        while y:
            top = y.bit_length() - 1
            if top not in basis:
                break
            y, c = y ^ basis[top][0], c ^ basis[top][1]
        if y == 0 and goal:
            return [j for j in range(i + 1) if c >> j & 1]
    return None


@dataclass(frozen=True, eq=False)
class _Cover:
    """What :meth:`_Search.refine_cells` found."""

    splits: dict
    """Per halved cell: ``simplex`` (index into the surface), ``level`` and ``code`` (the path
    of halvings), each a list of arrays to concatenate."""
    leaves: int
    """Cells accepted (bound below ``-margin``)."""
    worst: float
    """Largest bound among the accepted cells and the first failing batch."""
    checked: int
    """Cells bounded, at every level."""
    failing: int
    """Cells still not below ``-margin`` at ``max_depth`` (0: the cover closes)."""
    deepest: int
    """Deepest refinement level reached."""


#: Depths tried by default, as fractions of the deepest penetration along the segment from start
#: to goal, deepest first: a deeper surface leaves more room for the bound, a shallower one
#: separates more often.
_DEPTH_FRACTIONS = (0.7, 0.6, 0.5, 0.42, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1, 0.06, 0.03)

#: The proof surface is traced in the box grown by this many longest edges: every facet on
#: the traced set's rim then lies outside the joint-limit box (closure).
_GROW = 1.5

#: Cells per batch of the cover check (memory: ~ (d+1)·d·8 bytes a few times per cell).
_CHUNK = 200_000

#: Most candidate (simplex) rows per batch when collecting a component's simplices (a one-bit
#: edge lies in d! of them): bounds the scratch memory to about 40 bytes a row.
_SIMPLEX_SLOTS = 4_000_000

#: Most children made in one halving batch of the cover (each is (d+1) x d numbers, a few
#: times over): bounds its scratch memory.
_CHILD_SLOTS = 1_000_000

#: Bits per level in a cell's code (child numbers < 2^d <= 128).
_CODE_BITS = 7

#: A cell meets the surface unless its values are all above ``+tol`` or all below ``-tol``,
#: ``tol = _MEETS_TOL * max(1, max |g|)``: ten times the verifier's tolerance, so that the cells
#: the verifier reaches are among those the prover checked or halved.
_MEETS_TOL = 1e-8

#: A cell is accepted when its bound is below ``-(margin + _VERIFY_ROOM)``: the verifier demands
#: ``-margin`` with coal's distances, which may differ from nopath's in the last digits.
_VERIFY_ROOM = 1e-6


class _VertexCache:
    """Values, pairs and rates of fn at the vertices of one refinement level."""

    def __init__(self, search: _Search, level: int):
        self.s, self.level = search, level
        self.keys = np.zeros(0, np.int64)
        self.m = np.zeros(0)
        self.rho = np.zeros((0, search.d))

    def key(self, Yi: np.ndarray) -> np.ndarray:
        s, k = self.s, self.level
        Z = Yi - (s.kmin << k)
        bits = s.bits + k
        if int(bits.sum()) > 62:
            raise _Budget("refinement too deep for the vertex keys")
        shift = np.concatenate([[0], np.cumsum(bits)[:-1]])
        if np.any((Z < 0) | (Z >= (1 << bits))):
            raise _Budget("a cell left the proof lattice's key range")
        return np.sum(Z << shift, axis=-1)

    def get(self, Yi: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = self.s.d
        shape = Yi.shape[:-1]
        k = self.key(Yi.reshape(-1, d))
        uk, first, inv = np.unique(k, return_index=True, return_inverse=True)
        pos = np.searchsorted(self.keys, uk)
        known = np.zeros(len(uk), bool)
        if len(self.keys):
            known = self.keys[np.minimum(pos, len(self.keys) - 1)] == uk
        if not np.all(known):
            new = ~known
            Xn = np.clip(X.reshape(-1, d)[first[new]], self.s.p.lower, self.s.p.upper)
            if self.level == 0:
                v = self.s.lookup(Yi.reshape(-1, d)[first[new]])
                kk = self.s.vkey(Yi.reshape(-1, d)[first[new]])
                pair = self.s.vpair[np.searchsorted(self.s.keys, kk)]
            else:
                v, pair = self.s.oracle.values(Xn)
            v = self.s.oracle.above(Xn, v, pair)  # upper bounds (box-box gaps made distances)
            r = self.s.oracle.rates(Xn, pair)
            ins = np.searchsorted(self.keys, uk[new])
            self.keys = np.insert(self.keys, ins, uk[new])
            self.m = np.insert(self.m, ins, v)
            self.rho = np.insert(self.rho, ins, r, axis=0)
        pos = np.searchsorted(self.keys, uk)[inv]
        return self.m[pos].reshape(shape), self.rho[pos].reshape(*shape, d)
