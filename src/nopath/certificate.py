"""The certificate: seeds, tracing, crossing parity, culprits and the verdict (DESIGN §4-§5).

``certify_function`` is the whole pipeline for any ``fn(Q) -> values | (values, ids)`` on a box;
``nopath.certify`` (in :mod:`nopath.scenario`) wraps it for robot scenarios.

Verdicts:

* ``"infeasible"`` — some traced boundary component is crossed an odd number of times by the
  start→goal segment (paper Lemma 1): start and goal lie on different sides of it, so no
  collision-free path exists *at this resolution*. ``culprits`` names the obstacles recorded on the
  separating component(s).
* ``"not_separated"`` — tracing finished and every component has even parity: at this resolution
  the traced boundary does not separate start from goal. This is not a proof that a path exists.
* ``"unknown"`` — a budget ran out (``incomplete`` says which) or the query is unreliable at this
  resolution (e.g. the start lies within one lattice cell of an obstacle).
* ``"feasible"`` — a witness planner (OMPL, the ``plan`` extra) found a path that passed a dense
  re-check with ``fn`` itself (step bounded by clearance / sigma_max): a proof that a path exists.
  It wins over a resolution-dependent separation; the notes then say the separation was an
  artefact of the resolution (a passage narrower than the lattice).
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
from nopath.lattice import Lattice
from nopath.seeds import (
    evaluate,
    inside_midpoints,
    pl_segment_walk,
    ray_seeds,
    segment_crossings,
)
from nopath.trace import TraceConfig, TraceProgress, TraceResult, trace_components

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
    segment (robust: every change is attributed to exactly one traced component); ``"sampled"``
    counts the regula-falsi crossings of the sampled segment (the paper's query)."""
    max_edges: int = 50_000_000
    """Tracing budget in crossing edges; when exceeded the verdict is ``"unknown"``."""
    max_seconds: float = math.inf
    """Tracing budget in seconds; when exceeded the verdict is ``"unknown"``."""
    refine: bool = False
    """Refine traced crossing points by regula falsi on ``fn`` (costs evaluations)."""
    stream: bool = False
    """Keep every traced crossing edge and point in ``Certificate.trace`` (for plots/export)."""
    progress: Callable[[TraceProgress], None] | None = None
    """Called once per traced layer with the edges so far and the frontier size."""
    early_stop: bool = True
    """Stop tracing as soon as every component the segment crosses has even parity: components
    only merge as tracing goes on, and a union of even components is even, so the answer
    (``not_separated``) cannot change. The components are then reported partially traced."""
    witness_time: float = 3.0
    """Seconds of witness-path search (OMPL); 0 disables it. A short slice (``witness_first``)
    runs before tracing (feasible problems are often solved in milliseconds), the rest only after
    an ``infeasible`` trace. Needs ``sigma_max`` (given by ``nopath.certify``) and OMPL."""
    witness_planner: str = "rrtconnect"
    """Planner of the witness search (see ``nopath.plan.PLANNERS``)."""
    witness_first: float = 0.5
    """Seconds of the witness slice run before tracing (capped at a fifth of witness_time);
    0 traces first and searches only after an ``infeasible`` trace."""
    domain_margin: bool = True
    """Trace in the joint-limit box grown by one simplex diameter, evaluating fn at the nearest
    point of the box: crossings next to a joint limit are then always attributed, and the grown
    box has exactly the free-space connectivity of the joint-limit box. False traces in the box
    itself (crossings in simplices that cross a limit then make the answer ``unknown``)."""

    def __post_init__(self) -> None:
        if int(self.line_samples) < 2:
            raise InputError(f"line_samples must be >= 2, got {self.line_samples}")
        if self.parity not in PARITY_MODES:
            raise InputError(f"parity must be one of {PARITY_MODES}, got {self.parity!r}")
        if int(self.max_edges) < 1:
            raise InputError(f"max_edges must be >= 1, got {self.max_edges}")
        if not self.max_seconds > 0:
            raise InputError(f"max_seconds must be > 0, got {self.max_seconds}")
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
    """True iff ``crossings`` is odd: start and goal lie on different sides."""
    obstacles: list[str]
    """Names of the obstacles recorded at its crossing points, most frequent first."""
    edges: int
    """Crossing edges traced on this component."""
    reaches_boundary: bool = False
    """True if the component was cut by the (margin-grown) joint-limit box."""

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "crossings": self.crossings,
            "separating": self.separating,
            "obstacles": list(self.obstacles),
            "edges": self.edges,
            "reaches_boundary": self.reaches_boundary,
        }


@dataclass(frozen=True)
class Certificate:
    """The answer of :func:`certify_function` / :func:`nopath.certify`."""

    verdict: str
    """``"infeasible"``, ``"feasible"``, ``"not_separated"`` or ``"unknown"`` (module docstring)."""
    culprits: list[str]
    """Obstacle names on the separating component(s); empty unless infeasible."""
    components: list[Component]
    """Every traced component, in a deterministic order."""
    timings: dict[str, float]
    """Wall seconds: ``seed`` (segment, parity walk, rays), ``trace`` and ``total``."""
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
    """Crossings used by the parity query (equal to the above in ``"sampled"`` mode)."""
    parity: str
    """Parity mode used (``"pl"`` or ``"sampled"``)."""
    rays: int
    """Rays cast per inside midpoint."""
    seeds: int
    """Seed points given to the tracer (parity seeds plus ray seeds)."""
    notes: list[str] = field(default_factory=list)
    """Human-readable remarks on the answer (resolution warnings, unattributed crossings...)."""
    dim: int = 0
    """Dimension of the configuration space."""
    start: list[float] = field(default_factory=list)
    """Start configuration."""
    goal: list[float] = field(default_factory=list)
    """Goal configuration."""
    trace: TraceResult | None = field(default=None, repr=False, compare=False)
    """The raw tracing result (streamed edges when ``CertifyConfig.stream``); not serialised."""
    lattice: Lattice | None = field(default=None, repr=False, compare=False)
    """The lattice used (offset included); not serialised."""
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    """(K, d) witness path when the verdict is ``"feasible"``, else None."""
    witness: dict | None = None
    """The witness search: planner, found, time, min clearance, ... (None if none ran)."""
    traced_verdict: str | None = None
    """What the trace alone said (differs from ``verdict`` when a witness path overrides it)."""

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
            "notes": list(self.notes),
            "dim": int(self.dim),
            "start": [float(x) for x in self.start],
            "goal": [float(x) for x in self.goal],
            "path": None if self.path is None else np.asarray(self.path).tolist(),
            "witness": None if self.witness is None else dict(self.witness),
            "traced_verdict": self.traced_verdict,
        }


def _name_of(obstacle_names: Sequence[str] | None, oid: int) -> str:
    if oid < 0:
        return "unknown obstacle"
    if obstacle_names is not None and oid < len(obstacle_names):
        return str(obstacle_names[oid])
    return f"obstacle {oid}"


def _validate(fn, lower, upper, start, goal, resolution, rays, seed):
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
    start = as_vector("start", start, d)
    goal = as_vector("goal", goal, d)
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
    return lower, upper, start, goal, resolution, int(rays), int(seed)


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
    sigma_max: float | None = None,
) -> Certificate:
    """Certify whether ``goal`` is separated from ``start`` by the zero set of ``fn``.

    Args:
        fn: ``fn(Q)`` with ``Q`` a float64 array (N, d) returns values (N,) or ``(values (N,),
            obstacle_ids (N,) int)``. ``fn <= 0`` is the obstacle region (sign rule, DESIGN §2).
        lower, upper: (d,) joint-limit box, 2 <= d <= 6.
        start, goal: (d,) configurations inside the box with ``fn > 0``.
        resolution: lattice resolution λ (> 0).
        rays: rays cast per inside midpoint (Alg. 1); 0 disables ray seeds.
        seed: random seed of the lattice offset and the ray directions.
        obstacle_names: name per obstacle id; default ``"obstacle <id>"``.
        config: further options (:class:`CertifyConfig`).
        lambda_max: heuristic largest safe resolution, reported (and warned about) when given.
        sigma_max: Lipschitz bound of ``fn`` (robots: max speed of any point per unit joint
            motion); enables the witness-path search, whose dense re-check it makes rigorous.

    Returns:
        A :class:`Certificate`. Raises :class:`nopath.InputError` for invalid input, including a
        start or goal in collision.
    """
    t_total = time.perf_counter()
    config = config or CertifyConfig()
    lower, upper, start, goal, resolution, rays, seed = _validate(
        fn, lower, upper, start, goal, resolution, rays, seed
    )
    d = lower.shape[0]
    if not isinstance(fn(np.stack([start, goal])), tuple):
        # A plain function describes one obstacle region: call it obstacle 0.
        plain = fn

        def fn(Q):
            v = np.asarray(plain(Q), dtype=np.float64).reshape(-1)
            return v, np.zeros(v.shape, dtype=np.int64)

    ends_f, ends_id = evaluate(fn, np.stack([start, goal]))
    for name, fval, oid in (("start", ends_f[0], ends_id[0]), ("goal", ends_f[1], ends_id[1])):
        if not np.isfinite(fval):
            raise InputError(f"fn({name}) is not finite ({fval})")
        if fval <= 0:
            raise InputError(
                f"{name} is in collision: fn({name}) = {fval:.6g} <= 0 "
                f"(nearest obstacle: {_name_of(obstacle_names, int(oid))})"
            )

    lattice = Lattice.create(d, resolution, seed=seed)
    notes: list[str] = []
    if lambda_max is not None and resolution > lambda_max:
        notes.append(
            f"resolution {resolution:g} exceeds the heuristic lambda_max {lambda_max:.3g}: "
            "thin obstacles may be missed"
        )
    fn_evals = 2

    witness = _Witness(fn, lower, upper, start, goal, sigma_max, config, seed, notes)
    # A short witness slice first: feasible problems are often solved in milliseconds.
    witness.run(min(config.witness_first, 0.2 * config.witness_time))

    # --- seeds (Alg. 1) ---------------------------------------------------------------
    t_seed = time.perf_counter()
    length = float(np.linalg.norm(goal - start))
    samples = max(int(config.line_samples), math.ceil(2.0 * length / resolution) + 1)
    seg = segment_crossings(fn, start, goal, samples)
    fn_evals += seg.fn_evals

    def _done(verdict, comps, trace, edges, incomplete, parity_crossings, n_seeds, t_seed_end):
        traced = verdict
        t_trace_end = time.perf_counter()
        if verdict == "infeasible":
            witness.run(config.witness_time - witness.used)
        if witness.result is not None and witness.result.found:
            if traced == "infeasible":
                notes.append(
                    f"separated at resolution {resolution:g}, but a path exists: a passage is "
                    "narrower than the resolution"
                )
            verdict = "feasible"
        t_end = time.perf_counter()
        return Certificate(
            verdict=verdict,
            culprits=culprits if verdict == "infeasible" else [],
            components=comps,
            timings={
                "seed": t_seed_end - t_seed,
                "trace": (t_trace_end - t_seed_end) if trace is not None else 0.0,
                "witness": witness.seconds,
                "total": t_end - t_total,
            },
            resolution=resolution,
            circumradius=lattice.circumradius,
            lambda_max=lambda_max,
            edges=edges,
            fn_evals=fn_evals,
            incomplete=incomplete,
            seed=seed,
            segment_crossings=len(seg.t),
            parity_crossings=parity_crossings,
            parity=config.parity,
            rays=rays,
            seeds=n_seeds,
            notes=notes,
            dim=d,
            start=start.tolist(),
            goal=goal.tolist(),
            trace=trace,
            lattice=lattice,
            path=witness.result.path if verdict == "feasible" else None,
            witness=witness.summary(),
            traced_verdict=None if trace is None and traced == "feasible" else traced,
        )

    culprits: list[str] = []
    if witness.result is not None and witness.result.found:
        notes.append("the witness planner found a path before tracing")
        return _done("feasible", [], None, 0, None, 0, 0, time.perf_counter())
    if len(seg.t) == 0:
        notes.append(
            f"the straight segment start→goal has no sign change of fn at {samples} samples: "
            "start and goal are not separated"
        )
        return _done("not_separated", [], None, 0, None, 0, 0, time.perf_counter())

    mids = inside_midpoints(seg, start, goal)
    rng = np.random.default_rng(seed)
    rseeds, n = ray_seeds(fn, mids, rays, lower, upper, 0.5 * resolution, rng)
    fn_evals += n
    t_seed_end = time.perf_counter()

    # --- parity query and tracing (Alg. 2-3) ------------------------------------------------
    if config.domain_margin:
        # Trace in the box grown by one simplex diameter, with fn evaluated at the nearest point
        # of the joint-limit box (fn o clamp). Every simplex meeting the box is then whole, so
        # crossings next to a joint limit are attributed; and clamping maps free paths of the
        # grown box onto free paths of the box (it is 1-Lipschitz and keeps fn), so the grown
        # box has exactly the connectivity of the joint-limit box.
        m = (d + 1) // 2
        margin = resolution * math.sqrt(2.0 * m * (d + 1 - m) / (d + 1)) * 1.0001
        fn_t = _clamped(fn, lower, upper)
        lo_t, hi_t = lower - margin, upper + margin
    else:
        fn_t, lo_t, hi_t = fn, lower, upper
    att = _attempt(fn_t, lattice, lo_t, hi_t, start, goal, seg, rseeds, config, sigma_max)
    fn_evals += att.fn_evals
    notes.extend(att.notes)
    trace = att.trace
    comps, culprit_weight = _components(trace, att.counts, obstacle_names)
    culprits = sorted(culprit_weight, key=lambda k: (-culprit_weight[k], k))
    incomplete = att.incomplete()
    verdict = att.verdict(config)
    return _done(
        verdict, comps, trace, int(trace.edges), incomplete, att.n_parity, att.n_seeds, t_seed_end
    )


class _Attempt:
    """Parity query plus tracing in one domain box (see :func:`_attempt`)."""

    def __init__(self):
        self.notes: list[str] = []
        self.fn_evals = 0
        self.unattributed = 0
        self.endpoint_inside = False
        self.trace: TraceResult | None = None
        self.counts = np.zeros(0, dtype=np.int64)
        self.n_parity = 0
        self.n_seeds = 0

    def incomplete(self) -> str | None:
        if self.trace.incomplete is not None:
            return self.trace.incomplete
        if self.unattributed:
            return "unattributed_crossings"
        if self.endpoint_inside:
            return "endpoint_within_one_cell"
        return None

    def verdict(self, config) -> str:
        if self.incomplete() is not None:
            return "unknown"
        return "infeasible" if np.any(self.counts % 2 == 1) else "not_separated"


def _attempt(fn, lattice, lower, upper, start, goal, seg, rseeds, config, sigma_max) -> _Attempt:
    """Parity crossings, then tracing from them and the ray seeds, in the box [lower, upper]."""
    att = _Attempt()
    if config.parity == "pl":
        walk = pl_segment_walk(fn, lattice, start, goal)
        att.fn_evals += walk.fn_evals
        if walk.start_inside or walk.goal_inside:
            # The interpolated boundary passes on the wrong side of an endpoint (it lies within
            # one cell of C_obs). Walk instead to a free lattice vertex of its simplex that a
            # verified free segment joins to it: same free component, and the interpolant there
            # equals fn > 0.
            ends = [start, goal]
            for i, flag in enumerate((walk.start_inside, walk.goal_inside)):
                if flag:
                    anchor, n = _free_anchor(fn, lattice, ends[i], sigma_max, lower, upper)
                    att.fn_evals += n
                    if anchor is not None:
                        which = ("start", "goal")[i]
                        att.notes.append(
                            f"the {which} lies within one lattice cell of C_obs: parity is taken "
                            f"at the free lattice vertex {np.round(anchor, 4).tolist()}, joined "
                            f"to the {which} by a verified collision-free segment"
                        )
                        ends[i] = anchor
            walk2 = pl_segment_walk(fn, lattice, ends[0], ends[1])
            att.fn_evals += walk2.fn_evals
            if not (walk2.start_inside or walk2.goal_inside):
                walk = walk2
        parity_seeds = walk.seeds
        if walk.start_inside or walk.goal_inside:
            att.endpoint_inside = True
            which = " and ".join(
                n for n, flag in (("start", walk.start_inside), ("goal", walk.goal_inside)) if flag
            )
            att.notes.append(
                f"the {which} lies within one lattice cell of C_obs (the interpolated boundary "
                "passes on the wrong side of it): refine the resolution"
            )
    else:
        parity_seeds = seg.points
    seeds = np.concatenate([parity_seeds, rseeds]) if len(rseeds) else parity_seeds
    n_par = len(parity_seeds)

    def settled(roots: np.ndarray) -> str | None:
        r = roots[:n_par]
        if n_par == 0 or np.any(r < 0) or np.any(np.bincount(r) % 2):
            return None
        return "parity_settled"

    trace = trace_components(
        fn,
        lattice,
        lower,
        upper,
        seeds,
        TraceConfig(
            max_edges=int(config.max_edges),
            max_seconds=float(config.max_seconds),
            refine=bool(config.refine),
            stream=bool(config.stream),
            progress=config.progress,
            stop=settled if config.early_stop else None,
        ),
    )
    att.fn_evals += int(trace.fn_evals)
    if trace.stopped == "parity_settled":
        att.notes.append(
            f"tracing stopped after {trace.layers} layers: every component the segment crosses "
            "already had even parity, and merging components cannot make it odd (components "
            "are reported partially traced)"
        )
    att.trace = trace
    att.n_parity = len(parity_seeds)
    att.n_seeds = len(seeds)
    par_comp = np.asarray(trace.seed_component[: att.n_parity], dtype=np.int64)
    att.counts = np.bincount(par_comp[par_comp >= 0], minlength=len(trace.components))
    att.unattributed = int(np.sum(par_comp < 0))
    if att.unattributed:
        att.notes.append(
            f"{att.unattributed} segment crossing(s) fell in simplices without a traced crossing "
            "edge"
        )
    return att


def _components(trace: TraceResult, counts: np.ndarray, obstacle_names):
    """Certificate components (obstacles most frequent first) and the culprit weights."""
    comps: list[Component] = []
    culprit_weight: dict[str, int] = {}
    for tc in trace.components:
        order = np.lexsort((np.asarray(tc.obstacle_ids), -np.asarray(tc.obstacle_counts)))
        names: list[str] = []
        for j in order:
            nm = _name_of(obstacle_names, int(tc.obstacle_ids[j]))
            if nm not in names:
                names.append(nm)
        crossings = int(counts[tc.id]) if tc.id < len(counts) else 0
        sep = crossings % 2 == 1
        comps.append(
            Component(
                id=int(tc.id),
                crossings=crossings,
                separating=sep,
                obstacles=names,
                edges=int(tc.edges),
                reaches_boundary=bool(tc.reaches_boundary),
            )
        )
        if sep:
            for j in range(len(tc.obstacle_ids)):
                nm = _name_of(obstacle_names, int(tc.obstacle_ids[j]))
                culprit_weight[nm] = culprit_weight.get(nm, 0) + int(tc.obstacle_counts[j])
    return comps, culprit_weight


class _Witness:
    """Witness-path search in time slices (OMPL via :mod:`nopath.plan`), if available."""

    def __init__(self, fn, lower, upper, start, goal, sigma_max, config, seed, notes):
        self.args = (fn, lower, upper, start, goal)
        self.sigma_max = sigma_max
        self.config = config
        self.seed = seed
        self.notes = notes
        self.used = 0.0
        self.seconds = 0.0
        self.result = None
        self.evaluations = 0
        self.disabled = None
        if config.witness_time <= 0:
            self.disabled = "disabled (witness_time = 0)"
        elif sigma_max is None:
            self.disabled = "not run: fn has no sigma_max (Lipschitz bound) for the dense re-check"
        elif importlib.util.find_spec("ompl") is None:
            self.disabled = "not run: OMPL is not installed (pip install 'nopath[plan]')"
            notes.append(
                "no witness search ran: OMPL is not installed (pip install 'nopath[plan]')"
            )

    def run(self, seconds: float) -> None:
        if self.disabled or seconds <= 1e-3 or (self.result is not None and self.result.found):
            return
        from nopath.plan import plan_function

        t0 = time.perf_counter()
        res = plan_function(
            *self.args,
            float(self.sigma_max),
            planner=self.config.witness_planner,
            time=float(seconds),
            seed=self.seed,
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


def _free_anchor(fn, lattice: Lattice, q: np.ndarray, sigma_max: float | None, lower, upper):
    """A free vertex of the simplex containing ``q`` joined to ``q`` by a free segment, or None.

    With ``sigma_max`` (a Lipschitz bound of fn) the segment is certified by the dense check of
    :func:`nopath.plan.check_path`; without it, 256 samples along the segment must all be free
    (a heuristic, said in the notes). Returns (vertex or None, evaluations).
    """
    base, order = lattice.locate(q[None, :])
    verts = lattice.to_cartesian(lattice.simplex_vertices(base, order)[0])
    vals, _ = evaluate(fn, verts)
    evals = len(verts)
    in_box = np.all((verts >= lower) & (verts <= upper), axis=1)
    for j in np.argsort(-vals):
        if vals[j] <= 0:
            break
        if not in_box[j]:
            continue
        seg = np.stack([q, verts[j]])
        if sigma_max is not None:
            from nopath.plan import check_path

            chk = check_path(fn, seg, float(sigma_max))
            evals += int(chk.checked)
            ok = chk.valid
        else:
            t = np.linspace(0.0, 1.0, 256)[:, None]
            v, _ = evaluate(fn, q[None, :] + t * (verts[j] - q)[None, :])
            evals += len(t)
            ok = bool(np.all(v > 0))
        if ok:
            return verts[j], evals
    return None, evals


def _clamped(fn, lower: np.ndarray, upper: np.ndarray):
    """``fn`` composed with the projection onto the box [lower, upper] (same Lipschitz bound)."""

    def fn_clamped(Q):
        return fn(np.clip(Q, lower, upper))

    return fn_clamped
