"""Private Numba kernels of the frontier tracer (structure-of-arrays, no Python objects).

Two open-addressing hash tables (linear probing, Fibonacci hashing, capacity ``2^(64−shift)``,
empty slot = key ``-1``; all keys are non-negative packed lattice keys):

* vertex cache: ``vtab`` (cap, 2) int64 rows ``[key << 1 | inside, stamp]`` beside ``vval,
  vobs`` (cap,) — vertex key -> its sign (``inside``: ``f <= 0``, the sign rule), the last layer
  the entry was used (entries older than a window are dropped on rebuild), f value, obstacle
  id. The probe that finds a third vertex in pass A so finds its sign and stamp in one cache
  line, and pass B reads no value for it (a vertex inserted after pass A has its value in
  ``vval``);
* visited edges: ``etab`` (cap, 3) int64 rows ``[key, layer << 32 | label, done]`` — edge key
  -> BFS layer, component label (a seed index, below 2^31) and the edge's ``done`` mask (below).
  One row a probe: the probe that finds a key finds its layer and label in the same cache line
  (with separate arrays a visited hit cost three cache misses, and pass B is a chain of such
  probes). With the reduced visited set only layers ``k−1, k, k+1`` count as visited.

The tables are larger than the L2 cache on robot scenes, so a probe is mostly a wait for
memory: passes A and B first compute the keys of all triangles of an edge and prefetch their
home rows (:func:`_prefetch_row`), then probe; pass C prefetches ``_AHEAD`` candidates ahead.
Prefetches are hints and change no value.

Edge keys are ``(vertex_key << d) | S``; packed coordinates make "add an offset vector" one
integer addition (``w_dk``, ``near_dk``, ``far_dk``, ``mask_dk`` are precomputed deltas).

**Triangles already looked at.** A triangle through two traced crossing edges needs looking at
from one side only: from there the other edge is found, or the two labels are united. Pass C
sets, in the row of every edge of the new layer ``k+1``, the bit of each triangle (its index
among the rows of the edge's mask in the triangle table, bits 0..62) through which a layer-``k``
edge found it; the edge's expansion skips those triangles (slot code ``-5``). That changes no
edge, component, face or union: the skipped triangle's other crossing edge is in layer ``k``
(visited: no candidate), the union of the two labels was made when the edge was found, and its
third vertex is an endpoint of that layer-``k`` edge (in the box, so no face). Only cache
stamps differ (a skipped third vertex is not stamped), so ``fn_evals`` may differ by the odd
re-evaluation. ``rev_near[t]`` / ``rev_far[t]`` give triangle ``t``'s index among the rows of
its near / far edge. So that the masks do not depend on chunking, pass B passes an edge of
layer ``k+1`` found by an earlier chunk on to pass C as a candidate (a duplicate there: a
union and a bit), as one pass over the layer would.

Box membership of a vertex repeats :meth:`~nopath.triangulation.Lattice.to_cartesian` operation by
operation (no fastmath, so no contraction or reassociation) so the floats agree bit for bit.
"""

from __future__ import annotations

import types

import llvmlite.ir as ir
import numpy as np
from numba import njit, prange
from numba import types as nbtypes
from numba.core import cgutils
from numba.extending import intrinsic

_FIB = np.uint64(0x9E3779B97F4A7C15)

#: Frontier edges (or vertices) per parallel work item of the passes that need per-edge scratch
#: coordinates: the scratch is allocated once per block (an allocation per edge cost more than
#: the edge's hash probes).
_BLOCK = 256

#: Low 32 bits of an edge row's second column: the label.
_LABEL_MASK = np.int64(0xFFFFFFFF)

#: Triangle indices ``>= _DONE_BITS`` among a mask's rows are never skipped (d = 7 has up to
#: 126 triangles through an edge; the int64 masks keep bits 0..62).
_DONE_BITS = 63


#: Candidates (pass C) or vertices (``insert_missing``) whose home row is prefetched ahead of
#: the one being inserted.
_AHEAD = 32


@intrinsic
def _prefetch_row(typingctx, tab, row):
    """Hint the CPU to fetch row ``row`` of the 2-D table ``tab`` into cache (LLVM's
    ``prefetch``: read, high locality; no effect on values, and a row out of range is never
    passed). The probes of the visited table are random reads of a table larger than L2: the
    next candidates' rows are fetched while one is inserted."""
    sig = nbtypes.void(tab, row)

    def codegen(context, builder, signature, args):
        aty = signature.args[0]
        ary = context.make_array(aty)(context, builder, args[0])
        zero = context.get_constant(nbtypes.intp, 0)
        ptr = cgutils.get_item_pointer(context, builder, aty, ary, [args[1], zero])
        i8p = builder.bitcast(ptr, ir.IntType(8).as_pointer())
        i32 = ir.IntType(32)
        # the intrinsic is mangled by its pointer type: "ptr" (opaque pointers) or "i8*"
        name = "llvm.prefetch.p0" if str(i8p.type) == "ptr" else "llvm.prefetch.p0i8"
        fnty = ir.FunctionType(ir.VoidType(), [i8p.type, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, name)
        builder.call(fn, [i8p, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True, inline="always")
def _done(done, tl):
    """Whether triangle ``tl`` (index among its edge's rows) is in the ``done`` mask."""
    return tl < _DONE_BITS and ((done >> tl) & 1) != 0


@njit(cache=True, inline="always")
def _home(key, shift):
    return np.int64((np.uint64(key) * _FIB) >> np.uint64(shift))


@njit(cache=True, inline="always")
def _find_row(tab, key, shift, low):
    """Row of ``key`` in a table whose column 0 holds ``key << low`` plus ``low`` flag bits (the
    vertex cache: ``low = 1``, the sign; the visited table: ``low = 0``), or -1."""
    m = tab.shape[0] - 1
    i = _home(key, shift)
    while True:
        k = tab[i, 0]
        if k >> low == key:
            return i
        if k == -1:
            return -1
        i = (i + 1) & m


@njit(cache=True, inline="always")
def _probe_row(tab, key, shift, low):
    """Row where ``key`` is (see :func:`_find_row`), or the empty row where it would go."""
    m = tab.shape[0] - 1
    i = _home(key, shift)
    while True:
        k = tab[i, 0]
        if k == -1 or k >> low == key:
            return i
        i = (i + 1) & m


@njit(cache=True, inline="always")
def _root(parent, x):
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


@njit(cache=True, inline="always")
def _union(parent, a, b):
    """Union by smallest index, so every root is the smallest seed index of its set."""
    ra = _root(parent, a)
    rb = _root(parent, b)
    if ra < rb:
        parent[rb] = ra
    elif rb < ra:
        parent[ra] = rb


@njit(cache=True)
def roots(parent):
    """(K,) root of every element (compresses paths)."""
    out = np.empty(parent.shape[0], np.int64)
    for i in range(parent.shape[0]):
        out[i] = _root(parent, i)
    return out


@njit(cache=True, inline="always")
def _decode(vk, shifts, fmask, origin, out):
    for j in range(out.shape[0]):
        out[j] = ((vk >> shifts[j]) & fmask[j]) + origin[j]


@njit(cache=True, inline="always")
def _in_box(y, mat, lam, off, lo, hi):
    d = y.shape[0]
    for r in range(d):
        acc = 0.0
        for j in range(d):
            acc = acc + mat[r, j] * np.float64(y[j])
        x = acc * lam + off[r]
        if not (x >= lo[r] and x <= hi[r]):
            return False
    return True


@njit(cache=True, inline="always")
def _box_faces(y, mat, lam, off, lo, hi):
    """Faces of the box ``[lo, hi]`` that vertex ``y`` violates: bit ``2r`` when its Cartesian
    coordinate ``r`` is below ``lo[r]``, bit ``2r + 1`` when above ``hi[r]`` (0: in the box).
    Same arithmetic as :func:`_in_box`, so ``_box_faces(...) == 0`` iff ``_in_box(...)``."""
    d = y.shape[0]
    faces = np.int64(0)
    for r in range(d):
        acc = 0.0
        for j in range(d):
            acc = acc + mat[r, j] * np.float64(y[j])
        x = acc * lam + off[r]
        if not (x >= lo[r]):
            faces |= np.int64(1) << np.int64(2 * r)
        elif not (x <= hi[r]):
            faces |= np.int64(1) << np.int64(2 * r + 1)
    return faces


def _lookup_third_vertices(
    fkeys, fdone, slot_off, d, shifts, fmask, origin, mat, lam, off, lo, hi, inner_lo,
    inner_hi, start, w_off, w_dk, vtab, vshift, layer, wslot, wkey,
):  # fmt: skip
    """Pass A: third vertex of every triangle of every frontier edge.

    ``wslot[s]`` becomes ``-3`` or ``-4`` (cached, outside or inside: the sign is read with
    the key), ``-1`` (vertex outside the box; ``wkey[s]`` is then the mask of the box faces it
    violates, see :func:`_box_faces`), ``-5`` (a triangle in the edge's ``fdone`` mask:
    skipped) or ``-2`` (not cached yet, key in ``wkey[s]``; it becomes the vertex's cache row
    when inserted). Returns the number of ``-2`` slots. An edge whose base lies in
    ``[inner_lo, inner_hi]`` (the box shrunk by the triangles' reach plus a rounding margin)
    has every third vertex in the box, so the exact test is skipped.
    """
    n = fkeys.shape[0]
    smask = (np.int64(1) << d) - 1
    max_tri = 1
    for m in range(start.shape[0] - 1):
        max_tri = max(max_tri, start[m + 1] - start[m])
    n_miss = 0
    for c in prange((n + _BLOCK - 1) // _BLOCK):
        u = np.empty(d, np.int64)  # scratch per block of edges, not per edge
        w = np.empty(d, np.int64)
        wks = np.empty(max_tri, np.int64)  # third vertices' keys of one edge (-1: none)
        for i in range(c * _BLOCK, min(n, (c + 1) * _BLOCK)):
            key = fkeys[i]
            s = key & smask
            vk = key >> d
            _decode(vk, shifts, fmask, origin, u)
            interior = _in_box(u, mat, lam, off, inner_lo, inner_hi)
            done = fdone[i]
            t0 = start[s]
            t1 = start[s + 1]
            base = slot_off[i] - t0
            # first the third vertices' keys (and their rows prefetched), then the probes
            for t in range(t0, t1):
                sl = base + t
                wks[t - t0] = -1
                if done != 0 and _done(done, t - t0):
                    wslot[sl] = -5
                    continue
                if not interior:
                    for j in range(d):
                        w[j] = u[j] + w_off[t, j]
                    faces = _box_faces(w, mat, lam, off, lo, hi)
                    if faces != 0:
                        wslot[sl] = -1
                        wkey[sl] = faces
                        continue
                wk = vk + w_dk[t]
                wks[t - t0] = wk
                _prefetch_row(vtab, _home(wk, vshift))
            for t in range(t0, t1):
                wk = wks[t - t0]
                if wk < 0:
                    continue
                sl = base + t
                idx = _find_row(vtab, wk, vshift, 1)
                wkey[sl] = wk
                if idx >= 0:
                    vtab[idx, 1] = layer
                    wslot[sl] = -3 - (vtab[idx, 0] & 1)
                else:
                    wslot[sl] = -2
                    n_miss += 1
    return n_miss


@njit(cache=True)
def insert_missing(slots, start, wslot, wkey, vtab, vshift, layer, new_idx, new_keys):
    """Insert the vertices of the ``-2`` slots ``slots[start:]`` (slot indices, increasing)
    into the cache (deduplicated), at most ``new_idx.shape[0]`` new ones; returns ``(n, stop)``:
    how many are new, and the position in ``slots`` where it stopped (``slots.shape[0]`` when
    done; else the next slot's vertex is new and there was no room).

    Their rows go to ``new_idx[:n]`` and to their slots, their keys to ``new_keys[:n]``; their
    values (and sign bits) must be filled in with :func:`store_values`.
    """
    n_new = 0
    room = new_idx.shape[0]
    n = slots.shape[0]
    for a in range(start, n):
        if a + _AHEAD < n:
            _prefetch_row(vtab, _home(wkey[slots[a + _AHEAD]], vshift))
        sl = slots[a]
        k = wkey[sl]
        i = _probe_row(vtab, k, vshift, 1)
        if vtab[i, 0] == -1:
            if n_new == room:
                return n_new, a
            vtab[i, 0] = k << 1
            new_idx[n_new] = i
            new_keys[n_new] = k
            n_new += 1
        vtab[i, 1] = layer
        wslot[sl] = i
    return n_new, n


@njit(cache=True)
def slot_signs(slots, stop, wslot, vval):
    """Slots ``slots[:stop]`` that hold a cache row get the sign code instead (``-4`` inside,
    ``-3`` outside, as pass A writes for cached vertices), so the cache may be rebuilt."""
    for a in range(stop):
        sl = slots[a]
        i = wslot[sl]
        if i >= 0:
            wslot[sl] = -4 if vval[i] <= 0.0 else -3


@njit(cache=True)
def store_values(idx, vals, ids, vtab, vval, vobs):
    """fn's values and obstacle ids of new cache rows ``idx``, and their sign bits (the sign
    rule: inside iff ``f <= 0``)."""
    for a in range(idx.shape[0]):
        i = idx[a]
        vval[i] = vals[a]
        vobs[i] = ids[a]
        if vals[a] <= 0.0:
            vtab[i, 0] |= 1


def _vertex_points(vk, d, shifts, fmask, origin, mat, lam, off, out):
    """(N,) vertex keys -> ``out`` (N, d) Cartesian points, in ``Lattice.to_cartesian``'s order."""
    n = vk.shape[0]
    for c in prange((n + _BLOCK - 1) // _BLOCK):
        y = np.empty(d, np.int64)
        for i in range(c * _BLOCK, min(n, (c + 1) * _BLOCK)):
            _decode(vk[i], shifts, fmask, origin, y)
            for r in range(d):
                acc = 0.0
                for j in range(d):
                    acc = acc + mat[r, j] * np.float64(y[j])
                out[i, r] = acc * lam + off[r]


def _expand_candidates(
    fkeys, flabel, fin_u, slot_off, d, start, near_dk, far_dk, wslot, wkey, vval, etab, eshift,
    layer, full, cand, hitlab, faces,
):  # fmt: skip
    """Pass B: per triangle, the other crossing edge, tested against the visited set.

    Exactly one of the triangle's two other edges crosses (sign rule): the one through ``u``
    when ``w`` and ``u`` differ, else the one through ``u + 1_S``. ``cand[s]`` is that edge's
    key if it is new (or in layer ``layer + 1``, found by an earlier chunk: pass C then unites
    and sets the triangle's bit), else ``-1``; ``hitlab[s]`` is the label it was found under
    when that differs from the source edge's (a union to make), else ``-1``. A third vertex
    outside the box (one of the triangle's other edges then crosses and leaves the box) ORs the
    faces it violates (``wkey`` of that slot, from pass A) into ``faces[i]``. A skipped slot
    (``-5``) is neither. Returns the number of candidates (``cand >= 0``) and the number of
    edges with ``faces[i] != 0``.
    """
    n = fkeys.shape[0]
    smask = (np.int64(1) << d) - 1
    n_cand = 0
    n_out = 0
    for i in prange(n):
        key = fkeys[i]
        s = key & smask
        lab = flabel[i]
        in_u = fin_u[i]
        t0 = start[s]
        base = slot_off[i] - t0
        fc = np.int64(0)
        t1 = start[s + 1]
        # first the other crossing edges' keys (in cand, their rows prefetched), then probes
        for t in range(t0, t1):
            sl = base + t
            idx = wslot[sl]
            hitlab[sl] = -1
            if idx == -5:  # in the edge's done mask
                cand[sl] = -1
                continue
            if idx == -1:
                cand[sl] = -1
                fc |= wkey[sl]
                continue
            in_w = idx == -4 if idx < 0 else vval[idx] <= 0.0
            if in_w != in_u:
                nk = key + near_dk[t]
            else:
                nk = key + far_dk[t]
            cand[sl] = nk
            _prefetch_row(etab, _home(nk, eshift))
        for t in range(t0, t1):
            sl = base + t
            nk = cand[sl]
            if nk < 0:
                continue
            j = _find_row(etab, nk, eshift, 0)
            el = etab[j, 1] >> 32 if j >= 0 else np.int64(-1)
            if j >= 0 and el != layer + 1 and (full or el >= layer - 1):
                info = etab[j, 1]
                cand[sl] = -1
                other = info & _LABEL_MASK
                hitlab[sl] = other if other != lab else -1
            else:  # cand[sl] is nk already, hitlab[sl] -1
                n_cand += 1
        faces[i] = fc
        if fc != 0:
            n_out += 1
    return n_cand, n_out


@njit(cache=True)
def insert_candidates(
    cand, hitlab, fkeys, slot_off, flabel, d, start, near_dk, rev_near, rev_far, tri, parent,
    etab, eshift, new_layer, full, out_keys, out_labels, i0, sl0, n0, room,
):  # fmt: skip
    """Pass C (serial, deterministic): dedup candidates into layer ``new_layer``, union labels,
    set the ``done`` bits of the triangles through which the new layer's edges were found
    (``tri``: the slots are the triangles of the frontier edges ``fkeys``; False for the seed
    layer, whose candidates come from no triangle).

    Starts at frontier edge ``i0``, slot ``sl0``, with ``n0`` edges already written to
    ``out_keys/out_labels``, and inserts at most ``room`` new edges: returns ``(n, i, sl)``, the
    edges written in all (in slot order) and where it stopped (``i == fkeys.shape[0]`` when
    done; else slot ``sl`` holds a new edge and there was no room: call again from there once
    the table is larger; a slot's union is made again then, which changes nothing).
    """
    n_out = n0
    smask = (np.int64(1) << d) - 1
    n_slots = cand.shape[0]
    for i in range(i0, flabel.shape[0]):
        lab = flabel[i]
        key = fkeys[i]
        t0 = start[key & smask] if tri else 0
        for sl in range(max(sl0, slot_off[i]), slot_off[i + 1]):
            if sl + _AHEAD < n_slots and cand[sl + _AHEAD] >= 0:
                _prefetch_row(etab, _home(cand[sl + _AHEAD], eshift))
            h = hitlab[sl]
            if h >= 0:
                _union(parent, lab, h)
            k = cand[sl]
            if k < 0:
                continue
            bit = np.int64(0)
            if tri:
                t = t0 + sl - slot_off[i]
                rv = rev_near[t] if k - key == near_dk[t] else rev_far[t]
                if rv < _DONE_BITS:
                    bit = np.int64(1) << rv
            j = _probe_row(etab, k, eshift, 0)
            info = etab[j, 1]
            if etab[j, 0] == k and (full or (info >> 32) >= new_layer - 2):
                other = info & _LABEL_MASK
                if other != lab:
                    _union(parent, lab, other)
                if (info >> 32) == new_layer:
                    etab[j, 2] |= bit
            else:
                if n_out - n0 == room:
                    return n_out, i, sl
                etab[j, 0] = k
                etab[j, 1] = (np.int64(new_layer) << 32) | lab
                etab[j, 2] = bit
                out_keys[n_out] = k
                out_labels[n_out] = lab
                n_out += 1
    return n_out, flabel.shape[0], n_slots


def _endpoint_values(keys, d, mask_dk, vtab, vval, vobs, vshift, layer, fa, fb, oa, ob):
    """Cached f values and obstacle ids of both endpoints of each edge; returns misses (a bug)."""
    n = keys.shape[0]
    smask = (np.int64(1) << d) - 1
    missing = 0
    for i in prange(n):
        key = keys[i]
        vk = key >> d
        ia = _find_row(vtab, vk, vshift, 1)
        ib = _find_row(vtab, vk + mask_dk[key & smask], vshift, 1)
        if ia < 0 or ib < 0:
            missing += 1
            continue
        vtab[ia, 1] = layer
        vtab[ib, 1] = layer
        fa[i] = vval[ia]
        fb[i] = vval[ib]
        oa[i] = vobs[ia]
        ob[i] = vobs[ib]
    return missing


@njit(cache=True)
def rebuild_vertex_cache(vtab, vval, vobs, min_stamp, ntab, nv, no, shift):
    """Fill the empty cache ``ntab, nv, no`` (``ntab[:, 0]`` all -1, capacity
    ``2^(64−shift)``) with the entries of stamp ``>= min_stamp``; returns how many. (Tables are
    allocated by the caller so that tracemalloc sees them.)"""
    count = 0
    for i in range(vtab.shape[0]):
        k = vtab[i, 0]
        if k >= 0 and vtab[i, 1] >= min_stamp:
            j = _probe_row(ntab, k >> 1, shift, 1)
            ntab[j, 0] = k
            ntab[j, 1] = vtab[i, 1]
            nv[j] = vval[i]
            no[j] = vobs[i]
            count += 1
    return count


@njit(cache=True)
def rebuild_edge_table(etab, min_layer, new, shift):
    """Fill the empty visited table ``new`` (keys all -1) with the rows of layer
    ``>= min_layer``; returns how many."""
    count = 0
    for i in range(etab.shape[0]):
        k = etab[i, 0]
        if k >= 0 and (etab[i, 1] >> 32) >= min_layer:
            j = _probe_row(new, k, shift, 0)
            new[j, 0] = k
            new[j, 1] = etab[i, 1]
            new[j, 2] = etab[i, 2]
            count += 1
    return count


@njit(cache=True)
def purge_table(tab, low, sh, min_value, shift, pa, pb, payload):
    """Delete, in place, every row of an open-addressing table whose ``tab[i, 1] >> sh`` is
    below ``min_value`` (the vertex cache: ``low = 1, sh = 0``, stamps; the visited table:
    ``low = 0, sh = 32``, layers), keeping every other row findable; ``pa``, ``pb`` (with
    ``payload``) are per-row arrays moved with the rows. Returns the rows left.

    Backward-shift deletion for linear probing: after a row is emptied, each following row of
    its cluster moves back into the hole unless its home lies cyclically in (hole, row]; so no
    row is ever separated from its home by an empty row. A second table, as a rebuild needs, is
    not allocated: a rebuild to the same size costs no memory.
    """
    m = tab.shape[0] - 1
    ncol = tab.shape[1]
    for i in range(tab.shape[0]):
        while tab[i, 0] != -1 and (tab[i, 1] >> sh) < min_value:
            hole = i
            j = i
            while True:
                j = (j + 1) & m
                k = tab[j, 0]
                if k == -1:
                    break
                home = _home(k >> low, shift)
                if hole <= j:
                    stays = hole < home and home <= j
                else:
                    stays = home > hole or home <= j
                if not stays:
                    for c in range(ncol):
                        tab[hole, c] = tab[j, c]
                    if payload:
                        pa[hole] = pa[j]
                        pb[hole] = pb[j]
                    hole = j
            tab[hole, 0] = -1
    count = 0
    for i in range(tab.shape[0]):
        if tab[i, 0] != -1:
            count += 1
    return count


@njit(cache=True)
def gather_done(keys, etab, eshift, out):
    """``out[i]``: the ``done`` mask of edge ``keys[i]`` (every key is in the table)."""
    n = keys.shape[0]
    for i in range(n):
        if i + _AHEAD < n:
            _prefetch_row(etab, _home(keys[i + _AHEAD], eshift))
        out[i] = etab[_find_row(etab, keys[i], eshift, 0), 2]


@njit(cache=True)
def restamp_edges(keys, etab, eshift, layer):
    """Set the layer of edges ``keys`` in the visited table to ``layer`` (labels and ``done``
    bits kept); returns how many were not in the table (0 unless there is a bug)."""
    n = keys.shape[0]
    missing = 0
    for i in range(n):
        if i + _AHEAD < n:
            _prefetch_row(etab, _home(keys[i + _AHEAD], eshift))
        j = _find_row(etab, keys[i], eshift, 0)
        if j < 0:
            missing += 1
            continue
        etab[j, 1] = (np.int64(layer) << 32) | (etab[j, 1] & _LABEL_MASK)
    return missing


@njit(cache=True)
def count_live_edges(etab, min_layer):
    """Rows of the visited table with a key and layer ``>= min_layer``."""
    c = 0
    for i in range(etab.shape[0]):
        if etab[i, 0] >= 0 and (etab[i, 1] >> 32) >= min_layer:
            c += 1
    return c


@njit(cache=True)
def count_live(vtab, min_stamp):
    """Vertex-cache entries with a key and stamp ``>= min_stamp``."""
    c = 0
    for i in range(vtab.shape[0]):
        if vtab[i, 0] >= 0 and vtab[i, 1] >= min_stamp:
            c += 1
    return c


@njit(cache=True)
def pool_split(keys, labels, fin, prio, n, sel, out_keys, out_labels, out_fin):
    """The focus pool's take (``_focus.Waiting.take``): rows ``i < n`` with ``sel[i]`` go to
    ``out_*`` in pool order, the others are compacted to the front of ``keys, labels, fin,
    prio`` in place (order kept). Returns how many were taken. One pass instead of eight
    fancy-indexed copies."""
    j = 0
    r = 0
    for i in range(n):
        if sel[i]:
            out_keys[j] = keys[i]
            out_labels[j] = labels[i]
            out_fin[j] = fin[i]
            j += 1
        else:
            keys[r] = keys[i]
            labels[r] = labels[i]
            fin[r] = fin[i]
            prio[r] = prio[i]
            r += 1
    return j


def _clear_keys(tab):
    """Mark every row of a new table empty (column 0 = -1). A large table is fresh memory, and
    the first write to each page is a page fault: threaded, the faults are taken on every core
    (a 400 MB visited table took 0.15 s on one)."""
    for i in prange(tab.shape[0]):
        tab[i, 0] = -1


def _serial_build(f):
    """``njit(cache=True)`` of a copy of ``f`` named ``<name>_serial``.

    Numba's on-disk cache keys a function by module, qualified name, line and signature, not
    by its target options (numba/numba#6845), so a serial and a parallel build of one Python
    function overwrite each other's cache entry and, in the next process, both load whichever
    was saved last: every small layer then woke the thread pool (or, the other way round,
    every large one ran on one thread). The copy has its own name, hence its own cache file.
    """
    g = types.FunctionType(f.__code__, f.__globals__, f.__name__ + "_serial", f.__defaults__)
    g.__qualname__ = f.__qualname__ + "_serial"
    g.__doc__ = f.__doc__
    return njit(cache=True)(g)


# Each batched kernel is compiled twice: threaded for large batches, serial for small ones
# (a small BFS layer costs less than waking the thread pool, notably on a loaded machine).
lookup_third_vertices = njit(cache=True, parallel=True)(_lookup_third_vertices)
lookup_third_vertices_serial = _serial_build(_lookup_third_vertices)
vertex_points = njit(cache=True, parallel=True)(_vertex_points)
vertex_points_serial = _serial_build(_vertex_points)
expand_candidates = njit(cache=True, parallel=True)(_expand_candidates)
expand_candidates_serial = _serial_build(_expand_candidates)
endpoint_values = njit(cache=True, parallel=True)(_endpoint_values)
endpoint_values_serial = _serial_build(_endpoint_values)
clear_keys = njit(cache=True, parallel=True)(_clear_keys)
clear_keys_serial = _serial_build(_clear_keys)
