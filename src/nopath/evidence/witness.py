"""Witness planner: find a collision-free path with OMPL and prove it with our own geometry.

A certificate of infeasibility is resolution-dependent; a path is not. :func:`plan` searches for
one with an OMPL sampling-based planner (Python bindings 2.0.x) and reports it only after the
dense re-check of :mod:`nopath.evidence.paths` (a clearance bound and a Lipschitz bound), which
makes the path a proof of feasibility for the collision model (verdict ``feasible``).

The same certified walk is OMPL's motion validator, so one Python call checks a whole motion
with one batched call per refinement level; states are checked one per call (OMPL's validity
checker is per state). Continuous joints are planned in SO(2) and joined the short way round.
Only exact solutions count; approximate ones are failures.

OMPL is an optional dependency (``pip install 'nopath[plan]'``), imported when a plan runs.
"""

from __future__ import annotations

import contextlib
import gc
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from nopath._validate import as_vector
from nopath.errors import InputError
from nopath.tolerances import CLEARANCE_ROUNDING_M, STEP_FACTOR

#: Message of the InputError raised when OMPL is not installed.
OMPL_MISSING = "the witness planner needs OMPL: pip install 'nopath[plan]'"

#: Batches up to this size are evaluated with one Numba thread: waking a thread pool costs
#: more than the work for a handful of configurations (OMPL checks states one at a time).
_SERIAL_BATCH = 256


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
    """Options of :func:`plan` / :func:`plan_function` beyond the main arguments."""

    simplify_seconds: float | None = None
    """Time for OMPL's path simplifier; ``None``: ``min(1, 0.1·time)``; 0 disables it."""
    step_floor: float = 1e-9
    """An interval shorter than this that still needs splitting fails the dense check."""
    max_checks: int = 2_000_000
    """Most configurations one dense check (one motion, or the final path) may evaluate."""
    gaussian_sigma: float | None = None
    """Standard deviation of the Gaussian sampler's offset; ``None``: 2 % of the box diagonal."""
    sampler_batch: int = 512
    """Candidate pairs the Gaussian sampler evaluates per batched ``sdf`` call."""

    def __post_init__(self) -> None:
        if self.simplify_seconds is not None and not self.simplify_seconds >= 0:
            raise InputError(f"simplify_seconds must be >= 0, got {self.simplify_seconds!r}")
        if not (self.step_floor > 0 and math.isfinite(self.step_floor)):
            raise InputError(f"step_floor must be a finite number > 0, got {self.step_floor!r}")
        if int(self.max_checks) < 2:
            raise InputError(f"max_checks must be >= 2, got {self.max_checks!r}")
        if self.gaussian_sigma is not None and not self.gaussian_sigma > 0:
            raise InputError(f"gaussian_sigma must be > 0, got {self.gaussian_sigma!r}")
        if int(self.sampler_batch) < 1:
            raise InputError(f"sampler_batch must be >= 1, got {self.sampler_batch!r}")


@dataclass(frozen=True)
class PlanResult:
    """The answer of :func:`plan` / :func:`plan_function`."""

    found: bool
    """True iff a path was found *and* passed the dense re-check (it is then a proof)."""
    path: np.ndarray | None
    """(K, dof) float64 waypoints from start to goal, joined by straight segments; None
    unless ``found``."""
    time: float
    """Wall seconds in total (planning, simplification, re-check)."""
    planner: str
    """Planner name (a key of :data:`PLANNERS`)."""
    min_clearance: float | None
    """Smallest ``sdf`` among the configurations of the dense re-check; None unless ``found``."""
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
            "min_clearance": None if self.min_clearance is None else float(self.min_clearance),
            "checked": int(self.checked),
            "reason": self.reason,
            "seed": int(self.seed),
            "evaluations": int(self.evaluations),
            "plan_time": float(self.plan_time),
        }


def _import_ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise InputError(OMPL_MISSING) from None
    return ob, og, ou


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


def _make_motion_validator(ob, si, counter: _Counter, space: _Space, sigma: float, cfg: PlanConfig):
    wrap = space.wrap

    class _CertifiedMotionValidator(ob.MotionValidator):
        """OMPL motion validator running the certified walk on one motion (short way round)."""

        def __init__(self, si_) -> None:
            super().__init__(si_)

        def checkMotion(self, s1, s2) -> bool:
            a = space.get(s1)
            b = a + wrap.short_way(space.get(s2) - a)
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
            )
            return bool(res.valid)

    return _CertifiedMotionValidator(si)


def _make_gaussian_sampler(ob, si, counter, space: _Space, sigma, batch, rng):
    lower, upper = space.lower, space.upper
    d = lower.shape[0]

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
            if pick.shape[0] == 0:
                pick = q1[v1]
            self.queue.extend(pick[::-1])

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


def plan_function(
    fn,
    lower,
    upper,
    start,
    goal,
    sigma_max: float,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    config: PlanConfig | None = None,
    periodic=None,
) -> PlanResult:
    """Search for a collision-free path of ``fn > 0`` from ``start`` to ``goal`` in a box.

    Args:
        fn: ``fn(Q)`` on (N, d) float64 returns values (N,) or ``(values, ids)``; ``fn <= 0`` is
            the obstacle region. ``fn`` must be a clearance function (positive values are
            guaranteed lower bounds) with Lipschitz bound ``sigma_max`` (Euclidean norm).
        lower, upper: (d,) box (joint limits); the planner's state space bounds.
        start, goal: (d,) free configurations inside the box.
        sigma_max: Lipschitz bound of ``fn``; it sets the certified step of the dense check.
        planner: a name of :data:`PLANNERS`.
        time: planning time budget in seconds (OMPL's ``solve``).
        seed: seed of OMPL's RNG (``ompl.util.RNG.setSeed(seed + 1)``; OMPL seeds must be
            positive) and of the Gaussian sampler. Single-threaded planners are then
            reproducible; OMPL's PRM grows its roadmap in a second thread and is not.
        config: further options (:class:`PlanConfig`).
        periodic: (d,) bool, coordinates that wrap with period ``upper - lower`` (continuous
            joints): planned in SO(2), joined the short way round.

    Returns:
        A :class:`PlanResult`; ``found`` only for an exact solution that passed the dense
        re-check. Raises :class:`InputError` for invalid input (start or goal in collision,
        unknown planner) and when OMPL is missing.
    """
    t0 = _time.perf_counter()
    cfg = config or PlanConfig()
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
    lower = as_vector("lower", lower, None)
    d = lower.shape[0]
    upper = as_vector("upper", upper, d)
    if d < 1 or not np.all(lower < upper):
        raise InputError(f"box needs lower < upper per axis, got {lower}, {upper}")
    start = as_vector("start", start, d)
    goal = as_vector("goal", goal, d)
    for name, q in (("start", start), ("goal", goal)):
        if np.any(q < lower) or np.any(q > upper):
            raise InputError(f"{name} {q.tolist()} lies outside the box [{lower}, {upper}]")
    sigma = _check_sigma(sigma_max)
    spec = PLANNERS[planner]
    ob, og, ou = _import_ompl()
    wrap = Wrap(lower, upper, None if periodic is None else np.asarray(periodic, dtype=bool))
    fn = wrap.fn(fn)

    counter = _Counter(fn)
    ends = counter(np.stack([start, goal]))
    for name, v in (("start", ends[0]), ("goal", ends[1])):
        if not v > 0:
            raise InputError(f"{name} is in collision: fn({name}) = {v:.6g} <= 0")

    ou.setLogLevel(ou.LOG_NONE)
    # OMPL 2.0.1 re-seeds its seed generator on every call (it logs a warning after the first,
    # silenced above), so each run with the same seed replays the same samples.
    ou.RNG.setSeed(int(seed) % (2**31 - 2) + 1)
    rng = np.random.default_rng(seed)

    sp = _Space(ob, lower, upper, wrap)
    space = sp.space
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()

    def is_valid(state) -> bool:
        return bool(counter(sp.get(state)[None, :])[0] > CLEARANCE_ROUNDING_M)

    ss.setStateValidityChecker(is_valid)
    keep = [_make_motion_validator(ob, si, counter, sp, sigma, cfg)]
    si.setMotionValidator(keep[0])
    if spec.gaussian:
        gsig = cfg.gaussian_sigma or 0.02 * float(np.linalg.norm(upper - lower))

        def alloc(si_):
            s = _make_gaussian_sampler(ob, si_, counter, sp, gsig, int(cfg.sampler_batch), rng)
            keep.append(s)
            return s

        si.setValidStateSamplerAllocator(alloc)

    s_state = space.allocState()
    g_state = space.allocState()
    sp.set(s_state, start)
    sp.set(g_state, goal)
    ss.setStartAndGoalStates(s_state, g_state)
    ss.setPlanner(spec.make(og, si))

    t_plan = _time.perf_counter()
    status = ss.solve(float(time))
    plan_time = _time.perf_counter() - t_plan
    exact = bool(ss.haveExactSolutionPath())
    result_path = None
    reason = None
    check: PathCheck | None = None
    if not exact:
        reason = (
            f"only an approximate solution within {time:g} s"
            if ss.haveSolutionPath()
            else f"no solution within {time:g} s ({status.asString()})"
        )
    else:
        raw = _states_to_array(ss.getSolutionPath(), sp)
        candidates = []
        simp = cfg.simplify_seconds if cfg.simplify_seconds is not None else min(1.0, 0.1 * time)
        if simp > 0 and raw.shape[0] > 2:
            ss.simplifySolution(float(simp))
            candidates.append(_states_to_array(ss.getSolutionPath(), sp))
        candidates.append(raw)
        for cand in candidates:
            cand = _pin_ends(cand, start, goal)
            check = check_path(
                fn,
                cand,
                sigma,
                cfg.step_floor,
                int(cfg.max_checks),
                periodic=wrap.mask,
                lower=lower,
                upper=upper,
            )
            counter.count += check.checked
            if check.valid:
                result_path = cand
                break
        if result_path is None:
            reason = f"the dense re-check rejected OMPL's path: {check.reason}"
    # Break the Python <-> C++ reference cycles (our validator and sampler subclasses) now, so
    # nanobind does not report them as leaks at interpreter exit.
    keep.clear()
    del ss, si, space, s_state, g_state
    sp = None
    gc.collect()
    found = result_path is not None
    return PlanResult(
        found=found,
        path=result_path,
        time=_time.perf_counter() - t0,
        planner=planner,
        min_clearance=check.min_value if found else None,
        checked=0 if check is None else check.checked,
        reason=reason,
        seed=int(seed),
        evaluations=counter.count,
        plan_time=plan_time,
    )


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
    scenario,
    planner: str = "rrtconnect",
    time: float = 10.0,
    seed: int = 0,
    *,
    config: PlanConfig | None = None,
) -> PlanResult:
    """Search for a witness path of a scenario (a :class:`Scenario`, a built-in name or a file).

    The planner works in the joint-limit box (SO(2) for continuous joints) with the model's
    clearance (``SignedDistance.clearance``) as validity checker and its Lipschitz bound
    (``SignedDistance.lipschitz``) for the dense re-check. See :func:`plan_function`.
    """
    from nopath.scenarios import load_scenario

    sc = load_scenario(scenario)
    sc.check_endpoints()
    sd = sc.sdf
    return plan_function(
        sd.clearance,
        sc.lower,
        sc.upper,
        sc.start,
        sc.goal,
        sd.lipschitz,
        planner=planner,
        time=time,
        seed=seed,
        config=config,
        periodic=sc.periodic,
    )
