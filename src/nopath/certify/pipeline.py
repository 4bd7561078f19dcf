"""The certificate: seeds, tracing, crossing parity, culprits and the verdict (DESIGN §4-§5, §10).

``certify_function`` is the whole pipeline for any ``fn(Q) -> values | (values, ids)`` on a box;
``nopath.certify`` (in :mod:`nopath.scenarios`) wraps it for robot scenarios.

Verdicts:

* ``"infeasible"`` — a set of traced boundary components separates start from goal (paper
  Lemma 1): the start→goal segment crosses it an odd number of times, so no collision-free path
  exists *at this resolution*. ``culprits`` names the obstacles recorded on those components.
* ``"not_separated"`` — tracing finished and no traced component separates start and goal at
  this resolution. This is not a proof that a path exists.
* ``"unknown"`` — a budget ran out (``incomplete`` says which) or the query is unreliable at this
  resolution (e.g. the start lies within one lattice cell of an obstacle, or a separating
  surface winds round a continuous joint).
* ``"feasible"`` — a witness planner (OMPL, the ``plan`` extra) found a path that passed a dense
  re-check with a guaranteed lower bound of the clearance and a Lipschitz bound: a proof that a
  path exists. It wins over a resolution-dependent separation; the notes then say the
  separation was an artefact of the resolution (a passage narrower than the lattice).

Continuous joints (``periodic``): the configuration space is a circle in those coordinates and
the trace runs in the cut box ``[lower, upper]`` of one period. A set of components separates
start from goal *on the torus* only if (a) none of them reaches a cut face and (b) it bounds
there: every loop around a continuous coordinate crosses it an even number of times (mod-2
duality: the class of a relative cycle is detected by the loops generating H_1). Each loop runs
through the start with that coordinate going once round, and its crossings are counted with the
same piecewise-linear walk as the segment's. The certifying set is found by linear algebra over
GF(2) on the per-component (segment, loop) parities. When some odd component cannot be
certified this way the answer is ``unknown`` (``continuous_joint_wrap``).
"""

from __future__ import annotations

import importlib.util
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from nopath._validate import as_vector
from nopath.errors import InputError
from nopath.triangulation.lattice import Lattice
from nopath.notes import Note
from nopath.certify.seeds import (
    evaluate,
    inside_midpoints,
    pl_segment_walk,
    ray_seeds,
    segment_crossings,
)
from nopath.tolerances import DOMAIN_MARGIN_FACTOR, FREE_ANCHOR_SAMPLES
from nopath.triangulation.trace import TraceConfig, TraceProgress, TraceResult, trace_components

VERDICTS = ("infeasible", "feasible", "not_separated", "unknown")
PARITY_MODES = ("pl", "sampled")


@dataclass(frozen=True)
class CertifyConfig:
    """Options of :func:`certify_function` beyond the main keyword arguments."""

    line_samples: int = 1000
    """Minimum number of samples on the start→goal segment (paper: 1000). More are taken when
    needed so that consecutive samples are closer than half the resolution."""
    parity: str = "pl"
    """Parity query: ``"pl"`` counts sign changes of the piecewise-linear interpolant along the
    segment (every change is attributed to exactly one traced component: the verdict's query);
    ``"sampled"`` also reports the regula-falsi crossings of the sampled segment (the paper's
    query, for reproduction). A ``"sampled"`` separation that the PL query does not confirm
    is never reported as ``infeasible`` (it is ``unknown``)."""
    max_edges: int = 50_000_000
    """Tracing budget in crossing edges; when exceeded the verdict is ``"unknown"``."""
    max_seconds: float = math.inf
    """Tracing budget in seconds; when exceeded the verdict is ``"unknown"``."""
    max_memory_bytes: int | None = None
    """Tracing budget in bytes of the tracer's tables and frontier (None: the tracer's default,
    half of the physical memory); when it would be exceeded the verdict is ``"unknown"``
    (``max_memory``), never an out-of-memory error."""
    refine: bool = False
    """Refine traced crossing points by regula falsi on ``fn`` (costs evaluations)."""
    stream: bool = False
    """Keep every traced crossing edge and point in ``Certificate.trace`` (for plots/export)."""
    progress: Callable[[TraceProgress], None] | None = None
    """Called once per traced layer with the edges so far and the frontier size."""
    early_stop: bool = True
    """Stop tracing as soon as every component the segment crosses has even parity: components
    only merge as tracing goes on, and a sum of even components is even, so the answer
    (``not_separated``) cannot change. The components are then reported partially traced."""
    witness_time: float = 3.0
    """Seconds of witness-path search (OMPL); 0 disables it. A short slice (``witness_first``)
    runs before tracing (feasible problems are often solved in milliseconds), the rest only after
    an ``infeasible`` trace. Needs a Lipschitz bound (given by ``nopath.certify``) and OMPL."""
    witness_planner: str = "rrtconnect"
    """Planner of the witness search (see ``nopath.evidence.witness.PLANNERS``)."""
    witness_first: float = 0.5
    """Seconds of the witness slice run before tracing (capped at a fifth of witness_time);
    0 traces first and searches only after an ``infeasible`` trace."""
    domain_margin: bool = True
    """Trace in the joint-limit box grown by one simplex diameter in every bounded coordinate,
    evaluating fn at the nearest point of the box: crossings next to a joint limit are then
    always attributed, and the grown box has exactly the free-space connectivity of the
    joint-limit box. False traces in the box itself (crossings in simplices that cross a limit
    then make the answer ``unknown``). Continuous coordinates are never grown."""

    def __post_init__(self) -> None:
        if int(self.line_samples) < 2:
            raise InputError(f"line_samples must be >= 2, got {self.line_samples}")
        if self.parity not in PARITY_MODES:
            raise InputError(f"parity must be one of {PARITY_MODES}, got {self.parity!r}")
        if int(self.max_edges) < 1:
            raise InputError(f"max_edges must be >= 1, got {self.max_edges}")
        if not self.max_seconds > 0:
            raise InputError(f"max_seconds must be > 0, got {self.max_seconds}")
        if self.max_memory_bytes is not None and not int(self.max_memory_bytes) > 0:
            raise InputError(f"max_memory_bytes must be > 0, got {self.max_memory_bytes}")
        if not (math.isfinite(self.witness_time) and self.witness_time >= 0):
            raise InputError(
                f"witness_time must be a number of seconds >= 0, got {self.witness_time}"
            )
        if not (math.isfinite(self.witness_first) and self.witness_first >= 0):
            raise InputError(f"witness_first must be seconds >= 0, got {self.witness_first}")


@dataclass(frozen=True)
class Component:
    """One traced boundary component of C_obs."""

    id: int
    """Index of the component in the certificate."""
    crossings: int
    """How many times the start→goal segment crosses it (parity query)."""
    separating: bool
    """True iff it belongs to the set of components that separates start from goal (without
    continuous joints: iff ``crossings`` is odd)."""
    obstacles: list[str]
    """Names of the obstacles recorded at its crossing points, most frequent first."""
    edges: int
    """Crossing edges traced on this component."""
    reaches_boundary: bool = False
    """True if the component was cut by the (margin-grown) joint-limit box."""
    loop_crossings: list[int] = field(default_factory=list)
    """Crossings of the loop around each continuous coordinate (in ``Certificate.continuous``
    order); empty without continuous joints."""
    wraps: bool = False
    """True if it reaches a cut face of a continuous coordinate (it cannot certify)."""

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "crossings": self.crossings,
            "separating": self.separating,
            "obstacles": list(self.obstacles),
            "edges": self.edges,
            "reaches_boundary": self.reaches_boundary,
            "loop_crossings": list(self.loop_crossings),
            "wraps": self.wraps,
        }


@dataclass(frozen=True)
class Certificate:
    """The answer of :func:`certify_function` / :func:`nopath.certify`."""

    verdict: str
    """``"infeasible"``, ``"feasible"``, ``"not_separated"`` or ``"unknown"`` (module docstring)."""
    culprits: list[str]
    """Obstacle names on the separating component(s), most crossings first; empty unless
    infeasible. This is the paper's notion (every obstacle on the separating boundary), not a
    removal set: removing one culprit need not open a path."""
    components: list[Component]
    """Every traced component, in a deterministic order."""
    timings: dict[str, float]
    """Wall seconds: ``seed`` (segment, parity walk, rays), ``trace``, ``witness`` and ``total``."""
    resolution: float
    """Lattice resolution λ."""
    circumradius: float
    """Circumradius of a lattice simplex at this resolution (features thinner can be missed)."""
    lambda_max: float | None
    """Heuristic largest safe resolution ρ_min / (c σ_max) (None for plain functions)."""
    edges: int
    """Crossing edges traced."""
    fn_evals: int
    """Configurations evaluated by seeding and tracing (the witness search is not counted: it is
    time-bounded, so its count depends on the machine)."""
    incomplete: str | None
    """None, or why the answer is ``"unknown"``."""
    seed: int
    """Random seed of the lattice offset and the ray directions."""
    segment_crossings: int
    """Sign changes of ``fn`` found on the sampled start→goal segment."""
    parity_crossings: int
    """Crossings counted by the PL parity query along the segment."""
    parity: str
    """Parity mode used (``"pl"`` or ``"sampled"``)."""
    rays: int
    """Rays cast per inside midpoint."""
    seeds: int
    """Seed points given to the tracer (parity seeds plus ray seeds)."""
    notes: list[Note] = field(default_factory=list)
    """Remarks on the answer, each with a stable code (:mod:`nopath.notes`)."""
    dim: int = 0
    """Dimension of the configuration space."""
    start: list[float] = field(default_factory=list)
    """Start configuration (continuous coordinates wrapped into the cut box)."""
    goal: list[float] = field(default_factory=list)
    """Goal configuration (continuous coordinates wrapped into the cut box)."""
    trace: TraceResult | None = field(default=None, repr=False, compare=False)
    """The raw tracing result (streamed edges when ``CertifyConfig.stream``); not serialised."""
    lattice: Lattice | None = field(default=None, repr=False, compare=False)
    """The lattice used (offset included); not serialised."""
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    """(K, d) witness path when the verdict is ``"feasible"``, else None; consecutive waypoints
    are joined by straight segments, the short way round continuous joints."""
    witness: dict | None = None
    """The witness search: planner, found, time, min clearance, ... (None if none ran)."""
    traced_verdict: str | None = None
    """What the trace alone said (differs from ``verdict`` when a witness path overrides it)."""
    continuous: list[int] = field(default_factory=list)
    """Indices of the continuous (wrapping) coordinates."""
    model: dict | None = None
    """The collision model the answer is about (robot scenarios; None for plain functions)."""

    def to_dict(self) -> dict:
        """JSON-serialisable form (everything but ``trace`` and ``lattice``)."""
        return {
            "verdict": self.verdict,
            "culprits": list(self.culprits),
            "components": [c.to_dict() for c in self.components],
            "timings": {k: float(v) for k, v in self.timings.items()},
            "resolution": float(self.resolution),
            "circumradius": float(self.circumradius),
            "lambda_max": None if self.lambda_max is None else float(self.lambda_max),
            "edges": int(self.edges),
            "fn_evals": int(self.fn_evals),
            "incomplete": self.incomplete,
            "seed": int(self.seed),
            "segment_crossings": int(self.segment_crossings),
            "parity_crossings": int(self.parity_crossings),
            "parity": self.parity,
            "rays": int(self.rays),
            "seeds": int(self.seeds),
            "notes": [n.to_dict() for n in self.notes],
            "dim": int(self.dim),
            "start": [float(x) for x in self.start],
            "goal": [float(x) for x in self.goal],
            "path": None if self.path is None else np.asarray(self.path).tolist(),
            "witness": None if self.witness is None else dict(self.witness),
            "traced_verdict": self.traced_verdict,
            "continuous": list(self.continuous),
            "model": None if self.model is None else dict(self.model),
        }


def _name_of(obstacle_names: Sequence[str] | None, oid: int) -> str:
    if oid < 0:
        return "unknown obstacle"
    if obstacle_names is not None and oid < len(obstacle_names):
        return str(obstacle_names[oid])
    return f"obstacle {oid}"


# ---------------------------------------------------------------------- the problem


@dataclass(frozen=True, eq=False)
class _Problem:
    """The validated inputs of one certification (internal)."""

    fn: Callable
    lower: np.ndarray
    upper: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    periodic: np.ndarray
    lipschitz: float | None
    clearance: Callable | None
    names: Sequence[str] | None
    lambda_max: float | None

    @property
    def dim(self) -> int:
        return int(self.lower.shape[0])

    @property
    def period(self) -> np.ndarray:
        return self.upper - self.lower

    def wrap(self, Q: np.ndarray) -> np.ndarray:
        """Q with its periodic coordinates taken into [lower, upper)."""
        if not self.periodic.any():
            return Q
        Q = np.array(Q, dtype=np.float64, copy=True)
        p = self.periodic
        Q[..., p] = self.lower[p] + np.mod(Q[..., p] - self.lower[p], self.period[p])
        return Q


def _validate(fn, lower, upper, start, goal, resolution, rays, seed, periodic):
    lower = as_vector("lower", lower, None)
    d = lower.shape[0]
    if not 2 <= d <= 6:
        raise InputError(f"the configuration space must have 2 to 6 dimensions, got {d}")
    upper = as_vector("upper", upper, d)
    bad = np.nonzero(~(lower < upper))[0]
    if len(bad):
        i = int(bad[0])
        raise InputError(
            f"lower must be < upper in every joint; joint {i}: lower={lower[i]} upper={upper[i]}"
        )
    if periodic is None:
        per = np.zeros(d, dtype=bool)
    else:
        per = np.asarray(periodic)
        if per.shape != (d,) or per.dtype != bool:
            raise InputError(f"periodic must be {d} booleans (one per joint), got {periodic!r}")
    start = as_vector("start", start, d).copy()
    goal = as_vector("goal", goal, d).copy()
    for q in (start, goal):  # continuous coordinates: into [lower, upper)
        q[per] = lower[per] + np.mod(q[per] - lower[per], (upper - lower)[per])
    for name, q in (("start", start), ("goal", goal)):
        out = np.nonzero((q < lower) | (q > upper))[0]
        if len(out):
            i = int(out[0])
            raise InputError(
                f"{name} is outside the joint limits: joint {i} = {q[i]} not in "
                f"[{lower[i]}, {upper[i]}]"
            )
    try:
        resolution = float(resolution)
    except (TypeError, ValueError) as exc:
        raise InputError(f"resolution must be a number, got {resolution!r}") from exc
    if not (math.isfinite(resolution) and resolution > 0):
        raise InputError(f"resolution must be a finite number > 0, got {resolution}")
    if isinstance(rays, bool) or not isinstance(rays, int | np.integer) or rays < 0:
        raise InputError(f"rays must be an integer >= 0, got {rays!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError(f"seed must be an integer, got {seed!r}")
    if not callable(fn):
        raise InputError("fn must be callable: fn(Q (N, d)) -> values (N,) or (values, ids)")
    return lower, upper, start, goal, resolution, int(rays), int(seed), per


def _lipschitz_arg(lipschitz, sigma_max):
    if lipschitz is None:
        lipschitz = sigma_max  # deprecated name
    if lipschitz is None:
        return None
    try:
        L = float(lipschitz)
    except (TypeError, ValueError):
        raise InputError(f"lipschitz must be a number >= 0, got {lipschitz!r}") from None
    if not (math.isfinite(L) and L >= 0):
        raise InputError(f"lipschitz must be a finite number >= 0, got {lipschitz!r}")
    return L


def certify_function(
    fn: Callable[[np.ndarray], object],
    lower,
    upper,
    start,
    goal,
    resolution: float = 0.1,
    rays: int = 100,
    seed: int = 0,
    obstacle_names: Sequence[str] | None = None,
    config: CertifyConfig | None = None,
    *,
    lambda_max: float | None = None,
    lipschitz: float | None = None,
    periodic=None,
    clearance: Callable[[np.ndarray], object] | None = None,
    sigma_max: float | None = None,
) -> Certificate:
    """Certify whether ``goal`` is separated from ``start`` by the zero set of ``fn``.

    Args:
        fn: ``fn(Q)`` with ``Q`` a float64 array (N, d) returns values (N,) or ``(values (N,),
            obstacle_ids (N,) int)``. ``fn <= 0`` is the obstacle region (sign rule, DESIGN §2).
            ``fn`` must be deterministic (the same Q gives the same values, in any batch).
        lower, upper: (d,) joint-limit box, 2 <= d <= 6.
        start, goal: (d,) configurations inside the box with ``fn > 0``.
        resolution: lattice resolution λ (> 0).
        rays: rays cast per inside midpoint (Alg. 1); 0 disables ray seeds.
        seed: random seed of the lattice offset and the ray directions.
        obstacle_names: name per obstacle id; default ``"obstacle <id>"``.
        config: further options (:class:`CertifyConfig`).
        lambda_max: heuristic largest safe resolution, reported (and warned about) when given.
        lipschitz: a Lipschitz bound ``L`` of the clearance function (Euclidean norm in ``q``):
            ``|c(q) - c(q')| <= L |q - q'|`` wherever it matters, so that ``c(q) > 0`` certifies
            the ball of radius ``c(q) / L`` free. It enables the witness-path search and makes
            the free-anchor segments verified; without it they are only sampled, and a
            sampled anchor never decides a verdict. (Robots: ``SignedDistance.lipschitz``.)
        periodic: (d,) bool, coordinates that wrap with period ``upper - lower`` (continuous
            joints); ``fn`` must be periodic in them. Default: none.
        clearance: the function used to certify paths: like ``fn`` but every positive value is
            a guaranteed lower bound of the true clearance (robots:
            ``SignedDistance.clearance``). Default ``fn`` itself, which must then be one.
        sigma_max: deprecated name of ``lipschitz``.

    Returns:
        A :class:`Certificate`. Raises :class:`nopath.InputError` for invalid input, including a
        start or goal in collision.
    """
    t_total = time.perf_counter()
    config = config or CertifyConfig()
    lower, upper, start, goal, resolution, rays, seed, per = _validate(
        fn, lower, upper, start, goal, resolution, rays, seed, periodic
    )
    fn = _with_ids(fn, start, goal)
    prob = _Problem(
        fn=fn,
        lower=lower,
        upper=upper,
        start=start,
        goal=goal,
        periodic=per,
        lipschitz=_lipschitz_arg(lipschitz, sigma_max),
        clearance=clearance,
        names=obstacle_names,
        lambda_max=lambda_max,
    )
    _check_endpoints(prob)
    run = _Run(prob, config, resolution, rays, seed, t_total)
    return run.certify()


def _with_ids(fn, start, goal):
    """``fn`` as a ``(values, ids)`` function (a plain function is one obstacle, id 0)."""
    if isinstance(fn(np.stack([start, goal])), tuple):
        return fn
    plain = fn

    def fn_ids(Q):
        v = np.asarray(plain(Q), dtype=np.float64).reshape(-1)
        return v, np.zeros(v.shape, dtype=np.int64)

    return fn_ids


def _check_endpoints(prob: _Problem) -> None:
    ends_f, ends_id = evaluate(prob.fn, np.stack([prob.start, prob.goal]))
    for name, fval, oid in (("start", ends_f[0], ends_id[0]), ("goal", ends_f[1], ends_id[1])):
        if np.isnan(fval) or fval == -np.inf:  # +inf: nothing to collide with
            raise InputError(f"fn({name}) is not a number or -inf ({fval})")
        if fval <= 0:
            raise InputError(
                f"{name} is in collision: fn({name}) = {fval:.6g} <= 0 "
                f"(nearest obstacle: {_name_of(prob.names, int(oid))})"
            )


# ---------------------------------------------------------------------- the stages


@dataclass(frozen=True, eq=False)
class _Walks:
    """Parity seeds of the segment and of the loops, and what the walks found."""

    seeds: np.ndarray
    """(n_seg + sum(n_loop), d): segment parity seeds, then each loop's."""
    n_segment: int
    loop_slices: tuple[slice, ...]
    endpoint_inside: bool
    anchor_unverified: bool
    fn_evals: int
    notes: tuple[Note, ...]


@dataclass(frozen=True, eq=False)
class _Attribution:
    """Per-component counts after tracing."""

    components: list[Component]
    separating: list[int]
    odd: list[int]
    culprit_weight: dict[str, int]
    unattributed: int
    loops_unattributed: int


class _Run:
    """One certification: the stages of :func:`certify_function` in order (see ``certify``)."""

    def __init__(self, prob: _Problem, config: CertifyConfig, resolution, rays, seed, t0):
        self.prob = prob
        self.config = config
        self.resolution = resolution
        self.rays = rays
        self.seed = seed
        self.t0 = t0
        self.lattice = Lattice.create(prob.dim, resolution, seed=seed)
        self.notes: list[Note] = []
        self.fn_evals = 2
        self.witness = _Witness(prob, config, seed, self.notes)

    # -- orchestration ------------------------------------------------------------------
    def certify(self) -> Certificate:
        """Witness slice, seeds, parity walks, trace, attribution, verdict, witness rest."""
        prob, cfg = self.prob, self.config
        if prob.lambda_max is not None and self.resolution > prob.lambda_max:
            self.note(
                "resolution_above_lambda_max",
                f"resolution {self.resolution:g} exceeds the heuristic lambda_max "
                f"{prob.lambda_max:.3g}: thin obstacles may be missed",
            )
        # A short witness slice first: feasible problems are often solved in milliseconds.
        self.witness.run(min(cfg.witness_first, 0.2 * cfg.witness_time))
        t_seed = time.perf_counter()
        if self.witness.found:
            self.note("witness_before_trace", "the witness planner found a path before tracing")
            return self.finish("feasible", t_seed, t_seed)
        self.seg = self.segment()
        if len(self.seg.t) == 0:
            self.note(
                "no_segment_crossing",
                f"the straight segment start→goal has no sign change of fn at "
                f"{self.seg.samples} samples: start and goal are not separated",
            )
            return self.finish("not_separated", t_seed, time.perf_counter())
        rseeds = self.ray_seeds()
        fn_t, lo_t, hi_t = self.domain()
        walks = self.parity_walks(fn_t, lo_t, hi_t)
        t_seed_end = time.perf_counter()
        trace = self.trace(fn_t, lo_t, hi_t, walks, rseeds)
        att = self.attribute(trace, walks)
        verdict, incomplete = self.verdict(trace, walks, att)
        self.trace_result, self.att, self.walks = trace, att, walks
        return self.finish(verdict, t_seed, t_seed_end, incomplete)

    def note(self, code: str, message: str) -> None:
        self.notes.append(Note(code, message))

    # -- stages -------------------------------------------------------------------------
    def segment(self):
        """Sampled crossings of the start→goal segment (Alg. 1, line 1)."""
        p = self.prob
        length = float(np.linalg.norm(p.goal - p.start))
        samples = max(int(self.config.line_samples), math.ceil(2.0 * length / self.resolution) + 1)
        seg = segment_crossings(p.fn, p.start, p.goal, samples)
        self.fn_evals += seg.fn_evals
        return seg

    def ray_seeds(self) -> np.ndarray:
        """Ray seeds from the inside midpoints of the sampled segment (Alg. 1, lines 2-6)."""
        p = self.prob
        mids = inside_midpoints(self.seg, p.start, p.goal)
        rng = np.random.default_rng(self.seed)
        rseeds, n = ray_seeds(p.fn, mids, self.rays, p.lower, p.upper, 0.5 * self.resolution, rng)
        self.fn_evals += n
        return rseeds

    def domain(self):
        """The traced function and box.

        With ``domain_margin``, the box is grown by one simplex diameter in every bounded
        coordinate and fn is evaluated at the nearest point of the joint-limit box (fn o
        clamp). Every simplex meeting the box is then whole, so crossings next to a joint
        limit are attributed; and clamping maps free paths of the grown box onto free paths of
        the box (it is 1-Lipschitz and keeps fn), so the grown box has exactly the connectivity
        of the joint-limit box. Continuous coordinates keep the cut box (their faces are
        identified, not limits) and fn sees them wrapped into it.
        """
        p = self.prob
        d = p.dim
        fn_t = _clamped(p.fn, p.lower, p.upper, p.periodic)
        if not self.config.domain_margin:
            return fn_t, p.lower, p.upper
        m = (d + 1) // 2
        margin = self.resolution * math.sqrt(2.0 * m * (d + 1 - m) / (d + 1)) * DOMAIN_MARGIN_FACTOR
        grow = np.where(p.periodic, 0.0, margin)
        return fn_t, p.lower - grow, p.upper + grow

    def parity_walks(self, fn_t, lo_t, hi_t) -> _Walks:
        """PL walks: the segment (with free anchors for endpoints next to C_obs) and one loop
        around each continuous coordinate, through the start."""
        p = self.prob
        notes: list[Note] = []
        evals = 0
        walk = pl_segment_walk(fn_t, self.lattice, p.start, p.goal)
        evals += walk.fn_evals
        anchor_unverified = False
        if walk.start_inside or walk.goal_inside:
            # The interpolated boundary passes on the wrong side of an endpoint (it lies within
            # one cell of C_obs). Walk instead to a free lattice vertex of its simplex that a
            # free segment joins to it: same free component, and the interpolant there equals
            # fn > 0.
            ends = [p.start, p.goal]
            for i, flag in enumerate((walk.start_inside, walk.goal_inside)):
                if not flag:
                    continue
                anchor, n, verified = _free_anchor(fn_t, self.lattice, ends[i], p, lo_t, hi_t)
                evals += n
                if anchor is None:
                    continue
                which = ("start", "goal")[i]
                if verified:
                    notes.append(
                        Note(
                            "endpoint_anchor",
                            f"the {which} lies within one lattice cell of C_obs: parity is "
                            f"taken at the free lattice vertex {np.round(anchor, 4).tolist()}, "
                            f"joined to the {which} by a verified collision-free segment",
                        )
                    )
                    ends[i] = anchor
                else:
                    anchor_unverified = True
                    notes.append(
                        Note(
                            "anchor_sampled_only",
                            f"the {which} lies within one lattice cell of C_obs and fn has no "
                            "Lipschitz bound: the segment to a free lattice vertex was only "
                            f"sampled ({FREE_ANCHOR_SAMPLES} points), so it cannot decide the "
                            "verdict",
                        )
                    )
            walk2 = pl_segment_walk(fn_t, self.lattice, ends[0], ends[1])
            evals += walk2.fn_evals
            if not (walk2.start_inside or walk2.goal_inside):
                walk = walk2
        endpoint_inside = bool(walk.start_inside or walk.goal_inside) or anchor_unverified
        if walk.start_inside or walk.goal_inside:
            which = " and ".join(
                n for n, flag in (("start", walk.start_inside), ("goal", walk.goal_inside)) if flag
            )
            notes.append(
                Note(
                    "endpoint_near_obstacle",
                    f"the {which} lies within one lattice cell of C_obs (the interpolated "
                    "boundary passes on the wrong side of it): refine the resolution",
                )
            )
        parts = [walk.seeds]
        slices = []
        at = len(walk.seeds)
        for i in np.flatnonzero(p.periodic):
            a = p.start.copy()
            b = p.start.copy()
            a[i], b[i] = p.lower[i], p.upper[i]
            lw = pl_segment_walk(fn_t, self.lattice, a, b)
            evals += lw.fn_evals
            parts.append(lw.seeds)
            slices.append(slice(at, at + len(lw.seeds)))
            at += len(lw.seeds)
        self.fn_evals += evals
        self.notes.extend(notes)
        return _Walks(
            seeds=np.concatenate(parts) if len(parts) > 1 else walk.seeds,
            n_segment=len(walk.seeds),
            loop_slices=tuple(slices),
            endpoint_inside=endpoint_inside,
            anchor_unverified=anchor_unverified,
            fn_evals=evals,
            notes=tuple(notes),
        )

    def trace(self, fn_t, lo_t, hi_t, walks: _Walks, rseeds: np.ndarray) -> TraceResult:
        """Frontier tracing from the parity seeds (segment, loops), then the ray seeds."""
        cfg = self.config
        n_par = walks.n_segment
        if self.config.parity == "sampled":
            par = np.concatenate([walks.seeds, self.seg.points])
        else:
            par = walks.seeds
        self.n_parity_total = len(par)
        seeds = np.concatenate([par, rseeds]) if len(rseeds) else par

        def settled(roots: np.ndarray) -> str | None:
            r = roots[:n_par]
            if n_par == 0 or np.any(r < 0) or np.any(np.bincount(r) % 2):
                return None
            return "parity_settled"

        trace = trace_components(
            fn_t,
            self.lattice,
            lo_t,
            hi_t,
            seeds,
            TraceConfig(
                max_edges=int(cfg.max_edges),
                max_seconds=float(cfg.max_seconds),
                refine=bool(cfg.refine),
                stream=bool(cfg.stream),
                progress=cfg.progress,
                stop=settled if cfg.early_stop else None,
                **_memory_kw(cfg.max_memory_bytes),
            ),
        )
        self.fn_evals += int(trace.fn_evals)
        self.n_seeds = len(seeds)
        if trace.stopped == "parity_settled":
            self.note(
                "parity_settled",
                f"tracing stopped after {trace.layers} layers: every component the segment "
                "crosses already had even parity, and merging components cannot make it odd "
                "(components are reported partially traced)",
            )
        return trace

    def attribute(self, trace: TraceResult, walks: _Walks) -> _Attribution:
        """Per component: segment and loop crossings, cut faces, obstacles; the separating set."""
        p = self.prob
        K = len(trace.components)
        sc = np.asarray(trace.seed_component, dtype=np.int64)
        seg = sc[: walks.n_segment]
        counts = np.bincount(seg[seg >= 0], minlength=K)
        loops = []
        loops_unattr = 0
        for sl in walks.loop_slices:
            lc = sc[sl]
            loops_unattr += int(np.sum(lc < 0))
            loops.append(np.bincount(lc[lc >= 0], minlength=K))
        per_dims = np.flatnonzero(p.periodic)
        cut_bits = 0
        for i in per_dims:
            cut_bits |= 3 << (2 * int(i))
        wraps = []
        vectors = []
        for tc in trace.components:
            w = bool(tc.faces & cut_bits)
            wraps.append(w)
            v = int(counts[tc.id] % 2)
            for j, lcount in enumerate(loops):
                v |= int(lcount[tc.id] % 2) << (j + 1)
            vectors.append(v)
        odd = [c for c in range(K) if counts[c] % 2 == 1]
        separating = _separating_set(vectors, wraps)
        sep_set = set(separating)
        comps: list[Component] = []
        weight: dict[str, int] = {}
        for tc in trace.components:
            order = np.lexsort((np.asarray(tc.obstacle_ids), -np.asarray(tc.obstacle_counts)))
            names: list[str] = []
            for j in order:
                nm = _name_of(p.names, int(tc.obstacle_ids[j]))
                if nm not in names:
                    names.append(nm)
            comps.append(
                Component(
                    id=int(tc.id),
                    crossings=int(counts[tc.id]),
                    separating=tc.id in sep_set,
                    obstacles=names,
                    edges=int(tc.edges),
                    reaches_boundary=bool(tc.reaches_boundary),
                    loop_crossings=[int(lc[tc.id]) for lc in loops],
                    wraps=wraps[tc.id],
                )
            )
            if tc.id in sep_set:
                for j in range(len(tc.obstacle_ids)):
                    nm = _name_of(p.names, int(tc.obstacle_ids[j]))
                    weight[nm] = weight.get(nm, 0) + int(tc.obstacle_counts[j])
        unattributed = int(np.sum(seg < 0))
        if unattributed:
            self.note(
                "unattributed_crossings",
                f"{unattributed} segment crossing(s) fell in simplices without a traced "
                "crossing edge",
            )
        if len(per_dims):
            self.note(
                "continuous_joint_loops",
                f"continuous joint(s) {', '.join(map(str, per_dims.tolist()))}: a loop round "
                "each, through the start, was walked; a separating set must not reach the cut "
                "faces and must be crossed an even number of times by every loop",
            )
        return _Attribution(comps, separating, odd, weight, unattributed, loops_unattr)

    def verdict(self, trace: TraceResult, walks: _Walks, att: _Attribution):
        """``(verdict, incomplete)`` from the trace and the attribution."""
        if trace.incomplete is not None:
            return "unknown", trace.incomplete
        if att.unattributed:
            return "unknown", "unattributed_crossings"
        if walks.endpoint_inside:
            return "unknown", "endpoint_within_one_cell"
        if self.config.parity == "sampled":
            sc = np.asarray(trace.seed_component, dtype=np.int64)
            s = sc[len(walks.seeds) : self.n_parity_total]
            s = s[s >= 0]
            sampled_odd = bool(np.any(np.bincount(s, minlength=1) % 2 == 1)) if s.size else False
            if sampled_odd != bool(att.separating):
                self.note(
                    "sampled_parity_unconfirmed",
                    "the sampled segment crossings (the paper's query) and the PL parity "
                    "disagree; only the PL parity decides a verdict",
                )
                if sampled_odd:
                    return "unknown", "sampled_parity_unconfirmed"
        if att.separating:
            if att.loops_unattributed:
                return "unknown", "unattributed_crossings"
            return "infeasible", None
        if att.odd:
            self.note(
                "continuous_joint_wrap",
                "a traced component separates the cut box, but it reaches the cut faces of a "
                "continuous joint or is crossed an odd number of times by a loop round one: a "
                "path may go round the other way, so this cannot be certified",
            )
            return "unknown", "continuous_joint_wrap"
        return "not_separated", None

    def finish(self, verdict, t_seed, t_seed_end, incomplete=None) -> Certificate:
        """The witness rest (after ``infeasible``), then the certificate."""
        cfg, p = self.config, self.prob
        traced = verdict
        t_trace_end = time.perf_counter()
        if verdict == "infeasible":
            self.witness.run(cfg.witness_time - self.witness.used)
        if self.witness.found:
            if traced == "infeasible":
                self.note(
                    "separated_but_path_exists",
                    f"separated at resolution {self.resolution:g}, but a path exists: a "
                    "passage is narrower than the resolution",
                )
            verdict = "feasible"
        trace = getattr(self, "trace_result", None)
        att = getattr(self, "att", None)
        culprits: list[str] = []
        if verdict == "infeasible" and att is not None:
            culprits = sorted(att.culprit_weight, key=lambda k: (-att.culprit_weight[k], k))
        seg = getattr(self, "seg", None)
        walks = getattr(self, "walks", None)
        return Certificate(
            verdict=verdict,
            culprits=culprits,
            components=[] if att is None else att.components,
            timings={
                "seed": t_seed_end - t_seed,
                "trace": (t_trace_end - t_seed_end) if trace is not None else 0.0,
                "witness": self.witness.seconds,
                "total": time.perf_counter() - self.t0,
            },
            resolution=self.resolution,
            circumradius=self.lattice.circumradius,
            lambda_max=p.lambda_max,
            edges=0 if trace is None else int(trace.edges),
            fn_evals=self.fn_evals,
            incomplete=incomplete,
            seed=self.seed,
            segment_crossings=0 if seg is None else len(seg.t),
            parity_crossings=0 if walks is None else walks.n_segment,
            parity=cfg.parity,
            rays=self.rays,
            seeds=getattr(self, "n_seeds", 0),
            notes=self.notes,
            dim=p.dim,
            start=p.start.tolist(),
            goal=p.goal.tolist(),
            trace=trace,
            lattice=self.lattice,
            path=self.witness.result.path if verdict == "feasible" else None,
            witness=self.witness.summary(),
            traced_verdict=None if trace is None and traced == "feasible" else traced,
            continuous=np.flatnonzero(p.periodic).tolist(),
        )


def _memory_kw(max_memory_bytes) -> dict:
    """The memory budget for TraceConfig (None keeps the tracer's default)."""
    return {} if max_memory_bytes is None else {"max_memory_bytes": int(max_memory_bytes)}


def _separating_set(vectors: list[int], wraps: list[bool]) -> list[int]:
    """Components whose sum separates start from goal, or [] (GF(2) linear algebra).

    ``vectors[c]`` has bit 0 = segment parity of component c and bit j = parity of loop j;
    components that ``wraps`` are not eligible. The target is bit 0 alone. Components that hit
    the target on their own are returned all together (without continuous joints: every odd
    component); otherwise one combination found by Gaussian elimination, if any.
    """
    eligible = [c for c, w in enumerate(wraps) if not w]
    alone = [c for c in eligible if vectors[c] == 1]
    if alone:
        return alone
    # Gaussian elimination over GF(2): pivot rows (value, combination as a set of components).
    basis: dict[int, tuple[int, frozenset[int]]] = {}
    for c in eligible:
        v, combo = vectors[c], frozenset([c])
        while v:
            top = v.bit_length() - 1
            if top not in basis:
                basis[top] = (v, combo)
                break
            bv, bc = basis[top]
            v ^= bv
            combo = combo ^ bc
    v, combo = 1, frozenset()
    while v:
        top = v.bit_length() - 1
        if top not in basis:
            return []
        bv, bc = basis[top]
        v ^= bv
        combo = combo ^ bc
    return sorted(combo)


class _Witness:
    """Witness-path search in time slices (OMPL via :mod:`nopath.evidence.witness`), if available."""

    def __init__(self, prob: _Problem, config: CertifyConfig, seed: int, notes: list[Note]):
        self.prob = prob
        self.config = config
        self.seed = seed
        self.used = 0.0
        self.seconds = 0.0
        self.result = None
        self.evaluations = 0
        self.disabled = None
        if config.witness_time <= 0:
            self.disabled = "disabled (witness_time = 0)"
        elif prob.lipschitz is None:
            self.disabled = "not run: fn has no Lipschitz bound for the dense re-check"
        elif importlib.util.find_spec("ompl") is None:
            self.disabled = "not run: OMPL is not installed (pip install 'nopath[plan]')"
            notes.append(
                Note(
                    "witness_unavailable",
                    "no witness search ran: OMPL is not installed (pip install 'nopath[plan]')",
                )
            )

    @property
    def found(self) -> bool:
        return self.result is not None and bool(self.result.found)

    def run(self, seconds: float) -> None:
        if self.disabled or seconds <= 1e-3 or self.found:
            return
        from nopath.evidence.witness import plan_function

        p = self.prob
        t0 = time.perf_counter()
        res = plan_function(
            p.clearance if p.clearance is not None else p.fn,
            p.lower,
            p.upper,
            p.start,
            p.goal,
            float(p.lipschitz),
            planner=self.config.witness_planner,
            time=float(seconds),
            seed=self.seed,
            periodic=p.periodic,
        )
        self.used += float(seconds)
        self.seconds += time.perf_counter() - t0
        self.evaluations += int(res.evaluations)
        self.result = res

    def summary(self) -> dict | None:
        if self.disabled:
            return {"ran": False, "reason": self.disabled}
        if self.result is None:
            return {"ran": False, "reason": "not needed"}
        r = self.result
        return {
            "ran": True,
            "planner": r.planner,
            "found": bool(r.found),
            "budget": float(self.used),
            "min_clearance": None if r.min_clearance is None else float(r.min_clearance),
            "waypoints": None if r.path is None else len(r.path),
            "checked": int(r.checked),
            "reason": r.reason,
        }


def _free_anchor(fn, lattice: Lattice, q: np.ndarray, prob: _Problem, lower, upper):
    """A free vertex of the simplex containing ``q`` joined to ``q`` by a free segment.

    With a Lipschitz bound the segment is certified by the dense check of
    :func:`nopath.evidence.witness.check_path` (on the clearance function); without it,
    ``FREE_ANCHOR_SAMPLES`` samples along the segment must all be free (a heuristic: such an
    anchor is reported as sampled and never decides a verdict). Returns (vertex or None,
    evaluations, verified).
    """
    base, order = lattice.locate(q[None, :])
    verts = lattice.to_cartesian(lattice.simplex_vertices(base, order)[0])
    vals, _ = evaluate(fn, verts)
    evals = len(verts)
    in_box = np.all((verts >= lower) & (verts <= upper), axis=1)
    check_fn = prob.clearance if prob.clearance is not None else prob.fn
    for j in np.argsort(-vals):
        if vals[j] <= 0:
            break
        if not in_box[j]:
            continue
        # The vertex may lie in the grown margin: the traced function clamps it into the box.
        target = np.clip(verts[j], prob.lower, prob.upper)
        seg = np.stack([q, target])
        if prob.lipschitz is not None:
            from nopath.evidence.witness import check_path

            chk = check_path(check_fn, seg, float(prob.lipschitz))
            evals += int(chk.checked)
            if chk.valid:
                return verts[j], evals, True
        else:
            t = np.linspace(0.0, 1.0, FREE_ANCHOR_SAMPLES)[:, None]
            v, _ = evaluate(fn, q[None, :] + t * (verts[j] - q)[None, :])
            evals += len(t)
            if bool(np.all(v > 0)):
                return verts[j], evals, False
    return None, evals, False


def _clamped(fn, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray):
    """``fn`` at the nearest point of the box (bounded coordinates) with the periodic
    coordinates taken into [lower, upper) (same Lipschitz bound)."""
    per = np.asarray(periodic, dtype=bool)
    period = upper - lower

    def fn_clamped(Q):
        X = np.clip(Q, lower, upper)
        if per.any():
            X[:, per] = lower[per] + np.mod(Q[:, per] - lower[per], period[per])
        return fn(X)

    return fn_clamped
