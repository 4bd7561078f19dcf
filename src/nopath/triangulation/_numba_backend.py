"""The compiled tracer backend (``TraceConfig(backend="numba")``, the default).

Implements :class:`~nopath.triangulation.backend.TraceBackend` with open-addressing hash
tables and the Numba kernels of :mod:`nopath.triangulation._kernels`. Per layer: pass A finds
every triangle's third vertex and its cache slot, ``fn`` runs on the uncached vertices in
chunks, pass B picks each triangle's other crossing edge and tests it against the visited set,
and a serial pass C deduplicates and unites in slot order (deterministic).

A large layer is expanded in chunks of consecutive frontier edges (at most
``TraceConfig.layer_chunk_slots`` triangles each, three passes per chunk), so the scratch
arrays stay bounded and the budgets are checked between chunks. Chunking does not change the
result: chunks run in slot order, an edge a chunk finds in the next layer (added by an earlier
chunk) is a union exactly as the serial pass would have made it, and the tables drop stale
entries only before the first chunk (:meth:`NumbaBackend._fit_tables`); while a layer is
inserted they only grow, keeping everything, so the cache evicts the same entries and ``fn``
sees the same points whatever the chunking.

The visited table holds the last two layers (in a BFS, neighbours of layer ``k`` lie in
layers ``k-1..k+1``), or everything with ``full_visited`` and once focusing
(:meth:`NumbaBackend.keep_from`). Memory is accounted from the exact ``nbytes`` of the arrays:
before each large allocation the bytes held plus those about to be allocated are compared with
``TraceConfig.max_memory_bytes``.
"""

from __future__ import annotations

import functools

import numpy as np

from nopath.errors import InputError
from nopath.triangulation import _kernels as _k
from nopath.triangulation.backend import (
    Evaluator,
    LabelTotals,
    MemoryBudget,
    chunk_bounds,
    crossing_points,
    refine_crossings,
    seed_simplices,
    simplex_crossings,
)
from nopath.triangulation.lattice import Lattice, LatticeBox, triangle_table
from nopath.triangulation.results import TraceConfig

#: Vertex-cache entries unused for more than this many layers may be dropped (at the start of
#: a layer, ``_fit_tables``); larger keeps more values and saves re-evaluations, at some memory.
_CACHE_WINDOW_LAYERS = 3
_MIN_SHIFT_CAP = 10  # smallest hash table: 2^10 slots
#: The visited table grows when this full (the vertex cache at 1/2). Linear probing stays short
#: at 3/4 (unsuccessful probes ~8.5 rows, in one or two cache lines of 24-byte rows), and a BFS
#: window of a 6-D arm holds ~8 M edges: at 1/2 the table doubled to 768 MB in the largest
#: layers of ur5-cabinet.
_MAX_EDGE_LOAD = 0.75
#: A table this many times larger than a layer needs is rebuilt smaller (``_fit_tables``).
_SHRINK = 16
#: Batches smaller than this run the serial build of a kernel (thread start-up dominates).
_PARALLEL_MIN = 16_384
#: Allocations smaller than this draw on a credit (see ``NumbaBackend.need``) instead of a full
#: check against ``max_memory_bytes``; they cost more to account for than they weigh.
_SMALL_ALLOC = 1 << 16
_SMALL_CREDIT = 1 << 20


def _nbytes(a: np.ndarray) -> int:
    """Bytes held by ``a``: its base array's when it is a view (a view keeps the base alive)."""
    return int((a if a.base is None else a.base).nbytes)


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


class NumbaBackend:
    """The compiled backend (:class:`~nopath.triangulation.backend.TraceBackend`): hash tables
    and Numba kernels (``_kernels``), threaded for large batches.

    Tables: the vertex cache (rows ``[key << 1 | inside, stamp]`` plus values and obstacle ids;
    entries unused for ``_CACHE_WINDOW_LAYERS`` layers may go at a rebuild) and the visited
    table (rows ``[key, layer << 32 | label, done]``, the last two layers unless focusing or
    ``full_visited``). Per label: union-find parent, edges, faces, obstacle counts. Memory is
    accounted from array ``nbytes`` before each large allocation (:meth:`need`).
    """

    def __init__(self, fn, lattice: Lattice, box: LatticeBox, config: TraceConfig, n_seeds: int):
        self.lat = lattice
        self.box = box
        self.cfg = config
        self.ev = Evaluator(fn, config.chunk_size)
        d = lattice.dim
        self.d = d
        self.dim = d
        tab = triangle_table(d)
        self.tri_start = np.ascontiguousarray(tab.start)
        self.ntri = np.diff(self.tri_start)  # per mask (index 0 = empty mask)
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
        self.held: list[np.ndarray] = []  # the driver's arrays (``hold``)
        self.tmp: list[np.ndarray] = []  # scratch alive inside ``expand``
        self._stream: list[tuple[np.ndarray, ...]] = []
        self.stream_bytes = 0
        # ``focus``: the first layer that left edges waiting (None: plain BFS so far). From
        # then on every visited edge of layers >= keep_from - 1 counts (``full``): a layer-k
        # BFS edge has neighbours in layers k-1..k+1 only, and every edge found later lies
        # beyond layer keep_from.
        self._keep_from: int | None = None
        self._layer_edges: dict[int, int] = {}  # edges inserted per layer (``_fit_tables``)
        self._vpurged = 0  # vertex-cache entries right after its last purge (``_fit_tables``)
        self._resume_at: int | None = None  # ``resume_window``: the layer of the drain
        self.full = bool(config.full_visited)

    def alloc_tables(self) -> None:
        shift = _shift_for(256)
        self.need((1 << (64 - shift)) * 56)  # vertex cache 32, visited table 24 bytes a slot
        self._new_vcache(shift)
        self._new_etable(shift)

    # -- memory accounting ---------------------------------------------------------------
    # The arrays held come in groups: hash tables (``table_bytes``, kept up to date), per-seed
    # arrays, the driver's arrays (``held``: frontier, focus pool), the scratch of ``expand``
    # (``tmp``) and the streamed edges (``stream_bytes``). With ``stream`` a layer's keys and labels
    # belong to the stream once counted.
    def held_bytes(self) -> int:
        """Bytes of every array the tracer holds now (a view counts its base)."""
        b = self.seed_bytes + self.obs_counts.nbytes + self.stream_bytes + self.table_bytes
        for a in self.held:
            b += (a if a.base is None else a.base).nbytes
        for a in self.tmp:
            b += (a if a.base is None else a.base).nbytes
        self.peak = max(self.peak, b)
        return int(b)

    def need(self, extra: int) -> None:
        """Account for ``extra`` bytes about to be allocated; raise ``MemoryBudget`` when the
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
                raise MemoryBudget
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

    def _vcache_min_stamp(self, layer: int) -> int:
        """Oldest stamp a vertex-cache rebuild keeps while layer ``layer`` is expanded."""
        if self._keep_from is not None:  # focused: edges wait, their endpoints must stay
            return self._keep_from - _CACHE_WINDOW_LAYERS
        return layer - _CACHE_WINDOW_LAYERS

    def _etable_min_layer(self, layer: int) -> int:
        """Oldest layer a visited-table rebuild keeps while layer ``layer`` is expanded."""
        if self.cfg.full_visited:
            return -1
        if self._keep_from is not None:
            return self._keep_from - 1
        return layer - 1

    def _rebuild_vcache(self, shift: int, min_stamp: int) -> None:
        """A vertex cache of ``2^(64 - shift)`` slots with the entries stamped ``>=
        min_stamp`` (larger or smaller than the old one; the same size: purged in place)."""
        if shift == self.vshift:
            self.vcount = _k.purge_table(
                self.vtab, 1, 0, min_stamp, shift, self.vval, self.vobs, True
            )
            return
        self.need(32 << (64 - shift))
        new = self._vcache_arrays(shift)
        self.vcount = _k.rebuild_vertex_cache(
            self.vtab, self.vval, self.vobs, min_stamp, *new, shift
        )
        self.vtab, self.vval, self.vobs = new
        self.vshift = shift
        self._table_sizes()

    def _rebuild_etable(self, shift: int, min_layer: int) -> None:
        """A new visited table of ``2^(64 - shift)`` slots with the edges of layers ``>=
        min_layer`` (the same size: purged in place)."""
        if shift == self.eshift:
            none = np.empty(0, np.int64)
            self.ecount = _k.purge_table(self.etab, 0, 32, min_layer, shift, none, none, False)
            return
        self.need(24 << (64 - shift))
        new = self._etable_arrays(shift)
        self.ecount = _k.rebuild_edge_table(self.etab, min_layer, new, shift)
        self.etab = new
        self.eshift = shift
        self._table_sizes()

    def _reserve_vcache(self, extra: int, layer: int) -> None:
        """Room for ``extra`` inserts before they start, for the seed layer, which reads the
        new rows' values afterwards (a growth inside :meth:`_insert_vertices` turns rows into
        sign codes)."""
        if 2 * (self.vcount + extra) <= self.vtab.shape[0]:
            return
        min_stamp = self._vcache_min_stamp(layer)
        live = _k.count_live(self.vtab, min_stamp)
        self._rebuild_vcache(_shift_for(live + extra), min_stamp)

    def _fit_tables(self, layer: int, n_edges: int) -> None:
        """Fit the tables to layer ``layer``'s expansion, before it starts (so the same for any
        chunking): memory follows the frontier up and down.

        The visited table keeps its window (the edges of layers ``>= layer - 1``, counted per
        layer as they are inserted) plus room for ``n_edges`` new ones; it is rebuilt when that
        needs a table at least ``_SHRINK`` times smaller (not while it keeps every edge:
        ``full_visited`` or focusing). The vertex cache drops the entries out of its window
        when it is over a quarter full (purged in place, or into a smaller table), and moves to
        a smaller table when it is ``_SHRINK`` times larger than four times its entries. Both
        grow on demand while the layer is inserted. Table sizes change no edge, union or count;
        dropping vertex values only means evaluating them again when they are needed.
        """
        min_layer = self._etable_min_layer(layer)
        if self._keep_from is None and not self.cfg.full_visited:  # else: everything is kept
            for old in [k for k in self._layer_edges if k < min_layer]:
                del self._layer_edges[old]
            live = sum(self._layer_edges.values())
            shift = _shift_for(live + n_edges)
            if _SHRINK << (64 - shift) <= self.etab.shape[0]:
                self._rebuild_etable(shift, min_layer)
        cap = self.vtab.shape[0]
        # over a quarter full, and an eighth of the table inserted since the last purge
        filling = 4 * self.vcount > cap and 8 * (self.vcount - self._vpurged) > cap
        empty = _SHRINK * 4 * self.vcount < cap and cap > 1 << _MIN_SHIFT_CAP
        if filling or empty:
            min_stamp = self._vcache_min_stamp(layer)
            live = _k.count_live(self.vtab, min_stamp)
            shift = max(_shift_for(live), self.vshift) if filling else _shift_for(live)
            self._rebuild_vcache(shift, min_stamp)
            self._vpurged = self.vcount

    def _insert_vertices(self, wslot, wkey, layer: int, n_miss: int) -> None:
        """Insert the ``-2`` slots' vertices (``n_miss`` slots, repeats included), evaluate fn
        on the new ones. The cache grows when it is half full (doubling, every entry kept),
        so it is sized by the distinct vertices, not by the slots; the slots done before a
        growth get their sign codes (their rows move)."""
        self.need(wslot.shape[0] + 8 * n_miss)
        slots = np.flatnonzero(wslot == -2)  # a vectorised scan; the inserts are serial
        a = 0
        while a < slots.shape[0]:
            room = min(self.vtab.shape[0] // 2 - self.vcount, slots.shape[0] - a)
            if room <= 0:
                _k.slot_signs(slots, a, wslot, self.vval)
                self._rebuild_vcache(_shift_for(self.vcount), -(1 << 62))  # grow, keep all
                continue
            self.need(16 * room)
            new_idx = np.empty(room, np.int64)
            new_keys = np.empty(room, np.int64)
            n_new, a = _k.insert_missing(
                slots, a, wslot, wkey, self.vtab, self.vshift, layer, new_idx, new_keys
            )
            self.vcount += n_new
            if n_new:
                # X, fn's values and ids
                self.need((8 * self.d + 16) * n_new)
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
        """Pass C on candidates ``cand`` (``n_cand`` of them ``>= 0``, repeats included), the
        slots of the frontier edges ``fkeys`` (``tri``; False: no triangles, the seed layer).
        The visited table grows when it is three quarters full (so it is sized by the distinct
        new edges; _MAX_EDGE_LOAD says why that load)."""
        self.need(16 * n_cand)
        keys = np.empty(n_cand, np.int64)
        labels = np.empty(n_cand, np.int64)
        n, i, sl = 0, 0, 0
        while i < fkeys.shape[0]:
            room = int(self.etab.shape[0] * _MAX_EDGE_LOAD) - self.ecount
            if room <= 0:
                self._grow_etable(new_layer - 1)
                continue
            n0 = n
            n, i, sl = _k.insert_candidates(
                cand, hitlab, fkeys, slot_off, flabel, self.d, self.tri_start, self.near_dk,
                self.rev_near, self.rev_far, tri, self.parent, self.etab, self.eshift,
                new_layer, self.full, keys, labels, i, sl, n, room,
            )  # fmt: skip
            self.ecount += n - n0
        self._layer_edges[new_layer] = self._layer_edges.get(new_layer, 0) + n
        return keys[:n], labels[:n]

    def _grow_etable(self, layer: int) -> None:
        """Room in a full visited table (while layer ``layer`` is expanded): its rows out
        of the window purged in place when that leaves it at most half full, else a table
        twice as large."""
        min_layer = self._etable_min_layer(layer)
        live = _k.count_live_edges(self.etab, min_layer)
        shift = self.eshift if 2 * live <= self.etab.shape[0] else self.eshift - 1
        self._rebuild_etable(shift, min_layer)

    def _endpoint_values(self, keys, layer: int):
        n = keys.shape[0]
        self.need(32 * n)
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
    def start(self, seeds: np.ndarray):
        """Layer 0: the crossing edges (inside the box) of every seed's simplex.

        The box faces beyond the out-of-box vertices of a seed simplex that has a traced edge
        go to the seed's label (see ``TracedComponent.faces``).
        """
        self.alloc_tables()
        d, K = self.d, seeds.shape[0]
        box = self.box
        self.need(K * (d + 1) * (32 * d + 64))
        V, order, vfaces, vin = seed_simplices(self.lat, box, seeds)
        vals = np.zeros((K, d + 1), np.float64)
        if vin.any():
            vkeys = box.pack_vertices(V[vin])
            wslot = np.full(vkeys.shape[0], -2, np.int64)
            self._reserve_vcache(vkeys.shape[0], 0)
            self._insert_vertices(wslot, vkeys, 0, vkeys.shape[0])
            vals[vin] = self.vval[wslot]
        keys, rows = simplex_crossings(box, V, order, vin, vals)
        self.seed_has_edge[rows] = True
        self.label_faces |= np.where(self.seed_has_edge, np.bitwise_or.reduce(vfaces, axis=1), 0)
        slot_off = np.arange(keys.shape[0] + 1, dtype=np.int64)
        hitlab = np.full(keys.shape[0], -1, np.int64)
        n = keys.shape[0]
        return self._insert_edges(keys, hitlab, keys, slot_off, rows, 0, n, False)

    def midpoints(self, keys: np.ndarray) -> np.ndarray:
        """(n, d) Cartesian midpoints of edges (for ``focus``: rounding does not matter)."""
        n = keys.shape[0]
        self.need(8 * self.d * n)
        X = np.empty((n, self.d), np.float64)
        _build("vertex_points", n)(
            keys >> self.d, self.d, self.shifts, self.fmask, self.origin, self.mat, self.lam,
            self.off, X,
        )  # fmt: skip
        X += self.half_step[keys & ((1 << self.d) - 1)]
        return X

    def done_masks(self, keys: np.ndarray) -> np.ndarray:
        """(n,) the ``done`` masks of a produced layer's edges (see ``_kernels``)."""
        self.need(8 * keys.shape[0])
        out = np.empty(keys.shape[0], np.int64)
        _k.gather_done(keys, self.etab, self.eshift, out)
        return out

    def expand(self, fkeys, flabel, fin_u, layer: int, check):
        """Layer ``layer + 1`` from layer ``layer`` (see the protocol)."""
        fdone = self.done_masks(fkeys)
        held = self.held
        self.held = [*held, fdone]
        try:
            return self._expand(fkeys, flabel, fin_u, fdone, layer, check)
        finally:
            self.held = held
            if self._resume_at == layer:  # the drained pool is expanded: BFS window again
                self._keep_from = self._resume_at = None
                self.full = bool(self.cfg.full_visited)

    def _expand(self, fkeys, flabel, fin_u, fdone, layer: int, check):
        """Layer ``layer + 1`` from layer ``layer`` (``fkeys``, ``flabel``, their first
        vertices' signs ``fin_u`` and ``done`` masks ``fdone``), in chunks.

        ``check(n_new)`` runs between chunks with the new edges found so far; a string it
        returns stops the expansion. Returns the new layer's keys and labels (those found so
        far when stopped) and the stop reason or None.
        """
        d = self.d
        n = fkeys.shape[0]
        self.need(16 * (n + 1))
        slot_off = np.zeros(n + 1, np.int64)
        np.cumsum(self.ntri[fkeys & ((1 << d) - 1)], out=slot_off[1:])
        n_slots = int(slot_off[-1])
        self.tmp = [slot_off]
        self._fit_tables(layer, n)
        if n_slots <= self.cfg.layer_chunk_slots:  # one chunk
            keys, labels = self._expand_chunk(fkeys, flabel, fin_u, fdone, slot_off, layer)
            self.tmp = []
            return keys, labels, None
        bounds = chunk_bounds(slot_off, int(self.cfg.layer_chunk_slots))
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
        self.need(16 * n_new)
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
        self.need(32 * n_slots + 8 * n)
        wslot = np.empty(n_slots, np.int64)
        wkey = np.empty(n_slots, np.int64)
        tmp += (wslot, wkey)
        lookup = _build("lookup_third_vertices", n_slots)
        candidates = _build("expand_candidates", n_slots)
        n_miss = lookup(
            fkeys, fdone, slot_off, d, self.shifts, self.fmask, self.origin, self.mat, self.lam,
            self.off, self.lo, self.hi, self.inner_lo, self.inner_hi, self.tri_start, self.w_off,
            self.w_dk, self.vtab, self.vshift, layer, wslot, wkey,
        )  # fmt: skip
        if n_miss:
            self._insert_vertices(wslot, wkey, layer, n_miss)
        cand = np.empty(n_slots, np.int64)
        hitlab = np.empty(n_slots, np.int64)
        faces = np.empty(n, np.int64)
        tmp += (cand, hitlab, faces)
        n_cand, n_out = candidates(
            fkeys, flabel, fin_u, slot_off, d, self.tri_start, self.near_dk, self.far_dk, wslot,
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
        self.need(n * per_edge)
        per_label = np.bincount(labels, minlength=K)
        if want_points:
            pts, xa, xb = crossing_points(self.lat, self.box, keys, fa, fb)
        if cfg.refine:
            pts, obst = refine_crossings(self.ev, xa, xb, fa, fb, cfg.refine_iters)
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
            self._stream.append(piece)
            self.stream_bytes += sum(_nbytes(x) for x in piece)

    # -- the rest of the protocol ----------------------------------------------------------
    @property
    def fn_evals(self) -> int:
        return int(self.ev.evals)

    @property
    def peak_bytes(self) -> int:
        return int(self.peak)

    def count(self, keys, labels, layer: int) -> np.ndarray:
        fa, fb, oa, ob = self._endpoint_values(keys, layer)
        self.tmp = [fa, fb, oa, ob]
        self.record(keys, labels, fa, fb, oa, ob)
        self.tmp = []
        return fa <= 0

    def roots(self) -> np.ndarray:
        return _k.roots(self.parent)

    def seeds_with_edges(self) -> np.ndarray:
        return self.seed_has_edge

    def keep_from(self, layer: int) -> None:
        if self._keep_from is None:
            self._keep_from = int(layer)
            self.full = True

    def resume_window(self, keys, layer: int) -> None:
        """The whole pool ``keys`` is expanded at ``layer``: every found, unexpanded edge is in
        it, so no edge found later has a neighbour among the edges expanded before (it would
        have been found by them), and the two-layer window is exact again from the next layer
        on. The pool's edges are stamped ``layer``, and after this expansion (which still sees
        every edge kept) the visited table and vertex cache keep a window again."""
        if self._keep_from is None:
            return
        missing = _k.restamp_edges(keys, self.etab, self.eshift, layer)
        if missing:  # pragma: no cover - an internal invariant
            raise RuntimeError(f"tracer bug: {missing} waiting edges missing from the table")
        self._layer_edges = {int(layer): int(keys.shape[0])}
        self._resume_at = int(layer)

    def hold(self, arrays) -> None:
        self.held = list(arrays)

    def totals(self) -> LabelTotals:
        ids = np.array(sorted(self.obs_index), dtype=np.int64)
        cols = np.array([self.obs_index[i] for i in ids.tolist()], dtype=np.int64)
        return LabelTotals(
            roots=_k.roots(self.parent),
            has_edge=self.seed_has_edge.copy(),
            edges=self.label_edges.copy(),
            faces=self.label_faces.copy(),
            obstacle_ids=ids,
            obstacle_counts=self.obs_counts[:, cols],
        )

    def streamed(self):
        return list(self._stream)

    def release(self) -> None:
        self.vtab = self.vval = self.vobs = self.etab = None
        self._table_sizes()
