"""SVM-manifold infeasibility proof: a best-effort implementation of the Li & Dantam method.

The baseline of the paper's Table I (column "SVM"): learn a surface that separates the start's
free component from the goal's, build it with our Coxeter lattice, and accept it as a proof when
it lies in C_obs. See ``docs/svm.md`` for the method, the choices made here and what the proof
does and does not guarantee. In short, per iteration:

1. **Samples.** Uniform samples of the box plus Gaussian (boundary) samples; the free ones
   (``sdf > 0``) join a roadmap whose edges join k nearest neighbours and are *certified* free by
   the dense check of :func:`nopath.evidence.paths.check_segments`. Free samples in the
   start's roadmap component are labelled +1, every other free sample −1 (Li & Dantam's
   "reachable from the
   start or not"). If the roadmap joins start and goal, a path exists and nothing is proved.
2. **Classifier.** An RBF SVC (``gamma = 1``, ``C = 100`` as in their code) on the labelled
   samples; its decision function ``g`` is positive on the start side.
3. **Manifold.** The zero set of ``g`` is traced with our lattice (same λ and seed as
   :func:`nopath.certify`) from the sign changes of ``g`` on the start→goal segment; a component
   crossed an odd number of times separates start from goal.
4. **Facet check.** The proof is accepted when some separating component is complete and every
   one of its crossing points has ``sdf <= -facet_margin``. Otherwise its free crossing points
   become new samples (labelled through the roadmap) and the loop repeats within ``time``.

scikit-learn (and SciPy, which it requires) is optional: ``pip install 'nopath[svm]'``.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from nopath._optional import missing_message, require
from nopath.cspace.evaluate import evaluate
from nopath.cspace.lines import segment_crossings
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.evidence.paths import check_segments
from nopath.scenarios import as_problem
from nopath.triangulation.lattice import Lattice
from nopath.triangulation.trace import TraceConfig, trace_components

#: Message of the InputError raised when scikit-learn is not installed.
SKLEARN_MISSING = missing_message("sklearn", "svm", "the SVM proof")


@dataclass(frozen=True)
class SVMConfig:
    """Options of :func:`svm_proof` / :func:`svm_proof_problem`."""

    gamma: float = 1.0
    """RBF kernel width of the SVC (Li & Dantam: 1)."""
    C: float = 100.0
    """Soft-margin penalty of the SVC (Li & Dantam: 100)."""
    samples: int | None = None
    """Initial uniform samples; ``None``: 400 per dimension. As many Gaussian pairs are drawn."""
    gaussian_sigma: float | None = None
    """Standard deviation of the Gaussian samples' offset; ``None``: 3 % of the box diagonal."""
    neighbours: int = 10
    """Roadmap edges per new sample (k nearest neighbours), each certified free."""
    max_added: int = 400
    """Most failing crossing points added as samples per iteration."""
    facet_margin: float = 0.0
    """Facet check threshold: crossing points must have ``sdf <= -facet_margin``. With
    the Lipschitz bound of ``sdf`` times the lattice's longest edge it bounds whole facets (see
    docs/svm.md)."""
    max_iterations: int = 1000
    """Most train–trace–check rounds."""
    max_edges: int = 5_000_000
    """Tracing budget in crossing edges per round."""

    def __post_init__(self) -> None:
        for name in ("gamma", "C"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a finite number > 0, got {v!r}")
        if self.samples is not None and int(self.samples) < 1:
            raise InputError(f"samples must be >= 1, got {self.samples!r}")
        if self.gaussian_sigma is not None and not self.gaussian_sigma > 0:
            raise InputError(f"gaussian_sigma must be > 0, got {self.gaussian_sigma!r}")
        if int(self.neighbours) < 1:
            raise InputError(f"neighbours must be >= 1, got {self.neighbours!r}")
        if int(self.max_added) < 1:
            raise InputError(f"max_added must be >= 1, got {self.max_added!r}")
        if not (math.isfinite(self.facet_margin) and self.facet_margin >= 0):
            raise InputError(f"facet_margin must be a finite number >= 0, got {self.facet_margin}")
        if int(self.max_iterations) < 1:
            raise InputError(f"max_iterations must be >= 1, got {self.max_iterations!r}")
        if int(self.max_edges) < 1:
            raise InputError(f"max_edges must be >= 1, got {self.max_edges!r}")


@dataclass(frozen=True)
class SVMResult:
    """The answer of :func:`svm_proof`."""

    proved: bool
    """True iff a separating SVM surface passed the facet check (infeasible at this λ)."""
    time: float
    """Wall seconds in total."""
    iterations: int
    """Train–trace–check rounds run."""
    reason: str
    """Why the loop stopped (proof found, path found, time budget, ...)."""
    samples: int
    """Labelled free samples in the last training set."""
    support_vectors: int
    """Support vectors of the last classifier (0 if none was trained)."""
    edges: int
    """Crossing edges traced in the last round."""
    failing: int
    """Crossing points of the separating component(s) that failed the facet check, last round."""
    path_found: bool
    """True iff the roadmap joined start and goal (a certified path: feasible)."""
    resolution: float
    """Lattice resolution λ."""
    seed: int
    """Seed of the samples and of the lattice offset."""

    def to_dict(self) -> dict:
        """JSON-serialisable form."""
        return {
            "proved": bool(self.proved),
            "time": float(self.time),
            "iterations": int(self.iterations),
            "reason": self.reason,
            "samples": int(self.samples),
            "support_vectors": int(self.support_vectors),
            "edges": int(self.edges),
            "failing": int(self.failing),
            "path_found": bool(self.path_found),
            "resolution": float(self.resolution),
            "seed": int(self.seed),
        }


def _import_sklearn():
    what = "the SVM proof"
    sparse = require("scipy.sparse", "svm", what)
    csgraph = require("scipy.sparse.csgraph", "svm", what)
    spatial = require("scipy.spatial", "svm", what)
    svm = require("sklearn.svm", "svm", what)
    return svm.SVC, spatial.cKDTree, sparse.coo_matrix, csgraph.connected_components


def _values(fn, Q: np.ndarray) -> np.ndarray:
    if Q.shape[0] == 0:
        return np.zeros(0)
    return evaluate(fn, Q)[0]


class _Roadmap:
    """Free samples joined by certified straight edges; node 0 is the start, node 1 the goal."""

    def __init__(self, fn, sigma: float, k: int, libs) -> None:
        self.fn = fn
        self.sigma = sigma
        self.k = k
        _, self.kdtree, self.coo, self.components = libs
        self.X = np.zeros((0, 0))
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.checks = 0

    def add(self, P: np.ndarray) -> None:
        """Add free configurations ``P`` and certify edges to their nearest neighbours."""
        if P.shape[0] == 0:
            return
        first = self.X.shape[0]
        self.X = P.copy() if first == 0 else np.concatenate([self.X, P])
        n = self.X.shape[0]
        k = min(self.k + 1, n)
        _, nb = self.kdtree(self.X).query(self.X[first:], k=k)
        nb = np.asarray(nb).reshape(P.shape[0], k)
        i = np.repeat(np.arange(first, n), k)
        j = nb.reshape(-1)
        keep = i != j
        i, j = np.minimum(i[keep], j[keep]), np.maximum(i[keep], j[keep])
        pairs = np.unique(np.stack([i, j], axis=1), axis=0)
        if pairs.shape[0] == 0:
            return
        ok, n_checks = check_segments(self.fn, self.X[pairs[:, 0]], self.X[pairs[:, 1]], self.sigma)
        self.checks += n_checks
        self.rows.append(pairs[ok, 0])
        self.cols.append(pairs[ok, 1])

    def labels(self) -> np.ndarray:
        """Connected-component label per node."""
        n = self.X.shape[0]
        r = np.concatenate(self.rows) if self.rows else np.zeros(0, np.int64)
        c = np.concatenate(self.cols) if self.cols else np.zeros(0, np.int64)
        g = self.coo((np.ones(r.shape[0]), (r, c)), shape=(n, n)).tocsr()
        return self.components(g, directed=False)[1]


def _sample(fn, rng, lower, upper, n_uniform: int, n_gauss: int, sigma_g: float):
    """Free uniform samples and Gaussian boundary samples (the free one of a mixed pair)."""
    d = lower.shape[0]
    U = rng.uniform(lower, upper, size=(n_uniform, d))
    q1 = rng.uniform(lower, upper, size=(n_gauss, d))
    q2 = np.clip(q1 + rng.normal(0.0, sigma_g, size=(n_gauss, d)), lower, upper)
    v = _values(fn, np.concatenate([U, q1, q2])) > 0
    vu, v1, v2 = v[:n_uniform], v[n_uniform : n_uniform + n_gauss], v[n_uniform + n_gauss :]
    mixed = v1 != v2
    G = np.where(v1[:, None], q1, q2)[mixed]
    return np.concatenate([U[vu], G])


@dataclass
class _Progress:
    """Counters of an SVM proof run (what the result reports)."""

    t0: float
    budget: float
    iterations: int = 0
    samples: int = 0
    support_vectors: int = 0
    edges: int = 0
    failing: int = 0

    def left(self) -> float:
        return self.budget - (_time.perf_counter() - self.t0)


def svm_proof_problem(
    problem: Problem,
    resolution: float = 0.1,
    time: float = 60.0,
    seed: int = 0,
    *,
    config: SVMConfig | None = None,
) -> SVMResult:
    """Try to prove that the goal is unreachable from the start by an SVM surface in C_obs.

    ``problem.fn`` decides the facet check (its negative values are never deeper than the true
    penetration); ``problem.check_fn`` with ``problem.lipschitz`` certifies the roadmap's edges.
    ``resolution`` is the lattice resolution λ of the traced surface, ``time`` the budget in
    seconds (checked between stages; a stage in progress finishes), ``seed`` the seed of the
    samples and of the lattice offset. Continuous joints are not modelled (InputError).
    """
    cfg = config or SVMConfig()
    if not (isinstance(time, int | float) and not isinstance(time, bool)) or not (
        math.isfinite(time) and time > 0
    ):
        raise InputError(f"time must be a finite number of seconds > 0, got {time!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")
    if problem.periodic.any():
        raise InputError(
            f"{problem.name}: the SVM baseline does not model continuous joints; bound them "
            "with the scenario's joint_limits"
        )
    if problem.lipschitz is None:
        raise InputError(f"{problem.name}: the SVM baseline needs a Lipschitz bound of fn")
    libs = _import_sklearn()
    prog = _Progress(_time.perf_counter(), float(time))
    lattice = Lattice.create(problem.dim, resolution, seed=int(seed))
    proved, reason, path = _iterate(problem, lattice, cfg, libs, np.random.default_rng(seed), prog)
    return SVMResult(
        proved=proved,
        time=_time.perf_counter() - prog.t0,
        iterations=prog.iterations,
        reason=reason,
        samples=prog.samples,
        support_vectors=prog.support_vectors,
        edges=prog.edges,
        failing=0 if proved else prog.failing,
        path_found=path,
        resolution=lattice.resolution,
        seed=int(seed),
    )


def _iterate(prob: Problem, lattice, cfg: SVMConfig, libs, rng, prog: _Progress):
    """The train–trace–check rounds; returns (proved, reason, path found)."""
    SVC = libs[0]
    d, lower, upper = prob.dim, prob.lower, prob.upper
    n0 = int(cfg.samples) if cfg.samples is not None else 400 * d
    sigma_g = cfg.gaussian_sigma or 0.03 * float(np.linalg.norm(upper - lower))
    roadmap = _Roadmap(prob.check_fn, float(prob.lipschitz), int(cfg.neighbours), libs)
    roadmap.add(np.stack([prob.start, prob.goal]))
    roadmap.add(_sample(prob.fn, rng, lower, upper, n0, n0, sigma_g))
    while prog.iterations < int(cfg.max_iterations):
        lab = roadmap.labels()
        if lab[0] == lab[1]:
            return (
                False,
                "the roadmap joins start and goal with certified edges: a path exists",
                True,
            )
        if prog.left() <= 0:
            break
        prog.iterations += 1
        # Start's component vs every other free sample (goal's and third components alike):
        # the surface must keep all of them off itself, and a point left unlabelled could
        # never move it.
        y = np.where(lab == lab[0], 1, -1)
        prog.samples = int(roadmap.X.shape[0])
        svc = SVC(kernel="rbf", gamma=float(cfg.gamma), C=float(cfg.C))
        svc.fit(roadmap.X, y)
        prog.support_vectors = int(svc.support_vectors_.shape[0])
        # decision_function > 0 for classes_[1] == +1, the start side.
        outcome, new_points = _check_surface(prob, lattice, svc.decision_function, cfg, prog)
        if outcome is not None:
            return outcome
        if new_points.shape[0] > cfg.max_added:
            pick = rng.choice(new_points.shape[0], size=int(cfg.max_added), replace=False)
            new_points = new_points[np.sort(pick)]
        # Fresh samples every round too, so the loop makes progress when the failing points
        # cannot be labelled (or start/goal were misclassified and nothing separates).
        extra = _sample(prob.fn, rng, lower, upper, n0 // 10 + 1, n0 // 10 + 1, sigma_g)
        roadmap.add(np.concatenate([new_points, extra]))
    reason = (
        f"time budget of {prog.budget:g} s spent without a proof"
        if prog.left() <= 0
        else f"{int(cfg.max_iterations)} iterations without a proof"
    )
    return False, reason, False


def _check_surface(prob: Problem, lattice, g, cfg: SVMConfig, prog: _Progress):
    """Trace the zero set of the classifier ``g`` and check its separating components.

    Returns ``((proved, reason, path), new_points)``: an outcome (or None to go on) and the free
    failing crossing points, which become samples.
    """
    empty = np.zeros((0, prob.dim))
    n_line = max(
        1000,
        math.ceil(2.0 * float(np.linalg.norm(prob.goal - prob.start)) / lattice.resolution) + 1,
    )
    seg = segment_crossings(g, prob.start, prob.goal, n_line)
    if prog.left() <= 0 or not len(seg.t):
        return (None, empty) if prog.left() > 0 else ((False, _spent(prog), False), empty)
    tr = trace_components(
        g,
        lattice,
        prob.lower,
        prob.upper,
        seg.points,
        TraceConfig(stream=True, max_seconds=max(prog.left(), 1e-3), max_edges=int(cfg.max_edges)),
    )
    prog.edges = int(tr.edges)
    if tr.incomplete is not None:
        if tr.incomplete == "max_seconds" and prog.left() <= 0:
            return (False, _spent(prog), False), empty
        return (False, f"tracing the SVM surface ran out of budget ({tr.incomplete})", False), empty
    par = np.asarray(tr.seed_component[: len(seg.t)], dtype=np.int64)
    counts = np.bincount(par[par >= 0], minlength=len(tr.components))
    bad_pts = []
    prog.failing = 0
    for c in np.flatnonzero(counts % 2 == 1):
        pts = tr.points[tr.edge_component == c]
        v = _values(prob.fn, pts)
        bad = v > -cfg.facet_margin
        if not bad.any():
            reason = (
                f"SVM surface component {int(c)} separates start from goal and all its "
                f"{pts.shape[0]} crossing points are in C_obs"
            )
            return (True, reason, False), empty
        prog.failing += int(bad.sum())
        bad_pts.append(pts[bad & (v > 0)])  # free ones become samples
    return None, (np.concatenate(bad_pts) if bad_pts else empty)


def _spent(prog: _Progress) -> str:
    return f"time budget of {prog.budget:g} s spent without a proof"


def svm_proof(
    problem,
    resolution: float = 0.1,
    time: float = 60.0,
    seed: int = 0,
    *,
    config: SVMConfig | None = None,
) -> SVMResult:
    """SVM-manifold proof of a :class:`~nopath.cspace.Problem`, a scenario, a built-in name or a
    scenario file (see :func:`svm_proof_problem`). Robot scenarios use the signed distance for
    the facet check and its clearance bound and Lipschitz bound for the roadmap."""
    return svm_proof_problem(
        as_problem(problem), resolution=resolution, time=time, seed=seed, config=config
    )


def svm_proof_function(
    fn,
    lower,
    upper,
    start,
    goal,
    lipschitz: float,
    resolution: float = 0.1,
    time: float = 60.0,
    seed: int = 0,
    *,
    config: SVMConfig | None = None,
) -> SVMResult:
    """:func:`svm_proof_problem` for a plain function ``fn`` (values, or ``(values, ids)``) with
    Lipschitz bound ``lipschitz``; ``fn`` also certifies the roadmap's edges."""
    prob = Problem.from_function(fn, lower, upper, start, goal, lipschitz=lipschitz, name="fn")
    return svm_proof_problem(prob, resolution=resolution, time=time, seed=seed, config=config)
