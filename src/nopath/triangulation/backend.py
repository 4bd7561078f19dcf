"""The tracer's backend protocol: the array work of a trace, behind a typed interface.

The tracer is split in two (``docs/architecture.md``, "The tracer"):

* the **driver** (:mod:`nopath.triangulation.driver`) owns the frontier *policy*: which edges
  are expanded and when (breadth-first layers, ``focus``), when to stop (``stop``, budgets),
  progress, per-layer statistics and the assembly of the result;
* a **backend** owns the *data and kernels*: the vertex cache and ``fn``'s evaluation, the
  triangles of a frontier edge, the candidate edges, their deduplication against the visited
  set, the unions of labels, the per-label counts and its tables and their memory.

A backend is any object with the methods of :class:`TraceBackend`, built by a factory
registered under a name (:func:`register_backend`; ``TraceConfig.backend`` picks one). Two
are built in (registered by :mod:`nopath.triangulation.backends`):

* ``"numba"`` (:mod:`nopath.triangulation._numba_backend`): compiled, threaded hash-table
  kernels; the default;
* ``"reference"`` (:mod:`nopath.triangulation._reference_backend`): pure NumPy on sorted
  arrays, short and slow, there to be compared with.

Every backend must give the same result for the same inputs: the same edges in each layer (in
the same order), the same unions, box faces, obstacle counts and stop reasons. The
conformance suite ``tests/test_backends.py`` runs over every registered backend and checks
exactly that (against the reference backend and against a brute-force enumeration); a new
backend is done when it passes it unchanged.

Labels: a seed's index is its label; every traced edge carries the label of the search that
found it first, and labels whose searches met are united (union-find over the seeds). Keys
are the canonical edge keys of :class:`~nopath.triangulation.lattice.LatticeBox`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from nopath.errors import InputError
from nopath.triangulation.lattice import crosses, simplex_edges

if TYPE_CHECKING:
    from nopath.triangulation.lattice import Lattice, LatticeBox
    from nopath.triangulation.results import TraceConfig


class MemoryBudget(Exception):
    """Raised by a backend when the next allocation would pass ``max_memory_bytes``; the driver
    turns it (and ``MemoryError``) into ``incomplete="max_memory"``."""


#: ``check(n_new)`` as passed to :meth:`TraceBackend.expand`: called between chunks of a layer
#: with the number of new edges found so far; a string stops the expansion.
ChunkCheck = Callable[[int], "str | None"]


@dataclass(frozen=True, eq=False)
class LabelTotals:
    """What a backend has counted per label (= seed index) when the trace ends; the driver
    groups labels into components from it."""

    roots: np.ndarray
    """(K,) int64 union-find root of each label: the smallest label of its set."""
    has_edge: np.ndarray
    """(K,) bool: the seed's simplex had a crossing edge inside the box (it started a search)."""
    edges: np.ndarray
    """(K,) int64 crossing edges counted under each label."""
    faces: np.ndarray
    """(K,) int64 box-face bitmask reached by each label's triangles (see
    ``TracedComponent.faces``)."""
    obstacle_ids: np.ndarray
    """(m,) int64 increasing obstacle ids seen at the crossings (ids < 0 are not recorded)."""
    obstacle_counts: np.ndarray
    """(K, m) int64 crossings per label and obstacle id (columns as ``obstacle_ids``)."""


@runtime_checkable
class TraceBackend(Protocol):
    """The array work of a trace, for one ``fn``, lattice, box, config and number of seeds.

    The driver calls :meth:`start` once, then, per layer, :meth:`count` on the layer it got
    and :meth:`expand` on the part of it to expand (all of it, except while focusing), until
    nothing is left; then :meth:`totals` and :meth:`streamed`, and :meth:`release`. Arrays are
    NumPy at this interface (a device backend copies in and out here). Any method may raise
    :class:`MemoryBudget` or ``MemoryError``; the driver then stops with
    ``incomplete="max_memory"`` and keeps what :meth:`totals` holds.
    """

    dim: int
    """Dimension ``d`` of the lattice."""

    @property
    def fn_evals(self) -> int:
        """Configurations passed to ``fn`` so far (refinement included)."""
        ...

    @property
    def peak_bytes(self) -> int:
        """Most bytes the trace's arrays held at once (``TraceResult.peak_memory_bytes``)."""
        ...

    def start(self, seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Layer 0 from ``seeds`` (K, d) float64: the crossing edges (both endpoints in the
        box) of each seed's located simplex, in order of seed then vertex pair, each once.

        Returns ``(keys, labels)``, both (n,) int64; an edge in several seeds' simplices is
        listed under the first and the seeds' labels are united. Seeds whose simplex has such
        an edge are marked in ``LabelTotals.has_edge``, and the box faces beyond their
        simplex's out-of-box vertices go to their labels."""
        ...

    def count(self, keys: np.ndarray, labels: np.ndarray, layer: int) -> np.ndarray:
        """Count a produced layer (``keys``, ``labels`` (n,) int64): edges and obstacle ids per
        label (the id at a crossing is the endpoint's with the smaller ``|f|``, or ``fn``'s at
        the refined point with ``refine``), and, with ``stream``, keep the edges (keys, labels,
        crossing points, obstacle ids). Returns (n,) bool: the first endpoint ``u`` of each
        edge is inside (``f(u) <= 0``), as :meth:`expand` wants it."""
        ...

    def expand(
        self,
        keys: np.ndarray,
        labels: np.ndarray,
        inside_u: np.ndarray,
        layer: int,
        check: ChunkCheck,
    ) -> tuple[np.ndarray, np.ndarray, str | None]:
        """The edges of layer ``layer + 1`` found from the frontier ``keys``, ``labels``,
        ``inside_u`` (n,) (edges of layer ``layer``, counted).

        For each frontier edge in order and each triangle through it in triangle-table order
        (:func:`~nopath.triangulation.lattice.triangle_table`): if the third vertex is outside
        the box, OR the faces it lies beyond into the edge's label; else the triangle's other
        crossing edge (sign rule) is united with the edge already visited under that key, or,
        new, becomes an edge of the new layer under the frontier edge's label. Returns the new
        edges ``(keys, labels)`` in that order, and None, or the string ``check`` returned
        when called between chunks of the frontier (at most ``TraceConfig.layer_chunk_slots``
        triangles each, consecutive edges); the edges are then those of the chunks done."""
        ...

    def roots(self) -> np.ndarray:
        """(K,) int64 current union-find root of every label (smallest label of its set)."""
        ...

    def seeds_with_edges(self) -> np.ndarray:
        """(K,) bool: seeds that started a search (``LabelTotals.has_edge``)."""
        ...

    def midpoints(self, keys: np.ndarray) -> np.ndarray:
        """(n, d) float64 Cartesian midpoints of edges ``keys`` (``focus`` priorities)."""
        ...

    def keep_from(self, layer: int) -> None:
        """From now on, edges are produced out of breadth-first order (``focus``): keep every
        visited edge of layers ``>= layer - 1`` and every vertex value used since, so that
        dedup stays exact (a backend that keeps everything anyway does nothing)."""
        ...

    def resume_window(self, keys: np.ndarray, layer: int) -> None:
        """After :meth:`keep_from`: the frontier ``keys`` about to be expanded at ``layer`` is
        every edge found and not yet expanded (the focus pool, drained). No edge found later
        is adjacent to an edge expanded before, so once this layer is expanded a backend may
        keep only the edges of layers ``>= layer`` again (counting ``keys`` as of ``layer``)."""
        ...

    def hold(self, arrays: Sequence[np.ndarray]) -> None:
        """The driver's own arrays alive now (frontier, focus pool), for the memory budget."""
        ...

    def need(self, nbytes: int) -> None:
        """Account for ``nbytes`` about to be allocated by the driver; raise
        :class:`MemoryBudget` when that would pass ``max_memory_bytes``."""
        ...

    def held_bytes(self) -> int:
        """Bytes held now (tables, held arrays, scratch, stream)."""
        ...

    def totals(self) -> LabelTotals:
        """The per-label counts so far (consistent even after a :class:`MemoryBudget`)."""
        ...

    def streamed(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """With ``stream``: the counted layers as (keys, labels, points (n, d), obstacle ids),
        in order; else empty."""
        ...

    def release(self) -> None:
        """Drop the tables (the result's assembly may need their room)."""
        ...


#: A backend factory: ``factory(fn, lattice, box, config, n_seeds) -> TraceBackend``.
BackendFactory = Callable[["Callable", "Lattice", "LatticeBox", "TraceConfig", int], TraceBackend]

_REGISTRY: dict[str, BackendFactory] = {}


def register_backend(name: str, factory: BackendFactory) -> None:
    """Make ``factory`` available as ``TraceConfig(backend=name)`` (a name registered twice is
    replaced). The conformance suite runs over every registered name."""
    if not (isinstance(name, str) and name):
        raise ValueError(f"a backend name must be a non-empty string, got {name!r}")
    _REGISTRY[name] = factory


def backend_names() -> tuple[str, ...]:
    """Names of the registered backends, in registration order."""
    return tuple(_REGISTRY)


def create_backend(name: str, fn, lattice: Lattice, box: LatticeBox, config, n_seeds: int):
    """The backend ``name`` for one trace; an :class:`~nopath.errors.InputError` listing the
    registered names when there is none."""
    try:
        factory = _REGISTRY[name]
    except KeyError:
        raise InputError(
            f"unknown tracer backend {name!r}; registered: {', '.join(backend_names())}"
        ) from None
    return factory(fn, lattice, box, config, int(n_seeds))


# -- shared by the backends: fn's evaluation, crossing points, seed simplices -----------------
class Evaluator:
    """Calls ``fn`` in chunks of ``chunk_size`` rows, checks its output, counts evaluations."""

    def __init__(self, fn, chunk_size: int):
        self.fn = fn
        self.chunk = int(chunk_size)
        self.evals = 0
        self.has_ids = False

    def __call__(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values (N,) float64 and obstacle ids (N,) int64 (-1 when fn gives none) at X (N, d)."""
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


def crossing_points(lattice: Lattice, box: LatticeBox, keys, fa, fb):
    """Linear-interpolation crossing points (E, d) of edges ``keys`` with endpoint values
    ``fa``, ``fb`` (E,), and the endpoints' Cartesian points ``xa``, ``xb`` (E, d)."""
    a, b = box.edge_endpoints(keys)
    xa = lattice.to_cartesian(a)
    xb = lattice.to_cartesian(b)
    t = (fa / (fa - fb))[:, None]
    return xa + t * (xb - xa), xa, xb


def refine_crossings(evaluate: Evaluator, xa, xb, fa, fb, iters: int):
    """Regula falsi (Illinois variant) on fn inside each edge (``xa``, ``xb`` (E, d) with
    values ``fa``, ``fb`` of opposite signs).

    Returns the last iterate (E, d) and fn's obstacle ids there (E,). The Illinois step halves
    the value kept at an end that survived twice in a row, which avoids plain regula falsi's
    one-sided stagnation on curved zero sets. The bracket keeps the sign rule.
    """
    fa = fa.copy()
    fb = fb.copy()
    in_a = fa <= 0
    xm = xa
    om = np.full(fa.shape[0], -1, np.int64)
    last = np.zeros(fa.shape[0], np.int8)  # +1: a was replaced last, -1: b was
    for _ in range(iters):
        t = np.clip(fa / (fa - fb), 0.0, 1.0)[:, None]
        xm = xa + t * (xb - xa)
        fm, om = evaluate(xm)
        same = (fm <= 0) == in_a
        fb = np.where(same & (last == 1), 0.5 * fb, fb)
        fa = np.where(~same & (last == -1), 0.5 * fa, fa)
        xa = np.where(same[:, None], xm, xa)
        fa = np.where(same, fm, fa)
        xb = np.where(same[:, None], xb, xm)
        fb = np.where(same, fb, fm)
        last = np.where(same, 1, -1).astype(np.int8)
    return xm, om


def box_faces(X: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(N,) int64 box faces beyond each point of X (N, d): bit ``2i`` when ``X[:, i]`` is below
    ``lower[i]``, else bit ``2i + 1`` when above ``upper[i]`` (0: in the closed box)."""
    d = X.shape[1]
    out = np.zeros(X.shape[0], np.int64)
    for i in range(d):
        below = ~(X[:, i] >= lower[i])
        above = ~below & ~(X[:, i] <= upper[i])
        out |= below.astype(np.int64) << (2 * i)
        out |= above.astype(np.int64) << (2 * i + 1)
    return out


def seed_simplices(lattice: Lattice, box: LatticeBox, seeds: np.ndarray):
    """The located simplex of each seed (K, d): vertices ``V`` (K, d+1, d) int64, their
    ``order`` (K, d) (see ``Lattice.locate``), the box faces beyond each vertex ``vfaces``
    (K, d+1) int64 and ``vin`` (K, d+1) bool, a vertex in the box of a seed in the box (a seed
    outside the closed box starts nothing)."""
    d, K = lattice.dim, seeds.shape[0]
    seed_in = np.all((seeds >= box.lower) & (seeds <= box.upper), axis=1)
    base, order = lattice.locate(seeds)
    V = lattice.simplex_vertices(base, order)
    vfaces = box_faces(lattice.to_cartesian(V.reshape(-1, d)), box.lower, box.upper)
    vfaces = vfaces.reshape(K, d + 1)
    vin = (vfaces == 0) & seed_in[:, None]
    return V, order, vfaces, vin


def simplex_crossings(box: LatticeBox, V, order, vin, vals) -> tuple[np.ndarray, np.ndarray]:
    """The crossing edges with both endpoints in the box of the seeds' simplices (``V``,
    ``order``, ``vin`` from :func:`seed_simplices`, ``vals`` (K, d+1) their vertices' values,
    any value where ``vin`` is False): ``(keys, rows)`` (n,) int64, by seed then vertex pair,
    repeats included (``rows`` is the seed of each)."""
    d = V.shape[2]
    first, masks = simplex_edges(order)
    second = np.array([j for i in range(d + 1) for j in range(i + 1, d + 1)], dtype=np.int64)
    ok = vin[:, first] & vin[:, second] & crosses(vals[:, first], vals[:, second])
    rows, cols = np.nonzero(ok)  # row-major: by seed, then pair
    keys = box.pack_edges(V[rows, first[cols]], masks[rows, cols])
    return keys, rows.astype(np.int64)


def chunk_bounds(slot_off: np.ndarray, cap: int) -> list[int]:
    """Frontier rows ``[b[c], b[c+1])`` of each chunk of a layer whose edges' triangles start at
    ``slot_off`` (n + 1,): consecutive edges with at most ``cap`` triangles together (at least
    one edge a chunk)."""
    n = slot_off.shape[0] - 1
    bounds = [0]
    while bounds[-1] < n:
        a = bounds[-1]
        b = int(np.searchsorted(slot_off, slot_off[a] + cap, side="right")) - 1
        bounds.append(max(b, a + 1))
    return bounds
