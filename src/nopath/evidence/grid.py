"""Dense-lattice flood fill: the "global grid" baseline on our own lattice.

The paper argues against evaluating ``sdf`` everywhere; this module does exactly that, on the
same Coxeter lattice (same λ, same seed-drawn offset) as :func:`nopath.certify`, so the two can
be compared vertex for vertex:

1. Enumerate every lattice vertex ``y`` whose Cartesian point ``λ·M·y + b`` lies in the closed box
   ``[lower, upper]`` (the integer bounding box of the box's image in lattice coordinates, masked
   by the same rule as :class:`nopath.triangulation.LatticeBox`), and evaluate ``fn`` at all of
   them in memory-bounded chunks.
2. A vertex is *free* iff ``fn > 0`` (the sign rule; NaN is not free).
3. Two free vertices are adjacent iff they span a lattice edge, ``y' = y ± 1_S`` for a nonempty
   ``S ⊆ {0..d−1}`` (2(2^d − 1) neighbours), both in the box. Edges are not checked between their
   endpoints: this is connectivity of the sampled free set, not a proof either way.
4. **Start and goal vertices**: the free vertices of the lattice simplex containing the start
   (:meth:`~nopath.triangulation.Lattice.locate`), likewise for the goal. ``connected`` is True iff
   some
   start vertex and some goal vertex lie in the same free component. If every vertex of that
   simplex is blocked (or outside the box), the query is undecided at this resolution and
   :class:`InputError` says so (refine the resolution).

Memory: one byte per enumerated bounding-box point plus chunk buffers; the enumeration is refused
with :class:`InputError` above ``max_vertices`` points.
"""

from __future__ import annotations

import itertools
import math
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from nopath.cspace.evaluate import evaluate
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.scenarios import Scenario, as_problem
from nopath.triangulation.lattice import Lattice

#: Default bound on enumerated lattice points (one byte each: 200 MB).
DEFAULT_MAX_VERTICES = 200_000_000

#: Enumerated points per chunk (coordinates, box test and ``fn`` call).
_CHUNK = 1 << 18

# Vertex status codes in the flood-fill array.
_OUT = 0  # outside the box (or not a lattice point we evaluated)
_BLOCKED = 1  # fn <= 0
_FREE = 2  # fn > 0, not visited yet
_SEEN = 3  # visited, in a component with no start vertex
_START = 4  # visited, in a component holding a start vertex


@dataclass(frozen=True)
class GridResult:
    """The answer of :func:`grid_connectivity`."""

    connected: bool
    """True iff a free start vertex and a free goal vertex share a free component."""
    vertices: int
    """Lattice vertices in the box, all evaluated."""
    free: int
    """Vertices with ``fn > 0``."""
    components: int
    """Connected components of the free vertices."""
    time: float
    """Wall seconds in total."""
    eval_time: float
    """Wall seconds spent enumerating vertices and evaluating ``fn``."""
    resolution: float
    """Lattice resolution λ."""
    seed: int
    """Seed of the lattice offset (as in :func:`nopath.certify`)."""
    start_vertices: int
    """Free vertices of the start's simplex used as sources."""
    goal_vertices: int
    """Free vertices of the goal's simplex used as targets."""
    enumerated: int
    """Points of the integer bounding box scanned (the memory footprint in bytes)."""

    def to_dict(self) -> dict:
        """JSON-serialisable form."""
        return {
            "connected": bool(self.connected),
            "vertices": int(self.vertices),
            "free": int(self.free),
            "components": int(self.components),
            "time": float(self.time),
            "eval_time": float(self.eval_time),
            "resolution": float(self.resolution),
            "seed": int(self.seed),
            "start_vertices": int(self.start_vertices),
            "goal_vertices": int(self.goal_vertices),
            "enumerated": int(self.enumerated),
        }


def _problem(scenario_or_fn, lower, upper, start, goal) -> Problem:
    """A :class:`Problem` from a problem, a scenario (name, path, Scenario) or a function."""
    if isinstance(scenario_or_fn, Problem | Scenario | str | Path):
        prob = as_problem(scenario_or_fn)
        if any(x is not None for x in (lower, upper, start, goal)):
            prob = Problem.from_function(
                prob.fn,
                prob.lower if lower is None else lower,
                prob.upper if upper is None else upper,
                prob.start if start is None else start,
                prob.goal if goal is None else goal,
                periodic=prob.periodic,
                names=prob.names,
                name=prob.name,
            )
    elif callable(scenario_or_fn):
        prob = Problem.from_function(scenario_or_fn, lower, upper, start, goal)
    else:
        raise InputError(
            "grid_connectivity needs a problem, a scenario (name, path or Scenario) or a "
            f"function fn(Q), got {type(scenario_or_fn).__name__}"
        )
    if prob.periodic.any():
        names = [n for n, p in zip(prob.joint_names, prob.periodic, strict=True) if p]
        raise InputError(
            f"{prob.name}: the dense lattice does not model continuous joints "
            f"({', '.join(names)}); bound them with the scenario's joint_limits"
        )
    return prob


def lattice_bounds(lattice: Lattice, lower: np.ndarray, upper: np.ndarray):
    """Integer bounding box ``(ymin, shape)`` of the box's image in lattice coordinates.

    It has a margin of one on every side, so every lattice neighbour ``y ± 1_S`` of an in-box
    vertex lies inside it (flat-index arithmetic never wraps).
    """
    d = lattice.dim
    corners = np.array(list(itertools.product(*zip(lower, upper, strict=True))), dtype=float)
    Yc = lattice.to_lattice(corners.reshape(-1, d))
    ymin = np.floor(Yc.min(axis=0)).astype(np.int64) - 1
    ymax = np.ceil(Yc.max(axis=0)).astype(np.int64) + 1
    return ymin, ymax - ymin + 1


def _neighbour_offsets(shape: np.ndarray) -> np.ndarray:
    """Flat-index offsets of ``±1_S`` for every nonempty ``S`` (C order)."""
    d = len(shape)
    strides = np.ones(d, dtype=np.int64)
    for i in range(d - 2, -1, -1):
        strides[i] = strides[i + 1] * shape[i + 1]
    offs = []
    for mask in range(1, 1 << d):
        o = int(sum(int(strides[i]) for i in range(d) if mask >> i & 1))
        offs.extend((o, -o))
    return np.array(offs, dtype=np.int64)


@njit(cache=True)
def _flood(status, sources, mark, offsets, queue):
    """BFS over free vertices from ``sources`` (flat indices, already free), marking ``mark``.

    Returns (vertices reached, queue) — the queue array may have grown.
    """
    head = 0
    tail = 0
    cap = queue.shape[0]
    count = 0
    for s in sources:
        if status[s] != _FREE:
            continue
        status[s] = mark
        count += 1
        if tail - head == cap:
            queue, head, tail, cap = _grow(queue, head, tail, cap)
        queue[tail % cap] = s
        tail += 1
    while head < tail:
        v = queue[head % cap]
        head += 1
        for o in offsets:
            w = v + o
            if status[w] == _FREE:
                status[w] = mark
                count += 1
                if tail - head == cap:
                    queue, head, tail, cap = _grow(queue, head, tail, cap)
                queue[tail % cap] = w
                tail += 1
    return count, queue


@njit(cache=True)
def _grow(queue, head, tail, cap):
    new = np.empty(2 * cap, dtype=queue.dtype)
    n = tail - head
    for i in range(n):
        new[i] = queue[(head + i) % cap]
    return new, 0, n, 2 * cap


@njit(cache=True)
def _count_rest(status, offsets, queue):
    """Number of components among the still-unvisited free vertices (marks them seen)."""
    comps = 0
    src = np.empty(1, dtype=np.int64)
    for v in range(status.shape[0]):
        if status[v] == _FREE:
            src[0] = v
            _, queue = _flood(status, src, _SEEN, offsets, queue)
            comps += 1
    return comps


def _evaluate_lattice(fn, lattice, lower, upper, ymin, shape, status):
    """Fill ``status`` (flat, C order over the bounding box): out / blocked / free.

    ``M`` is upper triangular, so ``x_1..x_{d-1}`` do not depend on ``y_0`` and ``x_0`` is affine
    in it: per row (fixed ``y_1..y_{d-1}``) the in-box vertices form an interval of ``y_0``. Rows
    are scanned, each interval is widened by one and the exact membership rule
    (:meth:`Lattice.to_cartesian`, closed box) decides, so only about the in-box vertices are
    generated.
    """
    d = lattice.dim
    strides = np.ones(d, dtype=np.int64)
    for i in range(d - 2, -1, -1):
        strides[i] = strides[i + 1] * shape[i + 1]
    n_rows = int(strides[0])  # points of the bounding box of axes 1..d-1
    a0 = lattice.resolution * float(lattice.matrix[0, 0])
    n_in = 0
    n_free = 0
    pending_idx: list[np.ndarray] = []
    pending_X: list[np.ndarray] = []
    pending = 0

    def flush():
        nonlocal n_in, n_free, pending
        if not pending:
            return
        idx = np.concatenate(pending_idx)
        X = np.concatenate(pending_X)
        pending_idx.clear()
        pending_X.clear()
        pending = 0
        values, _ = evaluate(fn, X)
        free = values > 0
        status[idx] = np.where(free, _FREE, _BLOCKED).astype(np.uint8)
        n_in += idx.shape[0]
        n_free += int(free.sum())

    for a in range(0, n_rows, _CHUNK):
        rows = np.arange(a, min(a + _CHUNK, n_rows), dtype=np.int64)
        T = np.zeros((rows.shape[0], d), dtype=np.int64)
        rem = rows.copy()
        for i in range(d - 1, 0, -1):
            T[:, i] = rem % shape[i] + ymin[i]
            rem //= shape[i]
        Xt = lattice.to_cartesian(T)  # x_0 at y_0 = 0, and the exact x_1..x_{d-1}
        ok = np.all((Xt[:, 1:] >= lower[1:]) & (Xt[:, 1:] <= upper[1:]), axis=1)
        if not ok.any():
            continue
        T, Xt, rows = T[ok], Xt[ok], rows[ok]
        lo = np.maximum(np.ceil((lower[0] - Xt[:, 0]) / a0) - 1, ymin[0]).astype(np.int64)
        hi = np.minimum(np.floor((upper[0] - Xt[:, 0]) / a0) + 1, ymin[0] + shape[0] - 1)
        count = np.maximum(hi.astype(np.int64) - lo + 1, 0)
        total = int(count.sum())
        if total == 0:
            continue
        r = np.repeat(np.arange(T.shape[0]), count)
        Y = T[r]
        Y[:, 0] = lo[r] + (np.arange(total) - np.repeat(np.cumsum(count) - count, count))
        X = lattice.to_cartesian(Y)
        inb = np.all((X >= lower) & (X <= upper), axis=1)
        flat = rows[r] + (Y[:, 0] - ymin[0]) * strides[0]
        pending_idx.append(flat[inb])
        pending_X.append(X[inb])
        pending += int(inb.sum())
        if pending >= _CHUNK:
            flush()
    flush()
    return n_in, n_free


def _cell_vertices(lattice, ymin, shape, status, name: str, q: np.ndarray) -> np.ndarray:
    """Flat indices of the free vertices of the lattice simplex containing ``q``."""
    base, order = lattice.locate(q[None, :])
    V = lattice.simplex_vertices(base, order)[0] - ymin
    flat = np.ravel_multi_index(tuple(V.T), tuple(int(s) for s in shape))
    flat = np.unique(flat[status[flat] == _FREE])
    if flat.size == 0:
        raise InputError(
            f"every vertex of the lattice simplex containing the {name} is in collision "
            f"or outside the box at resolution {lattice.resolution:g}: the grid cannot "
            "answer; refine the resolution"
        )
    return flat.astype(np.int64)


def grid_connectivity(
    scenario_or_fn,
    resolution: float = 0.1,
    seed: int = 0,
    lower=None,
    upper=None,
    start=None,
    goal=None,
    max_vertices: int = DEFAULT_MAX_VERTICES,
) -> GridResult:
    """Flood-fill the free lattice vertices of a box and answer start–goal connectivity.

    Args:
        scenario_or_fn: a :class:`~nopath.cspace.Problem`, a scenario (built-in name, path or
            :class:`~nopath.scenarios.Scenario`) or a function ``fn(Q)`` returning values
            (N,) or ``(values, ids)``.
        resolution: lattice resolution λ.
        seed: seed of the lattice offset (the same lattice as ``certify(..., seed=seed)``).
        lower, upper, start, goal: override the scenario's (required for a function).
        max_vertices: refuse (InputError) when the integer bounding box holds more points.

    Returns:
        A :class:`GridResult`; see the module docstring for the exact rules.
    """
    t0 = _time.perf_counter()
    prob = _problem(scenario_or_fn, lower, upper, start, goal)
    fn, lower, upper, start, goal = prob.fn, prob.lower, prob.upper, prob.start, prob.goal
    d = prob.dim
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError(f"seed must be an integer, got {seed!r}")
    lattice = Lattice.create(d, resolution, seed=int(seed))
    ymin, shape = lattice_bounds(lattice, lower, upper)
    total = math.prod(int(s) for s in shape)
    if total > max_vertices:
        in_box = float(np.prod(upper - lower)) / (
            lattice.resolution**d * math.sqrt(2.0**d / (d + 1))
        )
        raise InputError(
            f"the dense lattice at resolution {lattice.resolution:g} in d={d} needs "
            f"{total:.3g} enumerated points (about {in_box:.3g} inside the box), more than "
            f"max_vertices={max_vertices:.3g}; use a coarser resolution or raise max_vertices"
        )
    status = np.zeros(total, dtype=np.uint8)
    n_in, n_free = _evaluate_lattice(fn, lattice, lower, upper, ymin, shape, status)
    t_eval = _time.perf_counter() - t0

    src = _cell_vertices(lattice, ymin, shape, status, "start", start)
    dst = _cell_vertices(lattice, ymin, shape, status, "goal", goal)
    offsets = _neighbour_offsets(shape)
    queue = np.empty(1 << 12, dtype=np.int64)
    comps = 0
    one = np.empty(1, dtype=np.int64)
    for s in src:
        if status[s] == _FREE:
            one[0] = s
            _, queue = _flood(status, one, _START, offsets, queue)
            comps += 1
    connected = bool(np.any(status[dst] == _START))
    comps += int(_count_rest(status, offsets, queue))
    return GridResult(
        connected=connected,
        vertices=n_in,
        free=n_free,
        components=comps,
        time=_time.perf_counter() - t0,
        eval_time=t_eval,
        resolution=lattice.resolution,
        seed=int(seed),
        start_vertices=int(src.size),
        goal_vertices=int(dst.size),
        enumerated=total,
    )
