"""The values of a trace: its config (:class:`TraceConfig`), its progress and per-layer records,
and its result (:class:`TraceResult`, :class:`TracedComponent`). No computation here: the
driver (:mod:`nopath.triangulation.driver`) and the backends
(:mod:`nopath.triangulation.backend`) produce them."""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from nopath.errors import InputError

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
    settle: Callable[[np.ndarray, np.ndarray], str | None] | None = None
    """Called once per layer after ``stop`` (when it did not stop) with the seeds' current
    components (as ``stop``) and (K,) bool: the seed's set still has edges waiting to be
    expanded. A set with none is a whole component: no later edge joins it, so its parity and
    obstacles are final. A returned string stops tracing early, as ``stop`` does; the sets
    still open are then reported with ``TracedComponent.complete`` False."""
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
    focus_batch: int = 2_000
    """Smallest number of edges a focused layer expands (see ``focus``); no set expands more
    than the target set with the fewest waiting edges has, or 256 (``_focus._PACE``)."""
    focus_after: int = 0
    """``focus`` starts once this many edges are traced (a smaller trace is breadth-first).
    From the start by default: on the robot scenes it settles both kinds of answer sooner
    (crossings on one component meet, a small separating component closes) and holds less."""
    backend: str = "numba"
    """Which registered backend does the array work (``nopath.triangulation.backend.
    backend_names()``; an unknown name is an ``InputError`` when the trace starts):
    ``"numba"`` (compiled, threaded; the default) or ``"reference"`` (pure NumPy, slow, for
    comparison). Every backend gives the same result; only speed and memory differ."""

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
        if not (isinstance(self.backend, str) and self.backend):
            # the name itself is checked against the registry when the trace starts
            raise InputError(f"backend must be a registered backend's name, got {self.backend!r}")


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
    complete: bool = True
    """The component was traced to its end: every triangle of its edges was looked at, so no
    further tracing can add to it or join it to another. False for every component of a trace a
    budget cut short, and for the components still being traced when ``stop`` or ``settle``
    ended the trace early."""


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
