"""The tracer's driver: the frontier policy over a backend (paper, Alg. 2–3).

Multi-source breadth-first search over *crossing edges*: two crossing edges are adjacent iff
they share a triangle. The backend (:class:`~nopath.triangulation.backend.TraceBackend`) makes
layer 0 from the seeds' simplices and layer ``k+1`` from layer ``k``; this module decides
everything else:

* **layers**: count each produced layer (progress, :class:`LayerStats`), expand it, repeat
  until no edge is left;
* **focus** (``TraceConfig.focus``): found edges wait in a pool
  (:mod:`nopath.triangulation._focus`) and each layer expands the part nearest to the targets;
  only the order changes;
* **early stop** (``TraceConfig.stop``, then ``TraceConfig.settle``) once per layer, with the
  seeds' current components (and, for ``settle``, which of them still have edges to expand);
* **budgets**: ``max_edges`` and ``max_seconds`` between layers and (through the backend's
  ``check``) between chunks of a layer; ``max_memory_bytes`` by the backend's accounting,
  which raises :class:`~nopath.triangulation.backend.MemoryBudget`;
* the **result**: components from the backend's per-label totals, and the stream.

Knows no kernels, tables or array layouts: a backend that passes the conformance suite plugs
in unchanged.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from nopath.triangulation import _focus
from nopath.triangulation.backend import LabelTotals, MemoryBudget, TraceBackend
from nopath.triangulation.results import (
    LayerStats,
    TraceConfig,
    TracedComponent,
    TraceProgress,
    TraceResult,
)


@dataclass
class _LayerRun:
    """What the layer loop produced."""

    edges: int = 0
    peak: int = 0
    layers: int = 0
    stats: list = field(default_factory=list)
    incomplete: str | None = None
    stopped: str | None = None
    open_roots: np.ndarray | None = None
    """After a ``stop``/``settle`` stop: the roots of the sets that still had edges to expand."""


def drive(backend: TraceBackend, seeds: np.ndarray, cfg: TraceConfig, t0: float) -> TraceResult:
    """Trace from ``seeds`` (K, d) with ``backend`` under ``cfg``; ``t0`` is the start time
    (``time.perf_counter``) the budgets and ``elapsed`` count from."""
    run = _run_layers(backend, seeds, cfg, t0)
    totals = backend.totals()
    components, seed_component, label_comp = _components(totals, _complete_roots(run, totals))
    backend.release()  # the stream's concatenation may need the tables' room
    stream_fields: dict[str, np.ndarray] = {}
    peak = backend.peak_bytes
    if cfg.stream:
        fields, peak = _stream_fields(backend, label_comp, seeds.shape[1])
        if fields is None:  # the streamed edges do not fit twice: give them up
            run.incomplete = run.incomplete or "max_memory"
        else:
            stream_fields = fields
    return TraceResult(
        components=tuple(components),
        seed_component=seed_component.astype(np.int64),
        edges=int(run.edges),
        fn_evals=int(backend.fn_evals),
        layers=int(run.layers),
        peak_frontier=int(run.peak),
        incomplete=run.incomplete,
        stopped=run.stopped,
        elapsed=time.perf_counter() - t0,
        layer_stats=tuple(run.stats),
        peak_memory_bytes=int(peak),
        **stream_fields,
    )


def _complete_roots(run: _LayerRun, totals: LabelTotals) -> np.ndarray:
    """(K,) bool per root label: its set was traced to its end. Every set of a trace that ran
    to its end; none of one a budget cut short (it may have stopped mid-layer); after an early
    stop, the sets with no edge left to expand."""
    K = totals.roots.shape[0]
    if run.incomplete is not None:
        return np.zeros(K, bool)
    done = np.ones(K, bool)
    if run.open_roots is not None:
        done[run.open_roots] = False
    return done


def _open_roots(tr: TraceBackend, labels: np.ndarray, wait) -> np.ndarray:
    """Sorted unique roots of the sets that still have edges to expand: the frontier's
    ``labels`` and the focus pool's."""
    roots = tr.roots()
    parts = [roots[np.asarray(labels, dtype=np.int64)]]
    if wait is not None and wait.n:
        parts.append(roots[np.asarray(wait.labels, dtype=np.int64)])
    return np.unique(np.concatenate(parts))


def _early_stop(tr: TraceBackend, cfg: TraceConfig, labels, wait, run: _LayerRun) -> bool:
    """Ask ``cfg.stop`` and then ``cfg.settle`` whether tracing may end here (after a whole
    layer, with more to trace); record the answer and the open sets."""
    seed_roots = _seed_roots(tr)
    if cfg.stop is not None:
        run.stopped = cfg.stop(seed_roots)
    open_roots = None
    if run.stopped is None and cfg.settle is not None:
        open_roots = _open_roots(tr, labels, wait)
        run.stopped = cfg.settle(seed_roots, np.isin(seed_roots, open_roots) & (seed_roots >= 0))
    if run.stopped is not None:
        run.open_roots = _open_roots(tr, labels, wait) if open_roots is None else open_roots
    return run.stopped is not None


def _seed_roots(backend: TraceBackend) -> np.ndarray:
    """(K,) each seed's current component (root label), -1 for a seed that started nothing."""
    return np.where(backend.seeds_with_edges(), backend.roots(), -1)


def _run_layers(tr: TraceBackend, seeds: np.ndarray, cfg: TraceConfig, t0: float) -> _LayerRun:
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
        keys, labels = tr.start(seeds)
        layer = 0
        while keys.shape[0] or waiting():
            fin = np.zeros(0, bool)
            own = [] if cfg.stream else [keys, labels]  # else the stream holds them
            if keys.shape[0]:
                tr.hold(own)
                fin = tr.count(keys, labels, layer)
                run.edges += keys.shape[0]
                run.peak = max(run.peak, keys.shape[0])
                run.layers = layer + 1
                elapsed = time.perf_counter() - t0
                run.stats.append(_layer_stats(tr, layer, keys, run.edges, elapsed, not cut_short))
                if cfg.progress is not None:
                    snap = TraceProgress(layer, run.edges, keys.shape[0], elapsed, tr.fn_evals)
                    cfg.progress(snap)
                if run.incomplete is not None:  # this layer was the last one produced
                    break
                if run.edges > cfg.max_edges:  # only layer 0 can get here: later ones are
                    run.incomplete = "max_edges"  # checked while they are produced
                    break
            tr.hold([*own, fin])
            if wait is not None:
                picked = _focus_layer(tr, cfg, wait, seeds, keys, labels, fin, layer, run)
                keys, labels, fin = picked
                tr.hold([keys, labels, fin, *wait.arrays()])
            keys, labels, reason = tr.expand(keys, labels, fin, layer, between_chunks)
            del fin
            tr.hold([keys, labels] + ([] if wait is None else wait.arrays()))
            layer += 1
            if reason is not None:
                run.incomplete = reason  # count the edges found so far, then stop
                cut_short = True
                continue
            more = keys.shape[0] + waiting()
            if more and _early_stop(tr, cfg, labels, wait, run):
                break
            # A budget makes the result incomplete only if there is more to trace.
            if more and run.edges + keys.shape[0] > cfg.max_edges:
                run.incomplete = "max_edges"
            elif more and time.perf_counter() - t0 > cfg.max_seconds:
                run.incomplete = "max_seconds"
            if run.incomplete is not None and not keys.shape[0]:
                break  # nothing new to count: stop here
    except (MemoryError, MemoryBudget):
        run.incomplete = "max_memory"
    tr.hold([])
    return run


def _focus_layer(
    tr: TraceBackend, cfg: TraceConfig, wait, seeds, keys, labels, fin, layer: int, run: _LayerRun
):
    """Put the layer just counted into the pool; return the part of the pool to expand now
    (keys, labels, first-vertex signs). While part of it is left waiting the backend keeps
    every edge (:meth:`TraceBackend.keep_from`); when the pool is taken whole after that, it may
    keep a window again (:meth:`TraceBackend.resume_window`)."""
    if keys.shape[0]:
        tr.need(wait.grow_bytes(keys.shape[0]))
        wait.add(keys, labels, fin)
    sel = _focus_selection(tr, cfg, wait, seeds, run)
    if sel is None:
        picked = wait.take(None)
        if wait.held_back:  # the pool drains: breadth-first again from here
            tr.resume_window(picked[0], layer)
            wait.held_back = False
        return picked
    tr.keep_from(layer)
    wait.held_back = True
    return wait.take(sel)


def _focus_selection(tr: TraceBackend, cfg: TraceConfig, wait, seeds, run: _LayerRun):
    """The rows of the pool to expand now (bool (n,)), or None for all of them."""
    if wait.off or run.edges < cfg.focus_after:
        return None
    roots = tr.roots()
    sroots = np.where(tr.seeds_with_edges(), roots, -1)
    targets, troot = _focus.target_sets(sroots, cfg.focus(sroots))
    sets = np.unique(troot)
    if not _focus.selective(wait, sets, run.edges, cfg.focus_batch):
        return None
    rows = _focus.set_rows(wait, roots, sets)
    if rows is None:
        wait.off = True
        return None
    new = np.flatnonzero(np.isnan(wait.prio))  # priorities are measured when first needed
    if new.size:
        tr.need((16 * tr.dim + 16) * new.size)
        mid = tr.midpoints(wait.keys[new])
        wait.prio[new] = _focus.priorities(mid, roots[wait.labels[new]], seeds[targets], troot)
        del mid
    return _focus.select(wait, rows, run.edges, cfg.focus_batch)


def _layer_stats(tr: TraceBackend, layer: int, keys, edges: int, elapsed: float, complete: bool):
    return LayerStats(
        layer=layer,
        layer_edges=int(keys.shape[0]),
        total_edges=int(edges),
        fn_evals=int(tr.fn_evals),
        elapsed=elapsed,
        memory_bytes=tr.held_bytes(),
        complete=complete,
    )


def _components(t: LabelTotals, complete: np.ndarray):
    """(components, seed_component (K,), label_comp (K,)): roots are the smallest seed index of
    each set, components ordered by it; ``complete`` (K,) says per root whether its set was
    traced to its end."""
    K = t.roots.shape[0]
    root = t.roots
    comp_roots = np.unique(root[t.has_edge])
    comp_of_root = np.full(K, -1, np.int64)
    comp_of_root[comp_roots] = np.arange(comp_roots.shape[0])
    seed_component = np.where(t.has_edge, comp_of_root[root], -1)
    label_comp = comp_of_root[root]
    n_comp = comp_roots.shape[0]
    has = t.edges > 0
    comp_edges = np.bincount(label_comp[has], weights=t.edges[has], minlength=n_comp)
    comp_faces = np.zeros(n_comp, np.int64)
    lab = label_comp >= 0
    np.bitwise_or.at(comp_faces, label_comp[lab], t.faces[lab])
    comp_obs = np.zeros((n_comp, t.obstacle_ids.size), np.int64)
    if t.obstacle_ids.size:
        np.add.at(comp_obs, label_comp[lab], t.obstacle_counts[lab])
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
                obstacle_ids=t.obstacle_ids[nz].copy(),
                obstacle_counts=counts[nz].copy(),
                seeds=seed_order[seed_start[c] : seed_start[c + 1]].copy(),
                reaches_boundary=bool(comp_faces[c] != 0),
                faces=int(comp_faces[c]),
                complete=bool(complete[comp_roots[c]]),
            )
        )
    return components, seed_component, label_comp


def _stream_fields(tr: TraceBackend, label_comp: np.ndarray, d: int):
    """The streamed edges as arrays (None if they do not fit in memory twice), and the peak
    bytes with their concatenation counted."""
    streamed = tr.streamed()
    n_streamed = sum(p[0].shape[0] for p in streamed)
    peak = max(tr.peak_bytes, tr.held_bytes() + (32 + 8 * d) * n_streamed)
    try:
        if streamed:
            cols_ = zip(*streamed, strict=True)
            s_keys, s_labels, s_pts, s_obst = (np.concatenate(x) for x in cols_)
        else:
            s_keys = np.zeros(0, np.int64)
            s_labels = np.zeros(0, np.int64)
            s_pts = np.zeros((0, d), np.float64)
            s_obst = np.zeros(0, np.int64)
        fields = {
            "edge_keys": s_keys,
            "points": s_pts,
            "point_obstacle": s_obst.astype(np.int64),
            "edge_component": label_comp[s_labels] if s_labels.size else s_labels,
        }
        return fields, peak
    except MemoryError:
        return None, peak
