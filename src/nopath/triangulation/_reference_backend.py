"""The reference tracer backend (``TraceConfig(backend="reference")``): plain NumPy, slow,
written to be obviously right and to be compared with.

Every choice is the simplest one that is correct: every vertex value ever computed is kept
(sorted keys, ``searchsorted``), every visited edge too (no reduced visited window, no cache
eviction, no ``done`` masks, no interior fast path, no hash tables), and the triangles of a
frontier edge come straight from :func:`~nopath.triangulation.lattice.triangle_table`. The
deduplication follows the rule of the protocol literally: in slot order (frontier edge, then
triangle), the first slot to find a new edge owns it; every other slot that finds it, and
every slot that finds an edge already visited, unites the two labels.
"""

from __future__ import annotations

import numpy as np

from nopath.triangulation.backend import (
    Evaluator,
    LabelTotals,
    MemoryBudget,
    box_faces,
    chunk_bounds,
    crossing_points,
    refine_crossings,
    seed_simplices,
    simplex_crossings,
)
from nopath.triangulation.lattice import Lattice, LatticeBox, mask_vector, triangle_table


class ReferenceBackend:
    """:class:`~nopath.triangulation.backend.TraceBackend` in plain NumPy (see the module)."""

    def __init__(self, fn, lattice: Lattice, box: LatticeBox, config, n_seeds: int):
        self.lat, self.box, self.cfg = lattice, box, config
        self.dim = lattice.dim
        self.ev = Evaluator(fn, config.chunk_size)
        self.tab = triangle_table(self.dim)
        K = int(n_seeds)
        self.parent = np.arange(K, dtype=np.int64)
        self.has_edge = np.zeros(K, bool)
        self.edges = np.zeros(K, np.int64)
        self.faces = np.zeros(K, np.int64)
        self.obs: dict[int, np.ndarray] = {}  # obstacle id -> (K,) crossings per label
        self.vkeys = np.zeros(0, np.int64)  # every vertex evaluated, sorted; values, ids
        self.vvals = np.zeros(0, np.float64)
        self.vids = np.zeros(0, np.int64)
        self.ekeys = np.zeros(0, np.int64)  # every visited edge, sorted; labels
        self.elabels = np.zeros(0, np.int64)
        self._stream: list[tuple[np.ndarray, ...]] = []
        self.held: list[np.ndarray] = []
        self.peak = 0

    # -- memory: the bytes of every array kept, checked before each batch -------------------
    def held_bytes(self) -> int:
        arrays = [self.vkeys, self.vvals, self.vids, self.ekeys, self.elabels, *self.held]
        arrays += [x for piece in self._stream for x in piece]
        b = sum(int(a.nbytes) for a in arrays)
        self.peak = max(self.peak, b)
        return b

    def need(self, nbytes: int) -> None:
        total = self.held_bytes() + int(nbytes)
        budget = self.cfg.max_memory_bytes
        if budget is not None and total > budget:
            raise MemoryBudget
        self.peak = max(self.peak, total)

    # -- union-find: the root of a set is its smallest label --------------------------------
    def _find(self, x: int) -> int:
        p = self.parent
        while p[x] != x:
            p[x] = p[p[x]]
            x = int(p[x])
        return x

    def _unite(self, a: np.ndarray, b: np.ndarray) -> None:
        """Unite label ``a[i]`` with ``b[i]`` for every i."""
        differ = a != b
        if not differ.any():
            return
        for x, y in np.unique(np.stack([a[differ], b[differ]], axis=1), axis=0).tolist():
            rx, ry = self._find(x), self._find(y)
            self.parent[max(rx, ry)] = min(rx, ry)

    # -- vertex values ------------------------------------------------------------------------
    def _values(self, vkeys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """fn's values and ids at vertices ``vkeys`` (n,) (all in the box); the ones never seen
        are evaluated, in order of first appearance."""
        uniq, first = np.unique(vkeys, return_index=True)
        seen = np.isin(uniq, self.vkeys)
        new = uniq[~seen][np.argsort(first[~seen], kind="stable")]
        if new.size:
            self.need(new.size * (8 * self.dim + 48))
            X = self.lat.to_cartesian(self.box.unpack_vertices(new))
            v, o = self.ev(X)
            keys = np.concatenate([self.vkeys, new])
            order = np.argsort(keys, kind="stable")
            self.vkeys = keys[order]
            self.vvals = np.concatenate([self.vvals, v])[order]
            self.vids = np.concatenate([self.vids, o])[order]
        pos = np.searchsorted(self.vkeys, vkeys)
        return self.vvals[pos], self.vids[pos]

    # -- edges --------------------------------------------------------------------------------
    def _add_edges(self, cand: np.ndarray, lab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Candidates ``cand`` found under labels ``lab`` (n,), in slot order: returns the new
        edges (keys, labels) in order of first appearance, and makes the unions."""
        self.need(cand.size * 64)
        uniq, first, inv = np.unique(cand, return_index=True, return_inverse=True)
        pos = np.searchsorted(self.ekeys, uniq)
        visited = np.zeros(uniq.size, bool)
        inside = pos < self.ekeys.size
        visited[inside] = self.ekeys[pos[inside]] == uniq[inside]
        owner = lab[first]
        owner[visited] = self.elabels[pos[visited]]
        self._unite(lab, owner[inv])
        fresh = np.flatnonzero(~visited)
        fresh = fresh[np.argsort(first[fresh], kind="stable")]
        keys, labels = uniq[fresh], owner[fresh]
        allk = np.concatenate([self.ekeys, keys])
        order = np.argsort(allk, kind="stable")
        self.ekeys = allk[order]
        self.elabels = np.concatenate([self.elabels, labels])[order]
        return keys, labels

    def start(self, seeds: np.ndarray):
        d, K = self.dim, seeds.shape[0]
        V, order, vfaces, vin = seed_simplices(self.lat, self.box, seeds)
        vals = np.zeros((K, d + 1), np.float64)
        if vin.any():
            vals[vin] = self._values(self.box.pack_vertices(V[vin]))[0]
        keys, rows = simplex_crossings(self.box, V, order, vin, vals)
        self.has_edge[rows] = True
        self.faces |= np.where(self.has_edge, np.bitwise_or.reduce(vfaces, axis=1), 0)
        return self._add_edges(keys, rows)

    def count(self, keys, labels, layer: int) -> np.ndarray:
        a, b = self.box.edge_endpoints(keys)
        fa, oa = self._values(self.box.pack_vertices(a))
        fb, ob = self._values(self.box.pack_vertices(b))
        obst = np.where(np.abs(fa) <= np.abs(fb), oa, ob)
        pts = None
        if self.cfg.stream or self.cfg.refine:
            pts, xa, xb = crossing_points(self.lat, self.box, keys, fa, fb)
            if self.cfg.refine:
                pts, obst = refine_crossings(self.ev, xa, xb, fa, fb, self.cfg.refine_iters)
        np.add.at(self.edges, labels, 1)
        for u in np.unique(obst[obst >= 0]).tolist():
            per_label = self.obs.setdefault(u, np.zeros(self.parent.size, np.int64))
            np.add.at(per_label, labels[obst == u], 1)
        if self.cfg.stream:
            self._stream.append((keys, labels, pts, obst))
        return fa <= 0

    def expand(self, keys, labels, inside_u, layer: int, check):
        ntri = np.diff(self.tab.start)[keys & ((1 << self.dim) - 1)]
        slot_off = np.concatenate([[0], np.cumsum(ntri)]).astype(np.int64)
        bounds = chunk_bounds(slot_off, int(self.cfg.layer_chunk_slots))
        parts = []
        reason = None
        for c in range(len(bounds) - 1):
            if c:
                reason = check(sum(p[0].size for p in parts))
                if reason is not None:
                    break
            s = slice(bounds[c], bounds[c + 1])
            parts.append(self._expand_chunk(keys[s], labels[s], inside_u[s]))
        new_keys = np.concatenate([p[0] for p in parts])
        new_labels = np.concatenate([p[1] for p in parts])
        return new_keys, new_labels, reason

    def _expand_chunk(self, keys, labels, inside_u):
        """Every triangle of every edge, in order (protocol: :meth:`TraceBackend.expand`)."""
        tab, box = self.tab, self.box
        base, masks = box.unpack_edges(keys)
        n_tri = tab.start[masks + 1] - tab.start[masks]
        src = np.repeat(np.arange(keys.size), n_tri)  # slot -> frontier edge
        t = (
            np.repeat(tab.start[masks], n_tri)
            + np.arange(src.size)
            - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
        )  # slot -> triangle-table row
        self.need(src.size * (40 * self.dim + 64))
        u = base[src]
        w = u + tab.w_offset[t]
        wfaces = box_faces(self.lat.to_cartesian(w), box.lower, box.upper)
        out = wfaces != 0  # the triangle's other crossing edge leaves the box
        np.bitwise_or.at(self.faces, labels[src[out]], wfaces[out])
        src, t, u, w = src[~out], t[~out], u[~out], w[~out]
        inside_w = self._values(box.pack_vertices(w))[0] <= 0
        near = box.pack_edges(u + tab.near_offset[t], tab.near_mask[t])  # through u and w
        far = box.pack_edges(u + tab.far_offset[t], tab.far_mask[t])  # through u + 1_S and w
        cand = np.where(inside_w != inside_u[src], near, far)
        return self._add_edges(cand, labels[src])

    # -- the rest of the protocol ---------------------------------------------------------------
    @property
    def fn_evals(self) -> int:
        return int(self.ev.evals)

    @property
    def peak_bytes(self) -> int:
        return int(self.peak)

    def roots(self) -> np.ndarray:
        return np.array([self._find(i) for i in range(self.parent.size)], dtype=np.int64)

    def seeds_with_edges(self) -> np.ndarray:
        return self.has_edge

    def midpoints(self, keys: np.ndarray) -> np.ndarray:
        base, masks = self.box.unpack_edges(keys)
        half = 0.5 * self.lat.resolution * (mask_vector(masks, self.dim) @ self.lat.matrix.T)
        return self.lat.to_cartesian(base) + half

    def keep_from(self, layer: int) -> None:
        """Nothing to do: every edge and vertex value is kept anyway."""

    def resume_window(self, keys, layer: int) -> None:
        """Nothing to do: every edge and vertex value is kept anyway."""

    def hold(self, arrays) -> None:
        self.held = list(arrays)

    def totals(self) -> LabelTotals:
        ids = np.array(sorted(self.obs), dtype=np.int64)
        counts = np.zeros((self.parent.size, ids.size), np.int64)
        for j, u in enumerate(ids.tolist()):
            counts[:, j] = self.obs[u]
        return LabelTotals(
            roots=self.roots(),
            has_edge=self.has_edge.copy(),
            edges=self.edges.copy(),
            faces=self.faces.copy(),
            obstacle_ids=ids,
            obstacle_counts=counts,
        )

    def streamed(self):
        return list(self._stream)

    def release(self) -> None:
        self.vkeys = self.ekeys = self.elabels = np.zeros(0, np.int64)
        self.vvals = np.zeros(0, np.float64)
        self.vids = np.zeros(0, np.int64)
