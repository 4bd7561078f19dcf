"""The lattice (nopath.triangulation): normalisation, coordinates, point location, keys, triangles.

Oracles are independent of the code under test: the Gram matrix and edge lengths are checked
against DESIGN.md §2's formulas, point location against barycentric coordinates, and the
triangle tables against a brute-force enumeration of the Freudenthal–Kuhn simplices.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nopath.errors import InputError
from nopath.triangulation import _kernels as _trace_kernels
from nopath.triangulation.lattice import (
    Lattice,
    LatticeBox,
    coxeter_matrix,
    crosses,
    mask_vector,
    simplex_edges,
    triangle_count,
    triangle_table,
)

DIMS = [1, 2, 3, 4, 5, 6, 7]


@pytest.mark.parametrize("d", DIMS)
def test_matrix_normalisation(d):
    M = coxeter_matrix(d)
    gram = 2.0 * (np.eye(d) - np.ones((d, d)) / (d + 1))
    np.testing.assert_allclose(M.T @ M, gram, atol=1e-14, err_msg="MᵀM != 2(I − J/(d+1))")
    assert np.array_equal(M, np.triu(M)), "M must be upper triangular"
    assert np.all(np.diag(M) > 0)
    if d == 1:
        assert M[0, 0] == 1.0, "d = 1 is the plain grid"


@pytest.mark.parametrize("d", DIMS)
def test_edge_lengths_and_circumradius(d):
    lam = 0.37
    lat = Lattice.create(d, lam, seed=3)
    for m in range(1, d + 1):
        y = np.zeros((2, d))
        y[1, :m] = 1
        x = lat.to_cartesian(y)
        want = lam * math.sqrt(2 * m * (d + 1 - m) / (d + 1))
        assert math.isclose(np.linalg.norm(x[1] - x[0]), want, rel_tol=1e-12), f"m={m}"
        assert math.isclose(lat.edge_length(m), want, rel_tol=1e-12)
    # circumradius of an actual simplex: centre c with |v_i − c| equal for all vertices
    base, order = lat.locate(np.full((1, d), 0.123))
    V = lat.to_cartesian(lat.simplex_vertices(base, order)[0])
    A = 2 * (V[1:] - V[0])
    b = np.sum(V[1:] ** 2, axis=1) - np.sum(V[0] ** 2)
    c = np.linalg.solve(A, b)
    R = np.linalg.norm(V - c, axis=1)
    np.testing.assert_allclose(R, R[0], rtol=1e-10)
    assert math.isclose(R[0], lat.circumradius, rel_tol=1e-10)
    table = {2: 0.667, 3: 0.791, 4: 0.894, 5: 0.986, 6: 1.069}
    if d in table:
        assert abs(lat.circumradius / lam - table[d]) < 1e-3, "DESIGN.md §2 figures"


def test_create_offsets():
    a = Lattice.create(3, 0.2, seed=7)
    b = Lattice.create(3, 0.2, seed=7)
    assert np.array_equal(a.offset, b.offset), "same seed, same offset"
    assert not np.array_equal(a.offset, Lattice.create(3, 0.2, seed=8).offset)
    r = np.linalg.solve(a.matrix, a.offset / 0.2)
    assert np.all((r >= 0) & (r < 1)), "offset is a point of one lattice cell"
    assert np.array_equal(Lattice.create(3, 0.2, seed=None).offset, np.zeros(3))
    explicit = Lattice.create(3, 0.2, seed=7, offset=[1.0, 2.0, 3.0])
    assert np.array_equal(explicit.offset, [1.0, 2.0, 3.0]), "explicit offset wins"
    with pytest.raises(InputError, match=r"1\.\.7"):
        Lattice.create(8, 0.1)
    with pytest.raises(InputError):
        Lattice.create(2, -1.0)
    with pytest.raises(InputError):
        Lattice(2, 0.1, np.zeros(3))
    assert issubclass(InputError, ValueError)


@pytest.mark.parametrize("d", DIMS)
def test_cartesian_roundtrip_and_kernel_bitwise(d):
    lat = Lattice.create(d, 0.31, seed=d)
    rng = np.random.default_rng(d)
    span = 50 if d < 7 else 20  # a 7-D box of +-50 needs more than an int64's key bits
    Y = rng.integers(-span, span, size=(200, d))
    X = lat.to_cartesian(Y)
    np.testing.assert_allclose(lat.to_lattice(X), Y, atol=1e-9)
    # the tracer's kernel must produce the very same floats (box membership, fn arguments)
    box = LatticeBox.create(lat, X.min(axis=0) - 1, X.max(axis=0) + 1)
    keys = box.pack_vertices(Y)
    Xk = np.empty_like(X)
    _trace_kernels.vertex_points(
        keys, d, box.shifts, (np.int64(1) << box.bits) - 1, box.origin, lat.matrix,
        lat.resolution, lat.offset, Xk,
    )  # fmt: skip
    assert np.array_equal(Xk, X), "kernel and to_cartesian differ bitwise"


def _barycentric(lat, X, base, order):
    V = lat.to_cartesian(lat.simplex_vertices(base, order).reshape(-1, lat.dim))
    V = V.reshape(len(X), lat.dim + 1, lat.dim)
    T = np.transpose(V[:, 1:] - V[:, :1], (0, 2, 1))
    lam_rest = np.linalg.solve(T, (X - V[:, 0])[..., None])[..., 0]
    return np.concatenate([1 - lam_rest.sum(axis=1, keepdims=True), lam_rest], axis=1)


@st.composite
def located_points(draw):
    d = draw(st.integers(2, 6))
    lam = draw(st.floats(0.01, 10.0))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    lat = Lattice.create(d, lam, seed=seed)
    # lattice coordinates with deliberate degeneracies: integers (on hyperplanes), repeated
    # fractional parts (ties, on the simplices' shared faces) and a nudge of one ulp
    Yf = rng.integers(-20, 20, size=(64, d)) + rng.random((64, d))
    Yf[:16] = np.round(Yf[:16])
    Yf[16:32, 1] = np.floor(Yf[16:32, 1]) + (Yf[16:32, 0] - np.floor(Yf[16:32, 0]))
    Yf[32:40] = np.nextafter(np.round(Yf[32:40]), np.inf)
    Yf[40:48] = np.nextafter(np.round(Yf[40:48]), -np.inf)
    return lat, lat.to_cartesian(Yf)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(located_points())
def test_locate_contains_point(case):
    lat, X = case
    base, order = lat.locate(X)
    assert base.dtype == np.int64 and order.dtype == np.int64
    assert np.array_equal(np.sort(order, axis=1), np.tile(np.arange(lat.dim), (len(X), 1)))
    bary = _barycentric(lat, X, base, order)
    assert bary.min() > -1e-7, f"point outside its simplex: min barycentric {bary.min()}"


@pytest.mark.parametrize("d", DIMS)
def test_simplex_vertices_chain(d):
    lat = Lattice.create(d, 1.0, seed=1)
    base, order = lat.locate(np.random.default_rng(0).normal(size=(10, d)))
    V = lat.simplex_vertices(base, order)
    assert V.shape == (10, d + 1, d)
    assert np.array_equal(V[:, 0], base)
    steps = np.diff(V, axis=1)
    assert np.all(steps.sum(axis=2) == 1) and np.all(steps >= 0)
    assert np.array_equal(np.argmax(steps, axis=2), order)
    first, masks = simplex_edges(order)
    pairs = [(i, j) for i in range(d + 1) for j in range(i + 1, d + 1)]
    for p, (i, j) in enumerate(pairs):
        assert first[p] == i
        np.testing.assert_array_equal(mask_vector(masks[:, p], d), V[:, j] - V[:, i])


def _kuhn_triangles_through(d, s):
    """Third vertices of triangles through the edge (0, 1_S), by brute force over simplices.

    Every simplex containing 0 and 1_S is a Kuhn chain in a cube c + [0,1]^d, c ∈ {−1,0}^d.
    """
    target = tuple((s >> i) & 1 for i in range(d))
    zero = (0,) * d
    found = set()
    for c in itertools.product((-1, 0), repeat=d):
        for perm in itertools.permutations(range(d)):
            v = list(c)
            chain = [tuple(v)]
            for axis in perm:
                v[axis] += 1
                chain.append(tuple(v))
            if zero in chain and target in chain:
                found.update(w for w in chain if w not in (zero, target))
    return found


@pytest.mark.parametrize("d", [1, 2, 3, 4])
def test_triangle_table_matches_brute_force(d):
    tab = triangle_table(d)
    for s in range(1, 1 << d):
        rows = range(tab.start[s], tab.start[s + 1])
        m = bin(s).count("1")
        assert len(rows) == triangle_count(d, m), f"S={s:b}"
        w_set = {tuple(tab.w_offset[t]) for t in rows}
        assert len(w_set) == len(rows), "duplicate triangles"
        assert w_set == _kuhn_triangles_through(d, s), f"triangles through S={s:b}"
        u = np.zeros(d, np.int64)
        v = mask_vector(np.array([s]), d)[0]
        for t in rows:
            w = tab.w_offset[t]
            for off, mask, ends in (
                (tab.near_offset[t], tab.near_mask[t], (u, w)),
                (tab.far_offset[t], tab.far_mask[t], (v, w)),
            ):
                lo_end = off
                hi_end = off + mask_vector(np.array([mask]), d)[0]
                got = {tuple(lo_end), tuple(hi_end)}
                assert got == {tuple(e) for e in ends}, f"S={s:b} t={t}"


def test_triangle_counts_design_figures():
    assert [triangle_count(4, m) for m in range(1, 5)] == [14, 8, 8, 14]
    assert [triangle_count(5, m) for m in range(1, 6)] == [30, 16, 12, 16, 30]
    assert len(triangle_table(6).w_offset) == 1806
    for d in range(2, 7):
        tab = triangle_table(d)
        sizes = [bin(s).count("1") for s in range(1, 1 << d)]
        assert list(np.diff(tab.start)[1:]) == [triangle_count(d, m) for m in sizes]


@pytest.mark.parametrize("d", [2, 3, 5, 6])
def test_key_packing_roundtrip_and_neighbours(d):
    lat = Lattice.create(d, 0.3, seed=2)
    box = LatticeBox.create(lat, -np.ones(d), np.ones(d))
    rng = np.random.default_rng(d)
    X = rng.uniform(-1, 1, size=(300, d))
    base, order = lat.locate(X)
    V = lat.simplex_vertices(base, order)
    first, masks = simplex_edges(order)
    u = V[:, first[0]]
    keys = box.pack_edges(u, masks[:, 0])
    assert keys.dtype == np.int64 and np.all(keys >= 0)
    ub, mb = box.unpack_edges(keys)
    assert np.array_equal(ub, u) and np.array_equal(mb, masks[:, 0])
    # distinct edges have distinct keys
    bases = V[:, first].reshape(-1, d)
    all_keys = box.pack_edges(bases, masks.reshape(-1))
    edges = {(tuple(b), int(m)) for b, m in zip(bases.tolist(), masks.reshape(-1), strict=True)}
    assert len(np.unique(all_keys)) == len(edges), "key collision"
    # batched neighbours: both edges of each triangle share a vertex with the source edge
    src, nb = box.neighbour_edges(keys[:20])
    a0, b0 = box.edge_endpoints(keys[:20][src])
    for col in range(2):
        a1, b1 = box.edge_endpoints(nb[:, col])
        shared = (
            np.all(a0 == a1, axis=1).astype(int) + np.all(a0 == b1, axis=1)
            + np.all(b0 == a1, axis=1) + np.all(b0 == b1, axis=1)
        )  # fmt: skip
        assert np.all(shared == 1), "neighbour shares exactly one vertex with the source"
    per_src = np.bincount(src, minlength=20)
    want = [triangle_count(d, bin(int(m)).count("1")) for m in masks[:20, 0]]
    assert np.all(per_src <= want)


def test_packing_too_big_is_input_error():
    lat = Lattice.create(6, 0.001, seed=0)
    with pytest.raises(InputError, match="int64 edge key"):
        LatticeBox.create(lat, -np.full(6, 10.0), np.full(6, 10.0))
    with pytest.raises(ValueError):
        LatticeBox.create(lat, np.ones(6), np.zeros(6))
    # 7-D: the message says how many bits the box needs and which resolution would fit
    lat7 = Lattice.create(7, 0.01, seed=0)
    box = -np.full(7, np.pi), np.full(7, np.pi)
    with pytest.raises(InputError, match=r"d=7 needs (\d+) bits \(7 mask bits") as info:
        LatticeBox.create(lat7, *box)
    fits = float(str(info.value).split("(about ")[1].split(" or coarser")[0])
    LatticeBox.create(Lattice.create(7, fits * 1.01, seed=0), *box)  # the hint fits
    with pytest.raises(InputError, match="int64 edge key"):
        LatticeBox.create(Lattice.create(7, fits / 1.2, seed=0), *box)
    lat2 = Lattice.create(2, 0.1, seed=0)
    box = LatticeBox.create(lat2, [-1, -1], [1, 1])
    with pytest.raises(InputError):
        box.pack_vertices(np.array([[10**6, 0]]))


def test_box_contains_closed():
    lat = Lattice.create(2, 1.0, seed=None)
    x = lat.to_cartesian(np.array([[3, 2]]))[0]
    box = LatticeBox.create(lat, x - 5, x)  # vertex exactly on the upper face
    assert box.contains(np.array([[3, 2]]))[0], "the box is closed"
    box2 = LatticeBox.create(lat, x - 5, np.nextafter(x, -np.inf))
    assert not box2.contains(np.array([[3, 2]]))[0]


def test_sign_rule():
    a = np.array([-1.0, 0.0, 0.0, 1.0, -0.0, np.nan])
    b = np.array([1.0, 1e-300, -1.0, 2.0, 1.0, -1.0])
    assert crosses(a, b).tolist() == [True, True, False, False, True, True]


@pytest.mark.parametrize("d", [2, 4, 6, 7])
def test_locate_is_bit_stable_across_batch_sizes(d):
    """A point gets the same lattice coordinates, bit for bit, alone and in any batch (points
    on and next to cell faces included, where a last-bit difference changes the simplex)."""
    from nopath.triangulation import Lattice

    lat = Lattice.create(d, 0.1, seed=5)
    rng = np.random.default_rng(d)
    Y = rng.integers(-20, 20, size=(300, d)) + rng.choice([0.0, 0.5, 1e-12, 1 - 1e-12], (300, d))
    X = np.concatenate([lat.to_cartesian(Y), rng.normal(size=(300, d))])
    whole = lat.to_lattice(X)
    base, order = lat.locate(X)
    for n in (1, 7, 64, 257):
        for s in range(0, len(X), n):
            part = lat.to_lattice(X[s : s + n])
            assert np.array_equal(part, whole[s : s + n])
            b, o = lat.locate(X[s : s + n])
            assert np.array_equal(b, base[s : s + n]) and np.array_equal(o, order[s : s + n])
