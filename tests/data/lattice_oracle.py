"""Brute-force oracle of the tracer (shared by ``tests/test_trace.py`` and the backend
conformance suite ``tests/test_backends.py``).

It enumerates *every* lattice vertex of a small box, builds all triangles as 2-faces of the
Freudenthal–Kuhn simplices of every cube (permutation chains ``u, u + e_p1, u + e_p1 + e_p2,
…`` — not the tracer's offset tables), links crossing edges that share a triangle and takes
connected components with scipy. Shares no code with the tracer beyond the lattice's
coordinates and key packing.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from nopath.triangulation.lattice import Lattice, LatticeBox
from nopath.triangulation.trace import TraceConfig, trace_components


# --------------------------------------------------------------------------------------------
# brute-force oracle
# --------------------------------------------------------------------------------------------
class Oracle:
    """All crossing edges of a box, their triangle-adjacency components, by enumeration."""

    def __init__(self, fn, lat: Lattice, lower, upper):
        d = lat.dim
        lower = np.asarray(lower, float)
        upper = np.asarray(upper, float)
        self.lower, self.upper = lower, upper
        corners = np.array(list(itertools.product(*zip(lower, upper, strict=True))))
        yc = lat.to_lattice(corners)
        a = np.floor(yc.min(axis=0)).astype(int) - 2
        b = np.ceil(yc.max(axis=0)).astype(int) + 2
        shape = tuple(b - a + 1)
        grid = np.stack(np.meshgrid(*[np.arange(lo, hi + 1) for lo, hi in zip(a, b, strict=True)],
                                    indexing="ij"), axis=-1).reshape(-1, d)  # fmt: skip
        X = lat.to_cartesian(grid)
        inbox = np.all((X >= lower) & (X <= upper), axis=1)
        # box faces beyond each vertex: bit 2i below lower[i], bit 2i+1 above upper[i]
        vface = np.zeros(len(grid), np.int64)
        for i in range(d):
            vface |= (X[:, i] < lower[i]).astype(np.int64) << (2 * i)
            vface |= (X[:, i] > upper[i]).astype(np.int64) << (2 * i + 1)
        out = fn(X)
        vals, ids = out if isinstance(out, tuple) else (out, np.full(len(X), -1))
        inside = np.asarray(vals) <= 0  # sign rule
        nv = len(grid)
        strides = np.array([int(np.prod(shape[i + 1 :])) for i in range(d)])
        cube = np.all(grid < b, axis=1)  # cubes whose far corner is in the grid
        cube_ids = np.flatnonzero(cube)
        # Only cubes with corners of both signs can hold a crossing edge, and every triangle
        # that matters (two crossing edges, or one crossing edge next to the box) lies in a
        # simplex of such a cube: the others are skipped (no loss; 6-D stays affordable).
        any_in = np.zeros(len(cube_ids), bool)
        any_out = np.zeros(len(cube_ids), bool)
        for corner in itertools.product((0, 1), repeat=d):
            c = cube_ids + int(np.dot(corner, strides))
            any_in |= inside[c]
            any_out |= ~inside[c]
        cube_ids = cube_ids[any_in & any_out]
        adj_a, adj_b, bnd_edges, bnd_faces = [], [], [], []
        for perm in itertools.permutations(range(d)):
            chain = [cube_ids]
            for axis in perm:
                chain.append(chain[-1] + strides[axis])
            for i, j, k in itertools.combinations(range(d + 1), 3):
                A, B, C = chain[i], chain[j], chain[k]
                eAB, eAC, eBC = A * nv + B, A * nv + C, B * nv + C
                cAB = inside[A] != inside[B]
                cAC = inside[A] != inside[C]
                cBC = inside[B] != inside[C]
                full = inbox[A] & inbox[B] & inbox[C]
                # exactly two of the three edges cross in a crossing triangle
                for e1, e2, c1, c2 in ((eAB, eAC, cAB, cAC), (eAB, eBC, cAB, cBC),
                                       (eAC, eBC, cAC, cBC)):  # fmt: skip
                    both = c1 & c2
                    adj_a.append(e1[both & full])
                    adj_b.append(e2[both & full])
                # in-box crossing edge sharing a triangle with a crossing edge leaving the box
                for e_in, _e_out, c_in, c_out, p, q, r in (
                    (eAB, eAC, cAB, cAC, A, B, C), (eAB, eBC, cAB, cBC, A, B, C),
                    (eAC, eAB, cAC, cAB, A, C, B), (eAC, eBC, cAC, cBC, A, C, B),
                    (eBC, eAB, cBC, cAB, B, C, A), (eBC, eAC, cBC, cAC, B, C, A),
                ):  # fmt: skip
                    sel = c_in & c_out & inbox[p] & inbox[q] & ~inbox[r]
                    bnd_edges.append(e_in[sel])
                    bnd_faces.append(vface[r[sel]])
        adj_a = np.concatenate(adj_a)
        adj_b = np.concatenate(adj_b)
        # every in-box crossing edge (including ones in no in-box triangle), from the cubes
        allc = []
        for perm in itertools.permutations(range(d)):
            chain = [cube_ids]
            for axis in perm:
                chain.append(chain[-1] + strides[axis])
            for i, j in itertools.combinations(range(d + 1), 2):
                P, Q = chain[i], chain[j]
                ok = inbox[P] & inbox[Q] & (inside[P] != inside[Q])
                allc.append(P[ok] * nv + Q[ok])
        self.edge_ids = np.unique(np.concatenate(allc))
        n = len(self.edge_ids)
        ia = np.searchsorted(self.edge_ids, adj_a)
        ib = np.searchsorted(self.edge_ids, adj_b)
        g = sp.coo_matrix((np.ones(len(ia)), (ia, ib)), shape=(n, n))
        self.n_comp, self.label = connected_components(g, directed=False)
        bnd = np.unique(np.concatenate(bnd_edges))
        self.comp_boundary = np.zeros(self.n_comp, bool)
        self.comp_boundary[self.label[np.searchsorted(self.edge_ids, bnd)]] = True
        # faces per component: those beyond the third vertex of any such triangle
        all_bnd = np.concatenate(bnd_edges)
        self.comp_faces = np.zeros(self.n_comp, np.int64)
        np.bitwise_or.at(self.comp_faces, self.label[np.searchsorted(self.edge_ids, all_bnd)],
                         np.concatenate(bnd_faces))  # fmt: skip
        # edge keys in the tracer's packing, for comparison
        self.box = LatticeBox.create(lat, lower, upper)
        P, Q = self.edge_ids // nv, self.edge_ids % nv
        masks = ((grid[Q] - grid[P]) << np.arange(d)).sum(axis=1)
        self.keys = self.box.pack_edges(grid[P], masks)
        # obstacle id at each crossing: the endpoint with the smaller |f|
        v = np.asarray(vals, float)
        self.obst = np.where(np.abs(v[P]) <= np.abs(v[Q]), ids[P], ids[Q])
        self.lat, self.grid, self.nv = lat, grid, nv
        self.index = {tuple(p): i for i, p in enumerate(grid.tolist())}

    def seed_components(self, seed) -> set[int]:
        """Oracle components of the crossing edges (in the box) of the seed's simplex; none for a
        seed outside the closed box (the tracer's documented convention: such seeds start
        nothing)."""
        seed = np.asarray(seed, float)
        if not np.all((seed >= self.lower) & (seed <= self.upper)):
            return set()
        base, order = self.lat.locate(np.asarray(seed, float).reshape(1, -1))
        V = self.lat.simplex_vertices(base, order)[0]
        ids = [self.index[tuple(v)] for v in V.tolist()]
        comps = set()
        for p, q in itertools.combinations(ids, 2):
            e = min(p, q) * self.nv + max(p, q)
            k = np.searchsorted(self.edge_ids, e)
            if k < len(self.edge_ids) and self.edge_ids[k] == e:
                comps.add(int(self.label[k]))
        return comps

    def component_keys(self, comps) -> np.ndarray:
        return np.sort(self.keys[np.isin(self.label, list(comps))])


def check_against_oracle(fn, lat, lower, upper, seeds, **cfg):
    """Trace from ``seeds`` and compare everything with the oracle; returns the result."""
    res = trace_components(fn, lat, lower, upper, seeds, TraceConfig(stream=True, **cfg))
    orc = Oracle(fn, lat, lower, upper)
    keys = res.edge_keys
    assert len(np.unique(keys)) == len(keys), "an edge was emitted twice"
    assert res.edges == len(keys)
    seed_comps = [orc.seed_components(s) for s in seeds]
    want_all = set().union(*seed_comps)
    assert np.array_equal(np.sort(keys), orc.component_keys(want_all)), (
        f"traced set differs from oracle: traced {len(keys)}, oracle "
        f"{len(orc.component_keys(want_all))}"
    )
    for k, comps in enumerate(seed_comps):
        if not comps:
            assert res.seed_component[k] == -1, f"seed {k} has no crossing edge"
            continue
        c = res.components[res.seed_component[k]]
        mine = np.sort(keys[res.edge_component == c.id])
        assert np.array_equal(mine, orc.component_keys(comps)), f"component of seed {k}"
        assert c.edges == len(mine)
        assert c.reaches_boundary == bool(orc.comp_boundary[list(comps)].any()), f"boundary {k}"
        want_faces = int(np.bitwise_or.reduce(orc.comp_faces[list(comps)]))
        assert c.faces == want_faces, f"faces of seed {k}: {c.faces:#x} != {want_faces:#x}"
        assert c.reaches_boundary == (c.faces != 0)
        assert k in c.seeds.tolist()
        # obstacle ids at crossings, counted exactly
        sel = np.isin(orc.label, list(comps))
        o = orc.obst[sel]
        o = o[o >= 0]
        u, cnt = np.unique(o, return_counts=True)
        assert np.array_equal(c.obstacle_ids, u) and np.array_equal(c.obstacle_counts, cnt)
    # a seed simplex's crossing edges are connected, so each seed has one oracle component
    assert all(len(c) <= 1 for c in seed_comps)
    distinct = {next(iter(c)) for c in seed_comps if c}
    assert len(res.components) == len(distinct), "tracer and oracle component counts"
    return res, orc
