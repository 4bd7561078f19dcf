"""Focused tracing (``TraceConfig.focus``): which waiting edges a layer expands.

A best-first order for a search whose caller waits for seeds' sets to meet: the edges found
wait in a pool, each with the squared distance from its midpoint to the nearest *target* seed
of another set (taken when it is found), and each layer expands, per set holding a target, its
share of the nearest waiting edges. The order is the only thing decided here; soundness does
not depend on it (every union the tracer makes joins two edges that share a triangle), and a
pool that drains gives the tracer the same edges as a breadth-first search.

NumPy and one compiled kernel, no I/O.
"""

from __future__ import annotations

import numpy as np

from nopath.triangulation import _kernels as _k

#: Most target seeds a priority is measured against (more are thinned evenly: the priority is
#: a heuristic, and its cost is linear in the targets).
_MAX_TARGETS = 64

#: A focused layer expands at least this fraction of the edges traced so far, so that a search
#: that does not meet (its targets lie on different components) ends in few, large layers.
_GROWTH = 1 / 128

#: Pacing: no target set expands more of its waiting edges in a layer than the target set with
#: the fewest waiting ones has, or than this many, whichever is more. A small closed surface
#: (a pocket round the goal) is then traced to its end at the pace of its own frontier, not
#: after as many layers of a large one (scara-big: 47 k edges instead of 161 k).
_PACE = 256


class Waiting:
    """Edges found and not yet expanded: keys, labels, first-vertex signs, priorities (all (n,)
    views of buffers that grow by doubling; a lower priority is expanded first, ``inf`` last,
    NaN: not measured yet). Appending copies only the new rows, and taking a selection is one
    compiled pass (:func:`nopath.triangulation._kernels.pool_split`)."""

    def __init__(self) -> None:
        #: set once a target set had nothing left to expand: focus is over for this trace
        self.off = False
        #: some edges were left waiting since the pool was last taken whole
        self.held_back = False
        self._empty()

    @property
    def keys(self) -> np.ndarray:
        return self._keys[: self.n]

    @property
    def labels(self) -> np.ndarray:
        return self._labels[: self.n]

    @property
    def fin(self) -> np.ndarray:
        return self._fin[: self.n]

    @property
    def prio(self) -> np.ndarray:
        return self._prio[: self.n]

    def arrays(self) -> list[np.ndarray]:
        """The buffers (for memory accounting: their whole capacity is held)."""
        return [self._keys, self._labels, self._fin, self._prio]

    def grow_bytes(self, m: int) -> int:
        """Bytes :meth:`add` of ``m`` rows allocates (0 when they fit)."""
        if self.n == 0:
            return 8 * m  # the priorities; the rows themselves are borrowed
        if self.n + m > self._keys.shape[0] or self._borrowed:
            return 25 * max(2 * self._keys.shape[0], self.n + m, 1024)
        return 0

    def add(self, keys, labels, fin) -> None:
        """Append edges; their priorities are NaN until measured. Into an empty pool the
        arrays are borrowed, not copied (a layer that is taken whole costs no copy); they are
        copied before anything is written to them."""
        m = keys.shape[0]
        if self.n == 0:
            self._keys, self._labels, self._fin = keys, labels, fin
            self._prio = np.full(m, np.nan)
            self.n, self._borrowed = m, True
            return
        if self.n + m > self._keys.shape[0] or self._borrowed:
            cap = max(2 * self._keys.shape[0], self.n + m, 1024)
            for name in ("_keys", "_labels", "_fin", "_prio"):
                old = getattr(self, name)
                grown = np.empty(cap, old.dtype)
                grown[: self.n] = old[: self.n]
                setattr(self, name, grown)
            self._borrowed = False
        a, b = self.n, self.n + m
        self._keys[a:b] = keys
        self._labels[a:b] = labels
        self._fin[a:b] = fin
        self._prio[a:b] = np.nan
        self.n = b

    def take(self, sel: np.ndarray | None):
        """Remove and return (keys, labels, fin) of the rows ``sel`` (bool (n,); None: all),
        in pool order."""
        if sel is None:
            out = self.keys, self.labels, self.fin
            self._empty()
            return out
        if self._borrowed:  # the rest is compacted in place: not in the caller's arrays
            self._keys, self._labels = self._keys.copy(), self._labels.copy()
            self._fin = self._fin.copy()
            self._borrowed = False
        m = int(np.count_nonzero(sel))
        out = np.empty(m, np.int64), np.empty(m, np.int64), np.empty(m, bool)
        taken = _k.pool_split(self._keys, self._labels, self._fin, self._prio, self.n, sel, *out)
        self.n -= taken
        return out

    def _empty(self) -> None:
        self.n = 0
        self._borrowed = False
        self._keys = np.empty(0, np.int64)
        self._labels = np.empty(0, np.int64)
        self._fin = np.empty(0, bool)
        self._prio = np.empty(0, np.float64)


def target_sets(roots: np.ndarray, targets) -> tuple[np.ndarray, np.ndarray]:
    """Valid targets (seed indices with an edge) and their sets' roots, both (T,) int64.

    ``roots`` (K,): each seed's set (-1: no edge). Raises ``ValueError`` on an index out of
    range (a caller's bug, not a user's input)."""
    t = np.unique(np.asarray(targets, dtype=np.int64).reshape(-1))
    if t.size and (t[0] < 0 or t[-1] >= roots.shape[0]):
        raise ValueError(f"focus returned seed indices outside 0..{roots.shape[0] - 1}")
    r = roots[t]
    keep = r >= 0
    return t[keep], r[keep]


def priorities(mid: np.ndarray, edge_root: np.ndarray, tpoints: np.ndarray, troot: np.ndarray):
    """(N,) squared distance from each midpoint (N, d) to the nearest target point (T, d) of a
    set other than the edge's; ``inf`` for edges of sets that hold no target."""
    if tpoints.shape[0] > _MAX_TARGETS:
        pick = np.linspace(0, tpoints.shape[0] - 1, _MAX_TARGETS).round().astype(np.int64)
        tpoints, troot = tpoints[pick], troot[pick]
    h = np.full(mid.shape[0], np.inf)
    aims = np.isin(edge_root, troot)
    for j in range(tpoints.shape[0]):
        d2 = np.sum((mid - tpoints[j]) ** 2, axis=1)
        np.minimum(h, d2, out=h, where=aims & (edge_root != troot[j]))
    return h


def _quota(edges: int, batch: int) -> int:
    return max(int(batch), int(edges * _GROWTH))


def selective(wait: Waiting, sets: np.ndarray, edges: int, batch: int) -> bool:
    """Whether a layer may leave edges waiting: two or more sets hold targets and more than
    ``max(batch, edges * _GROWTH)`` edges wait."""
    return sets.shape[0] >= 2 and wait.n > _quota(edges, batch)


def set_rows(wait: Waiting, roots: np.ndarray, sets: np.ndarray) -> list[np.ndarray] | None:
    """Per target set, the rows of ``wait`` in it; None when one has none (it is a whole
    component: the sets it was to meet can no longer meet it, so focus is over)."""
    er = roots[wait.labels]
    rows = [np.flatnonzero(er == x) for x in sets.tolist()]
    return None if any(r.size == 0 for r in rows) else rows


def select(wait: Waiting, rows: list[np.ndarray], edges: int, batch: int) -> np.ndarray:
    """Rows of ``wait`` (priorities measured) to expand this layer, bool (n,): per target set
    (``rows`` from :func:`set_rows`), its share of the quota with the lowest priorities, paced
    (``_PACE``) by the set with the fewest waiting edges."""
    share = max(1, _quota(edges, batch) // len(rows))
    share = min(share, max(_PACE, min(ix.size for ix in rows)))
    sel = np.zeros(wait.n, bool)
    for ix in rows:
        if ix.size > share:
            ix = ix[np.argpartition(wait.prio[ix], share - 1)[:share]]
        sel[ix] = True
    return sel
