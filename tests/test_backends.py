"""Conformance suite of the tracer backends (``nopath.triangulation.backend``).

Every registered backend runs every case. Two oracles, neither of them a backend under test:

* the brute-force enumeration of ``tests/data/lattice_oracle.py`` (every lattice edge of a
  small box, components by scipy): edges, components, box faces and obstacle counts;
* the reference backend, for what enumeration cannot see: the order of the edges in the
  stream, the layers, and where a budget, ``stop`` or ``focus`` leaves a trace. The reference
  is itself checked against the enumeration here.

A new backend (a GPU one, a distributed one) is done when it passes this file unchanged.
d = 6 cases are in the slow set.
"""

from __future__ import annotations

import numpy as np
import pytest

from _data import load
from nopath.errors import InputError
from nopath.triangulation import Lattice
from nopath.triangulation.backend import (
    TraceBackend,
    backend_names,
    create_backend,
    register_backend,
)
from nopath.triangulation.lattice import LatticeBox
from nopath.triangulation.trace import TraceConfig, trace_components

_oracle = load("lattice_oracle")
check_against_oracle = _oracle.check_against_oracle

BACKENDS = backend_names()
DIMS = [2, 3, 4, 5, pytest.param(6, marks=pytest.mark.slow)]
#: resolution and half-width of the box per dimension: a few thousand edges each
SIZES = {2: (0.06, 1.1), 3: (0.12, 1.1), 4: (0.2, 1.1), 5: (0.32, 1.1), 6: (0.45, 1.1)}


def blobs(centres, radii):
    """Union of balls; the id of the nearest ball (10, 11, ...) at each point."""
    C = np.asarray(centres, float)
    R = np.asarray(radii, float)

    def f(X):
        v = np.sqrt(np.sum((X[:, None, :] - C[None]) ** 2, axis=2)) - R
        return v.min(axis=1), v.argmin(axis=1) + 10

    return f


def case(d: int, n_balls: int = 3, seed: int = 0):
    """Balls cut by the box (some reach its faces), seeds on each ball, a lattice."""
    lam, h = SIZES[d]
    rng = np.random.default_rng(100 + 10 * d + seed)
    C = rng.uniform(-0.7, 0.7, size=(n_balls, d))
    R = rng.uniform(0.35, 0.6, size=n_balls)
    seeds = np.concatenate([C + R[:, None] * np.eye(d)[0], C - R[:, None] * np.eye(d)[1]])
    lat = Lattice.create(d, lam, seed=d + seed)
    return blobs(C, R), lat, -np.full(d, h), np.full(d, h), seeds


def same_trace(a, b, what: str) -> None:
    """Everything a backend decides, equal (not ``fn_evals`` or memory: their own business)."""
    for f in ("edges", "layers", "peak_frontier", "incomplete", "stopped"):
        assert getattr(a, f) == getattr(b, f), f"{what}: {f} {getattr(a, f)} != {getattr(b, f)}"
    assert np.array_equal(a.seed_component, b.seed_component), f"{what}: seed components"
    assert [s.layer_edges for s in a.layer_stats] == [s.layer_edges for s in b.layer_stats], (
        f"{what}: edges per layer"
    )
    assert [s.complete for s in a.layer_stats] == [s.complete for s in b.layer_stats], what
    assert len(a.components) == len(b.components), f"{what}: number of components"
    for x, y in zip(a.components, b.components, strict=True):
        assert (x.edges, x.faces, x.reaches_boundary, x.complete) == (
            y.edges,
            y.faces,
            y.reaches_boundary,
            y.complete,
        ), f"{what}: component {x.id}"
        assert np.array_equal(x.seeds, y.seeds), f"{what}: seeds of component {x.id}"
        assert np.array_equal(x.obstacle_ids, y.obstacle_ids), f"{what}: obstacles of {x.id}"
        assert np.array_equal(x.obstacle_counts, y.obstacle_counts), f"{what}: counts of {x.id}"
    for f in ("edge_keys", "edge_component", "point_obstacle", "points"):
        u, v = getattr(a, f), getattr(b, f)
        assert (u is None) == (v is None), f"{what}: {f} streamed by one backend only"
        if u is not None:
            assert np.array_equal(u, v), f"{what}: streamed {f} differ (order included)"


def both(backend: str, fn, lat, lo, hi, seeds, **cfg):
    """The trace by ``backend`` and by the reference backend, same config."""
    got = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend=backend, **cfg))
    ref = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend="reference", **cfg))
    return got, ref


def test_registry_holds_the_built_in_backends():
    assert {"numba", "reference"} <= set(BACKENDS)
    assert TraceConfig().backend == "numba"


@pytest.mark.parametrize("backend", BACKENDS)
def test_backend_implements_the_protocol(backend):
    fn, lat, lo, hi, _ = case(2)
    b = create_backend(backend, fn, lat, LatticeBox.create(lat, lo, hi), TraceConfig(), 3)
    assert isinstance(b, TraceBackend)
    assert b.dim == 2


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("d", DIMS)
def test_matches_the_enumeration(backend, d):
    """Edges, components, faces and obstacle counts equal the brute-force enumeration's."""
    fn, lat, lo, hi, seeds = case(d)
    res, _ = check_against_oracle(fn, lat, lo, hi, seeds, backend=backend)
    assert res.incomplete is None and res.edges > 100
    assert any(c.faces for c in res.components), "the case should reach the box"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("d", DIMS)
def test_same_trace_as_the_reference(backend, d):
    """Same edges in the same order, same layers, components and stream; chunked or not."""
    fn, lat, lo, hi, seeds = case(d, seed=1)
    for chunk in (1 << 21, 257):
        got, ref = both(backend, fn, lat, lo, hi, seeds, stream=True, layer_chunk_slots=chunk)
        same_trace(got, ref, f"{backend} d={d} chunk={chunk}")
        assert got.incomplete is None


@pytest.mark.parametrize("backend", BACKENDS)
def test_refined_crossings_equal(backend):
    fn, lat, lo, hi, seeds = case(3, seed=2)
    got, ref = both(backend, fn, lat, lo, hi, seeds, stream=True, refine=True)
    same_trace(got, ref, f"{backend} refine")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("max_edges", [0, 40, 900])
def test_max_edges_stops_at_the_same_edge(backend, max_edges):
    """A budget checked between chunks of a layer stops both backends at the same place."""
    fn, lat, lo, hi, seeds = case(3, seed=3)
    got, ref = both(
        backend, fn, lat, lo, hi, seeds, stream=True, max_edges=max_edges, layer_chunk_slots=64
    )
    same_trace(got, ref, f"{backend} max_edges={max_edges}")
    assert got.incomplete == "max_edges"


@pytest.mark.parametrize("backend", BACKENDS)
def test_time_and_memory_budgets_give_the_same_stop_reason(backend):
    fn, lat, lo, hi, seeds = case(3, seed=4)
    for b in (backend, "reference"):
        r = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend=b, max_seconds=1e-9))
        assert r.incomplete == "max_seconds", b
        assert r.edges > 0, "the seeds' layer is counted before the budget is looked at"
        r = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend=b, max_memory_bytes=1))
        assert r.incomplete == "max_memory", b


@pytest.mark.parametrize("backend", BACKENDS)
def test_stop_rule_stops_at_the_same_layer(backend):
    """``stop`` sees the same components after every layer and stops both at one layer."""
    fn, lat, lo, hi, seeds = case(4, seed=5)
    seen = {}

    def stop_when_joined(b):
        def stop(comp):
            seen.setdefault(b, []).append(comp.copy())
            roots = comp[comp >= 0]
            return "joined" if roots.size and np.unique(roots).size < roots.size else None

        return stop

    got = trace_components(
        fn, lat, lo, hi, seeds, TraceConfig(backend=backend, stream=True, stop=stop_when_joined(1))
    )
    ref = trace_components(
        fn,
        lat,
        lo,
        hi,
        seeds,
        TraceConfig(backend="reference", stream=True, stop=stop_when_joined(2)),
    )
    same_trace(got, ref, f"{backend} stop")
    assert got.stopped == "joined"
    assert len(seen[1]) == len(seen[2])
    for x, y in zip(seen[1], seen[2], strict=True):
        assert np.array_equal(x, y), "the stop rule saw different components"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("d", [3, 4])
def test_settle_stops_when_a_set_is_whole_and_that_set_is_the_whole_component(backend, d):
    """``settle`` is told which seeds' sets still have edges to expand. Stopping at the first
    set with none, that set is a whole component: its edges are exactly the enumeration's
    component (not one edge more can join it), and the sets left open are flagged."""
    lam, h = SIZES[d]
    # a small ball (closes first) and a large one cut by the box
    C = np.array([[0.55] + [0.3] * (d - 1), [-0.45] + [-0.2] * (d - 1)])
    R = np.array([0.3, 0.7])
    fn = blobs(C, R)
    seeds = C + R[:, None] * np.eye(d)[0]
    lat = Lattice.create(d, lam, seed=d)
    lo, hi = -np.full(d, h), np.full(d, h)
    calls = []

    def first_whole(roots, is_open):
        calls.append((roots.copy(), is_open.copy()))
        return "whole" if np.any((roots >= 0) & ~is_open) else None

    got = trace_components(
        fn, lat, lo, hi, seeds, TraceConfig(backend=backend, stream=True, settle=first_whole)
    )
    assert got.stopped == "whole" and got.incomplete is None
    assert [c.complete for c in got.components] == [True, False]
    assert all(is_open.all() for _, is_open in calls[:-1])
    orc = _oracle.Oracle(fn, lat, lo, hi)
    small = got.components[0]
    keys = np.sort(got.edge_keys[got.edge_component == small.id])
    assert np.array_equal(keys, orc.component_keys(orc.seed_components(seeds[0])))
    big = orc.component_keys(orc.seed_components(seeds[1]))
    assert 0 < got.components[1].edges < len(big), "the large ball was still being traced"
    ref = trace_components(
        fn, lat, lo, hi, seeds, TraceConfig(backend="reference", stream=True, settle=first_whole)
    )
    same_trace(got, ref, f"{backend} settle")
    full = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend=backend))
    assert all(c.complete for c in full.components) and full.stopped is None


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("d", [3, 4])
def test_focus_gives_the_same_order_and_the_same_complete_trace(backend, d):
    """Focused (best-first) from the first layer: the same order as the reference, and run to
    its end the same edges and components as breadth-first."""
    fn, lat, lo, hi, seeds = case(d, seed=6)

    def targets(comp):
        return np.flatnonzero(comp >= 0)

    focus = {"focus": targets, "focus_after": 0, "focus_batch": 16}
    got, ref = both(backend, fn, lat, lo, hi, seeds, stream=True, **focus)
    same_trace(got, ref, f"{backend} focus d={d}")
    bfs = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend=backend, stream=True))
    assert got.edges == bfs.edges
    assert np.array_equal(np.sort(got.edge_keys), np.sort(bfs.edge_keys))
    assert np.array_equal(got.seed_component, bfs.seed_component)
    cut, cut_ref = both(backend, fn, lat, lo, hi, seeds, stream=True, max_edges=300, **focus)
    same_trace(cut, cut_ref, f"{backend} focus cut d={d}")


def test_unknown_backend_names_the_registered_ones():
    fn, lat, lo, hi, seeds = case(2)
    with pytest.raises(InputError, match=r"registered: .*numba.*reference"):
        trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend="cuda-someday"))
    with pytest.raises(InputError, match="backend"):
        TraceConfig(backend="")


def test_a_registered_backend_is_used():
    """register_backend plugs a new backend in by name (here: the reference, counted)."""
    from nopath.triangulation._reference_backend import ReferenceBackend

    made = []

    def factory(*args):
        made.append(args)
        return ReferenceBackend(*args)

    register_backend("counted-reference", factory)
    try:
        fn, lat, lo, hi, seeds = case(2)
        r = trace_components(fn, lat, lo, hi, seeds, TraceConfig(backend="counted-reference"))
        assert len(made) == 1 and r.edges > 0
    finally:
        from nopath.triangulation import backend as registry

        registry._REGISTRY.pop("counted-reference")
