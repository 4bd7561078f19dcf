"""One certification problem in configuration space, validated once: :class:`Problem`.

Every stage after it (certificate, witness planner, dense lattice, SVM baseline, removal sets)
takes a ``Problem``; the scenario loader builds one from a robot scenario, and
:meth:`Problem.from_function` from any function of the configuration.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from nopath._validate import as_vector
from nopath.cspace.limits import parse_limit
from nopath.errors import InputError
from nopath.notes import Note

#: Dimensions a problem may have (the lattice's edge keys fit in one int64 up to 7; a 7-D box
#: at a fine resolution may still need more bits, which LatticeBox reports).
MIN_DIM, MAX_DIM = 2, 7


#: A joint-limit culprit without a harder bound is widened by this fraction of its range ...
LIMIT_WIDENING = 0.25
#: ... and at least this much (rad or m).
LIMIT_WIDENING_MIN = 0.1


@dataclass(frozen=True, eq=False)
class Problem:
    """A configuration space, the obstacle region in it, a start and a goal.

    Build it with :meth:`from_function` (checks every field) or from a scenario
    (``Scenario.problem()``); the fields are then read-only and consistent.
    """

    fn: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    """``fn(Q (N, d)) -> (values (N,), ids (N,))``: ``values <= 0`` is the obstacle region (sign
    rule); ``ids`` index :attr:`names`. Deterministic (same Q, same values, in any batch)."""
    lower: np.ndarray
    """(d,) lower corner of the box (joint limits; the cut for periodic coordinates)."""
    upper: np.ndarray
    """(d,) upper corner of the box."""
    start: np.ndarray
    """(d,) start, inside the box (periodic coordinates taken into [lower, upper))."""
    goal: np.ndarray
    """(d,) goal, inside the box (periodic coordinates taken into [lower, upper))."""
    periodic: np.ndarray
    """(d,) bool: coordinates that wrap with period ``upper - lower`` (continuous joints)."""
    names: tuple[str, ...] = ()
    """Name per obstacle id (empty: ``"obstacle <id>"``)."""
    lipschitz: float | None = None
    """A Lipschitz bound of :attr:`clearance_bound` in ``q`` (Euclidean), or None: without it
    no path can be verified (robots: the fastest relative motion of two solids per unit joint
    motion)."""
    clearance_bound: Callable | None = None
    """The function that certifies paths: like ``fn`` but every positive value is a guaranteed
    lower bound of the clearance (None: ``fn`` itself must be one)."""
    lambda_max: float | None = None
    """Heuristic largest safe resolution from a guaranteed speed bound (reported beside the
    certificate), or None."""
    lambda_max_sampled: float | None = None
    """The same heuristic with sampled Jacobian norms, as in the paper (not a bound), or None."""
    joint_names: tuple[str, ...] = ()
    """Name per coordinate (empty: ``q0, q1, ...``)."""
    model: dict | None = None
    """The collision model the problem describes (robots), for certificates and reports."""
    notes: tuple[Note, ...] = ()
    """Remarks on how the problem was built (e.g. a continuous joint bounded by the scenario)."""
    name: str = "problem"
    """A name for reports."""
    resolution: float = 0.1
    """Default lattice resolution λ of stages that trace."""
    rays: int = 100
    """Default rays per inside midpoint."""
    hard_lower: np.ndarray | None = None
    """(d,) how far each lower limit may be widened (a joint-limit culprit "removed"): the robot
    description's own limit where the scenario narrowed it; None or -inf entries: by
    :data:`LIMIT_WIDENING` of the range."""
    hard_upper: np.ndarray | None = None
    """(d,) the same for the upper limits."""
    inert: tuple[int, ...] = ()
    """Coordinates ``fn`` does not depend on (robots: ``Robot.inert_coordinates``, a joint
    that only spins solids symmetric about its axis). Their joint-limit faces are never
    culprits: with the coordinate held inside its limits any path stays a path, so widening
    them cannot open one."""
    _without: Callable | None = field(default=None, repr=False)
    """``names -> Problem`` with those obstacles removed (robots: the SignedDistance mask)."""

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_function(
        cls,
        fn: Callable[[np.ndarray], object],
        lower,
        upper,
        start,
        goal,
        *,
        periodic=None,
        names: Sequence[str] | None = None,
        lipschitz: float | None = None,
        clearance_bound: Callable | None = None,
        lambda_max: float | None = None,
        lambda_max_sampled: float | None = None,
        joint_names: Sequence[str] | None = None,
        model: dict | None = None,
        notes: Iterable[Note] = (),
        name: str = "problem",
        resolution: float = 0.1,
        rays: int = 100,
        without: Callable | None = None,
        hard_lower=None,
        hard_upper=None,
        inert=(),
    ) -> Problem:
        """Validate and build a problem (see the fields). ``fn`` may return values alone (one
        obstacle region, id 0) or ``(values, ids)``. Raises InputError, also for a start or goal
        in collision."""
        if not callable(fn):
            raise InputError("fn must be callable: fn(Q (N, d)) -> values (N,) or (values, ids)")
        lower, upper, per = _box(lower, upper, periodic)
        start = _endpoint("start", start, lower, upper, per)
        goal = _endpoint("goal", goal, lower, upper, per)
        L = _lipschitz(lipschitz)
        res = float(resolution)
        if not (math.isfinite(res) and res > 0):
            raise InputError(f"resolution must be a finite number > 0, got {resolution!r}")
        if isinstance(rays, bool) or not isinstance(rays, int | np.integer) or rays < 0:
            raise InputError(f"rays must be an integer >= 0, got {rays!r}")
        for a in (lower, upper, start, goal, per):
            a.setflags(write=False)
        inert_t = tuple(sorted({int(i) for i in inert}))
        if any(not 0 <= i < lower.shape[0] for i in inert_t):
            raise InputError(
                f"inert coordinates must lie in 0..{lower.shape[0] - 1}, got {inert!r}"
            )
        prob = cls(
            fn=_with_ids(fn, start, goal),
            lower=lower,
            upper=upper,
            start=start,
            goal=goal,
            periodic=per,
            names=tuple(str(n) for n in (names or ())),
            lipschitz=L,
            clearance_bound=clearance_bound,
            lambda_max=None if lambda_max is None else float(lambda_max),
            lambda_max_sampled=None if lambda_max_sampled is None else float(lambda_max_sampled),
            joint_names=tuple(joint_names)
            if joint_names
            else tuple(f"q{i}" for i in range(lower.shape[0])),
            model=None if model is None else dict(model),
            notes=tuple(notes),
            name=str(name),
            resolution=res,
            rays=int(rays),
            _without=without,
            hard_lower=None if hard_lower is None else np.asarray(hard_lower, dtype=np.float64),
            hard_upper=None if hard_upper is None else np.asarray(hard_upper, dtype=np.float64),
            inert=inert_t,
        )
        prob.check_endpoints()
        return prob

    def __repr__(self) -> str:
        """One line (the arrays stay out of it): name, dimension, obstacles, step."""
        names = ", ".join(self.names[:6]) + (", ..." if len(self.names) > 6 else "")
        return (
            f"Problem({self.name!r}, {self.dim} DOF, {len(self.names)} obstacle name(s)"
            f"{': ' + names if names else ''}, resolution {self.resolution:g})"
        )

    # ------------------------------------------------------------------ properties

    @property
    def dim(self) -> int:
        """Dimension ``d`` of the configuration space."""
        return int(self.lower.shape[0])

    @property
    def period(self) -> np.ndarray:
        """(d,) box widths (the period of periodic coordinates)."""
        return self.upper - self.lower

    @property
    def check_fn(self) -> Callable:
        """The function that certifies paths (:attr:`clearance_bound`, else :attr:`fn`)."""
        return self.clearance_bound if self.clearance_bound is not None else self.fn

    def name_of(self, oid: int) -> str:
        """The obstacle name of an id (``"unknown obstacle"`` for -1)."""
        if oid < 0:
            return "unknown obstacle"
        if oid < len(self.names):
            return self.names[oid]
        return f"obstacle {oid}"

    def wrap(self, Q: np.ndarray) -> np.ndarray:
        """Q (..., d) with its periodic coordinates taken into [lower, upper)."""
        if not self.periodic.any():
            return Q
        Q = np.array(Q, dtype=np.float64, copy=True)
        p = self.periodic
        Q[..., p] = self.lower[p] + np.mod(Q[..., p] - self.lower[p], self.period[p])
        return Q

    def check_endpoints(self) -> None:
        """InputError when the start or the goal is in collision (or fn is not a number there)."""
        from nopath.cspace.evaluate import evaluate

        ends_f, ends_id = evaluate(self.fn, np.stack([self.start, self.goal]))
        for label, fval, oid in (
            ("start", ends_f[0], ends_id[0]),
            ("goal", ends_f[1], ends_id[1]),
        ):
            if np.isnan(fval) or fval == -np.inf:  # +inf: nothing to collide with
                raise InputError(f"fn({label}) is not a number or -inf ({fval})")
            if fval <= 0:
                raise InputError(
                    f"{label} is in collision: {self.name_of(int(oid))} "
                    f"({'touching' if fval == 0 else f'{-fval:.3g} m deep'}; "
                    f"fn({label}) = {fval:.6g})"
                )

    # ------------------------------------------------------------------ variants

    @property
    def removable(self) -> bool:
        """True when :meth:`without` can remove obstacles (robot problems)."""
        return self._without is not None

    def without(self, names: Iterable[str]) -> Problem:
        """The same problem with the named obstacles removed (InputError if not removable)."""
        if self._without is None:
            raise InputError(f"{self.name}: this problem's obstacles cannot be removed")
        return self._without(frozenset(names))

    def widened(self, faces: Iterable[str]) -> Problem:
        """The same problem with the named joint-limit faces (``limit:<joint>:lower|upper``)
        moved out: to :attr:`hard_lower` / :attr:`hard_upper` where those are finite and
        beyond the limit, else by :data:`LIMIT_WIDENING` of the joint's range (at least
        :data:`LIMIT_WIDENING_MIN`). InputError for an unknown joint or a continuous one."""
        lower, upper = self.lower.copy(), self.upper.copy()
        names = list(self.joint_names) or [f"q{i}" for i in range(self.dim)]
        for face in faces:
            parsed = parse_limit(face)
            joint, side = parsed if parsed else ("", "")
            if joint not in names:
                raise InputError(
                    f"{self.name}: {face!r} is not a joint-limit face (limit:<joint>:lower|upper "
                    f"of {', '.join(names)})"
                )
            i = names.index(joint)
            if self.periodic[i]:
                raise InputError(f"{self.name}: joint {joint} is continuous: it has no limits")
            step = max(LIMIT_WIDENING * float(self.upper[i] - self.lower[i]), LIMIT_WIDENING_MIN)
            if side == "lower":
                hard = -np.inf if self.hard_lower is None else float(self.hard_lower[i])
                lower[i] = hard if np.isfinite(hard) and hard < lower[i] else lower[i] - step
            else:
                hard = np.inf if self.hard_upper is None else float(self.hard_upper[i])
                upper[i] = hard if np.isfinite(hard) and hard > upper[i] else upper[i] + step
        for a in (lower, upper):
            a.setflags(write=False)
        return replace(self, lower=lower, upper=upper)

    def with_endpoints(self, start, goal) -> Problem:
        """The same obstacle region with another start and goal (validated)."""
        return Problem.from_function(
            self.fn,
            self.lower,
            self.upper,
            start,
            goal,
            periodic=self.periodic,
            names=self.names,
            lipschitz=self.lipschitz,
            clearance_bound=self.clearance_bound,
            lambda_max=self.lambda_max,
            lambda_max_sampled=self.lambda_max_sampled,
            joint_names=self.joint_names,
            model=self.model,
            notes=self.notes,
            name=self.name,
            resolution=self.resolution,
            rays=self.rays,
            without=self._without,
            hard_lower=self.hard_lower,
            hard_upper=self.hard_upper,
            inert=self.inert,
        )

    def replace(self, **changes) -> Problem:
        """A copy with some fields changed (no re-validation: for the stages' own variants)."""
        return replace(self, **changes)


def _box(lower, upper, periodic):
    """(lower, upper, periodic) validated: 2..7 dimensions, lower < upper, periodic booleans."""
    lower = as_vector("lower", lower, None)
    d = lower.shape[0]
    if not MIN_DIM <= d <= MAX_DIM:
        raise InputError(
            f"the configuration space must have {MIN_DIM} to {MAX_DIM} dimensions, got {d}"
        )
    upper = as_vector("upper", upper, d)
    bad = np.nonzero(~(lower < upper))[0]
    if len(bad):
        i = int(bad[0])
        raise InputError(
            f"lower must be < upper in every joint; joint {i}: lower={lower[i]} upper={upper[i]}"
        )
    per = np.zeros(d, dtype=bool) if periodic is None else np.asarray(periodic)
    if per.shape != (d,) or per.dtype != bool:
        raise InputError(f"periodic must be {d} booleans (one per joint), got {periodic!r}")
    return lower, upper, per


def _endpoint(label: str, q, lower, upper, per) -> np.ndarray:
    """A start/goal: periodic coordinates taken into [lower, upper), inside the box."""
    q = as_vector(label, q, lower.shape[0]).copy()
    q[per] = lower[per] + np.mod(q[per] - lower[per], (upper - lower)[per])
    out = np.nonzero((q < lower) | (q > upper))[0]
    if len(out):
        i = int(out[0])
        raise InputError(
            f"{label} is outside the joint limits: joint {i} = {q[i]} not in "
            f"[{lower[i]}, {upper[i]}]"
        )
    return q


def _lipschitz(lipschitz) -> float | None:
    if lipschitz is None:
        return None
    try:
        L = float(lipschitz)
    except (TypeError, ValueError):
        raise InputError(f"lipschitz must be a number >= 0, got {lipschitz!r}") from None
    if not (math.isfinite(L) and L >= 0):
        raise InputError(f"lipschitz must be a finite number >= 0, got {lipschitz!r}")
    return L


def _with_ids(fn, start, goal):
    """``fn`` as a ``(values, ids)`` function (a plain function is one obstacle, id 0)."""
    if isinstance(fn(np.stack([start, goal])), tuple):
        return fn
    plain = fn

    def fn_ids(Q):
        v = np.asarray(plain(Q), dtype=np.float64).reshape(-1)
        return v, np.zeros(v.shape, dtype=np.int64)

    return fn_ids
