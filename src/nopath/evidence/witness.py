"""Witness planner: find a collision-free path with OMPL and prove it with our own geometry.

A certificate of infeasibility is resolution-dependent; a path is not. :func:`plan` searches for
one with an OMPL sampling-based planner (Python bindings 2.0.x) and reports it only after the
dense re-check of :mod:`nopath.evidence.paths` (a clearance bound and a Lipschitz bound), which
makes the path a proof of feasibility for the collision model (verdict ``feasible``).

The same walk is OMPL's motion validator, so one Python call checks a whole motion with one
batched call per refinement level; states are checked one per call (OMPL's validity checker
is per state). While planning, the walk accepts an interval shorter than
``PlanConfig.motion_spacing_m / Lipschitz bound`` once both its ends are free (a sampled check,
as OMPL's own), so a motion of length ``l`` costs at most about ``2 l L / spacing``
evaluations however small the clearance, where the certified walk may take up to
``max_checks``. Only the re-check of the final path is the proof. :func:`plan_attempts`
runs the search as restarts with new seeds. Continuous joints are planned in SO(2) and joined
the short way round. Only exact solutions count; approximate ones are failures.

OMPL is an optional dependency (``pip install 'nopath[plan]'``), imported when a plan runs.
"""

from __future__ import annotations

import atexit
import gc
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from nopath._optional import missing_message, require
from nopath._validate import as_points
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.evidence.paths import (
    PathCheck,
    Wrap,
    _check_intervals,
    _Counter,
    check_path,
    motion_walker,
)
from nopath.scenarios import as_problem
from nopath.tolerances import CLEARANCE_ROUNDING_M

#: Message of the InputError raised when OMPL is not installed.
OMPL_MISSING = missing_message("ompl", "plan", "the witness planner")


@dataclass(frozen=True)
class PlannerSpec:
    """One entry of :data:`PLANNERS`."""

    description: str
    """One line for humans (CLI help)."""
    make: Callable[[object, object], object] = field(repr=False)
    """``make(ompl.geometric, space_information) -> planner``."""
    gaussian: bool = False
    """Use the Gaussian valid-state sampler (narrow passages) instead of uniform sampling."""


#: Planner registry: name -> :class:`PlannerSpec`.
PLANNERS: dict[str, PlannerSpec] = {
    "rrtconnect": PlannerSpec(
        "bidirectional RRT (RRT-Connect), fast single-query", lambda og, si: og.RRTConnect(si)
    ),
    "rrt": PlannerSpec("single-tree RRT", lambda og, si: og.RRT(si)),
    "prm": PlannerSpec(
        "probabilistic roadmap with a Gaussian valid-state sampler",
        lambda og, si: og.PRM(si),
        gaussian=True,
    ),
}


def planner_names() -> list[str]:
    """Names accepted by ``plan(planner=...)``."""
    return sorted(PLANNERS)


@dataclass(frozen=True)
class PlanConfig:
    """Options of :func:`plan` / :func:`plan_problem` beyond the main arguments."""

    simplify_rounds: int = 4
    """Rounds of OMPL's vertex reduction and close-vertex collapse on a found path (each a
    fixed number of steps, not a time, so that the same seed gives the same path on a loaded
    machine as on an idle one); 0 disables."""
    step_floor: float = 1e-9
    """An interval shorter than this that still needs splitting fails the dense check."""
    max_checks: int = 2_000_000
    """Most configurations one dense check (one motion, or the final path) may evaluate."""
    compiled_walk: bool = True
    """Check motions and states of a robot model in one compiled call each
    (:class:`~nopath.evidence.paths.MotionWalker`, the same walk and the same answers); False
    keeps the NumPy walk (a baseline). Other functions always take the NumPy walk."""
    motion_spacing_m: float | None = 0.02
    """While planning, a motion is checked at configurations at most this far apart in
    clearance units, metres for robots (``motion_spacing_m / Problem.lipschitz`` in the
    coordinates), and farther apart where the clearance certifies more. This is a sampled
    check, as OMPL's own, so narrow passages cost little. None certifies every motion, which
    is slow where the clearance is small. Either way a path counts only after the full
    certified re-check."""
    gaussian_sigma: float | None = None
    """Standard deviation of the Gaussian sampler's offset; ``None``: 2 % of the box diagonal."""
    sampler_batch: int = 512
    """Candidate pairs the Gaussian sampler evaluates per batched ``sdf`` call."""
    hints: np.ndarray | None = None
    """(K, d) points near the obstacle boundary (a certificate's crossing points and ray seeds):
    with them the sampler also draws Gaussian and bridge-test samples around the hints, where
    narrow passages are (PRM). None: uniform Gaussian sampling only."""
    hint_sigma: float | None = None
    """Spread of the samples around a hint; ``None``: 1 % of the box diagonal."""

    def __post_init__(self) -> None:
        if self.hints is not None:
            object.__setattr__(self, "hints", as_points("hints", self.hints))
        if self.hint_sigma is not None and not (
            math.isfinite(self.hint_sigma) and self.hint_sigma > 0
        ):
            raise InputError(f"hint_sigma must be a number > 0, got {self.hint_sigma!r}")
        if not (isinstance(self.simplify_rounds, int) and self.simplify_rounds >= 0):
            raise InputError(f"simplify_rounds must be an int >= 0, got {self.simplify_rounds!r}")
        if not (self.step_floor > 0 and math.isfinite(self.step_floor)):
            raise InputError(f"step_floor must be a finite number > 0, got {self.step_floor!r}")
        if int(self.max_checks) < 2:
            raise InputError(f"max_checks must be >= 2, got {self.max_checks!r}")
        if not isinstance(self.compiled_walk, bool):
            raise InputError(f"compiled_walk must be True or False, got {self.compiled_walk!r}")
        if self.motion_spacing_m is not None and not (
            isinstance(self.motion_spacing_m, int | float)
            and math.isfinite(self.motion_spacing_m)
            and self.motion_spacing_m > 0
        ):
            raise InputError(
                f"motion_spacing_m must be a number > 0 or None, got {self.motion_spacing_m!r}"
            )
        if self.gaussian_sigma is not None and not self.gaussian_sigma > 0:
            raise InputError(f"gaussian_sigma must be > 0, got {self.gaussian_sigma!r}")
        if int(self.sampler_batch) < 1:
            raise InputError(f"sampler_batch must be >= 1, got {self.sampler_batch!r}")


@dataclass(frozen=True)
class PlanResult:
    """The answer of :func:`plan` / :func:`plan_problem`."""

    found: bool
    """True iff a path was found *and* passed the dense re-check (it is then a proof)."""
    path: np.ndarray | None
    """(K, dof) float64 waypoints from start to goal, joined by straight segments; None
    unless ``found``."""
    time: float
    """Wall seconds in total (planning, simplification, re-check)."""
    planner: str
    """Planner name (a key of :data:`PLANNERS`)."""
    min_clearance_bound: float | None
    """Smallest clearance bound among the configurations of the dense re-check (the path keeps
    at least this clearance, up to the check's rounding allowance); None unless ``found``."""
    checked: int
    """Configurations evaluated by the dense re-check(s) of the reported (or rejected) path."""
    reason: str | None = None
    """None when found; otherwise why not (timeout, approximate solution, re-check failure)."""
    seed: int = 0
    """Seed of OMPL's RNG and of the Gaussian sampler."""
    evaluations: int = 0
    """``sdf`` configurations evaluated in total, planning included."""
    plan_time: float = 0.0
    """Wall seconds spent in OMPL's ``solve``."""

    def to_dict(self) -> dict:
        """JSON-serialisable form."""
        return {
            "found": bool(self.found),
            "path": None if self.path is None else self.path.tolist(),
            "time": float(self.time),
            "planner": self.planner,
            "min_clearance_bound": None
            if self.min_clearance_bound is None
            else float(self.min_clearance_bound),
            "checked": int(self.checked),
            "reason": self.reason,
            "seed": int(self.seed),
            "evaluations": int(self.evaluations),
            "plan_time": float(self.plan_time),
        }


def _import_ompl():
    what = "the witness planner"
    return tuple(require(f"ompl.{sub}", "plan", what) for sub in ("base", "geometric", "util"))


class _Space:
    """OMPL state space of a box: RealVector for bounded coordinates, SO(2) for periodic ones."""

    def __init__(self, ob, lower: np.ndarray, upper: np.ndarray, wrap: Wrap) -> None:
        self.lower, self.upper, self.wrap = lower, upper, wrap
        d = lower.shape[0]
        self.d = d
        self.bounded = np.flatnonzero(~wrap.mask)
        self.per = np.flatnonzero(wrap.mask)
        if not wrap.any:
            space = ob.RealVectorStateSpace(d)
            space.setBounds(self._bounds(ob, np.arange(d)))
            self.space = space
            self.parts = []
            return
        space = ob.CompoundStateSpace()
        self.parts = []
        if self.bounded.size:
            rv = ob.RealVectorStateSpace(int(self.bounded.size))
            rv.setBounds(self._bounds(ob, self.bounded))
            space.addSubspace(rv, 1.0)
            self.parts.append(rv)
        for _ in self.per:
            so2 = ob.SO2StateSpace()
            space.addSubspace(so2, 1.0)
            self.parts.append(so2)
        self.space = space

    def _bounds(self, ob, idx):
        b = ob.RealVectorBounds(len(idx))
        for k, i in enumerate(idx):
            b.setLow(k, float(self.lower[i]))
            b.setHigh(k, float(self.upper[i]))
        return b

    def get(self, state) -> np.ndarray:
        if not self.wrap.any:
            return np.array(state[0 : self.d], dtype=np.float64)
        q = np.empty(self.d)
        k = 0
        if self.bounded.size:
            sub = state[0]
            q[self.bounded] = [sub[j] for j in range(self.bounded.size)]
            k = 1
        for j, i in enumerate(self.per):
            theta = state[k + j].value  # [-pi, pi)
            q[i] = self.lower[i] + (theta + math.pi) / (2.0 * math.pi) * self.wrap.period[i]
        return self.wrap.into_box(q)

    def set(self, state, q: np.ndarray) -> None:
        if not self.wrap.any:
            for i in range(self.d):
                state[i] = float(q[i])
            return
        k = 0
        if self.bounded.size:
            sub = state[0]
            for j, i in enumerate(self.bounded):
                sub[j] = float(q[i])
            k = 1
        for j, i in enumerate(self.per):
            u = (q[i] - self.lower[i]) / self.wrap.period[i]
            state[k + j].value = float(2.0 * math.pi * (u - math.floor(u)) - math.pi)


def _make_motion_validator(
    ob, si, counter: _Counter, space: _Space, sigma: float, cfg: PlanConfig, clock: list, walker
):
    wrap = space.wrap
    accept = 0.0
    if cfg.motion_spacing_m is not None and sigma > 0:  # sigma 0: every end certifies all
        accept = float(cfg.motion_spacing_m) / sigma

    class _CertifiedMotionValidator(ob.MotionValidator):
        """OMPL motion validator running the walk on one motion (short way round): certified,
        or sampled at ``PlanConfig.motion_spacing_m`` where the clearance certifies less."""

        def __init__(self, si_) -> None:
            super().__init__(si_)

        def checkMotion(self, s1, s2) -> bool:
            a = space.get(s1)
            b = a + wrap.short_way(space.get(s2) - a)
            if walker is not None:  # the same walk, compiled
                if _time.perf_counter() > clock[0]:
                    return False
                valid, _, count = walker(a, b, sigma, cfg.step_floor, int(cfg.max_checks), accept)
                counter.count += count
                return valid
            ends = counter(np.stack([a, b]))
            res = _check_intervals(
                counter,
                a[None, :],
                b[None, :],
                ends[:1],
                ends[1:],
                sigma,
                cfg.step_floor,
                int(cfg.max_checks),
                accept,
                clock[0],
            )
            return bool(res.valid)

    return _CertifiedMotionValidator(si)


#: Gradient steps of the medial-axis push of hint samples.
_ASCENT_STEPS = 8


def _make_gaussian_sampler(ob, si, counter, space: _Space, sigma, batch, rng, hints=None):
    lower, upper = space.lower, space.upper
    d = lower.shape[0]

    def guided() -> np.ndarray:
        """Free samples around the hints, pushed up the clearance: a few normalised gradient
        steps (central differences) carry a sample in a narrow passage to its middle, where
        the path must run (medial-axis sampling); the free end points are kept."""
        pts, hs = hints
        n = max(batch // 8, 8)
        c = pts[rng.integers(len(pts), size=n)] + rng.normal(0.0, hs, size=(n, d))
        c = np.clip(c, lower, upper)
        h = 1e-4 * float(np.max(upper - lower))
        step = hs
        out = []
        for _ in range(_ASCENT_STEPS):
            probe = np.concatenate(
                [c] + [c + h * e for e in np.eye(d)] + [c - h * e for e in np.eye(d)]
            )
            v = counter(np.clip(probe, lower, upper))
            v0 = v[:n]
            g = (v[n : n * (d + 1)].reshape(d, n) - v[n * (d + 1) :].reshape(d, n)).T / (2 * h)
            norm = np.linalg.norm(g, axis=1, keepdims=True)
            c = np.clip(c + step * g / np.maximum(norm, 1e-12), lower, upper)
            out.append(c[v0 > 0] if False else c[:0])
            step *= 0.6
        v = counter(c)
        return c[v > 0]

    class _GaussianValidStateSampler(ob.ValidStateSampler):
        """Gaussian sampling (Boor et al.): of a uniform q1 and q2 = q1 + N(0, σ²), keep the free
        one when exactly one is free. Candidates are made and evaluated in batches; when a
        batch yields none, free uniform samples are used instead (open space)."""

        def __init__(self, si_) -> None:
            super().__init__(si_)
            self.queue: list[np.ndarray] = []

        def _refill(self) -> None:
            q1 = rng.uniform(lower, upper, size=(batch, d))
            q2 = np.clip(q1 + rng.normal(0.0, sigma, size=(batch, d)), lower, upper)
            v = counter(np.concatenate([q1, q2])) > 0
            v1, v2 = v[:batch], v[batch:]
            pick = np.where(v1[:, None], q1, q2)[v1 != v2]
            if hints is not None:
                pick = np.concatenate([pick, guided()])
            if pick.shape[0] == 0:
                pick = q1[v1]
            self.queue.extend(pick[rng.permutation(len(pick))])

        def sample(self, state) -> bool:
            for _ in range(8):
                if self.queue:
                    space.set(state, self.queue.pop())
                    return True
                self._refill()
            return False

        def sampleNear(self, state, near, distance) -> bool:
            c = space.get(near)
            for _ in range(8):
                cand = c + rng.uniform(-distance, distance, size=(batch, d))
                cand = space.wrap.into_box(np.clip(cand, lower, upper))
                ok = np.flatnonzero(counter(cand) > 0)
                if ok.size:
                    space.set(state, cand[ok[0]])
                    return True
            return False

    return _GaussianValidStateSampler(si)


def _states_to_array(path, space: _Space) -> np.ndarray:
    return np.array([space.get(s) for s in path.getStates()], dtype=np.float64).reshape(-1, space.d)


def plan_problem(
    problem: Problem,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    config: PlanConfig | None = None,
) -> PlanResult:
    """Search for a collision-free path of a :class:`~nopath.cspace.Problem`.

    The planner works in the box (SO(2) for periodic coordinates) with the problem's clearance
    bound (``Problem.check_fn``) as validity checker, and every reported path passed the dense
    re-check with ``Problem.lipschitz``. ``seed`` seeds OMPL's RNG (``setSeed(seed + 1)``: OMPL
    seeds must be positive) and the Gaussian sampler: single-threaded planners are then
    reproducible; OMPL's PRM grows its roadmap in a second thread and is not.

    Returns a :class:`PlanResult`; ``found`` only for an exact solution that passed the dense
    re-check. Raises :class:`InputError` for invalid options, a problem without a Lipschitz bound
    and when OMPL is missing.
    """
    t0 = _time.perf_counter()
    cfg = config or PlanConfig()
    _check_options(planner, time, seed)
    if problem.lipschitz is None:
        raise InputError(f"{problem.name}: a witness path needs a Lipschitz bound of fn")
    if cfg.hints is not None and cfg.hints.shape[1] != problem.dim:
        raise InputError(
            f"hints have {cfg.hints.shape[1]} coordinates, the problem has {problem.dim}"
        )
    ob, og, ou = _import_ompl()
    wrap = Wrap(problem.lower, problem.upper, problem.periodic)
    counter = _Counter(wrap.fn(problem.check_fn))
    ends = counter(np.stack([problem.start, problem.goal]))
    for name, v in (("start", ends[0]), ("goal", ends[1])):
        if not v > CLEARANCE_ROUNDING_M:
            raise InputError(f"{name} has no proven clearance: {v:.6g}")
    ou.setLogLevel(ou.LOG_NONE)
    # OMPL 2.0.1 re-seeds its seed generator on every call (it logs a warning after the first,
    # silenced above), so each run with the same seed replays the same samples.
    ou.RNG.setSeed(int(seed) % (2**31 - 2) + 1)
    setup = _Setup(ob, og, problem, wrap, counter, PLANNERS[planner], cfg, seed)
    try:
        t_plan = _time.perf_counter()
        # Past its budget (and a second), a motion check fails closed and OMPL stops; the
        # re-check of the path found may take as long again (``_checked_solution``).
        setup.clock[0] = t_plan + float(time) + 1.0
        status = setup.ss.solve(float(time))
        plan_time = _time.perf_counter() - t_plan
        path, check, reason = _checked_solution(setup, status, time, cfg)
    finally:
        setup.close()
    found = path is not None
    return PlanResult(
        found=found,
        path=path,
        time=_time.perf_counter() - t0,
        planner=planner,
        min_clearance_bound=check.min_value if found else None,
        checked=0 if check is None else check.checked,
        reason=reason,
        seed=int(seed),
        evaluations=counter.count,
        plan_time=plan_time,
    )


#: Seconds of the first attempt of :func:`plan_attempts`; each next one doubles.
FIRST_ATTEMPT = 1.0

#: Seed offset between consecutive attempts of :func:`plan_attempts`.
SEED_STRIDE = 7919


def plan_attempts(
    problem: Problem,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    attempt: int = 0,
    config: PlanConfig | None = None,
) -> tuple[PlanResult, int]:
    """:func:`plan_problem` as restarts within ``time`` seconds: attempts of
    :data:`FIRST_ATTEMPT` seconds, doubling, attempt ``k`` with seed ``seed + SEED_STRIDE * k``.

    RRT-Connect's time to a path varies widely between seeds (a MotionBenchMaker UR5 box
    problem: 0.7 s to over 10 s for seeds 0-4), and restarts cut an unlucky run short.
    ``attempt`` numbers the first attempt, so that a search continued later goes on with new
    seeds instead of replaying old ones. A remainder shorter than half the next attempt joins
    the one before it. Returns the last attempt's result and the next attempt's number; the
    same arguments give the same attempts. After an attempt whose path the certified re-check
    found in collision, the next ones certify every motion (``PlanConfig.motion_spacing_m =
    None``)."""
    _check_options(planner, time, seed)
    if isinstance(attempt, bool) or not isinstance(attempt, int) or attempt < 0:
        raise InputError(f"attempt must be an integer >= 0, got {attempt!r}")
    left = float(time)
    res = None
    evaluations = 0
    t0 = _time.perf_counter()
    while res is None or (left > 1e-3 and not res.found):
        span = FIRST_ATTEMPT * 2.0 ** min(attempt, 30)
        span = left if left < 1.5 * span else span
        res = plan_problem(problem, planner, span, int(seed) + SEED_STRIDE * attempt, config=config)
        evaluations += res.evaluations
        attempt += 1
        left -= span
        if res.reason is not None and res.reason.startswith(f"{_REJECTED}: configuration in"):
            # The sampled motion check let a motion through that the proof refused: the
            # passage is narrower than its spacing, so go on with certified motions.
            config = replace(config or PlanConfig(), motion_spacing_m=None)
    total = _time.perf_counter() - t0
    return replace(res, time=total, evaluations=evaluations), attempt


def _check_options(planner, time, seed) -> None:
    if not isinstance(planner, str) or planner not in PLANNERS:
        raise InputError(
            f"unknown planner {planner!r}; valid planners: {', '.join(planner_names())}"
        )
    if not (isinstance(time, int | float) and not isinstance(time, bool)) or not (
        math.isfinite(time) and time > 0
    ):
        raise InputError(f"time must be a finite number of seconds > 0, got {time!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")


class _Setup:
    """OMPL's SimpleSetup for a problem: space, validity checker, motion validator, sampler."""

    def __init__(self, ob, og, problem: Problem, wrap: Wrap, counter, spec, cfg, seed):
        self.problem, self.wrap, self.counter = problem, wrap, counter
        lower, upper = problem.lower, problem.upper
        sp = _Space(ob, lower, upper, wrap)
        self.sp = sp
        self.ss = og.SimpleSetup(sp.space)
        si = self.ss.getSpaceInformation()

        walker = motion_walker(problem.check_fn, wrap) if cfg.compiled_walk else None

        def is_valid(state) -> bool:
            if walker is not None:
                counter.count += 1
                return walker.free(sp.get(state))
            return bool(counter(sp.get(state)[None, :])[0] > CLEARANCE_ROUNDING_M)

        self.ss.setStateValidityChecker(is_valid)
        #: [deadline of a motion check]: set when planning starts (``plan_problem``).
        self.clock: list = [None]
        self.keep = [
            _make_motion_validator(ob, si, counter, sp, problem.lipschitz, cfg, self.clock, walker)
        ]
        si.setMotionValidator(self.keep[0])
        if spec.gaussian:
            diag = float(np.linalg.norm(upper - lower))
            gsig = cfg.gaussian_sigma or 0.02 * diag
            rng = np.random.default_rng(seed)
            hints = None
            if cfg.hints is not None and len(cfg.hints):
                hints = (np.asarray(cfg.hints, dtype=np.float64), cfg.hint_sigma or 0.01 * diag)

            def alloc(si_):
                s = _make_gaussian_sampler(
                    ob, si_, counter, sp, gsig, int(cfg.sampler_batch), rng, hints
                )
                self.keep.append(s)
                return s

            si.setValidStateSamplerAllocator(alloc)
        s_state = sp.space.allocState()
        g_state = sp.space.allocState()
        sp.set(s_state, problem.start)
        sp.set(g_state, problem.goal)
        self.ss.setStartAndGoalStates(s_state, g_state)
        self.ss.setPlanner(spec.make(og, si))

    def close(self) -> None:
        """Drop our references. The Python <-> C++ reference cycles (our validator and sampler
        subclasses, with the planner's tree) are broken by a full collection at most every
        :data:`_COLLECT_EVERY_S` seconds and once at exit, so nanobind reports no leaks. A full
        collection takes about 0.1 s with nopath's kernels loaded: one per plan was 13 % of
        ``adjust``'s time on 4dof-link2 (28 plans in 20 s)."""
        self.keep.clear()
        self.ss = None
        self.sp = None
        _collect_cycles()


#: Seconds between the full collections of :func:`_collect_cycles`.
_COLLECT_EVERY_S = 5.0

_last_collect = [-math.inf]


def _collect_cycles() -> None:
    now = _time.perf_counter()
    if now - _last_collect[0] < _COLLECT_EVERY_S:
        return
    if _last_collect[0] == -math.inf:
        atexit.register(gc.collect)  # runs before nanobind's leak check at finalisation
    gc.collect()
    _last_collect[0] = _time.perf_counter()


def _checked_solution(setup: _Setup, status, time: float, cfg: PlanConfig):
    """(path or None, the last PathCheck or None, reason) of OMPL's answer after the re-check."""
    ss, sp, prob = setup.ss, setup.sp, setup.problem
    if not ss.haveExactSolutionPath():
        reason = (
            f"only an approximate solution within {time:g} s"
            if ss.haveSolutionPath()
            else f"no solution within {time:g} s ({status.asString()})"
        )
        return None, None, reason
    raw = _states_to_array(ss.getSolutionPath(), sp)
    candidates = []
    rounds = int(cfg.simplify_rounds)
    if rounds > 0 and raw.shape[0] > 2:
        # Step-bounded, not time-bounded: OMPL's simplifySolution(seconds) stops wherever the
        # clock says, so the same seed gave different paths under load.
        path = ss.getSolutionPath()
        simplifier = ss.getPathSimplifier()
        for _ in range(rounds):
            n = path.getStateCount()
            simplifier.reduceVertices(path)
            simplifier.collapseCloseVertices(path)
            if path.getStateCount() >= n:
                break
        candidates.append(_states_to_array(path, sp))
    candidates.append(raw)
    check: PathCheck | None = None
    for cand in candidates:
        cand = _pin_ends(cand, prob.start, prob.goal)
        check = check_path(
            prob.check_fn,
            cand,
            float(prob.lipschitz),
            cfg.step_floor,
            int(cfg.max_checks),
            periodic=prob.periodic,
            lower=prob.lower,
            upper=prob.upper,
            deadline=setup.clock[0] + float(time),
        )
        setup.counter.count += check.checked
        if check.valid:
            return cand, check, None
    return None, check, f"{_REJECTED}: {check.reason}"


#: Start of ``PlanResult.reason`` when the certified re-check refused the planner's path.
_REJECTED = "the dense re-check rejected OMPL's path"


def _pin_ends(path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The path with its ends set exactly to start and goal (OMPL copies them; be exact)."""
    out = path.copy()
    if out.shape[0] == 0:
        return np.stack([start, goal])
    if not np.array_equal(out[0], start):
        out = np.concatenate([start[None, :], out])
    if not np.array_equal(out[-1], goal):
        out = np.concatenate([out, goal[None, :]])
    return out


def plan(
    problem,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    config: PlanConfig | None = None,
) -> PlanResult:
    """Search for a witness path: ``problem`` is a :class:`~nopath.cspace.Problem`, a
    :class:`~nopath.scenarios.Scenario`, a built-in name or a scenario file (see
    :func:`plan_problem`). Robot scenarios use the model's clearance bound and Lipschitz bound
    (``SignedDistance.clearance_bound`` and ``.lipschitz``)."""
    return plan_problem(as_problem(problem), planner=planner, time=time, seed=seed, config=config)


def plan_function(
    fn,
    lower,
    upper,
    start,
    goal,
    lipschitz: float,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    config: PlanConfig | None = None,
    periodic=None,
) -> PlanResult:
    """:func:`plan_problem` for a plain function: ``fn`` is a clearance bound (positive values
    are guaranteed lower bounds) with Lipschitz bound ``lipschitz``; ``periodic`` as in
    :class:`~nopath.cspace.Problem`."""
    prob = Problem.from_function(
        fn, lower, upper, start, goal, periodic=periodic, lipschitz=lipschitz, name="fn"
    )
    return plan_problem(prob, planner=planner, time=time, seed=seed, config=config)
