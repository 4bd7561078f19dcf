"""Certified path checks: a piecewise-linear path is free, proven with a clearance bound.

* The check runs on a *clearance bound* ``c`` whose positive values are guaranteed lower bounds
  of the true distance (robots: ``SignedDistance.clearance_bound``), with a bound ``L`` on how
  fast any robot point moves relative to what it could hit per unit joint motion
  (``SignedDistance.lipschitz``). Hence every ``q'`` with ``||q' − q|| < (c(q) − ε) / L`` is free
  when ``c(q) > ε`` (ε = ``tolerances.CLEARANCE_ROUNDING_M``): ``q`` certifies a ball.
* Each straight path segment is walked adaptively (batched over segments): an interval
  ``[p, q]`` is certified when both ends are free and ``||q − p|| < 0.9·(max(c(p), c(q)) − ε) /
  L`` — one end's ball then holds the whole interval; otherwise it is split into pieces of about
  that length and the pieces are checked in turn.
* Continuous joints (``periodic``): consecutive waypoints are joined the short way round (the
  difference is taken modulo the period into [-period/2, period/2)) and the configurations
  checked are wrapped back into the box.
* The path fails if any checked configuration has clearance ``<= ε``, if an interval shorter
  than ``step_floor`` still needs splitting (the path grazes C_obs: not validated), or if
  ``max_checks`` is exhausted.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass

import numpy as np

from nopath.cspace.evaluate import evaluate
from nopath.errors import InputError
from nopath.tolerances import CLEARANCE_ROUNDING_M, STEP_FACTOR

#: Batches up to this size are evaluated with one Numba thread: waking a thread pool costs
#: more than the work for a handful of configurations (OMPL checks states one at a time).
_SERIAL_BATCH = 256


@dataclass(frozen=True)
class PathCheck:
    """Result of :func:`check_path`."""

    valid: bool
    """True iff every segment was certified free."""
    min_value: float
    """Smallest ``sdf`` among the checked configurations (``inf`` if none)."""
    checked: int
    """Configurations evaluated."""
    reason: str | None = None
    """None when valid; otherwise what failed."""
    witness: np.ndarray | None = None
    """(dof,) the configuration that failed the check (in collision, or where steps vanished)."""


# ---------------------------------------------------------------------- evaluation


@contextlib.contextmanager
def _numba_threads(n: int):
    import numba

    old = numba.get_num_threads()
    if n >= old:
        yield
        return
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(old)


class _Counter:
    """``fn`` normalised to values only, with a count of evaluated configurations."""

    def __init__(self, fn) -> None:
        self.fn = fn
        self.count = 0

    def __call__(self, Q: np.ndarray) -> np.ndarray:
        Q = np.ascontiguousarray(Q, dtype=np.float64)
        self.count += Q.shape[0]
        if Q.shape[0] <= _SERIAL_BATCH:
            with _numba_threads(1):
                values, _ = evaluate(self.fn, Q)
        else:
            values, _ = evaluate(self.fn, Q)
        return values


def _check_intervals(
    values_fn: _Counter,
    P: np.ndarray,
    Q: np.ndarray,
    fP: np.ndarray,
    fQ: np.ndarray,
    lipschitz: float,
    step_floor: float,
    max_checks: int,
    accept_below: float = 0.0,
    deadline: float | None = None,
) -> PathCheck:
    """Certified adaptive walk of the straight intervals ``P[i] -> Q[i]`` (see module doc).

    ``accept_below`` > 0 makes it a *sampled* check, not a proof: an interval shorter than
    that with both ends free is accepted uncertified (the planner's motion check; every path
    it returns is re-checked with ``accept_below = 0``). ``deadline``: a ``time.perf_counter()``
    value past which the walk fails closed, as when ``max_checks`` runs out."""
    start_count = values_fn.count
    vmin = math.inf
    if fP.size:
        vmin = float(min(fP.min(), fQ.min()))
    while P.shape[0]:
        for pts, vals in ((P, fP), (Q, fQ)):
            bad = np.flatnonzero(~(vals > CLEARANCE_ROUNDING_M))
            if bad.size:
                i = int(bad[0])
                return PathCheck(
                    False,
                    vmin,
                    values_fn.count - start_count,
                    f"configuration in collision (sdf = {vals[i]:.3g})",
                    pts[i].copy(),
                )
        length = np.linalg.norm(Q - P, axis=1)
        radius = np.maximum(_certified_radius(np.maximum(fP, fQ), lipschitz), accept_below)
        todo = ~(length < radius)
        if not todo.any():
            break
        P, Q, fP, fQ, length, radius = (a[todo] for a in (P, Q, fP, fQ, length, radius))
        tiny = np.flatnonzero(length < step_floor)
        if tiny.size:
            i = int(tiny[0])
            return PathCheck(
                False,
                vmin,
                values_fn.count - start_count,
                f"the certified step fell below {step_floor:g} (the path grazes C_obs)",
                P[i].copy(),
            )
        # Split each interval into pieces of about the certified length at its better end.
        pieces = np.clip(np.ceil(length / np.maximum(radius, step_floor)), 2, 64).astype(np.int64)
        new_points = int(np.sum(pieces - 1))
        if deadline is not None and time.perf_counter() > deadline:
            return PathCheck(
                False, vmin, values_fn.count - start_count, "the dense check ran out of time", None
            )
        if values_fn.count - start_count + new_points > max_checks:
            return PathCheck(
                False,
                vmin,
                values_fn.count - start_count,
                f"the dense check exceeded its budget of {max_checks} configurations",
                None,
            )
        # Nodes of original interval i: P_i = node 0, node j = P_i + (j/n_i)(Q_i - P_i),
        # Q_i = node n_i (ends copied exactly); its sub-intervals join consecutive nodes.
        group = pieces + 1
        gstart = np.cumsum(group) - group
        rows = np.repeat(np.arange(P.shape[0]), group)
        j = np.arange(int(group.sum())) - gstart[rows]
        t = (j / pieces[rows])[:, None]
        nodes = P[rows] + t * (Q[rows] - P[rows])
        nodes[gstart] = P
        nodes[gstart + pieces] = Q
        fnodes = np.empty(nodes.shape[0])
        fnodes[gstart] = fP
        fnodes[gstart + pieces] = fQ
        inner = (j > 0) & (j < pieces[rows])
        fm = values_fn(nodes[inner])
        fnodes[inner] = fm
        vmin = min(vmin, float(np.min(fm)))
        left = np.flatnonzero(j < pieces[rows])
        P, fP = nodes[left], fnodes[left]
        Q, fQ = nodes[left + 1], fnodes[left + 1]
    return PathCheck(True, vmin, values_fn.count - start_count)


class MotionWalker:
    """The walk of one motion (:func:`_check_intervals` on one interval), compiled, for a
    robot model's own function (:func:`motion_walker`): one Numba call a motion."""

    def __init__(self, tables: tuple, wrap: Wrap) -> None:
        self.tables, self.mim_c, self.mim_mult, self.mim_off, self.padding = tables
        self.periodic = np.ascontiguousarray(wrap.mask, dtype=np.bool_)
        self.lower = np.ascontiguousarray(wrap.lower, dtype=np.float64)
        self.period = np.ascontiguousarray(wrap.period, dtype=np.float64)

    def __call__(
        self,
        a: np.ndarray,
        b: np.ndarray,
        lipschitz: float,
        step_floor: float,
        max_checks: int,
        accept_below: float,
    ) -> tuple[bool, float, int]:
        """``(valid, smallest value, configurations evaluated)`` of the motion ``a -> b``
        ((d,) each; its ends evaluated first), as :func:`_check_intervals` decides it."""
        from nopath.evidence._walk import VALID, walk_kernel

        answer, vmin, count = walk_kernel(
            np.ascontiguousarray(a, dtype=np.float64),
            np.ascontiguousarray(b, dtype=np.float64),
            float(lipschitz),
            STEP_FACTOR,
            CLEARANCE_ROUNDING_M,
            float(step_floor),
            int(max_checks),
            float(accept_below),
            self.periodic,
            self.lower,
            self.period,
            self.mim_c,
            self.mim_mult,
            self.mim_off,
            self.padding,
            self.tables,
        )
        return answer == VALID, float(vmin), int(count)

    def free(self, x: np.ndarray) -> bool:
        """True when the function's value at ``x`` (d,) is above the rounding tolerance (the
        walk of the motion from ``x`` to itself: no second kernel to compile)."""
        return self(x, x, 1.0, 1e-9, 2, 0.0)[0]


def motion_walker(fn, wrap: Wrap) -> MotionWalker | None:
    """The compiled walk for ``fn`` when it is a robot model's :meth:`SignedDistance.sdf` or
    :meth:`~SignedDistance.clearance_bound` itself (a bound method), else None (any other
    function is walked by :func:`_check_intervals`)."""
    from nopath.cspace.signed_distance import SignedDistance

    sd = getattr(fn, "__self__", None)
    func = getattr(fn, "__func__", None)
    clearance = {SignedDistance.clearance_bound: True, SignedDistance.sdf: False}.get(func)
    if not isinstance(sd, SignedDistance) or clearance is None:
        return None
    return MotionWalker(sd.walk_tables(clearance=clearance), wrap)


def _certified_radius(clearance: np.ndarray, lipschitz: float) -> np.ndarray:
    """Length of an interval that an end with this clearance certifies (see module doc)."""
    if lipschitz > 0:
        return STEP_FACTOR * (clearance - CLEARANCE_ROUNDING_M) / lipschitz
    return np.full(np.shape(clearance), math.inf)


def check_segments(
    fn,
    A,
    B,
    lipschitz: float,
    step_floor: float = 1e-9,
    max_checks: int = 50_000_000,
) -> tuple[np.ndarray, int]:
    """Certify many straight segments ``A[i] -> B[i]`` at once (each as in :func:`check_path`).

    Returns ``(valid (S,) bool, configurations evaluated)``. A segment is valid only when its
    certified walk finished; segments still open when ``max_checks`` runs out are invalid.
    """
    A = np.ascontiguousarray(A, dtype=np.float64)
    B = np.ascontiguousarray(B, dtype=np.float64)
    if A.ndim != 2 or A.shape != B.shape:
        raise InputError(f"A and B must have the same shape (S, d), got {A.shape}, {B.shape}")
    sigma = _check_lipschitz(lipschitz)
    counter = _Counter(fn)
    S = A.shape[0]
    ok = np.ones(S, dtype=bool)
    if S == 0:
        return ok, 0
    f = counter(np.concatenate([A, B]))
    P, Q, fP, fQ = A, B, f[:S], f[S:]
    seg = np.arange(S)
    while seg.size:
        bad = ~(fP > CLEARANCE_ROUNDING_M) | ~(fQ > CLEARANCE_ROUNDING_M)
        ok[seg[bad]] = False
        length = np.linalg.norm(Q - P, axis=1)
        radius = _certified_radius(np.maximum(fP, fQ), sigma)
        tiny = (length < step_floor) & ~(length < radius)
        ok[seg[tiny]] = False
        todo = ok[seg] & ~(length < radius)
        if not todo.any():
            break
        P, Q, fP, fQ, length, radius, seg = (a[todo] for a in (P, Q, fP, fQ, length, radius, seg))
        pieces = np.clip(np.ceil(length / np.maximum(radius, step_floor)), 2, 64).astype(np.int64)
        if counter.count + int(np.sum(pieces - 1)) > max_checks:
            ok[seg] = False
            break
        group = pieces + 1
        gstart = np.cumsum(group) - group
        rows = np.repeat(np.arange(P.shape[0]), group)
        j = np.arange(int(group.sum())) - gstart[rows]
        nodes = P[rows] + (j / pieces[rows])[:, None] * (Q[rows] - P[rows])
        nodes[gstart] = P
        nodes[gstart + pieces] = Q
        fnodes = np.empty(nodes.shape[0])
        fnodes[gstart] = fP
        fnodes[gstart + pieces] = fQ
        inner = (j > 0) & (j < pieces[rows])
        fnodes[inner] = counter(nodes[inner])
        left = np.flatnonzero(j < pieces[rows])
        P, fP, Q, fQ = nodes[left], fnodes[left], nodes[left + 1], fnodes[left + 1]
        seg = seg[rows[left]]
    return ok, counter.count


class Wrap:
    """Periodic coordinates of a box: ``periodic`` (d,) bool, period ``upper - lower``."""

    def __init__(self, lower, upper, periodic) -> None:
        self.lower = np.asarray(lower, dtype=np.float64)
        self.period = np.asarray(upper, dtype=np.float64) - self.lower
        self.mask = np.zeros(self.lower.shape, bool) if periodic is None else np.asarray(periodic)
        if self.mask.shape != self.lower.shape or self.mask.dtype != bool:
            raise InputError(f"periodic must be {self.lower.shape[0]} booleans, got {periodic!r}")
        self._any = bool(self.mask.any())

    @property
    def any(self) -> bool:
        """True when some coordinate is periodic."""
        return self._any

    def into_box(self, Q: np.ndarray) -> np.ndarray:
        """Q with its periodic coordinates taken into [lower, upper)."""
        if not self.any:
            return Q
        Q = np.array(Q, dtype=np.float64, copy=True)
        m = self.mask
        Q[..., m] = self.lower[m] + np.mod(Q[..., m] - self.lower[m], self.period[m])
        return Q

    def short_way(self, delta: np.ndarray) -> np.ndarray:
        """Differences with periodic coordinates taken into [-period/2, period/2)."""
        if not self.any:
            return delta
        delta = np.array(delta, dtype=np.float64, copy=True)
        m = self.mask
        half = 0.5 * self.period[m]
        delta[..., m] = np.mod(delta[..., m] + half, self.period[m]) - half
        return delta

    def unwrap(self, W: np.ndarray) -> np.ndarray:
        """Waypoints (K, d) joined the short way: each step's difference taken short way."""
        if not self.any or W.shape[0] < 2:
            return W
        steps = self.short_way(np.diff(W, axis=0))
        return np.concatenate([W[:1], W[:1] + np.cumsum(steps, axis=0)])

    def fn(self, fn):
        """``fn`` evaluated with the periodic coordinates taken into the box."""
        if not self.any:
            return fn
        return lambda Q: fn(self.into_box(np.asarray(Q, dtype=np.float64)))


def check_path(
    fn,
    path,
    lipschitz: float,
    step_floor: float = 1e-9,
    max_checks: int = 2_000_000,
    *,
    periodic=None,
    lower=None,
    upper=None,
    deadline: float | None = None,
) -> PathCheck:
    """Densely re-check the piecewise-linear path ``path`` (K, d) against ``fn`` (see module doc).

    ``fn`` is a clearance function (positive values are guaranteed lower bounds of the true
    clearance) and ``lipschitz`` a Lipschitz bound of it (Euclidean norm in ``q``). ``valid`` is a
    proof that every configuration on the path is free. With ``periodic`` (and the box
    ``lower``, ``upper`` whose width is the period), consecutive waypoints are joined the short
    way round those coordinates. ``deadline``, a ``time.perf_counter()`` value, fails the check
    closed (not valid) once passed, as ``max_checks`` does.
    """
    W = np.asarray(path, dtype=np.float64)
    if W.ndim != 2 or W.shape[0] < 1:
        raise InputError(f"path must have shape (K, d) with K >= 1, got {np.shape(path)}")
    if periodic is not None and np.any(periodic):
        if lower is None or upper is None:
            raise InputError("check_path: periodic coordinates need the box lower/upper")
        wrap = Wrap(lower, upper, np.asarray(periodic, dtype=bool))
        W = wrap.unwrap(W)
        fn = wrap.fn(fn)
    lipschitz = _check_lipschitz(lipschitz)
    counter = _Counter(fn)
    fW = counter(W)
    if W.shape[0] == 1:
        ok = bool(fW[0] > CLEARANCE_ROUNDING_M)
        return PathCheck(ok, float(fW[0]), 1, None if ok else "configuration in collision", None)
    res = _check_intervals(
        counter,
        W[:-1],
        W[1:],
        fW[:-1],
        fW[1:],
        lipschitz,
        float(step_floor),
        int(max_checks),
        deadline=deadline,
    )
    return PathCheck(
        res.valid, min(res.min_value, float(fW.min())), counter.count, res.reason, res.witness
    )


def _check_lipschitz(lipschitz) -> float:
    try:
        s = float(lipschitz)
    except (TypeError, ValueError):
        raise InputError(f"lipschitz must be a number >= 0, got {lipschitz!r}") from None
    if not (math.isfinite(s) and s >= 0):
        raise InputError(f"lipschitz must be a finite number >= 0, got {lipschitz!r}")
    return s


# ---------------------------------------------------------------------- OMPL glue


def resample_path(path: np.ndarray, frames: int, periodic=None) -> np.ndarray:
    """``frames`` configurations evenly spaced by joint-space length along a polyline.

    Args:
        path: (K, d) waypoints, joined by straight segments (the short way round the
            coordinates where ``periodic`` is True, wrapped into [-pi, pi)).
        frames: number of configurations (>= 2).
        periodic: (d,) bool, or None.

    Returns:
        (frames, d) float64.
    """
    P = np.asarray(path, dtype=np.float64)
    if P.ndim != 2 or len(P) == 0:
        raise InputError(f"a path must be (K, d) waypoints, got shape {P.shape}")
    if len(P) == 1:
        return np.repeat(P, frames, axis=0)
    steps = np.diff(P, axis=0)
    if periodic is not None and np.any(periodic):
        per = np.asarray(periodic, dtype=bool)
        steps[:, per] = (steps[:, per] + np.pi) % (2 * np.pi) - np.pi
    lengths = np.linalg.norm(steps, axis=1)
    s = np.concatenate([[0.0], np.cumsum(lengths)])
    if s[-1] <= 0:
        return np.repeat(P[:1], frames, axis=0)
    target = np.linspace(0.0, s[-1], frames)
    seg = np.clip(np.searchsorted(s, target, side="right") - 1, 0, len(steps) - 1)
    frac = np.where(
        lengths[seg] > 0, (target - s[seg]) / np.where(lengths[seg] > 0, lengths[seg], 1), 0
    )
    out = P[seg] + frac[:, None] * steps[seg]
    if periodic is not None and np.any(periodic):
        per = np.asarray(periodic, dtype=bool)
        out[:, per] = (out[:, per] + np.pi) % (2 * np.pi) - np.pi
    return out
