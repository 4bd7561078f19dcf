"""Freudenthal simplices of the lattice as arrays: vertices, facet neighbours, barycentric
coordinates, refinement into halves and the walk of a segment (pure array helpers, no I/O).

Conventions (``docs/architecture.md`` §3): in lattice coordinates ``y`` the triangulation is the
Freudenthal–Kuhn triangulation of ``Z^d``; a simplex is ``(base, perm)`` with vertices
``v_0 = base`` and ``v_k = v_{k-1} + e_{perm[k-1]}``. Its points are those ``y`` whose
fractional parts ``f = y - base`` satisfy ``1 >= f[perm[0]] >= ... >= f[perm[d-1]] >= 0``.

Halving the lattice refines the triangulation: the hyperplanes ``y_i ∈ Z`` and
``y_i - y_j ∈ Z`` that bound the simplices are among those of ``(1/2) Z^d``, so every simplex
is the union of ``2^d`` simplices of the half lattice (:func:`children`).
"""

from __future__ import annotations

import functools
import itertools

import numpy as np


@functools.cache
def permutations(dim: int) -> np.ndarray:
    """(d!, d) int64: every permutation of ``0..d-1`` in lexicographic order."""
    return np.array(list(itertools.permutations(range(dim))), dtype=np.int64)


def perm_index(perms: np.ndarray) -> np.ndarray:
    """(N, d) permutations -> (N,) int64 rank in :func:`permutations` (Lehmer code)."""
    perms = np.asarray(perms, dtype=np.int64)
    n, d = perms.shape
    rank = np.zeros(n, dtype=np.int64)
    for i in range(d):
        smaller_later = np.sum(perms[:, i + 1 :] < perms[:, i : i + 1], axis=1)
        rank = rank * (d - i) + smaller_later
    return rank


def vertices(base: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """(N, d) bases and (N, d) perms -> (N, d+1, d) vertices (same dtype as ``base``)."""
    n, d = base.shape
    steps = np.zeros((n, d + 1, d), dtype=base.dtype)
    rows = np.arange(n)[:, None]
    steps[rows, np.arange(1, d + 1)[None, :], perm] = 1
    return base[:, None, :] + np.cumsum(steps, axis=1)


def neighbour(base: np.ndarray, perm: np.ndarray, facet: int) -> tuple[np.ndarray, np.ndarray]:
    """The simplices across the facet opposite vertex ``facet`` (0..d) of each simplex.

    Opposite ``v_0``: base ``+ e_{perm[0]}``, perm rotated left; opposite ``v_d``: base
    ``- e_{perm[d-1]}``, perm rotated right; opposite ``v_k`` (0 < k < d): perm with positions
    ``k-1`` and ``k`` swapped, same base.
    """
    n, d = base.shape
    rows = np.arange(n)
    nb = base.copy()
    if facet == 0:
        nb[rows, perm[:, 0]] += 1
        np_ = np.roll(perm, -1, axis=1)
    elif facet == d:
        nb[rows, perm[:, d - 1]] -= 1
        np_ = np.roll(perm, 1, axis=1)
    else:
        np_ = perm.copy()
        np_[:, [facet - 1, facet]] = perm[:, [facet, facet - 1]]
    return nb, np_


def barycentric(Y: np.ndarray, base: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """(N, d) points in the simplices ``(base, perm)`` -> (N, d+1) barycentric coordinates."""
    n, d = Y.shape
    f = np.take_along_axis(Y - base, perm, axis=1)
    out = np.empty((n, d + 1))
    out[:, 0] = 1.0 - f[:, 0]
    out[:, 1:d] = f[:, :-1] - f[:, 1:]
    out[:, d] = f[:, d - 1]
    return out


def locate(Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, d) lattice points -> ``(base, perm)`` of a simplex containing each (stable ties)."""
    base = np.floor(Y)
    order = np.argsort(-(Y - base), axis=1, kind="stable").astype(np.int64)
    return base.astype(np.int64), order


@functools.cache
def _child_template(dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``2^d`` children of the simplex ``(0, identity)`` in doubled coordinates:
    offsets (2^d, d) in {0, 1} and perms (2^d, d)."""
    perms = permutations(dim)
    offsets, kids = [], []
    for o in itertools.product((0, 1), repeat=dim):
        o = np.array(o, dtype=np.int64)
        for p in perms:
            # centroid of the child (o, p) in doubled coordinates, then in the parent's
            v = vertices(o[None, :], p[None, :])[0].astype(np.float64)
            c = v.mean(axis=0) / 2.0
            if np.all(np.diff(c) < 0) and c[0] < 1.0 and c[-1] > 0.0:
                offsets.append(o)
                kids.append(p)
    offsets, kids = np.array(offsets), np.array(kids)
    assert len(offsets) == 2**dim, (dim, len(offsets))
    return offsets, kids


def children(base: np.ndarray, perm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ``2^d`` children of each simplex in the half lattice (doubled integer coordinates).

    Returns ``(bases (N, 2^d, d), perms (N, 2^d, d))``; child ``c`` of every simplex is the
    image of template child ``c`` under the simplex's coordinate permutation, so child numbers
    mean the same thing for every parent.
    """
    n, d = base.shape
    off, kid = _child_template(d)
    m = off.shape[0]
    cb = np.repeat(2 * base[:, None, :], m, axis=1)
    rows = np.arange(n)[:, None, None]
    cols = np.broadcast_to(perm[:, None, :], (n, m, d))
    cb[rows, np.arange(m)[None, :, None], cols] += off[None, :, :]
    cp = perm[:, kid]  # (N, m, d): perm[kid[c, k]]
    return cb, cp


def segment_pieces(Y0: np.ndarray, Y1: np.ndarray) -> np.ndarray:
    """Breakpoints ``0 = t_0 < ... < t_m = 1`` of the segment ``Y0 -> Y1`` (lattice coordinates)
    where it crosses a hyperplane ``y_i ∈ Z`` or ``y_i - y_j ∈ Z``: between two consecutive
    breakpoints the segment stays in one simplex."""
    d = Y0.shape[0]
    rows = [np.eye(d)[i] for i in range(d)]
    rows += [np.eye(d)[i] - np.eye(d)[j] for i in range(d) for j in range(i + 1, d)]
    ts = [np.array([0.0, 1.0])]
    for a in rows:
        z0, z1 = float(a @ Y0), float(a @ Y1)
        if z0 == z1:
            continue
        lo, hi = min(z0, z1), max(z0, z1)
        ks = np.arange(np.ceil(lo), np.floor(hi) + 1)
        ts.append((ks - z0) / (z1 - z0))
    t = np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))
    return t


@functools.cache
def child_vertex_parents(dim: int) -> np.ndarray:
    """(2^d, d+1, 2) int64: vertex ``k`` of child ``c`` is the midpoint of parent vertices
    ``[c, k, 0]`` and ``[c, k, 1]`` (equal for a parent corner), in the numbering of
    :func:`children` -- the same for every parent, since children are images of the template's
    under the parent's coordinate permutation, which keeps vertex numbers."""
    off, kid = _child_template(dim)
    P = vertices(np.zeros((1, dim), np.int64), np.arange(dim)[None])[0]  # (d+1, d) parent
    out = np.zeros((len(off), dim + 1, 2), dtype=np.int64)
    for c in range(len(off)):
        W = vertices(off[c][None], kid[c][None])[0]  # doubled coordinates
        for k in range(dim + 1):
            hits = [
                (a, b)
                for a in range(dim + 1)
                for b in range(a, dim + 1)
                if np.array_equal(P[a] + P[b], W[k])
            ]
            assert len(hits) == 1, (dim, c, k, hits)
            out[c, k] = hits[0]
    return out
