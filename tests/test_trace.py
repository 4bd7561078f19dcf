"""Tests of nopath.triangulation.trace against independent oracles.

The main oracle (``tests/data/lattice_oracle.py``) enumerates *every* lattice vertex of a small
box by brute force, builds all triangles as 2-faces of the Freudenthal–Kuhn simplices of every
cube (not the tracer's offset tables), links crossing edges that share a triangle and takes
connected components with scipy. The traced edge set from a seed must equal that seed's
component exactly, and so must the box faces its triangles reach.
Plus GUDHI's golden count (1118 edges).
"""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _data import load
from nopath.errors import InputError
from nopath.triangulation._numba_backend import NumbaBackend, _unique_counts, _unique_inverse
from nopath.triangulation.lattice import Lattice, LatticeBox, triangle_count
from nopath.triangulation.trace import (
    LayerStats,
    TraceConfig,
    TraceProgress,
    default_max_memory_bytes,
    trace_components,
)

_ORACLE = load("lattice_oracle")
Oracle = _ORACLE.Oracle
check_against_oracle = _ORACLE.check_against_oracle


# --------------------------------------------------------------------------------------------
# analytic test functions
# --------------------------------------------------------------------------------------------
def sphere(centre, r):
    c = np.asarray(centre, float)
    return lambda X: np.sum((X - c) ** 2, axis=1) - r * r


def torus(R, r):
    def f(X):
        rho = np.sqrt(X[:, 0] ** 2 + X[:, 1] ** 2)
        return (rho - R) ** 2 + np.sum(X[:, 2:] ** 2, axis=1) - r * r

    return f


def blobs(centres, radii):
    C = np.asarray(centres, float)
    Rr = np.asarray(radii, float)

    def f(X):
        v = np.sqrt(np.sum((X[:, None, :] - C[None]) ** 2, axis=2)) - Rr
        return v.min(axis=1), v.argmin(axis=1) + 10

    return f


def slab(c, w):
    return lambda X: np.abs(X[:, 0] - c) - w


BOXES = {2: (0.1, 1.3), 3: (0.22, 1.2), 4: (0.45, 1.5)}


def _lat_box(d, seed=0):
    lam, h = BOXES[d]
    return Lattice.create(d, lam, seed=seed), -np.full(d, h), np.full(d, h)


def _on_sphere(d, c, r, n, rng):
    v = rng.normal(size=(n, d))
    return np.asarray(c) + r * v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_sphere_matches_oracle(d):
    lat, lo, hi = _lat_box(d)
    res, orc = check_against_oracle(sphere(np.full(d, 0.05), 0.8), lat, lo, hi,
                                    _on_sphere(d, np.full(d, 0.05), 0.8, 1,
                                               np.random.default_rng(1)))  # fmt: skip
    assert len(res.components) == 1 and not res.components[0].reaches_boundary
    assert orc.n_comp == 1, "a sphere at this resolution is one component"


@pytest.mark.parametrize("d", [2, 3, 4])
def test_torus_matches_oracle(d):
    lat, lo, hi = _lat_box(d)
    R, r = 0.7, 0.3 if d > 2 else 0.2
    seed = np.zeros((1, d))
    seed[0, 0] = R + r
    check_against_oracle(torus(R, r), lat, lo, hi, seed)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_blobs_with_ids_match_oracle(d):
    lat, lo, hi = _lat_box(d)
    rng = np.random.default_rng(d)
    C = rng.uniform(-0.6, 0.6, size=(4, d))
    Rr = rng.uniform(0.2, 0.45, size=4)
    seeds = np.array([C[i] + Rr[i] * np.eye(d)[0] for i in range(4)])
    res, _ = check_against_oracle(blobs(C, Rr), lat, lo, hi, seeds)
    assert all(c.obstacle_ids.size for c in res.components), "blob ids recorded"


@pytest.mark.parametrize("d", [2, 3, 4])
def test_slab_cut_by_box(d):
    lat, lo, hi = _lat_box(d)
    seeds = np.zeros((2, d))
    seeds[0, 0], seeds[1, 0] = 0.1 - 0.3, 0.1 + 0.3
    res, _ = check_against_oracle(slab(0.1, 0.3), lat, lo, hi, seeds)
    assert len(res.components) == 2, "two planes, two components"
    assert all(c.reaches_boundary for c in res.components), "planes reach the box boundary"


@pytest.mark.parametrize("d", [2, 3])
def test_exact_zeros_at_vertices(d):
    """fn vanishes exactly on a set of vertices (sign rule: inside)."""
    lat = Lattice.create(d, BOXES[d][0], seed=None)
    lo, hi = -np.full(d, BOXES[d][1]), np.full(d, BOXES[d][1])
    x0 = lat.to_cartesian(np.array([[2] + [1] * (d - 1)]))[0]
    fn = lambda X: X[:, 0] - x0[0]  # noqa: E731 - exact zero at vertices with that coordinate
    res, _ = check_against_oracle(fn, lat, lo, hi, x0[None, :])
    assert res.edges > 0


def test_gudhi_golden_1118():
    lat = Lattice.create(3, 1.0, seed=None)
    r = 5.1111
    res = trace_components(sphere(np.zeros(3), r), lat, -np.full(3, 8.0), np.full(3, 8.0),
                           [[r, 0.0, 0.0]])  # fmt: skip
    assert res.edges == 1118, f"GUDHI's test value is 1118, traced {res.edges}"
    assert res.incomplete is None and len(res.components) == 1


def test_reduced_visited_equals_full():
    for d, lam in [(3, 0.1), (4, 0.25), (5, 0.45), (6, 0.7)]:
        lat = Lattice.create(d, lam, seed=d)
        f = blobs(np.array([np.full(d, -0.3), np.full(d, 0.35)]), [0.5, 0.45])
        seeds = np.array([np.full(d, -0.3) + 0.5 * np.eye(d)[0]])
        a = trace_components(f, lat, -np.ones(d), np.ones(d), seeds, TraceConfig(stream=True))
        b = trace_components(f, lat, -np.ones(d), np.ones(d), seeds,
                             TraceConfig(stream=True, full_visited=True))  # fmt: skip
        assert np.array_equal(a.edge_keys, b.edge_keys), f"d={d}: reduced != full visited"
        assert len(np.unique(a.edge_keys)) == a.edges, "no edge emitted twice"
        assert a.edges == b.edges and a.layers == b.layers


def test_two_seeds_one_sphere_one_component():
    lat, lo, hi = _lat_box(3)
    seeds = _on_sphere(3, [0, 0, 0], 0.8, 2, np.random.default_rng(5))
    res = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, seeds)
    assert len(res.components) == 1
    assert res.components[0].seeds.tolist() == [0, 1]
    assert res.seed_component.tolist() == [0, 0]
    single = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, seeds[:1])
    assert single.edges == res.edges, "the meeting fronts trace the same sphere once"


def test_two_disjoint_spheres_two_components():
    lat, lo, hi = _lat_box(3)
    f = blobs([[-0.5, 0, 0], [0.5, 0, 0]], [0.35, 0.35])
    seeds = np.array([[0.85, 0, 0], [-0.15, 0, 0], [-0.85, 0, 0]])
    res = trace_components(f, lat, lo, hi, seeds)
    assert len(res.components) == 2
    assert res.seed_component.tolist() == [0, 1, 1], "order by smallest seed index"
    assert res.components[0].seeds.tolist() == [0]
    assert res.components[1].seeds.tolist() == [1, 2]
    assert res.components[0].obstacle_ids.tolist() == [11]
    assert res.components[1].obstacle_ids.tolist() == [10]
    assert sum(c.edges for c in res.components) == res.edges


def test_seed_outside_box_or_off_surface():
    lat, lo, hi = _lat_box(2)
    seeds = np.array([[5.0, 5.0], [0.0, 0.0], [0.8, 0.0]])
    res = trace_components(sphere([0, 0], 0.8), lat, lo, hi, seeds)
    assert res.seed_component.tolist() == [-1, -1, 0]
    assert len(res.components) == 1


def test_no_seeds_and_bad_inputs():
    lat, lo, hi = _lat_box(2)
    res = trace_components(sphere([0, 0], 0.5), lat, lo, hi, np.zeros((0, 2)))
    assert res.edges == 0 and res.components == () and res.layers == 0
    with pytest.raises(InputError):
        trace_components(sphere([0, 0], 0.5), lat, lo, hi, np.zeros((1, 3)))
    with pytest.raises(InputError):
        trace_components(lambda X: np.full(len(X), np.nan), lat, lo, hi, [[0.5, 0]])
    with pytest.raises(InputError):
        trace_components(lambda X: np.zeros(len(X) + 1), lat, lo, hi, [[0.5, 0]])
    with pytest.raises(InputError):
        TraceConfig(chunk_size=0)


def test_budgets_and_progress():
    lat, lo, hi = _lat_box(3)
    seen: list[TraceProgress] = []
    full = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, [[0.8, 0, 0]],
                            TraceConfig(progress=seen.append))  # fmt: skip
    assert full.incomplete is None
    assert len(seen) == full.layers and [p.layer for p in seen] == list(range(full.layers))
    assert seen[-1].edges == full.edges
    assert all(b.edges > a.edges for a, b in itertools.pairwise(seen))
    assert max(p.frontier for p in seen) == full.peak_frontier
    cut = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, [[0.8, 0, 0]],
                           TraceConfig(max_edges=50))  # fmt: skip
    assert cut.incomplete == "max_edges" and 50 <= cut.edges < full.edges
    timed = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, [[0.8, 0, 0]],
                             TraceConfig(max_seconds=1e-9))  # fmt: skip
    assert timed.incomplete == "max_seconds"
    exact = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, [[0.8, 0, 0]],
                             TraceConfig(max_edges=full.edges))  # fmt: skip
    assert exact.incomplete is None, "a budget met exactly with nothing left is complete"


def test_chunking_and_eval_counts():
    lat, lo, hi = _lat_box(3)
    calls = []

    def f(X):
        calls.append(len(X))
        return np.sum(X * X, axis=1) - 0.64

    res = trace_components(f, lat, lo, hi, [[0.8, 0, 0]], TraceConfig(chunk_size=7))
    assert max(calls) <= 7 and sum(calls) == res.fn_evals
    assert res.fn_evals <= 3 * res.edges, "vertex cache: at most 3 evaluations per edge"


def test_stream_off_by_default_and_deterministic():
    lat, lo, hi = _lat_box(3)
    f = blobs([[-0.5, 0, 0], [0.5, 0, 0]], [0.35, 0.35])
    seeds = np.array([[0.85, 0, 0], [-0.15, 0, 0]])
    a = trace_components(f, lat, lo, hi, seeds)
    assert a.edge_keys is None and a.points is None and a.edge_component is None
    b = trace_components(f, lat, lo, hi, seeds, TraceConfig(stream=True))
    c = trace_components(f, lat, lo, hi, seeds, TraceConfig(stream=True))
    for field in ("edge_keys", "points", "point_obstacle", "edge_component", "seed_component"):
        assert np.array_equal(getattr(b, field), getattr(c, field)), field
    assert a.edges == b.edges and a.fn_evals == b.fn_evals


def test_crossing_points_and_refinement():
    lat, lo, hi = _lat_box(3)
    f = blobs([[-0.5, 0, 0], [0.5, 0, 0]], [0.35, 0.35])
    seeds = np.array([[0.85, 0, 0]])
    lin = trace_components(f, lat, lo, hi, seeds, TraceConfig(stream=True))
    cfg = TraceConfig(stream=True, refine=True, refine_iters=10)
    ref = trace_components(f, lat, lo, hi, seeds, cfg)
    assert np.array_equal(lin.edge_keys, ref.edge_keys)
    box = LatticeBox.create(lat, lo, hi)
    a, b = box.edge_endpoints(lin.edge_keys)
    xa, xb = lat.to_cartesian(a), lat.to_cartesian(b)
    # points lie on their edges
    t = np.sum((lin.points - xa) * (xb - xa), axis=1) / np.sum((xb - xa) ** 2, axis=1)
    np.testing.assert_allclose(lin.points, xa + t[:, None] * (xb - xa), atol=1e-12)
    assert np.all((t >= 0) & (t <= 1))
    err_lin = np.abs(f(lin.points)[0]).max()
    err_ref = np.abs(f(ref.points)[0]).max()
    assert err_ref < 1e-9 and err_lin > 1e-3, f"refinement: {err_lin} -> {err_ref}"
    assert ref.fn_evals == lin.fn_evals + 10 * lin.edges
    assert np.all(ref.point_obstacle == 11)


# --------------------------------------------------------------------------------------------
# property tests
# --------------------------------------------------------------------------------------------
@st.composite
def small_cases(draw):
    d = draw(st.integers(2, 3))
    lam = draw(st.floats(0.12, 0.35)) if d == 2 else draw(st.floats(0.25, 0.5))
    off_seed = draw(st.integers(0, 2**20))
    lat = Lattice.create(d, lam, seed=off_seed)
    c = np.array(draw(st.lists(st.floats(-0.3, 0.3), min_size=d, max_size=d)))
    r = draw(st.floats(0.3, 0.9))
    kind = draw(st.sampled_from(["sphere", "vertex_plane", "vertex_sphere"]))
    if kind == "sphere":
        fn = sphere(c, r)
        seed = c + r * np.eye(d)[0]
    else:
        # exact zeros: the zero set passes through lattice vertices (bit-identical floats)
        v = lat.to_cartesian(lat.locate(c[None])[0])[0]
        fn = (
            (lambda X: X[:, 0] - v[0])
            if kind == "vertex_plane"
            else sphere(v + r * np.eye(d)[0], r)
        )
        seed = v
    # seeds on / next to lattice hyperplanes: a vertex, an edge midpoint, nudged by an ulp
    where = draw(st.sampled_from(["as_is", "vertex", "midpoint", "nudged"]))
    if where != "as_is":
        base, order = lat.locate(seed[None])
        V = lat.to_cartesian(lat.simplex_vertices(base, order)[0])
        seed = V[0] if where == "vertex" else 0.5 * (V[0] + V[1])
        if where == "nudged":
            seed = np.nextafter(seed, np.inf)
    return fn, lat, -np.ones(d), np.ones(d), seed[None]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_cases())
def test_property_matches_oracle(case):
    fn, lat, lo, hi, seeds = case
    check_against_oracle(fn, lat, lo, hi, seeds)


@st.composite
def high_dim_cases(draw):
    d = draw(st.integers(2, 7))
    lam = draw(st.floats(0.2, 0.6)) * (1 + 0.25 * (d - 2))
    lat = Lattice.create(d, lam, seed=draw(st.integers(0, 2**20)))
    r = draw(st.floats(0.4, 0.9))
    exact = draw(st.booleans())
    c = np.zeros(d)
    if exact:
        c = lat.to_cartesian(np.zeros((1, d), np.int64))[0] - r * np.eye(d)[0]
    seed = c + r * np.eye(d)[0]
    return sphere(c, r), lat, -np.ones(d), np.ones(d), seed[None]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(high_dim_cases())
def test_property_closed_under_adjacency(case):
    """d = 2..7: every traced edge crosses and lies in the box; the set is closed under
    triangle adjacency (every crossing neighbour is traced); reduced == full visited set."""
    fn, lat, lo, hi, seeds = case
    res = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stream=True))
    full = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stream=True, full_visited=True))
    assert np.array_equal(res.edge_keys, full.edge_keys)
    keys = res.edge_keys
    assert len(np.unique(keys)) == len(keys)
    box = LatticeBox.create(lat, lo, hi)
    a, b = box.edge_endpoints(keys)
    assert box.contains(a).all() and box.contains(b).all()
    fa, fb = fn(lat.to_cartesian(a)), fn(lat.to_cartesian(b))
    assert np.all((fa <= 0) != (fb <= 0)), "every traced edge crosses"
    _, nb = box.neighbour_edges(keys)
    n_end = np.concatenate(box.edge_endpoints(nb.reshape(-1)))
    vals = fn(lat.to_cartesian(n_end)).reshape(2, -1)
    crossing_nb = nb.reshape(-1)[(vals[0] <= 0) != (vals[1] <= 0)]
    assert np.isin(crossing_nb, keys).all(), "a crossing neighbour was not traced"
    assert math.isfinite(res.elapsed)


@pytest.mark.parametrize("d", [5])
def test_sphere_matches_oracle_d5(d):
    lat = Lattice.create(d, 0.55, seed=0)
    check_against_oracle(sphere(np.zeros(d), 0.7), lat, -np.ones(d), np.ones(d),
                         [[0.7, 0, 0, 0, 0]])  # fmt: skip


def test_sphere_cut_by_the_box_matches_oracle_d6():
    """6-D, exactly against the brute-force enumeration: an off-centre sphere that the box cuts
    (edge set, component, box faces, obstacle counts). About 12 s on 2 cores (the oracle
    enumerates 720 permutation chains over the mixed-sign cubes of a 1.6-million-vertex grid)."""
    d = 6
    lat = Lattice.create(d, 0.7, seed=0)
    c = np.zeros(d)
    c[0] = 0.5
    seeds = _on_sphere(d, c, 0.75, 3, np.random.default_rng(0))
    res, _ = check_against_oracle(sphere(c, 0.75), lat, -np.ones(d), np.ones(d), seeds)
    assert res.edges > 100 and res.components[0].faces != 0


@pytest.mark.slow
def test_sphere_matches_oracle_d6_finer():
    """6-D at lambda = 0.5 (about 1,200 edges; ~20 s)."""
    d = 6
    lat = Lattice.create(d, 0.5, seed=0)
    seed = np.zeros(d)
    seed[0] = 0.7
    res, _ = check_against_oracle(sphere(np.zeros(d), 0.7), lat, -np.full(d, 0.9),
                                  np.full(d, 0.9), [seed])  # fmt: skip
    assert res.edges > 1000


def test_one_dimensional_lattice_is_the_plain_grid():
    """d = 1 has no triangles: every crossing edge is its own component."""
    lat = Lattice.create(1, 0.1, seed=0)
    seeds = [[0.5], [-0.5], [0.52]]
    res = trace_components(lambda X: X[:, 0] ** 2 - 0.25, lat, [-1], [1], seeds)
    assert res.edges == 2 and len(res.components) == 2
    assert res.seed_component.tolist() == [0, 1, 0], "seeds in one grid cell share its edge"


# --------------------------------------------------------------------------------------------
# box faces reached (TracedComponent.faces) against the oracle
# --------------------------------------------------------------------------------------------
def _all_faces_but(d, axes):
    return sum(3 << (2 * i) for i in range(d) if i not in axes)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_faces_plane_cut_by_box(d):
    """The plane x0 = c crosses every face of the box but the two x0 faces."""
    lat, lo, hi = _lat_box(d)
    seed = np.zeros((1, d))
    seed[0, 0] = 0.1
    res, _ = check_against_oracle(lambda X: X[:, 0] - 0.1, lat, lo, hi, seed)
    assert len(res.components) == 1
    assert res.components[0].faces == _all_faces_but(d, {0})


@pytest.mark.parametrize("d", [2, 3, 4])
def test_faces_spheres_cut_by_the_box_and_a_tilted_plane(d):
    lat, lo, hi = _lat_box(d)
    h = hi[0]
    k = 2.0 if d == 4 else 1.0  # the d = 4 lattice is coarse
    # a sphere around the upper corner: only the upper faces (bits 2i+1)
    c = np.full(d, h)
    seed = (c - 0.6 * k / np.sqrt(d))[None, :]
    res, _ = check_against_oracle(sphere(c, 0.6 * k), lat, lo, hi, seed)
    assert res.components[0].faces == sum(1 << (2 * i + 1) for i in range(d))
    # a sphere through one face: that face only
    c = np.zeros(d)
    c[1] = lo[1]
    seed = c[None, :] + 0.5 * k * np.eye(d)[1:2]
    res, _ = check_against_oracle(sphere(c, 0.5 * k), lat, lo, hi, seed)
    assert res.components[0].faces == 1 << 2
    # two blobs, one cut by the box near its lower corner, a seed on each
    C = np.array([np.full(d, 0.2 - h), np.full(d, -0.1)])
    R = np.array([0.5, 0.3]) * k
    seeds = C + R[:, None] * np.eye(d)[0]
    res, _ = check_against_oracle(blobs(C, R), lat, lo, hi, seeds)
    assert [c.faces for c in res.components] == [sum(1 << (2 * i) for i in range(d)), 0]
    # a tilted plane
    normal = np.arange(1, d + 1, dtype=float)
    seed = (0.2 / normal.dot(normal) * normal)[None, :]
    res, _ = check_against_oracle(lambda X: X @ normal - 0.2, lat, lo, hi, seed)
    assert res.components[0].faces != 0


def test_faces_from_the_seed_simplex():
    """A seed simplex with vertices outside the box sets their faces from layer 0 on, before
    any expansion (max_edges=0 stops right after layer 0); expansion then finds the rest."""
    d = 3
    lat, lo, hi = _lat_box(d)
    fn = lambda X: X[:, 0] - 0.1  # noqa: E731
    box = LatticeBox.create(lat, lo, hi)
    # a seed in the box whose simplex has a crossing edge in the box and a vertex outside
    for dy, z in itertools.product(np.linspace(0.01, 0.2, 20), np.linspace(-0.5, 0.5, 11)):
        seed = np.array([[0.1, hi[1] - dy, z]])
        V = lat.simplex_vertices(*lat.locate(seed))[0]
        inside = box.contains(V)
        side = fn(lat.to_cartesian(V)) <= 0
        if not inside.all() and side[inside].any() and not side[inside].all():
            break
    else:  # pragma: no cover - the lattice offset is fixed
        pytest.fail("no seed simplex crossing the box face")
    want = 0
    for x in lat.to_cartesian(V[~inside]):
        for i in range(d):
            want |= (int(x[i] < lo[i]) << (2 * i)) | (int(x[i] > hi[i]) << (2 * i + 1))
    assert want == 1 << 3, "beyond upper[1] only"
    early = trace_components(fn, lat, lo, hi, seed, TraceConfig(max_edges=0))
    assert early.incomplete == "max_edges" and early.layers == 1 and early.edges > 0
    assert early.components[0].faces == want and early.components[0].reaches_boundary
    full, _ = check_against_oracle(fn, lat, lo, hi, seed)
    assert full.components[0].faces == _all_faces_but(d, {0})


# --------------------------------------------------------------------------------------------
# layers in chunks, budgets inside a layer, memory budget, per-layer statistics
# --------------------------------------------------------------------------------------------
def _same_result(a, b):
    assert a.edges == b.edges and a.fn_evals == b.fn_evals
    assert a.layers == b.layers and a.peak_frontier == b.peak_frontier
    assert a.incomplete == b.incomplete
    assert np.array_equal(a.seed_component, b.seed_component)
    for f in ("edge_keys", "points", "point_obstacle", "edge_component"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert len(a.components) == len(b.components)
    for x, y in zip(a.components, b.components, strict=True):
        assert (x.edges, x.faces, x.reaches_boundary) == (y.edges, y.faces, y.reaches_boundary)
        assert np.array_equal(x.seeds, y.seeds)
        assert np.array_equal(x.obstacle_ids, y.obstacle_ids)
        assert np.array_equal(x.obstacle_counts, y.obstacle_counts)
    assert [(s.layer, s.layer_edges, s.total_edges, s.fn_evals) for s in a.layer_stats] == [
        (s.layer, s.layer_edges, s.total_edges, s.fn_evals) for s in b.layer_stats
    ]


@pytest.mark.parametrize("d, lam", [(3, 0.05), (4, 0.12)])
def test_chunked_layers_give_the_same_result(d, lam):
    """Expanding layers in chunks changes nothing: edges (in BFS order), components, faces,
    obstacle counts and fn evaluations (the vertex cache is resized once per layer)."""
    lat = Lattice.create(d, lam, seed=d)
    rng = np.random.default_rng(d)
    C = rng.uniform(-0.6, 0.6, size=(5, d))
    R = rng.uniform(0.3, 0.6, size=5)
    f = blobs(C, R)
    seeds = np.array([C[i] + R[i] * np.eye(d)[0] for i in range(5)])
    lo, hi = -np.ones(d), np.ones(d)
    ref = trace_components(f, lat, lo, hi, seeds, TraceConfig(stream=True))
    assert ref.incomplete is None and any(c.faces for c in ref.components)
    for chunk in (1, 97, 5000):
        for full in (False, True):
            cfg = TraceConfig(stream=True, layer_chunk_slots=chunk, full_visited=full)
            _same_result(ref, trace_components(f, lat, lo, hi, seeds, cfg))


def _many_seeds_sphere(d, lam, n_seeds, r=0.8):
    lat = Lattice.create(d, lam, seed=1)
    seeds = _on_sphere(d, np.zeros(d), r, n_seeds, np.random.default_rng(2))
    return sphere(np.zeros(d), r), lat, -np.ones(d), np.ones(d), seeds


def test_max_edges_and_max_seconds_stop_inside_a_layer():
    fn, lat, lo, hi, seeds = _many_seeds_sphere(4, 0.08, 400)
    chunk = 4096
    full = trace_components(fn, lat, lo, hi, seeds, TraceConfig(layer_chunk_slots=chunk))
    layer0 = full.layer_stats[0].layer_edges
    assert full.incomplete is None and full.layer_stats[1].layer_edges > chunk // 10
    budget = layer0 + 50
    cut = trace_components(fn, lat, lo, hi, seeds,
                           TraceConfig(layer_chunk_slots=chunk, max_edges=budget))  # fmt: skip
    assert cut.incomplete == "max_edges"
    assert budget < cut.edges <= budget + chunk, "at most one chunk of new edges past the budget"
    assert cut.layers == 2 and not cut.layer_stats[-1].complete and cut.layer_stats[0].complete
    assert cut.layer_stats[-1].layer_edges < full.layer_stats[1].layer_edges
    assert sum(c.edges for c in cut.components) == cut.edges
    t = time.perf_counter()
    timed = trace_components(fn, lat, lo, hi, seeds,
                             TraceConfig(layer_chunk_slots=chunk, max_seconds=1e-9))  # fmt: skip
    assert time.perf_counter() - t < 60, "stopped at all"
    assert timed.incomplete == "max_seconds"
    # stopped after the first chunk of layer 0's expansion
    assert timed.layers == 2 and not timed.layer_stats[-1].complete
    assert timed.edges <= layer0 + chunk
    assert timed.layer_stats[-1].layer_edges < full.layer_stats[1].layer_edges


def test_huge_layer_stops_with_default_chunks():
    """One layer over the default chunk (2 Mi slots) stops inside it on a tiny max_seconds."""
    fn, lat, lo, hi, seeds = _many_seeds_sphere(4, 0.02, 60_000, r=0.9)
    cfg = TraceConfig(max_seconds=1e-9)
    res = trace_components(fn, lat, lo, hi, seeds, cfg)
    assert res.incomplete == "max_seconds" and res.layers == 2
    s0, s1 = res.layer_stats
    assert s0.complete and not s1.complete
    fewest = min(triangle_count(4, m) for m in range(1, 5))  # triangles through an edge
    assert s0.layer_edges * fewest > cfg.layer_chunk_slots, "layer 0 spans several chunks"
    assert s1.layer_edges <= cfg.layer_chunk_slots
    assert res.elapsed < 120, "stopped at all"


def test_memory_budget_stops_cleanly():
    """A budget below the accounted peak stops the trace with "max_memory" (never above the
    budget, never an exception); one at the peak or above changes nothing."""
    fn, lat, lo, hi, seeds = _many_seeds_sphere(4, 0.08, 400)
    full = trace_components(fn, lat, lo, hi, seeds, TraceConfig(max_memory_bytes=None))
    peak = full.peak_memory_bytes
    assert full.incomplete is None and peak > 0
    assert all(0 < x.memory_bytes <= peak for x in full.layer_stats)
    budgets = sorted({1, *np.geomspace(2**16, peak, 12).astype(int).tolist(), peak - 1, peak})
    edges = []
    for budget in budgets:
        res = trace_components(fn, lat, lo, hi, seeds, TraceConfig(max_memory_bytes=budget))
        assert res.incomplete == ("max_memory" if budget < peak else None), budget
        # (the per-seed arrays, 25 bytes a seed, exist before anything can be checked)
        assert res.peak_memory_bytes <= max(budget, 25 * len(seeds))
        assert res.layers == len(res.layer_stats)
        assert sum(c.edges for c in res.components) == res.edges
        edges.append(res.edges)
        if 0 < res.layers < full.layers:  # stopped inside a later layer: that one is dropped
            assert res.layer_stats[-1].complete
            assert res.edges == full.layer_stats[res.layers - 1].total_edges
    assert edges == sorted(edges) and edges[0] == 0 and edges[-1] == full.edges
    assert any(0 < e < full.layer_stats[-2].total_edges for e in edges), "stops inside"
    # the stop between layer 0 and layer 1: less than the first expansion needs
    assert any(e == full.layer_stats[0].layer_edges for e in edges)


def test_memory_budget_counts_the_stream():
    """Streamed edges are held (and counted twice against the budget: their final
    concatenation needs as much again)."""
    fn, lat, lo, hi, seeds = _many_seeds_sphere(3, 0.03, 5)
    plain = trace_components(fn, lat, lo, hi, seeds, TraceConfig(max_memory_bytes=None))
    streamed = trace_components(fn, lat, lo, hi, seeds,
                                TraceConfig(max_memory_bytes=None, stream=True))  # fmt: skip
    assert streamed.layer_stats[-1].memory_bytes > plain.layer_stats[-1].memory_bytes
    assert streamed.peak_memory_bytes > plain.peak_memory_bytes
    budget = streamed.peak_memory_bytes  # enough without the stream, not with it counted twice
    res = trace_components(fn, lat, lo, hi, seeds, TraceConfig(max_memory_bytes=budget))
    assert res.incomplete is None and res.edges == plain.edges
    res = trace_components(fn, lat, lo, hi, seeds,
                           TraceConfig(max_memory_bytes=budget, stream=True))  # fmt: skip
    assert res.incomplete == "max_memory" and res.peak_memory_bytes <= budget
    assert 0 < len(res.edge_keys) == res.edges < plain.edges


def test_memory_error_becomes_a_clean_stop():
    lat, lo, hi = _lat_box(3)
    calls = []

    def fn(X):
        calls.append(len(X))
        if len(calls) == 4:
            raise MemoryError("fn could not allocate")
        return np.sum(X * X, axis=1) - 0.64

    res = trace_components(fn, lat, lo, hi, [[0.8, 0, 0]])
    assert res.incomplete == "max_memory" and 0 < res.edges
    assert len(res.components) == 1 and res.layers == len(res.layer_stats)


def test_layer_stats_follow_progress():
    lat, lo, hi = _lat_box(3)
    seen: list[TraceProgress] = []
    res = trace_components(sphere([0, 0, 0], 0.8), lat, lo, hi, [[0.8, 0, 0]],
                           TraceConfig(progress=seen.append))  # fmt: skip
    st = res.layer_stats
    assert len(st) == res.layers == len(seen) and all(isinstance(x, LayerStats) for x in st)
    assert [x.layer for x in st] == list(range(res.layers))
    assert [x.total_edges for x in st] == [p.edges for p in seen]
    assert [x.layer_edges for x in st] == [p.frontier for p in seen]
    assert [x.fn_evals for x in st] == [p.fn_evals for p in seen]
    assert sum(x.layer_edges for x in st) == res.edges and st[-1].fn_evals <= res.fn_evals
    assert all(a.elapsed <= b.elapsed for a, b in itertools.pairwise(st))
    assert all(x.complete for x in st)
    assert all(0 < x.memory_bytes <= res.peak_memory_bytes for x in st)


def test_new_config_fields():
    assert TraceConfig().max_memory_bytes == default_max_memory_bytes()
    assert TraceConfig().max_memory_bytes is None or TraceConfig().max_memory_bytes > 0
    assert TraceConfig(max_memory_bytes=None).max_memory_bytes is None
    for bad in (0, -1, 1.5):
        with pytest.raises(InputError):
            TraceConfig(max_memory_bytes=bad)
    for bad in (0, 2.0):
        with pytest.raises(InputError):
            TraceConfig(layer_chunk_slots=bad)


def test_a_seed_outside_the_box_starts_nothing():
    # found by the property test: a sphere's seed at x = 1.03 beyond the box [-1, 1]^3
    lat = Lattice(dim=3, resolution=0.421875, offset=np.array([0.27558909, 0.1214438, 0.01728571]))
    fn = sphere(np.array([0.13125, 0.0, 0.0]), 0.9)
    seeds = np.array([[1.03125, 0.0, 0.0]])
    res = trace_components(fn, lat, -np.ones(3), np.ones(3), seeds, TraceConfig(stream=True))
    assert res.edges == 0 and res.seed_component[0] == -1
    check_against_oracle(fn, lat, -np.ones(3), np.ones(3), seeds)


# --------------------------------------------------------------------------------------------
# the tracer's shortcut: triangles skipped from the side that found an edge
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_reverse_triangle_tables(d):
    """rev_near[t] / rev_far[t] name the same triangle (same three lattice vertices) among the
    rows of the triangle's near / far edge."""
    from nopath.triangulation._numba_backend import _reverse_triangles
    from nopath.triangulation.lattice import triangle_table

    tab = triangle_table(d)
    rev_near, rev_far = _reverse_triangles(d)
    bits = (np.arange(1 << d)[:, None] >> np.arange(d)) & 1
    for s in range(1, 1 << d):
        for t in range(tab.start[s], tab.start[s + 1]):
            tri = {(0,) * d, tuple(bits[s]), tuple(tab.w_offset[t])}
            for off, mask, rev in ((tab.near_offset[t], tab.near_mask[t], rev_near[t]),
                                   (tab.far_offset[t], tab.far_mask[t], rev_far[t])):  # fmt: skip
                r = tab.start[mask] + rev
                assert tab.start[mask] <= r < tab.start[mask + 1]
                other = {tuple(off), tuple(off + bits[mask]), tuple(off + tab.w_offset[r])}
                assert other == tri, (s, t, mask)


@pytest.mark.parametrize("d, lam", [(3, 0.07), (4, 0.15)])
def test_skipped_triangles_change_no_edge(d, lam, monkeypatch):
    """With every ``done`` mask forced to zero (no triangle skipped) the trace finds the same
    edges in the same order, components, faces, obstacle counts and layers as with the masks;
    and the masks do skip triangles (some are nonzero)."""

    lat = Lattice.create(d, lam, seed=d)
    rng = np.random.default_rng(d + 10)
    C = rng.uniform(-0.6, 0.6, size=(4, d))
    R = rng.uniform(0.3, 0.6, size=4)
    f = blobs(C, R)
    seeds = np.array([C[i] + R[i] * np.eye(d)[0] for i in range(4)])
    lo, hi = -np.ones(d), np.ones(d)
    seen = []
    inner = NumbaBackend.done_masks

    def spy(self, keys):
        out = inner(self, keys)
        seen.append(int(np.count_nonzero(out)))
        return out

    monkeypatch.setattr(NumbaBackend, "done_masks", spy)
    for chunk in (1 << 21, 97):
        cfg = TraceConfig(stream=True, layer_chunk_slots=chunk)
        got = trace_components(f, lat, lo, hi, seeds, cfg)
        assert got.incomplete is None and any(len(c.seeds) > 1 for c in got.components)
        assert sum(seen) > 0, "no triangle was skipped"
        monkeypatch.setattr(
            NumbaBackend, "done_masks", lambda self, keys: np.zeros(len(keys), np.int64)
        )
        ref = trace_components(f, lat, lo, hi, seeds, cfg)
        monkeypatch.setattr(NumbaBackend, "done_masks", spy)
        assert (got.edges, got.layers, got.peak_frontier) == (
            ref.edges,
            ref.layers,
            ref.peak_frontier,
        )
        for fld in ("edge_keys", "points", "point_obstacle", "edge_component", "seed_component"):
            assert np.array_equal(getattr(got, fld), getattr(ref, fld)), fld
        for x, y in zip(got.components, ref.components, strict=True):
            assert (x.edges, x.faces) == (y.edges, y.faces)
            assert np.array_equal(x.seeds, y.seeds)
            assert np.array_equal(x.obstacle_counts, y.obstacle_counts)
        assert len(got.components) == len(ref.components)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 50), max_size=200) | st.lists(st.integers(0, 2**40), max_size=50))
def test_per_layer_counting_helpers_equal_numpy_unique(values):
    x = np.array(values, dtype=np.int64)
    u, inv = _unique_inverse(x)
    u_ref, inv_ref = np.unique(x, return_inverse=True)
    assert np.array_equal(u, u_ref) and np.array_equal(inv, inv_ref)
    for bound in (int(x.max()) + 1 if x.size else 1, 2**41):
        cells, cnt = _unique_counts(x, bound)
        cells_ref, cnt_ref = np.unique(x, return_counts=True)
        assert np.array_equal(cells, cells_ref) and np.array_equal(cnt, cnt_ref)


def _probing_invariant(tab, low, shift):
    """Every occupied row is reachable from its home without crossing an empty row."""
    from nopath.triangulation import _kernels as k

    cap = tab.shape[0]
    for j in np.flatnonzero(tab[:, 0] != -1).tolist():
        i = int(k._home(np.int64(tab[j, 0] >> low), shift))
        while i != j:
            assert tab[i, 0] != -1, f"row {j} cut off from its home {i}"
            i = (i + 1) % cap


@settings(max_examples=40, deadline=None)
@given(st.integers(10, 13), st.floats(0.05, 0.5), st.integers(0, 10), st.integers(0, 2**31))
def test_purge_in_place_keeps_exactly_the_live_rows(bits, load, cut, seed):
    """purge_table (used when a table is rebuilt to its own size) against a set model: the live
    rows stay findable with their payloads, the dead ones are gone, nothing else moves out."""
    from nopath.triangulation import _kernels as k

    rng = np.random.default_rng(seed)
    cap = 1 << bits
    shift = 64 - bits
    n = int(load * cap)
    keys = rng.choice(1 << 40, size=n, replace=False).astype(np.int64)
    layers = rng.integers(0, 10, size=n)
    src = np.full((n, 3), -1, np.int64)
    src[:, 0], src[:, 1], src[:, 2] = keys, (layers << 32) | 7, keys % 1000
    tab = np.full((cap, 3), -1, np.int64)
    assert k.rebuild_edge_table(src, -1, tab, shift) == n
    none = np.empty(0, np.int64)
    left = k.purge_table(tab, 0, 32, cut, shift, none, none, False)
    live = layers >= cut
    assert left == int(live.sum())
    _probing_invariant(tab, 0, shift)
    assert k.restamp_edges(keys[live], tab, shift, 3) == 0, "a live row was lost"
    assert k.restamp_edges(keys[~live], tab, shift, 3) == int((~live).sum()), "a dead row stayed"
    out = np.empty(int(live.sum()), np.int64)
    k.gather_done(keys[live], tab, shift, out)
    assert np.array_equal(out, keys[live] % 1000), "a row's payload moved without it"
    # the vertex cache's layout: key << 1 | sign, stamp; values and ids beside the rows
    vt = np.full((cap, 2), -1, np.int64)
    src2 = np.stack([(keys << 1) | (keys & 1), layers], axis=1)
    vv, vo = np.empty(cap), np.empty(cap, np.int64)
    assert k.rebuild_vertex_cache(src2, keys * 0.5, keys % 7, -1, vt, vv, vo, shift) == n
    assert k.purge_table(vt, 1, 0, cut, shift, vv, vo, True) == int(live.sum())
    _probing_invariant(vt, 1, shift)
    rows = np.flatnonzero(vt[:, 0] != -1)
    got = np.stack([vt[rows, 0] >> 1, vv[rows] * 2, vo[rows]], axis=1)
    want = np.stack([keys[live], keys[live], keys[live] % 7], axis=1)
    got, want = got[np.argsort(got[:, 0])], want[np.argsort(want[:, 0])]
    assert np.array_equal(got.astype(np.int64), want)
