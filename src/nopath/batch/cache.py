"""The trace cache: the boundary components of one obstacle region, traced once for many queries.

A :class:`TraceCache` is a drop-in for :func:`~nopath.triangulation.trace.trace_components`
(the ``tracer`` of :func:`~nopath.certificate.pipeline.certify_problem`): same arguments, same
result for the seeds it is given, but it keeps every component it has traced *completely* and
answers a seed that lies on one of them without tracing again.

Why the answers are the ones a fresh trace would give (``docs/architecture.md`` §3):

* The crossing edges inside one box, and the triangle adjacency between them, are a fixed graph
  for a given function, lattice and box: the sign of a vertex is ``fn`` at a point computed bit
  for bit the same on every code path. A complete trace from any seeds returns, for each seed,
  the connected component of that graph holding its simplex's crossing edges (the BFS sees
  every adjacency, so labels that touch are united).
* A completely traced component is a maximal connected set: nothing traced later can merge into
  it. Its edge count, obstacle counts and the box faces it reaches depend on its edges alone, not
  on the seeds it was found from.
* All crossing edges of one simplex inside the box lie on one component (two of them share a
  triangle, or both share one with a third). So a seed inside the box whose located simplex has
  one cached edge lies on that edge's component; a seed outside the box owns no edge, as in the
  tracer.
* Every other seed goes to a real trace (:func:`trace_components`, ``stream`` on, no early
  stop). Its components are disjoint from the cached ones (a seed with no cached edge in its
  simplex is on no cached component), so they are new. Only a trace that finished (no budget
  cut it short, no early stop) is added to the cache; a cut trace answers its own query
  (``incomplete``, hence ``unknown``) and is forgotten.

The result lists the components the call's seeds lie on, ordered by their smallest seed index
as the tracer orders them, so attribution (loops, the separating set's elimination order) reads
it exactly as it reads a fresh trace. What it does not reproduce: components found only from
seeds that are not given (a fresh ``certify`` adds ray seeds), and the work counts (``fn_evals``
counts this call's new tracing only; ``edges`` is the edge total of the components returned).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from dataclasses import dataclass

import numpy as np

from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.triangulation.lattice import Lattice, LatticeBox, simplex_edges
from nopath.triangulation.trace import (
    TraceConfig,
    TracedComponent,
    TraceResult,
    trace_components,
)

#: Handles of components of an unfinished trace (not kept) start here, above every cached id.
_LOCAL = 1 << 62


@dataclass(frozen=True, eq=False)
class _Component:
    """What a completely traced component is, independently of the seeds it was found from."""

    edges: int
    obstacle_ids: np.ndarray
    obstacle_counts: np.ndarray
    faces: int


@dataclass(frozen=True)
class CacheStats:
    """What a :class:`TraceCache` has done so far."""

    calls: int
    """Tracer calls (one per query that reached the trace stage)."""
    answered: int
    """Calls answered from cached components alone: no new crossing edge was traced (seeds
    whose simplex has no cached edge are still located and evaluated, d + 1 values each)."""
    traced: int
    """Calls that traced crossing edges not in the cache yet."""
    not_kept: int
    """New traces that a budget cut short (their components are not kept)."""
    components: int
    """Completely traced components held (all lattices)."""
    edges: int
    """Crossing edges held (all lattices)."""


class _Table:
    """The complete components of one lattice, box and refinement setting."""

    def __init__(self, lattice: Lattice, box: LatticeBox):
        self.lattice = lattice
        self.box = box
        d = lattice.dim
        pairs = [(i, j) for i in range(d + 1) for j in range(i + 1, d + 1)]
        self.first = np.array([i for i, _ in pairs], dtype=np.int64)
        self.second = np.array([j for _, j in pairs], dtype=np.int64)
        # (sorted edge keys, component id per key), replaced whole so readers see one snapshot
        self.index = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.components: list[_Component] = []

    @property
    def edges(self) -> int:
        return int(self.index[0].shape[0])

    def lookup(self, seeds: np.ndarray) -> np.ndarray:
        """(K,) per seed: a cached component id, -1 (outside the box: no edge, as the tracer
        says) or -2 (not known: to be traced)."""
        keys_idx, comp_idx = self.index
        box, lat = self.box, self.lattice
        K, d = seeds.shape
        out = np.full(K, -2, np.int64)
        seed_in = np.all((seeds >= box.lower) & (seeds <= box.upper), axis=1)
        out[~seed_in] = -1
        rows = np.flatnonzero(seed_in)
        if not len(rows) or not len(keys_idx):
            return out
        base, order = lat.locate(seeds[rows])
        V = lat.simplex_vertices(base, order)  # (n, d+1, d)
        vin = box.contains(V.reshape(-1, d)).reshape(len(rows), d + 1)
        _, masks = simplex_edges(order)
        r, c = np.nonzero(vin[:, self.first] & vin[:, self.second])
        if not len(r):
            return out
        keys = box.pack_edges(V[r, self.first[c]], masks[r, c])
        pos = np.minimum(np.searchsorted(keys_idx, keys), len(keys_idx) - 1)
        hit = keys_idx[pos] == keys
        hr, hc = r[hit], comp_idx[pos[hit]]
        if len(hr):
            lo = np.full(len(rows), np.iinfo(np.int64).max)
            hi = np.full(len(rows), -1)
            np.minimum.at(lo, hr, hc)
            np.maximum.at(hi, hr, hc)
            found = hi >= 0
            if np.any(lo[found] != hi[found]):  # pragma: no cover - an internal invariant
                raise RuntimeError(
                    "trace cache: the crossing edges of one simplex lie on two cached components"
                )
            out[rows[found]] = hi[found]
        return out

    def merge(self, tr: TraceResult) -> np.ndarray:
        """Add the components of a finished, streamed trace; their cache ids (one per component
        of ``tr``). A component already held (traced meanwhile by another thread: complete
        components are equal or disjoint) keeps its id."""
        n = len(tr.components)
        keys, ec = tr.edge_keys, tr.edge_component
        if n == 0:
            return np.zeros(0, np.int64)
        keys_idx, comp_idx = self.index
        order = np.argsort(ec, kind="stable")
        start = np.searchsorted(ec[order], np.arange(n + 1))
        first_key = keys[order[start[:-1]]]
        gid = np.empty(n, np.int64)
        held = np.zeros(n, bool)
        if len(keys_idx):
            pos = np.minimum(np.searchsorted(keys_idx, first_key), len(keys_idx) - 1)
            held = keys_idx[pos] == first_key
        for c, tc in enumerate(tr.components):
            if held[c]:
                gid[c] = comp_idx[pos[c]]
                if self.components[gid[c]].edges != tc.edges:  # pragma: no cover - invariant
                    raise RuntimeError("trace cache: a component was traced twice differently")
                continue
            gid[c] = len(self.components)
            self.components.append(
                _Component(
                    edges=int(tc.edges),
                    obstacle_ids=tc.obstacle_ids.copy(),
                    obstacle_counts=tc.obstacle_counts.copy(),
                    faces=int(tc.faces),
                )
            )
        add = ~held[ec]
        all_keys = np.concatenate([keys_idx, keys[add]])
        all_comp = np.concatenate([comp_idx, gid[ec[add]]])
        o = np.argsort(all_keys, kind="stable")
        all_keys, all_comp = all_keys[o], all_comp[o]
        if np.any(all_keys[1:] == all_keys[:-1]):  # pragma: no cover - an internal invariant
            raise RuntimeError("trace cache: a new component shares an edge with a cached one")
        self.index = (all_keys, all_comp)
        return gid


class TraceCache:
    """The traced boundary components of one obstacle region, for many queries of one scene.

    Pass it as ``tracer`` to :func:`~nopath.certificate.certify_problem` (or let
    :func:`nopath.certify_many` make one). It serves one problem's obstacle region
    (:meth:`bind`): the function, box and continuous joints; start and goal may change. Inside,
    one table per lattice (resolution, offset), traced box and refinement setting. Safe to
    share between threads. See the module docstring for why its answers are a fresh trace's.
    """

    def __init__(self) -> None:
        self._tables: dict[tuple, _Table] = {}
        self._lock = threading.Lock()
        self._owner: tuple | None = None
        self._calls = self._answered = self._traced = self._not_kept = 0

    # ------------------------------------------------------------------ the problem served
    def bind(self, problem: Problem) -> None:
        """Serve ``problem``'s obstacle region; InputError if the cache already serves
        another one (another function, box or set of continuous joints)."""
        owner = (
            problem.fn,
            problem.lower.tobytes(),
            problem.upper.tobytes(),
            problem.periodic.tobytes(),
        )
        with self._lock:
            if self._owner is None:
                self._owner = owner
                return
            same = self._owner[0] is owner[0] and self._owner[1:] == owner[1:]
        if not same:
            raise InputError(
                f"this TraceCache serves another obstacle region than problem {problem.name!r} "
                "(another function, joint box or continuous joints): use one cache per scene "
                "(Problem.with_endpoints keeps the region)"
            )

    @property
    def stats(self) -> CacheStats:
        """Counts so far (:class:`CacheStats`)."""
        with self._lock:
            tables = list(self._tables.values())
            return CacheStats(
                calls=self._calls,
                answered=self._answered,
                traced=self._traced,
                not_kept=self._not_kept,
                components=sum(len(t.components) for t in tables),
                edges=sum(t.edges for t in tables),
            )

    def _table(self, lattice: Lattice, lower, upper, cfg: TraceConfig) -> _Table:
        lo = np.array(lower, dtype=np.float64).reshape(-1)
        hi = np.array(upper, dtype=np.float64).reshape(-1)
        key = (
            lattice.dim,
            lattice.resolution,
            lattice.offset.tobytes(),
            lo.tobytes(),
            hi.tobytes(),
            bool(cfg.refine),
            int(cfg.refine_iters) if cfg.refine else 0,
        )
        with self._lock:
            table = self._tables.get(key)
            if table is None:
                table = _Table(lattice, LatticeBox.create(lattice, lo, hi))
                self._tables[key] = table
            return table

    # ------------------------------------------------------------------ the tracer
    def __call__(
        self, fn, lattice: Lattice, lower, upper, seeds, config: TraceConfig | None = None
    ) -> TraceResult:
        """:func:`~nopath.triangulation.trace.trace_components` for these seeds, from the cache
        where it can, tracing the rest to completion (``config.stop`` is not used: a trace is
        kept only when complete). ``fn`` must be the bound problem's traced function."""
        t0 = time.perf_counter()
        cfg = config if config is not None else TraceConfig()
        if cfg.stream:
            raise InputError(
                "the trace cache keeps no streamed edges per query: use stream=False "
                "(certify one query alone for its streamed edges)"
            )
        if not isinstance(lattice, Lattice):
            raise InputError(f"lattice must be a nopath.triangulation.Lattice, got {lattice!r}")
        seeds = np.asarray(seeds, dtype=np.float64)
        if seeds.ndim != 2 or seeds.shape[1] != lattice.dim:
            raise InputError(f"seeds must have shape (K, {lattice.dim}), got {seeds.shape}")
        if not np.all(np.isfinite(seeds)):
            raise InputError("seeds must be finite")
        table = self._table(lattice, lower, upper, cfg)
        handle = table.lookup(seeds)
        new = np.flatnonzero(handle == -2)
        records = {}
        traced = None
        if len(new):
            traced = trace_components(
                fn,
                lattice,
                lower,
                upper,
                seeds[new],
                dataclasses.replace(cfg, stream=True, stop=None, settle=None, focus=None),
            )
            sc = traced.seed_component
            on = sc >= 0
            if traced.incomplete is None and traced.edge_keys is not None:
                with self._lock:
                    gid = table.merge(traced)
            else:  # answers this call only
                gid = _LOCAL + np.arange(len(traced.components), dtype=np.int64)
                for tc in traced.components:
                    records[int(gid[tc.id])] = _Component(
                        tc.edges, tc.obstacle_ids, tc.obstacle_counts, int(tc.faces)
                    )
            handle[new] = -1
            handle[new[on]] = gid[sc[on]]
        with self._lock:
            self._calls += 1
            if traced is None or traced.edges == 0:
                self._answered += 1
            else:
                self._traced += 1
                self._not_kept += int(traced.incomplete is not None)
            comps = table.components
            for h in np.unique(handle[(handle >= 0) & (handle < _LOCAL)]).tolist():
                records[h] = comps[h]
        return _result(handle, records, traced, t0)


def _result(handle: np.ndarray, records: dict, traced: TraceResult | None, t0: float):
    """The TraceResult of one call: the components its seeds lie on, ordered by smallest seed."""
    on = np.flatnonzero(handle >= 0)
    uniq, first = np.unique(handle[on], return_index=True)
    by_seed = uniq[np.argsort(on[first], kind="stable")]
    local = {int(h): i for i, h in enumerate(by_seed.tolist())}
    seed_component = np.full(handle.shape[0], -1, np.int64)
    components = []
    for h, i in local.items():
        mine = np.flatnonzero(handle == h)
        seed_component[mine] = i
        rec = records[h]
        components.append(
            TracedComponent(
                id=i,
                edges=rec.edges,
                obstacle_ids=rec.obstacle_ids.copy(),
                obstacle_counts=rec.obstacle_counts.copy(),
                seeds=mine.astype(np.int64),
                reaches_boundary=rec.faces != 0,
                faces=rec.faces,
            )
        )
    return TraceResult(
        components=tuple(components),
        seed_component=seed_component,
        edges=int(sum(c.edges for c in components)),
        fn_evals=0 if traced is None else int(traced.fn_evals),
        layers=0 if traced is None else int(traced.layers),
        peak_frontier=0 if traced is None else int(traced.peak_frontier),
        incomplete=None if traced is None else traced.incomplete,
        elapsed=time.perf_counter() - t0,
        layer_stats=() if traced is None else traced.layer_stats,
        peak_memory_bytes=0 if traced is None else int(traced.peak_memory_bytes),
    )
