"""Frontier tracing of the zero set of ``fn`` over the Coxeter triangulation (paper, Alg. 2–3).

Multi-source breadth-first search over *crossing edges* (``docs/architecture.md`` §3): two
crossing edges are adjacent iff they share a triangle. Each seed locates its simplex; that
simplex's crossing edges form layer 0 under the seed's label. Layer ``k+1`` is every crossing
edge adjacent to layer ``k`` that is not in layers ``k−1`` or ``k`` (the reduced visited set: in
a BFS, neighbours of layer ``k`` lie in layers ``k−1..k+1``), so memory follows the frontier,
not the manifold. When two searches meet on an edge (or an edge finds a visited neighbour under
another label) their labels are united (union-find over seed indices).

Domain rule: a vertex is in the box iff its Cartesian point lies in the closed box
``[lower, upper]``; an edge is traced iff both endpoints are in the box. ``fn`` is never
evaluated outside the box. A triangle of a traced edge whose third vertex lies outside the box
always has a crossing edge leaving the box (sign rule), so that is what sets
``reaches_boundary``, and the faces of the box that vertex lies beyond set
``TracedComponent.faces``.

Everything per layer is batched: one pass finds every triangle's third vertex and its cache
slot, ``fn`` runs on the uncached vertices in chunks, a second pass picks each triangle's other
crossing edge and tests it against the visited set, and a serial pass deduplicates and unites
in slot order (deterministic).

With ``TraceConfig.focus`` the search is best-first instead: found edges wait in a pool
(:mod:`nopath.triangulation._focus`) and each layer expands the part nearest to the targets; a
pool that drains gives the same edges, components and unions (only the order differs).

A large layer is expanded in chunks of consecutive frontier edges (at most
``TraceConfig.layer_chunk_slots`` triangles each, three passes per chunk), so the scratch
arrays stay bounded and the budgets are checked between chunks, not only between layers.
Chunking does not change the result: chunks run in slot order, an edge a chunk finds in the
next layer (added by an earlier chunk) is a union exactly as the serial pass would have made
it, and before the first chunk a counting pass over the whole layer makes room in the vertex
cache exactly as one pass over the layer would (so the cache evicts the same entries and
``fn`` sees the same points). Memory is accounted from the exact ``nbytes`` of the tracer's
arrays: before each large allocation the bytes held plus the bytes about to be allocated are
compared with ``TraceConfig.max_memory_bytes``.
"""

from __future__ import annotations

import functools
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from nopath.errors import InputError
from nopath.triangulation import _focus
from nopath.triangulation import _kernels as _k
from nopath.triangulation.lattice import Lattice, LatticeBox, crosses, simplex_edges, triangle_table

#: Vertex-cache entries unused for more than this many layers may be dropped (only when the
#: table is rebuilt); larger keeps more values and saves re-evaluations, at some memory.
_CACHE_WINDOW_LAYERS = 3
_MIN_SHIFT_CAP = 10  # smallest hash table: 2^10 slots
#: Batches smaller than this run the serial build of a kernel (thread start-up dominates).
_PARALLEL_MIN = 16_384
#: Fraction of the machine's memory the tracer may hold by default (``max_memory_bytes``).
_DEFAULT_MEMORY_FRACTION = 0.5


@functools.cache
def physical_memory_bytes() -> int | None:
    """The machine's memory in bytes (``os.sysconf``), lowered to the cgroup v2 limit
    (``/sys/fs/cgroup/memory.max``) when one is set; None when it cannot be read."""
    try:
        total = int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None
    if total <= 0:
        return None
    try:
        with open("/sys/fs/cgroup/memory.max") as fh:
            text = fh.read().strip()
        if text != "max" and 0 < int(text) < total:
            total = int(text)
    except (OSError, ValueError):
        pass
    return total


def default_max_memory_bytes() -> int | None:
    """Default ``TraceConfig.max_memory_bytes``: half of :func:`physical_memory_bytes`
    (None, no limit, when the machine's memory cannot be read)."""
    total = physical_memory_bytes()
    return None if total is None else int(total * _DEFAULT_MEMORY_FRACTION)


#: Allocations smaller than this draw on a credit (see ``_Tracer._need``) instead of a full
#: check against ``max_memory_bytes``; they cost more to account for than they weigh.
_SMALL_ALLOC = 1 << 16
_SMALL_CREDIT = 1 << 20


class _MemoryBudget(Exception):
    """Raised inside the tracer when the next allocation would pass ``max_memory_bytes``."""


def _nbytes(a: np.ndarray) -> int:
    """Bytes held by ``a``: its base array's when it is a view (a view keeps the base alive)."""
    return int((a if a.base is None else a.base).nbytes)


@dataclass(frozen=True)
class TraceProgress:
    """Snapshot passed to ``TraceConfig.progress`` after each layer."""

    layer: int
    """Index of the layer just produced (0 = the seeds' edges)."""
    edges: int
    """Crossing edges traced so far (all layers)."""
    frontier: int
    """Edges in the layer just produced (to be expanded next)."""
    elapsed: float
    """Seconds since the trace started."""
    fn_evals: int
    """Configurations passed to ``fn`` so far."""


class LayerStats(NamedTuple):
    """One BFS layer of a trace (``TraceResult.layer_stats``), recorded after the layer's edges
    are counted and before it is expanded (an immutable record; a named tuple, cheap to make
    once per layer)."""

    layer: int
    """Layer index (0 = the seeds' edges)."""
    layer_edges: int
    """Crossing edges in this layer."""
    total_edges: int
    """Crossing edges in layers ``0..layer`` (``TraceResult.edges`` after the last layer)."""
    fn_evals: int
    """Configurations passed to ``fn`` so far (everything needed to produce and count this
    layer, refinement included)."""
    elapsed: float
    """Seconds since the trace started."""
    memory_bytes: int
    """Bytes held by the tracer at that point, summed from array ``nbytes`` (not an OS
    reading): vertex cache and visited-edge hash tables, this layer's frontier arrays (keys,
    labels, endpoint values), the per-seed arrays and, with ``stream``, the streamed edges."""
    complete: bool = True
    """False for a last layer a budget cut short while it was being produced (only the edges
    found by the chunks expanded before the stop)."""


@dataclass(frozen=True)
class TraceConfig:
    """Budgets and options of :func:`trace_components`."""

    max_edges: int = 50_000_000
    """Stop once more than this many edges are traced while some remain to be expanded, and
    mark the result incomplete ("max_edges"). Checked after layer 0 and after every chunk of a
    layer's expansion (see ``layer_chunk_slots``), so the count passes it by at most the new
    edges of one chunk (at most ``layer_chunk_slots``; layer 0, the seeds' edges, counts
    whole). The edges found before the stop are kept (counted, streamed, in components)."""
    max_seconds: float = math.inf
    """Stop after this wall time and mark the result incomplete ("max_seconds"); checked after
    every chunk of a layer's expansion, so it is passed by at most one chunk's work (and one
    layer's counting). The edges found before the stop are kept."""
    max_memory_bytes: int | None = field(default_factory=default_max_memory_bytes)
    """Most bytes the tracer's arrays may hold at once (hash tables, frontier, scratch of a
    chunk, a table being rebuilt, fn's input and output arrays, streamed edges counted twice
    for their final concatenation; ``fn``'s own temporaries are not seen). Before each large
    allocation the bytes held plus those about to be allocated are compared with it; when
    they would pass it, or an allocation raises ``MemoryError``, tracing stops cleanly with
    ``incomplete="max_memory"`` (the edges of a layer still being produced are dropped).
    Default: half of the machine's memory (:func:`default_max_memory_bytes`, read once);
    None: no limit (a ``MemoryError`` still stops cleanly)."""
    layer_chunk_slots: int = 1 << 21
    """Most triangle slots (frontier edges times their triangles) a layer expands at once. A
    larger layer is expanded in consecutive chunks of frontier edges, with the budgets checked
    between chunks; the result does not depend on it. A chunk's scratch is about 32 bytes a
    slot plus 16 per new edge, so the default (2 Mi slots) keeps it near 64–100 MiB."""
    refine: bool = False
    """Refine each crossing point by regula falsi on ``fn`` (``refine_iters`` extra evaluations
    per edge, counted in ``fn_evals``); the obstacle id is then ``fn``'s at the refined point."""
    refine_iters: int = 6
    """Regula-falsi iterations when ``refine``."""
    stream: bool = False
    """Keep every crossing edge (key, crossing point, obstacle id, component) in the result.
    Off by default: memory then stays bounded by the frontier."""
    chunk_size: int = 1 << 16
    """Most configurations per ``fn`` call."""
    progress: Callable[[TraceProgress], None] | None = None
    """Called once per layer with a :class:`TraceProgress`."""
    stop: Callable[[np.ndarray], str | None] | None = None
    """Called once per layer with the current component of every seed ((K,) int64: the
    smallest seed index of its union-find set, -1 if the seed owns no crossing edge). A
    returned string stops tracing early; it is reported as ``TraceResult.stopped`` (the
    caller decided the rest cannot change its answer, so the result is not incomplete)."""
    full_visited: bool = False
    """Keep every traced edge in the visited set instead of the last two layers (a check of
    the reduced visited set; results are identical, memory grows with the manifold)."""
    focus: Callable[[np.ndarray], np.ndarray] | None = None
    """Steer the search toward joining seeds' sets (best-first instead of breadth-first), for
    callers whose ``stop`` waits for sets to meet. Called once per layer while focusing (from
    ``focus_after`` edges on) with the seeds' current components (as ``stop``), it returns the
    indices of the *target* seeds (an empty array: none). While the targets lie in two or more sets
    and more than ``focus_batch`` edges wait to be expanded, each layer expands, for each set
    holding a target, its share of ``max(focus_batch, edges traced / 128)`` waiting edges of that
    set, those whose midpoints are nearest to a target seed of another set (measured when first
    needed); the other edges wait for a later layer. Once a target set has nothing left to expand
    (it is a whole component, so ``stop`` can no longer be waiting for it to meet another), focus is
    over and the rest of the trace is breadth-first; while fewer than two sets hold targets, every
    waiting edge is expanded. Only the order changes: a trace that runs to its end finds the same
    edges, components, faces, obstacle counts and unions as without ``focus`` (``layers``,
    ``layer_stats``, the stream's order and ``fn_evals`` may differ); one cut short holds a
    different part. From the first layer that leaves edges waiting, the visited set and the vertex
    cache keep everything found from then on (as ``full_visited``), so memory grows with the traced
    part of the manifold."""
    focus_batch: int = 20_000
    """Smallest number of edges a focused layer expands (see ``focus``)."""
    focus_after: int = 1_000_000
    """``focus`` starts once this many edges are traced: a smaller trace is breadth-first
    throughout (about a second of tracing on two cores; it would gain little and pay for the
    larger tables)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.max_edges, int | np.integer) and self.max_edges >= 0):
            raise InputError(f"max_edges must be an integer >= 0, got {self.max_edges!r}")
        if not (self.max_seconds > 0):
            raise InputError(f"max_seconds must be > 0, got {self.max_seconds!r}")
        if not (isinstance(self.refine_iters, int | np.integer) and self.refine_iters >= 1):
            raise InputError(f"refine_iters must be an integer >= 1, got {self.refine_iters!r}")
        if not (isinstance(self.chunk_size, int | np.integer) and self.chunk_size >= 1):
            raise InputError(f"chunk_size must be an integer >= 1, got {self.chunk_size!r}")
        m = self.max_memory_bytes
        if m is not None and not (isinstance(m, int | np.integer) and m >= 1):
            raise InputError(f"max_memory_bytes must be None or an integer >= 1, got {m!r}")
        c = self.layer_chunk_slots
        if not (isinstance(c, int | np.integer) and c >= 1):
            raise InputError(f"layer_chunk_slots must be an integer >= 1, got {c!r}")
        b = self.focus_batch
        if not (isinstance(b, int | np.integer) and b >= 1):
            raise InputError(f"focus_batch must be an integer >= 1, got {b!r}")
        a = self.focus_after
        if not (isinstance(a, int | np.integer) and a >= 0):
            raise InputError(f"focus_after must be an integer >= 0, got {a!r}")
        if self.focus is not None and not callable(self.focus):
            raise InputError(f"focus must be None or callable, got {self.focus!r}")


@dataclass(frozen=True, eq=False)
class TracedComponent:
    """One traced boundary component (a union of seeds' searches)."""

    id: int
    """Index into ``TraceResult.components``."""
    edges: int
    """Crossing edges in this component."""
    obstacle_ids: np.ndarray
    """(k,) int64 sorted unique obstacle ids seen at its crossings (empty if fn gives no ids;
    negative ids are taken to mean "no obstacle" and not recorded)."""
    obstacle_counts: np.ndarray
    """(k,) int64 crossings per obstacle id, aligned with ``obstacle_ids``."""
    seeds: np.ndarray
    """(s,) int64 indices of the input seeds absorbed by this component, increasing."""
    reaches_boundary: bool
    """Some crossing edge adjacent to the component leaves the box (not traced); equals
    ``faces != 0``."""
    faces: int = 0
    """Box faces the component reaches, as a bitmask: bit ``2*i`` is set when one of its
    triangles (a traced edge plus a third lattice vertex) has its third vertex below
    ``lower[i]``, bit ``2*i + 1`` when above ``upper[i]`` (coordinate ``i`` of the vertex's
    Cartesian point; a vertex beyond a corner sets several bits). Such a triangle's other
    crossing edge leaves the box through that side. The triangles looked at are those of the
    expanded edges, plus, for each seed with a traced edge, its located simplex (every vertex
    triple of a simplex is a lattice triangle, so an out-of-box vertex of a seed simplex that
    has a traced edge sets its bits from layer 0 on, even if a budget stops the trace before
    layer 0 is expanded; for a complete trace this adds nothing the expansion does not find)."""


@dataclass(frozen=True, eq=False)
class TraceResult:
    """What :func:`trace_components` found."""

    components: tuple[TracedComponent, ...]
    """Components, ordered by their smallest seed index."""
    seed_component: np.ndarray
    """(K,) int64 component index per seed; -1 if the seed is outside the box or its simplex
    has no crossing edge inside the box."""
    edges: int
    """Total crossing edges traced (each counted once)."""
    fn_evals: int
    """Configurations passed to ``fn`` (each vertex once while cached; refinement included)."""
    layers: int
    """BFS layers produced (0 if no seed had a crossing edge)."""
    peak_frontier: int
    """Largest layer."""
    incomplete: str | None
    """None, or the budget that stopped the trace ("max_edges", "max_seconds",
    "max_memory")."""
    elapsed: float
    """Wall seconds."""
    edge_keys: np.ndarray | None = None
    """With ``stream``: (E,) int64 edge keys (see ``LatticeBox``), in BFS order; else None."""
    points: np.ndarray | None = None
    """With ``stream``: (E, d) float64 crossing points."""
    point_obstacle: np.ndarray | None = None
    """With ``stream``: (E,) int64 obstacle id at each crossing (-1 when fn gives none)."""
    edge_component: np.ndarray | None = None
    """With ``stream``: (E,) int64 final component index of each edge."""
    stopped: str | None = None
    """None, or the reason ``TraceConfig.stop`` gave for stopping early."""
    layer_stats: tuple[LayerStats, ...] = ()
    """One :class:`LayerStats` per layer counted in ``edges``, in order."""
    peak_memory_bytes: int = 0
    """Most bytes the tracer's arrays held at once, as accounted for ``max_memory_bytes``
    (array ``nbytes`` at each large allocation, scratch and tables being rebuilt included;
    ``fn``'s own temporaries and small Python objects not)."""


class _Evaluator:
    """Calls ``fn`` in chunks, checks its output, counts evaluations."""

    def __init__(self, fn, chunk_size: int):
        self.fn = fn
        self.chunk = int(chunk_size)
        self.evals = 0
        self.has_ids = False

    def __call__(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = X.shape[0]
        vals = np.empty(n, dtype=np.float64)
        ids = np.full(n, -1, dtype=np.int64)
        for a in range(0, n, self.chunk):
            b = min(n, a + self.chunk)
            out = self.fn(X[a:b])
            if isinstance(out, tuple):
                if len(out) != 2:
                    raise InputError("fn must return values or a (values, obstacle_ids) pair")
                v, o = out
                o = np.asarray(o)
                if o.shape != (b - a,):
                    raise InputError(f"fn's obstacle ids must have shape ({b - a},), got {o.shape}")
                ids[a:b] = o
                self.has_ids = True
            else:
                v = out
            v = np.asarray(v, dtype=np.float64)
            if v.shape != (b - a,):
                raise InputError(f"fn's values must have shape ({b - a},), got {v.shape}")
            if np.isnan(v).any():
                raise InputError("fn returned NaN; the sign rule needs a value at every point")
            vals[a:b] = v
        self.evals += n
        return vals, ids


def _build(kernel: str, n: int):
    """The threaded build of a batched kernel for ``n >= _PARALLEL_MIN`` items, else its serial
    build (``<kernel>_serial``)."""
    return getattr(_k, kernel if n >= _PARALLEL_MIN else kernel + "_serial")


def _clear_keys(tab: np.ndarray) -> None:
    """Column 0 of a new hash table = -1 (empty), threaded for a large table."""
    _build("clear_keys", tab.shape[0])(tab)


def _shift_for(n_items: int) -> int:
    """Hash shift for a table of at least 4·n_items slots (load <= 1/4 after a rebuild)."""
    bits = max(_MIN_SHIFT_CAP, int(max(1, 4 * n_items) - 1).bit_length())
    return 64 - bits


@functools.cache
def _reverse_triangles(dim: int) -> tuple[np.ndarray, np.ndarray]:
    """``(rev_near, rev_far)`` (T,) int64: for triangle row ``t`` of the triangle table, its
    index among the rows of its near edge's mask and of its far edge's mask (the same triangle
    seen from the other edge; see the ``done`` masks in ``_kernels``)."""
    tab = triangle_table(dim)
    index = {}
    for m in range(1, 1 << dim):
        for t in range(tab.start[m], tab.start[m + 1]):
            index[(m, tuple(tab.w_offset[t].tolist()))] = t - tab.start[m]
    bits = (np.arange(1 << dim, dtype=np.int64)[:, None] >> np.arange(dim)) & 1
    rev_near = np.empty(tab.w_offset.shape[0], np.int64)
    rev_far = np.empty(tab.w_offset.shape[0], np.int64)
    for s in range(1, 1 << dim):
        for t in range(tab.start[s], tab.start[s + 1]):
            # seen from the near edge (through u and w) the third vertex is u + 1_S, from the
            # far edge (through u + 1_S and w) it is u
            third = tuple((bits[s] - tab.near_offset[t]).tolist())
            rev_near[t] = index[(int(tab.near_mask[t]), third)]
            rev_far[t] = index[(int(tab.far_mask[t]), tuple((-tab.far_offset[t]).tolist()))]
    rev_near.setflags(write=False)
    rev_far.setflags(write=False)
    return rev_near, rev_far


def _unique_inverse(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(x, return_inverse=True)`` for (n,) non-negative ints; a lookup table when
    they are small (obstacle ids: one pass instead of a sort, once per layer)."""
    if x.size == 0 or x.max() > 4 * x.size + 4096:
        return np.unique(x, return_inverse=True)
    uniq = np.flatnonzero(np.bincount(x))
    lut = np.empty(int(uniq[-1]) + 1, np.int64)
    lut[uniq] = np.arange(uniq.size)
    return uniq, lut[x]


def _unique_counts(x: np.ndarray, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(x, return_counts=True)`` for (n,) ints in ``[0, bound)``; a bincount when
    ``bound`` is small."""
    if bound > 4 * x.size + 4096:
        return np.unique(x, return_counts=True)
    c = np.bincount(x, minlength=bound)
    cells = np.flatnonzero(c)
    return cells, c[cells]


class _Tracer:
    def __init__(self, fn, lattice: Lattice, box: LatticeBox, config: TraceConfig, n_seeds: int):
        self.lat = lattice
        self.box = box
        self.cfg = config
        self.ev = _Evaluator(fn, config.chunk_size)
        d = lattice.dim
        self.d = d
        tab = triangle_table(d)
        self.start = np.ascontiguousarray(tab.start)
        self.ntri = np.diff(self.start)  # per mask (index 0 = empty mask)
        self.w_off = np.ascontiguousarray(tab.w_offset)
        weights = np.int64(1) << box.shifts

        def vdelta(off):
            return off @ weights if off.size else np.zeros(0, np.int64)

        masks_near = tab.near_mask
        masks_far = tab.far_mask
        own_mask = np.repeat(np.arange(len(self.ntri), dtype=np.int64), self.ntri)
        self.w_dk = vdelta(tab.w_offset)
        self.near_dk = (vdelta(tab.near_offset) << d) + masks_near - own_mask
        self.far_dk = (vdelta(tab.far_offset) << d) + masks_far - own_mask
        self.rev_near, self.rev_far = _reverse_triangles(d)
        bitvec = (np.arange(1 << d, dtype=np.int64)[:, None] >> np.arange(d)) & 1
        self.mask_dk = bitvec @ weights
        # (2^d, d) half of each edge direction, Cartesian: base vertex + this = midpoint
        self.half_step = 0.5 * float(lattice.resolution) * (bitvec @ lattice.matrix.T)
        self.shifts = np.ascontiguousarray(box.shifts)
        self.fmask = (np.int64(1) << box.bits) - 1
        self.origin = np.ascontiguousarray(box.origin)
        self.mat = np.ascontiguousarray(lattice.matrix)
        self.lam = float(lattice.resolution)
        self.off = np.ascontiguousarray(lattice.offset)
        self.lo = np.ascontiguousarray(box.lower)
        self.hi = np.ascontiguousarray(box.upper)
        # Interior fast path of pass A: an edge base this far inside the box has all its
        # triangles' third vertices inside. The margin covers the rounding of to_cartesian
        # (a few ulps of the largest term) many times over.
        reach = np.zeros(d)
        if len(self.w_off):
            reach = np.abs(self.w_off @ self.mat.T).max(axis=0) * self.lam
        ymax = np.maximum(np.abs(box.origin), np.abs(box.origin + box.extent)).max()
        scale = self.lam * np.abs(self.mat).sum(axis=1).max() * ymax + np.abs(self.off).max()
        margin = 1e-9 * (1.0 + scale + np.abs(self.lo).max() + np.abs(self.hi).max())
        self.inner_lo = self.lo + reach + margin
        self.inner_hi = self.hi - reach - margin
        # per seed (= label): union-find, whether it owns an edge, edges, faces, obstacles
        K = int(n_seeds)
        if K >= 1 << 31:  # labels share an int64 with the layer in the visited table
            raise InputError(f"at most 2^31 - 1 seeds, got {K}")
        self.K = K
        self.parent = np.arange(K, dtype=np.int64)
        self.seed_has_edge = np.zeros(K, bool)
        self.label_edges = np.zeros(K, np.int64)
        self.label_faces = np.zeros(K, np.int64)
        self.obs_index: dict[int, int] = {}
        self.obs_counts = np.zeros((K, 0), np.int64)
        self.seed_bytes = sum(
            a.nbytes for a in (self.parent, self.seed_has_edge, self.label_edges, self.label_faces)
        )
        # memory accounting (array nbytes); the tables come from ``alloc_tables``
        self.budget = config.max_memory_bytes
        self.peak = 0
        self._credit = 0
        self.vtab = self.vval = self.vobs = None
        self.etab = None
        self.table_bytes = 0
        self.frontier: list[np.ndarray] = []  # arrays of the layer being counted or expanded
        self.tmp: list[np.ndarray] = []  # scratch alive inside ``expand``
        self.streamed: list[tuple[np.ndarray, ...]] = []
        self.stream_bytes = 0
        # ``focus``: the first layer that left edges waiting (None: plain BFS so far). From
        # then on every visited edge of layers >= keep_from - 1 counts (``full``): a layer-k
        # BFS edge has neighbours in layers k-1..k+1 only, and every edge found later lies
        # beyond layer keep_from.
        self.keep_from: int | None = None
        self.full = bool(config.full_visited)

    def alloc_tables(self) -> None:
        shift = _shift_for(256)
        self._need((1 << (64 - shift)) * 56)  # vertex cache 32, visited table 24 bytes a slot
        self._new_vcache(shift)
        self._new_etable(shift)

    # -- memory accounting ---------------------------------------------------------------
    # The arrays held come in groups: hash tables (``table_bytes``, kept up to date), per-seed
    # arrays, the current layer's arrays (``frontier``), the scratch of ``expand`` (``tmp``)
    # and the streamed edges (``stream_bytes``). With ``stream`` a layer's keys and labels
    # belong to the stream once counted.
    def held_bytes(self) -> int:
        """Bytes of every array the tracer holds now (a view counts its base)."""
        b = self.seed_bytes + self.obs_counts.nbytes + self.stream_bytes + self.table_bytes
        for a in self.frontier:
            b += (a if a.base is None else a.base).nbytes
        for a in self.tmp:
            b += (a if a.base is None else a.base).nbytes
        self.peak = max(self.peak, b)
        return int(b)

    def _need(self, extra: int) -> None:
        """Account for ``extra`` bytes about to be allocated; raise ``_MemoryBudget`` when the
        bytes held, plus those, plus the streamed edges' final concatenation, pass the budget.

        Small allocations (under ``_SMALL_ALLOC``) draw on a credit of at most
        ``_SMALL_CREDIT`` bytes below the budget, renewed at every full check, so that small
        layers are not slowed by the accounting: the budget is never passed, and the peak
        misses at most the credit.
        """
        if extra < _SMALL_ALLOC and extra <= self._credit:
            self._credit -= extra
            return
        total = self.held_bytes() + int(extra)
        room = _SMALL_CREDIT
        if self.budget is not None:
            room = self.budget - total - self.stream_bytes
            if room < 0:
                raise _MemoryBudget
        self.peak = max(self.peak, total)
        self._credit = min(room, _SMALL_CREDIT)

    # -- tables --------------------------------------------------------------------------
    @staticmethod
    def _vcache_arrays(shift: int):
        """Vertex cache: rows ``[key << 1 | inside, stamp]``, values, obstacle ids (32 bytes a
        slot)."""
        cap = 1 << (64 - shift)
        tab = np.empty((cap, 2), np.int64)
        _clear_keys(tab)
        return tab, np.empty(cap, np.float64), np.empty(cap, np.int64)

    @staticmethod
    def _etable_arrays(shift: int) -> np.ndarray:
        """Visited table: rows ``[key, layer << 32 | label, done]`` (24 bytes a slot)."""
        tab = np.empty((1 << (64 - shift), 3), np.int64)
        _clear_keys(tab)
        return tab

    def _new_vcache(self, shift: int) -> None:
        self.vshift = shift
        self.vtab, self.vval, self.vobs = self._vcache_arrays(shift)
        self.vcount = 0
        self._table_sizes()

    def _new_etable(self, shift: int) -> None:
        self.eshift = shift
        self.etab = self._etable_arrays(shift)
        self.ecount = 0
        self._table_sizes()

    def _table_sizes(self) -> None:
        tables = (self.vtab, self.vval, self.vobs, self.etab)
        self.table_bytes = sum(t.nbytes for t in tables if t is not None)

    def _reserve_vcache(self, extra: int, layer: int) -> bool:
        """Make room for ``extra`` inserts; returns True when the table was rebuilt."""
        if 2 * (self.vcount + extra) <= self.vtab.shape[0]:
            return False
        min_stamp = layer - _CACHE_WINDOW_LAYERS
        if self.keep_from is not None:  # focused: edges wait, their endpoints must stay
            min_stamp = self.keep_from - _CACHE_WINDOW_LAYERS
        live = _k.count_live(self.vtab, min_stamp)
        shift = min(self.vshift, _shift_for(live + extra))
        self._need(32 << (64 - shift))
        new = self._vcache_arrays(shift)
        self.vcount = _k.rebuild_vertex_cache(
            self.vtab, self.vval, self.vobs, min_stamp, *new, shift
        )
        self.vtab, self.vval, self.vobs = new
        self.vshift = shift
        self._table_sizes()
        return True

    def _reserve_etable(self, extra: int, layer: int) -> None:
        if 2 * (self.ecount + extra) <= self.etab.shape[0]:
            return
        if self.cfg.full_visited:
            min_layer = -1
        elif self.keep_from is not None:
            min_layer = self.keep_from - 1
        else:
            min_layer = layer - 1
        live = _k.count_live_edges(self.etab, min_layer)
        shift = min(self.eshift, _shift_for(live + extra))
        self._need(24 << (64 - shift))
        new = self._etable_arrays(shift)
        self.ecount = _k.rebuild_edge_table(self.etab, min_layer, new, shift)
        self.etab = new
        self.eshift = shift
        self._table_sizes()

    def _insert_vertices(self, wslot, wkey, layer: int, n_miss: int) -> None:
        """Insert the ``-2`` slots' vertices (``n_miss`` of them), evaluate fn on the new ones."""
        self._need(wslot.shape[0] + 24 * n_miss)
        slots = np.flatnonzero(wslot == -2)  # a vectorised scan; the inserts are serial
        new_idx = np.empty(n_miss, np.int64)
        new_keys = np.empty(n_miss, np.int64)
        n_new = _k.insert_missing(
            slots, wslot, wkey, self.vtab, self.vshift, layer, new_idx, new_keys
        )
        del slots
        self.vcount += n_new
        if n_new:
            # X, fn's values and ids
            self._need((8 * self.d + 16) * n_new)
            X = np.empty((n_new, self.d), np.float64)
            _build("vertex_points", n_new)(
                new_keys[:n_new], self.d, self.shifts, self.fmask, self.origin, self.mat,
                self.lam, self.off, X,
            )  # fmt: skip
            vals, ids = self.ev(X)
            _k.store_values(new_idx[:n_new], vals, ids, self.vtab, self.vval, self.vobs)

    def _insert_edges(
        self, cand, hitlab, fkeys, slot_off, flabel, new_layer: int, n_cand: int, tri: bool = True
    ):
        """Pass C on candidates ``cand`` (``n_cand`` of them ``>= 0``), the slots of the
        frontier edges ``fkeys`` (``tri``; False: no triangles, the seed layer)."""
        self._reserve_etable(n_cand, new_layer - 1)
        self._need(16 * n_cand)
        keys = np.empty(n_cand, np.int64)
        labels = np.empty(n_cand, np.int64)
        n = _k.insert_candidates(
            cand, hitlab, fkeys, slot_off, flabel, self.d, self.start, self.near_dk,
            self.rev_near, self.rev_far, tri, self.parent, self.etab, self.eshift, new_layer,
            self.full, keys, labels,
        )  # fmt: skip
        self.ecount += n
        return keys[:n], labels[:n]

    def _endpoint_values(self, keys, layer: int):
        n = keys.shape[0]
        self._need(32 * n)
        fa = np.empty(n, np.float64)
        fb = np.empty(n, np.float64)
        oa = np.empty(n, np.int64)
        ob = np.empty(n, np.int64)
        missing = _build("endpoint_values", n)(
            keys, self.d, self.mask_dk, self.vtab, self.vval, self.vobs, self.vshift, layer,
            fa, fb, oa, ob,
        )  # fmt: skip
        if missing:  # pragma: no cover - an internal invariant
            raise RuntimeError(f"tracer bug: {missing} edge endpoints missing from the cache")
        return fa, fb, oa, ob

    # -- layers --------------------------------------------------------------------------
    def seed_layer(self, seeds: np.ndarray):
        """Layer 0: the crossing edges (inside the box) of every seed's simplex.

        The box faces beyond the out-of-box vertices of a seed simplex that has a traced edge
        go to the seed's label (see ``TracedComponent.faces``).
        """
        d, K = self.d, seeds.shape[0]
        lat, box = self.lat, self.box
        self._need(K * (d + 1) * (32 * d + 64))
        seed_in = np.all((seeds >= box.lower) & (seeds <= box.upper), axis=1)
        base, order = lat.locate(seeds)
        V = lat.simplex_vertices(base, order)  # (K, d+1, d)
        X = lat.to_cartesian(V.reshape(-1, d))
        bit = np.int64(1) << (2 * np.arange(d, dtype=np.int64))
        vfaces = ((X < box.lower) * bit + (X > box.upper) * (bit << 1)).sum(axis=1)
        vfaces = vfaces.astype(np.int64).reshape(K, d + 1)
        vin = (vfaces == 0) & seed_in[:, None]  # == box.contains (same floats)
        vals = np.zeros((K, d + 1), np.float64)
        if vin.any():
            vkeys = box.pack_vertices(V[vin])
            wslot = np.full(vkeys.shape[0], -2, np.int64)
            self._reserve_vcache(vkeys.shape[0], 0)
            self._insert_vertices(wslot, vkeys, 0, vkeys.shape[0])
            vals[vin] = self.vval[wslot]
        first, masks = simplex_edges(order)
        pairs = [(i, j) for i in range(d + 1) for j in range(i + 1, d + 1)]
        second = np.array([j for _, j in pairs], dtype=np.int64)
        ok = vin[:, first] & vin[:, second] & crosses(vals[:, first], vals[:, second])
        rows, cols = np.nonzero(ok)  # row-major: by seed, then pair
        keys = box.pack_edges(V[rows, first[cols]], masks[rows, cols])
        self.seed_has_edge[rows] = True
        self.label_faces |= np.where(self.seed_has_edge, np.bitwise_or.reduce(vfaces, axis=1), 0)
        slot_off = np.arange(keys.shape[0] + 1, dtype=np.int64)
        hitlab = np.full(keys.shape[0], -1, np.int64)
        n = keys.shape[0]
        return self._insert_edges(keys, hitlab, keys, slot_off, rows.astype(np.int64), 0, n, False)

    def _chunk_bounds(self, slot_off: np.ndarray) -> list[int]:
        """Frontier rows ``[b[c], b[c+1])`` of each chunk: consecutive edges with at most
        ``layer_chunk_slots`` slots together (at least one edge)."""
        n = slot_off.shape[0] - 1
        cap = int(self.cfg.layer_chunk_slots)
        bounds = [0]
        while bounds[-1] < n:
            a = bounds[-1]
            b = int(np.searchsorted(slot_off, slot_off[a] + cap, side="right")) - 1
            bounds.append(max(b, a + 1))
        return bounds

    def edge_midpoints(self, keys: np.ndarray) -> np.ndarray:
        """(n, d) Cartesian midpoints of edges (for ``focus``: rounding does not matter)."""
        n = keys.shape[0]
        self._need(8 * self.d * n)
        X = np.empty((n, self.d), np.float64)
        _build("vertex_points", n)(
            keys >> self.d, self.d, self.shifts, self.fmask, self.origin, self.mat, self.lam,
            self.off, X,
        )  # fmt: skip
        X += self.half_step[keys & ((1 << self.d) - 1)]
        return X

    def done_masks(self, keys: np.ndarray) -> np.ndarray:
        """(n,) the ``done`` masks of a produced layer's edges (see ``_kernels``)."""
        self._need(8 * keys.shape[0])
        out = np.empty(keys.shape[0], np.int64)
        _k.gather_done(keys, self.etab, self.eshift, out)
        return out

    def expand(self, fkeys, flabel, fin_u, fdone, layer: int, check):
        """Layer ``layer + 1`` from layer ``layer`` (``fkeys``, ``flabel``, their first
        vertices' signs ``fin_u`` and ``done`` masks ``fdone``), in chunks.

        ``check(n_new)`` runs between chunks with the new edges found so far; a string it
        returns stops the expansion. Returns the new layer's keys and labels (those found so
        far when stopped) and the stop reason or None.
        """
        d = self.d
        n = fkeys.shape[0]
        self._need(16 * (n + 1))
        slot_off = np.zeros(n + 1, np.int64)
        np.cumsum(self.ntri[fkeys & ((1 << d) - 1)], out=slot_off[1:])
        n_slots = int(slot_off[-1])
        self.tmp = [slot_off]
        if n_slots <= self.cfg.layer_chunk_slots:  # one chunk
            keys, labels = self._expand_chunk(fkeys, flabel, fin_u, fdone, slot_off, layer)
            self.tmp = []
            return keys, labels, None
        bounds = self._chunk_bounds(slot_off)
        if 2 * (self.vcount + n_slots) > self.vtab.shape[0]:
            # Resize the vertex cache for the whole layer now, as a single pass would.
            # (pass A that only counts its misses and stamps: write=False)
            count = _build("lookup_third_vertices", n_slots)
            none = np.empty(0, np.int64)
            n_miss = count(
                fkeys, fdone, slot_off, d, self.shifts, self.fmask, self.origin, self.mat,
                self.lam, self.off, self.lo, self.hi, self.inner_lo, self.inner_hi, self.start,
                self.w_off, self.w_dk, self.vtab, self.vshift, layer, none, none, False,
            )  # fmt: skip
            if n_miss:
                self._reserve_vcache(n_miss, layer)
        parts: list[tuple[np.ndarray, np.ndarray]] = []
        n_new = 0
        reason = None
        for c in range(len(bounds) - 1):
            lo, hi = bounds[c], bounds[c + 1]
            if c:
                reason = check(n_new)
                if reason is not None:
                    break
            off = slot_off[lo : hi + 1] - slot_off[lo]
            part = self._expand_chunk(
                fkeys[lo:hi], flabel[lo:hi], fin_u[lo:hi], fdone[lo:hi], off, layer
            )
            parts.append(part)
            self.tmp.extend(part)
            n_new += part[0].shape[0]
        self._need(16 * n_new)
        keys = np.concatenate([p[0] for p in parts])
        labels = np.concatenate([p[1] for p in parts])
        self.tmp = []
        return keys, labels, reason

    def _expand_chunk(self, fkeys, flabel, fin_u, fdone, slot_off, layer: int):
        """Passes A, B, C on consecutive frontier edges (``slot_off`` from 0)."""
        d = self.d
        n = fkeys.shape[0]
        n_slots = int(slot_off[-1])
        tmp = self.tmp
        n_outer = len(tmp)
        # wslot, wkey now; cand, hitlab, faces after pass A, while wslot and wkey live
        self._need(32 * n_slots + 8 * n)
        wslot = np.empty(n_slots, np.int64)
        wkey = np.empty(n_slots, np.int64)
        tmp += (wslot, wkey)
        lookup = _build("lookup_third_vertices", n_slots)
        candidates = _build("expand_candidates", n_slots)
        n_miss = lookup(
            fkeys, fdone, slot_off, d, self.shifts, self.fmask, self.origin, self.mat, self.lam,
            self.off, self.lo, self.hi, self.inner_lo, self.inner_hi, self.start, self.w_off,
            self.w_dk, self.vtab, self.vshift, layer, wslot, wkey, True,
        )  # fmt: skip
        if n_miss:
            # The slots hold signs and keys, not cache rows, so a rebuild here (which moves
            # rows and keeps every entry pass A just stamped) leaves them valid.
            self._reserve_vcache(n_miss, layer)
            self._insert_vertices(wslot, wkey, layer, n_miss)
        cand = np.empty(n_slots, np.int64)
        hitlab = np.empty(n_slots, np.int64)
        faces = np.empty(n, np.int64)
        tmp += (cand, hitlab, faces)
        n_cand, n_out = candidates(
            fkeys, flabel, fin_u, slot_off, d, self.start, self.near_dk, self.far_dk, wslot,
            wkey, self.vval, self.etab, self.eshift, layer,
            self.full, cand, hitlab, faces,
        )  # fmt: skip
        if n_out:  # edges with a triangle leaving the box: their faces go to their labels
            hit = np.flatnonzero(faces)
            np.bitwise_or.at(self.label_faces, flabel[hit], faces[hit])
            del hit
        del wslot, wkey, faces, tmp[n_outer:]
        tmp += (cand, hitlab)
        out = self._insert_edges(cand, hitlab, fkeys, slot_off, flabel, layer + 1, n_cand)
        del tmp[n_outer:]
        return out

    def record(self, keys, labels, fa, fb, oa, ob) -> None:
        """Count a layer's edges per label and obstacle; keep them when streaming.

        Allocates first and updates the counts last, so a stop for memory in between leaves
        the counts as they were.
        """
        cfg, K = self.cfg, self.K
        n = keys.shape[0]
        want_points = cfg.stream or cfg.refine
        per_edge = 24 + (56 * self.d + 48 if want_points else 0)
        per_edge += 48 * self.d if cfg.refine else 0
        self._need(n * per_edge)
        per_label = np.bincount(labels, minlength=K)
        if want_points:
            pts, xa, xb = self.crossing_points(keys, fa, fb)
        if cfg.refine:
            pts, obst = self.refine(xa, xb, fa, fb)
        elif cfg.stream or self.ev.has_ids:  # else every id is -1 and none is kept
            obst = np.where(np.abs(fa) <= np.abs(fb), oa, ob)
        cells = cnt = None
        obs_index = self.obs_index
        if self.ev.has_ids:
            obs_index = dict(obs_index)
            keep = obst >= 0
            ids = obst[keep]
            uniq, inv = _unique_inverse(ids)
            for u in uniq.tolist():
                obs_index.setdefault(int(u), len(obs_index))
            dense = np.array([obs_index[int(u)] for u in uniq.tolist()], np.int64)[inv]
            flat = labels[keep] * len(obs_index) + dense
            cells, cnt = _unique_counts(flat, K * len(obs_index))
        if len(obs_index) > self.obs_counts.shape[1]:
            grown = np.zeros((K, len(obs_index)), np.int64)
            grown[:, : self.obs_counts.shape[1]] = self.obs_counts
        else:
            grown = self.obs_counts
        # commit
        self.obs_counts = grown
        self.obs_index = obs_index
        if cells is not None:
            self.obs_counts.flat[cells] += cnt
        self.label_edges += per_label
        if cfg.stream:
            piece = (keys, labels, pts, obst)
            self.streamed.append(piece)
            self.stream_bytes += sum(_nbytes(x) for x in piece)

    def crossing_points(self, keys, fa, fb):
        """Linear-interpolation crossing points of edges (E, d)."""
        a, b = self.box.edge_endpoints(keys)
        xa = self.lat.to_cartesian(a)
        xb = self.lat.to_cartesian(b)
        t = (fa / (fa - fb))[:, None]
        return xa + t * (xb - xa), xa, xb

    def refine(self, xa, xb, fa, fb):
        """Regula falsi (Illinois variant) on fn inside each edge.

        Returns the last iterate and fn's obstacle ids there. The Illinois step halves the
        value kept at an end that survived twice in a row, which avoids plain regula falsi's
        one-sided stagnation on curved zero sets. The bracket keeps the sign rule.
        """
        fa = fa.copy()
        fb = fb.copy()
        in_a = fa <= 0
        xm = xa
        om = np.full(fa.shape[0], -1, np.int64)
        last = np.zeros(fa.shape[0], np.int8)  # +1: a was replaced last, -1: b was
        for _ in range(self.cfg.refine_iters):
            t = np.clip(fa / (fa - fb), 0.0, 1.0)[:, None]
            xm = xa + t * (xb - xa)
            fm, om = self.ev(xm)
            same = (fm <= 0) == in_a
            fb = np.where(same & (last == 1), 0.5 * fb, fb)
            fa = np.where(~same & (last == -1), 0.5 * fa, fa)
            xa = np.where(same[:, None], xm, xa)
            fa = np.where(same, fm, fa)
            xb = np.where(same[:, None], xb, xm)
            fb = np.where(same, fb, fm)
            last = np.where(same, 1, -1).astype(np.int8)
        return xm, om


def trace_components(
    fn, lattice: Lattice, lower, upper, seeds, config: TraceConfig | None = None
) -> TraceResult:
    """Trace the zero-set components of ``fn`` reached from ``seeds`` inside ``[lower, upper]``.

    ``fn(Q)`` takes (N, d) float64 configurations and returns (N,) float64 values, or a pair
    (values (N,), obstacle_ids (N,) int). A vertex is inside iff ``f <= 0``. ``seeds`` is
    (K, d), typically points on or near the zero set. Same inputs give an identical result.
    A budget (``max_edges``, ``max_seconds``, ``max_memory_bytes``) that runs out stops the
    trace cleanly with ``incomplete`` set; the components then hold what was traced.
    """
    t0 = time.perf_counter()
    cfg = config if config is not None else TraceConfig()
    if not isinstance(lattice, Lattice):
        raise InputError(f"lattice must be a nopath.triangulation.Lattice, got {type(lattice)!r}")
    box = LatticeBox.create(lattice, lower, upper)
    seeds = np.asarray(seeds, dtype=np.float64)
    if seeds.ndim != 2 or seeds.shape[1] != lattice.dim:
        raise InputError(f"seeds must have shape (K, {lattice.dim}), got {seeds.shape}")
    if not np.all(np.isfinite(seeds)):
        raise InputError("seeds must be finite")
    tr = _Tracer(fn, lattice, box, cfg, seeds.shape[0])
    run = _run_layers(tr, seeds, cfg, t0)
    components, seed_component, label_comp = _components(tr)
    # the tables are no longer needed; the stream's concatenation may need their room
    tr.vtab = tr.vval = tr.vobs = tr.etab = None
    tr._table_sizes()
    stream_fields: dict[str, np.ndarray | None] = {}
    if cfg.stream:
        stream_fields = _stream_fields(tr, label_comp, lattice.dim)
        if stream_fields is None:  # the streamed edges do not fit twice: give them up
            stream_fields = {}
            run.incomplete = run.incomplete or "max_memory"
    return TraceResult(
        components=tuple(components),
        seed_component=seed_component.astype(np.int64),
        edges=int(run.edges),
        fn_evals=int(tr.ev.evals),
        layers=int(run.layers),
        peak_frontier=int(run.peak),
        incomplete=run.incomplete,
        stopped=run.stopped,
        elapsed=time.perf_counter() - t0,
        layer_stats=tuple(run.stats),
        peak_memory_bytes=int(tr.peak),
        **stream_fields,
    )


@dataclass
class _LayerRun:
    """What the layer loop of :func:`trace_components` produced."""

    edges: int = 0
    peak: int = 0
    layers: int = 0
    stats: list = field(default_factory=list)
    incomplete: str | None = None
    stopped: str | None = None


def _run_layers(tr: _Tracer, seeds: np.ndarray, cfg: TraceConfig, t0: float) -> _LayerRun:
    """The BFS: seed layer, then one layer after another until nothing is left, ``stop`` says
    so, or a budget runs out (checked between chunks of a layer, too). With ``focus``, the
    edges a layer finds wait in a pool and each layer expands the part of it that
    :func:`nopath.triangulation._focus.select` picks."""
    run = _LayerRun()
    cut_short = False  # the last layer's production was stopped between chunks
    wait = _focus.Waiting() if cfg.focus is not None else None

    def between_chunks(n_new: int) -> str | None:
        # Called with chunks of the layer still to expand, so there is more to trace.
        if run.edges + n_new > cfg.max_edges:
            return "max_edges"
        if time.perf_counter() - t0 > cfg.max_seconds:
            return "max_seconds"
        return None

    def waiting() -> int:
        return 0 if wait is None else wait.n

    try:
        tr.alloc_tables()
        keys, labels = tr.seed_layer(seeds)
        layer = 0
        while keys.shape[0] or waiting():
            own: list[np.ndarray] = []
            fin = np.zeros(0, bool)
            if keys.shape[0]:
                fa, fb, oa, ob, own = _record_layer(tr, keys, labels, layer, cfg)
                run.edges += keys.shape[0]
                run.peak = max(run.peak, keys.shape[0])
                run.layers = layer + 1
                elapsed = time.perf_counter() - t0
                run.stats.append(_layer_stats(tr, layer, keys, run.edges, elapsed, not cut_short))
                if cfg.progress is not None:
                    progress = TraceProgress(layer, run.edges, keys.shape[0], elapsed, tr.ev.evals)
                    cfg.progress(progress)
                if run.incomplete is not None:  # this layer was the last one produced
                    break
                if run.edges > cfg.max_edges:  # only layer 0 can get here: later ones are
                    run.incomplete = "max_edges"  # checked while they are produced
                    break
                fin = fa <= 0
                del fa, fb, oa, ob
            tr.frontier = [*own, fin]
            if wait is not None:
                keys, labels, fin = _focus_layer(tr, wait, seeds, keys, labels, fin, layer, run)
                tr.frontier = [keys, labels, fin, *wait.arrays()]
            done = tr.done_masks(keys)
            tr.frontier = [*tr.frontier, done]
            keys, labels, reason = tr.expand(keys, labels, fin, done, layer, between_chunks)
            del done, fin
            tr.frontier = [keys, labels] + ([] if wait is None else wait.arrays())
            layer += 1
            if reason is not None:
                run.incomplete = reason  # count the edges found so far, then stop
                cut_short = True
                continue
            more = keys.shape[0] + waiting()
            if more and cfg.stop is not None:
                run.stopped = cfg.stop(np.where(tr.seed_has_edge, _k.roots(tr.parent), -1))
                if run.stopped is not None:
                    break
            # A budget makes the result incomplete only if there is more to trace.
            if more and run.edges + keys.shape[0] > cfg.max_edges:
                run.incomplete = "max_edges"
            elif more and time.perf_counter() - t0 > cfg.max_seconds:
                run.incomplete = "max_seconds"
            if run.incomplete is not None and not keys.shape[0]:
                break  # nothing new to count: stop here
    except (MemoryError, _MemoryBudget):
        run.incomplete = "max_memory"
    tr.frontier = []
    tr.tmp = []
    return run


def _focus_layer(tr: _Tracer, wait, seeds, keys, labels, fin, layer: int, run: _LayerRun):
    """Put the layer just counted into the pool; return the part of the pool to expand now
    (keys, labels, first-vertex signs). The first time part of it is left waiting, the
    visited set and the vertex cache start keeping everything (``_Tracer.keep_from``)."""
    if keys.shape[0]:
        tr._need(25 * (wait.n + keys.shape[0]))
        wait.add(keys, labels, fin)
    if wait.off or run.edges < tr.cfg.focus_after:
        return wait.take(None)
    roots = _k.roots(tr.parent)
    sroots = np.where(tr.seed_has_edge, roots, -1)
    targets, troot = _focus.target_sets(sroots, tr.cfg.focus(sroots))
    sets = np.unique(troot)
    if not _focus.selective(wait, sets, run.edges, tr.cfg.focus_batch):
        return wait.take(None)
    rows = _focus.set_rows(wait, roots, sets)
    if rows is None:
        wait.off = True
        return wait.take(None)
    new = np.flatnonzero(np.isnan(wait.prio))  # priorities are measured when first needed
    if new.size:
        tr._need((16 * tr.d + 16) * new.size)
        mid = tr.edge_midpoints(wait.keys[new])
        wait.prio[new] = _focus.priorities(mid, roots[wait.labels[new]], seeds[targets], troot)
        del mid
    sel = _focus.select(wait, rows, run.edges, tr.cfg.focus_batch)
    if tr.keep_from is None:
        tr.keep_from = layer
        tr.full = True
    return wait.take(sel)


def _record_layer(tr: _Tracer, keys, labels, layer: int, cfg: TraceConfig):
    """Endpoint values of a produced layer, recorded (counts, obstacles, stream)."""
    tr.frontier = [keys, labels]
    fa, fb, oa, ob = tr._endpoint_values(keys, layer)
    tr.frontier = [keys, labels, fa, fb, oa, ob]
    tr.record(keys, labels, fa, fb, oa, ob)
    own = [] if cfg.stream else [keys, labels]  # else the stream holds them
    tr.frontier = [*own, fa, fb, oa, ob]
    return fa, fb, oa, ob, own


def _layer_stats(tr: _Tracer, layer: int, keys, edges: int, elapsed: float, complete: bool):
    return LayerStats(
        layer=layer,
        layer_edges=int(keys.shape[0]),
        total_edges=int(edges),
        fn_evals=int(tr.ev.evals),
        elapsed=elapsed,
        memory_bytes=tr.held_bytes(),
        complete=complete,
    )


def _components(tr: _Tracer):
    """(components, seed_component (K,), label_comp (K,)): roots are the smallest seed index of
    each set, components ordered by it."""
    K = tr.parent.shape[0]
    root = _k.roots(tr.parent)
    comp_roots = np.unique(root[tr.seed_has_edge])
    comp_of_root = np.full(K, -1, np.int64)
    comp_of_root[comp_roots] = np.arange(comp_roots.shape[0])
    seed_component = np.where(tr.seed_has_edge, comp_of_root[root], -1)
    label_comp = comp_of_root[root]
    n_comp = comp_roots.shape[0]
    label_edges = tr.label_edges
    has = label_edges > 0
    comp_edges = np.bincount(label_comp[has], weights=label_edges[has], minlength=n_comp)
    comp_faces = np.zeros(n_comp, np.int64)
    lab = label_comp >= 0
    np.bitwise_or.at(comp_faces, label_comp[lab], tr.label_faces[lab])
    obs_index, obs_counts = tr.obs_index, tr.obs_counts
    obs_ids_sorted = np.array(sorted(obs_index), dtype=np.int64)
    cols = np.array([obs_index[i] for i in obs_ids_sorted.tolist()], dtype=np.int64)
    comp_obs = np.zeros((n_comp, cols.size), np.int64)
    if cols.size:
        np.add.at(comp_obs, label_comp[lab], obs_counts[lab][:, cols])
    # seeds grouped by component (one sort, not one scan of all seeds per component)
    seed_order = np.argsort(seed_component, kind="stable").astype(np.int64)
    seed_start = np.searchsorted(seed_component[seed_order], np.arange(n_comp + 1))
    components = []
    for c in range(n_comp):
        counts = comp_obs[c]
        nz = counts > 0
        components.append(
            TracedComponent(
                id=c,
                edges=int(comp_edges[c]),
                obstacle_ids=obs_ids_sorted[nz].copy(),
                obstacle_counts=counts[nz].copy(),
                seeds=seed_order[seed_start[c] : seed_start[c + 1]].copy(),
                reaches_boundary=bool(comp_faces[c] != 0),
                faces=int(comp_faces[c]),
            )
        )
    return components, seed_component, label_comp


def _stream_fields(tr: _Tracer, label_comp: np.ndarray, d: int) -> dict | None:
    """The streamed edges as arrays (None if they do not fit in memory twice)."""
    streamed = tr.streamed
    n_streamed = sum(p[0].shape[0] for p in streamed)
    tr.peak = max(tr.peak, tr.held_bytes() + (32 + 8 * d) * n_streamed)
    try:
        if streamed:
            cols_ = zip(*streamed, strict=True)
            s_keys, s_labels, s_pts, s_obst = (np.concatenate(x) for x in cols_)
        else:
            s_keys = np.zeros(0, np.int64)
            s_labels = np.zeros(0, np.int64)
            s_pts = np.zeros((0, d), np.float64)
            s_obst = np.zeros(0, np.int64)
        return {
            "edge_keys": s_keys,
            "points": s_pts,
            "point_obstacle": s_obst.astype(np.int64),
            "edge_component": label_comp[s_labels] if s_labels.size else s_labels,
        }
    except MemoryError:
        return None
