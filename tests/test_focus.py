"""Focused tracing (``TraceConfig.focus``, ``CertifyConfig.focus``) against independent oracles.

Focus changes the order in which edges are expanded, never what is found: a focused trace run
to its end must give exactly the brute-force oracle's edges, components, faces and obstacle
counts (``tests/test_trace.py``'s enumeration of every lattice vertex and triangle, linked
with scipy), and a focused trace stopped once two seeds' sets meet must only have joined seeds
that the oracle puts on one component. The thresholds are set low here so that small cases
leave edges waiting (``focus_after=0``, a small ``focus_batch``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nopath.certificate.pipeline as pipeline
from nopath.certificate import CertifyConfig, certify_function
from nopath.certificate.pipeline import odd_segment_seeds
from nopath.errors import InputError
from nopath.triangulation import Lattice
from nopath.triangulation.trace import TraceConfig, trace_components
from test_trace import Oracle, blobs, check_against_oracle


def _all_seeds(n):
    return lambda roots: np.arange(n)


def _blob_case(d, lam, seed):
    """Three disjoint blobs (the first cut by the box face x0 = 1), four seeds: seeds 1 and 3 on
    blob 1, seed 2 on blob 2 (the targets), seed 0 on blob 0 (not a target: its edges wait)."""
    C = np.zeros((3, d))
    C[0, 0], C[1, :2], C[2, :2] = 0.85, (-0.45, -0.35), (-0.2, 0.5)
    R = np.array([0.35, 0.35, 0.35])
    seeds = np.array([C[i] - R[i] * np.eye(d)[0] for i in range(3)] + [C[1] + R[1] * np.eye(d)[1]])
    return blobs(C, R), Lattice.create(d, lam, seed=seed), -np.ones(d), np.ones(d), seeds


def _focused(targets=(1, 2, 3), batch=8, **kw):
    t = np.array(targets, np.int64)
    # the edge budget turns a search that cycles (a visited set that forgets) into a failure
    return {"focus": lambda roots: t, "focus_batch": batch, "focus_after": 0,
            "max_edges": 500_000, **kw}  # fmt: skip


@pytest.mark.parametrize("d, lam", [(2, 0.04), (3, 0.1), (4, 0.3)])
@pytest.mark.parametrize("full", [False, True])
def test_focused_trace_run_to_the_end_matches_the_oracle(d, lam, full):
    fn, lat, lo, hi, seeds = _blob_case(d, lam, 7 + d)
    res, _ = check_against_oracle(fn, lat, lo, hi, seeds, full_visited=full, **_focused(batch=2))
    assert res.incomplete is None and res.stopped is None
    assert any(c.faces for c in res.components), "the case exercises the box faces"
    bfs = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stream=True))
    assert res.layers > bfs.layers, "focus left edges waiting (else this tests nothing)"
    assert res.edges == bfs.edges


@pytest.mark.parametrize("chunk", [1, 97])
def test_focused_trace_in_chunks_matches_the_oracle(chunk):
    fn, lat, lo, hi, seeds = _blob_case(3, 0.1, 3)
    check_against_oracle(fn, lat, lo, hi, seeds, layer_chunk_slots=chunk, **_focused(batch=5))


@st.composite
def blob_cases(draw):
    d = draw(st.integers(2, 3))
    lam = draw(st.floats(0.08, 0.2)) if d == 2 else draw(st.floats(0.15, 0.3))
    n = draw(st.integers(1, 3))
    C = np.array(draw(st.lists(st.lists(st.floats(-0.7, 0.7), min_size=d, max_size=d),
                               min_size=n, max_size=n)))  # fmt: skip
    R = np.array(draw(st.lists(st.floats(0.2, 0.6), min_size=n, max_size=n)))
    k = draw(st.integers(1, 4))
    idx = draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k))
    rng = np.random.default_rng(draw(st.integers(0, 2**20)))
    v = rng.normal(size=(k, d))
    seeds = C[idx] + R[idx, None] * v / np.linalg.norm(v, axis=1, keepdims=True)
    lat = Lattice.create(d, lam, seed=draw(st.integers(0, 2**20)))
    targets = np.array(draw(st.lists(st.integers(0, k - 1), max_size=k)), np.int64)
    batch = draw(st.integers(1, 40))
    return blobs(C, R), lat, seeds, targets, batch


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(blob_cases())
def test_property_focused_trace_matches_the_oracle(case):
    fn, lat, seeds, targets, batch = case
    d = lat.dim
    check_against_oracle(fn, lat, -np.ones(d), np.ones(d), seeds, focus=lambda r: targets,
                         focus_batch=batch, focus_after=0)  # fmt: skip


def _plane_case(d=3, lam=0.05):
    """One wide sheet (x0 = 0.1), two seeds far apart on it: the sheet is one component."""
    fn = lambda X: X[:, 0] - 0.1  # noqa: E731
    seeds = np.zeros((2, d))
    seeds[:, 0] = 0.1
    seeds[0, 1], seeds[1, 1] = -0.8, 0.8
    return fn, Lattice.create(d, lam, seed=1), -np.ones(d), np.ones(d), seeds


def _met(roots):
    return "met" if roots[0] >= 0 and roots[0] == roots[1] else None


def test_focus_meets_sooner_and_only_joins_what_the_oracle_joins():
    fn, lat, lo, hi, seeds = _plane_case()
    orc = Oracle(fn, lat, lo, hi)
    assert orc.seed_components(seeds[0]) == orc.seed_components(seeds[1])
    bfs = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stop=_met))
    foc = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stop=_met, **_focused((0, 1), 10)))
    assert bfs.stopped == foc.stopped == "met"
    assert foc.seed_component.tolist() == [0, 0]
    assert foc.edges < bfs.edges / 2, (foc.edges, bfs.edges)
    # every edge the focused trace holds is one of the oracle's, in the seeds' component
    st_ = trace_components(fn, lat, lo, hi, seeds,
                           TraceConfig(stop=_met, stream=True, **_focused((0, 1), 10)))  # fmt: skip
    comp = orc.component_keys(orc.seed_components(seeds[0]))
    assert np.isin(st_.edge_keys, comp).all() and len(np.unique(st_.edge_keys)) == st_.edges


def test_focus_never_joins_separate_components():
    # Two disjoint spheres, targets on both: the focused search must not stop early with them
    # joined, and each ends as the oracle's component.
    d = 3
    fn = blobs([[-0.5, 0, 0], [0.5, 0, 0]], [0.3, 0.3])
    lat = Lattice.create(d, 0.08, seed=2)
    seeds = np.array([[-0.2, 0, 0], [0.2, 0, 0]])
    res, _ = check_against_oracle(fn, lat, -np.ones(d), np.ones(d), seeds,
                                  stop=_met, **_focused((0, 1), 4))  # fmt: skip
    assert res.stopped is None and res.seed_component.tolist() == [0, 1]


def test_focus_after_and_a_single_target_set_leave_the_order_alone():
    fn, lat, lo, hi, seeds = _plane_case(lam=0.1)
    ref = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stream=True))
    for cfg in (
        {"focus": _all_seeds(2), "focus_batch": 1, "focus_after": 10**9},
        {"focus": lambda r: np.array([0]), "focus_batch": 1, "focus_after": 0},
        {"focus": lambda r: np.zeros(0, np.int64), "focus_batch": 1, "focus_after": 0},
    ):
        res = trace_components(fn, lat, lo, hi, seeds, TraceConfig(stream=True, **cfg))
        assert np.array_equal(res.edge_keys, ref.edge_keys) and res.layers == ref.layers


def test_focus_budgets_still_stop_cleanly():
    fn, lat, lo, hi, seeds = _plane_case()
    res = trace_components(fn, lat, lo, hi, seeds, TraceConfig(**_focused((0, 1), max_edges=3000)))
    assert res.incomplete == "max_edges" and res.edges <= 3000 + (1 << 21)


def test_focus_config_is_validated():
    with pytest.raises(InputError, match="focus_batch"):
        TraceConfig(focus_batch=0)
    with pytest.raises(InputError, match="focus_after"):
        TraceConfig(focus_after=-1)
    with pytest.raises(InputError, match="focus must be"):
        TraceConfig(focus=3)
    fn, lat, lo, hi, seeds = _plane_case(lam=0.1)
    with pytest.raises(ValueError, match="seed indices"):
        trace_components(fn, lat, lo, hi, seeds,
                         TraceConfig(focus=lambda r: np.array([5]), focus_after=0,
                                     focus_batch=1))  # fmt: skip


def test_odd_segment_seeds():
    def f(r, n):
        return odd_segment_seeds(np.array(r), n).tolist()

    assert f([0, 1], 2) == [0, 1]
    assert f([0, 0], 2) == []  # one even set: settled
    assert f([0, 1, 1], 3) == []  # one odd set left: nothing to join
    assert f([0, 1, 2, 2], 4) == [0, 1]
    assert f([0, 1, 2], 3) == [0, 1, 2]
    assert f([0, -1], 2) == []  # a seed without an edge: the early stop cannot fire
    assert f([0, 1, 0, 1], 2) == [0, 1]  # only the first n_seg are segment seeds
    assert f([], 0) == []


def test_certify_focus_gives_the_same_answer(monkeypatch):
    """A shell with a hole, crossed twice by the segment (one component, even parity): the
    focused certificate (thresholds lowered) says ``not_separated`` like the breadth-first
    and the full trace, and a separating closed shell stays ``infeasible``."""
    seen = []
    real = pipeline.trace_components

    def low_thresholds(fn, lat, lo, hi, seeds, cfg):
        if cfg.focus is not None:
            cfg = dataclasses.replace(cfg, focus_after=0, focus_batch=4)
        seen.append(cfg.focus is not None)
        return real(fn, lat, lo, hi, seeds, cfg)

    monkeypatch.setattr(pipeline, "trace_components", low_thresholds)
    d = 3
    c = np.array([-0.3, 0, 0])

    def shell(X, hole):
        v = np.abs(np.linalg.norm(X - c, axis=1) - 0.5) - 0.15
        if hole:
            v = np.maximum(v, -(np.linalg.norm(X - (c + np.array([0, 0.5, 0])), axis=1) - 0.35))
        return v, np.zeros(len(X), np.int64)

    def run(hole, **kw):
        return certify_function(lambda X: shell(X, hole), -np.ones(d), np.ones(d), c,
                                np.array([0.85, 0, 0]), resolution=0.08, rays=0,
                                obstacle_names=["shell"], config=CertifyConfig(**kw))  # fmt: skip

    foc, bfs, full = run(True), run(True, focus=False), run(True, early_stop=False)
    assert foc.verdict == bfs.verdict == full.verdict == "not_separated"
    assert foc.trace.stopped == bfs.trace.stopped == "parity_settled"
    closed = run(False)
    assert closed.verdict == run(False, focus=False).verdict == "infeasible"
    assert seen[0] and not seen[1] and not seen[2], "focus is passed only with early_stop"


def test_focused_trace_is_deterministic():
    fn, lat, lo, hi, seeds = _blob_case(3, 0.1, 5)
    cfg = TraceConfig(stream=True, **_focused(batch=3))
    a = trace_components(fn, lat, lo, hi, seeds, cfg)
    b = trace_components(fn, lat, lo, hi, seeds, cfg)
    assert np.array_equal(a.edge_keys, b.edge_keys)
    assert np.array_equal(a.edge_component, b.edge_component)
    assert [(s.layer_edges, s.fn_evals) for s in a.layer_stats] == [
        (s.layer_edges, s.fn_evals) for s in b.layer_stats
    ]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 40), st.integers(0, 3)), min_size=1, max_size=12))
def test_pool_takes_and_keeps_rows_in_order(steps):
    """The pool against a plain list: adds, whole takes and selective takes (every third row,
    say) give the same rows in the same order; the arrays it borrowed are never written."""
    from nopath.triangulation._focus import Waiting

    pool, model, serial = Waiting(), [], 0
    for m, mode in steps:
        keys = np.arange(serial, serial + m, dtype=np.int64)
        serial += m
        given_keys = keys.copy()
        pool.add(keys, keys + 1000, keys % 2 == 0)
        model += keys.tolist()
        if mode == 0:
            got = pool.take(None)
            want, model = model, []
        else:
            sel = np.arange(pool.n) % (mode + 1) == 0
            got = pool.take(sel)
            want = [k for k, s in zip(model, sel.tolist(), strict=True) if s]
            model = [k for k, s in zip(model, sel.tolist(), strict=True) if not s]
        assert got[0].tolist() == want
        assert got[1].tolist() == [k + 1000 for k in want]
        assert got[2].tolist() == [k % 2 == 0 for k in want]
        assert pool.keys.tolist() == model and pool.n == len(model)
        assert pool.labels.tolist() == [k + 1000 for k in model]
        assert np.array_equal(keys, given_keys), "the pool wrote into an array it borrowed"


def test_breadth_first_window_resumes_after_the_pool_drains(monkeypatch):
    """Two balls of different sizes, a target on each: focus holds edges back until the small
    ball is traced whole, then the pool drains and the rest is breadth-first with a two-layer
    window again (``resume_window``). The trace still equals the enumeration, edge for edge,
    and the window did resume: at the end the visited table holds fewer edges than a trace
    that keeps every edge (``full_visited``)."""
    from nopath.triangulation._numba_backend import NumbaBackend

    d = 3
    lat = Lattice.create(d, 0.06, seed=5)
    C = np.array([[-0.55, 0.0, 0.0], [0.45, 0.0, 0.0]])
    R = np.array([0.2, 0.45])
    f = blobs(C, R)
    seeds = np.array([C[0] + [R[0], 0, 0], C[1] - [R[1], 0, 0]])
    calls, kept = [], []
    inner, release = NumbaBackend.resume_window, NumbaBackend.release

    def spy(self, keys, layer):
        calls.append((layer, keys.shape[0], self._keep_from))
        return inner(self, keys, layer)

    def count_then_release(self):
        kept.append(int(np.count_nonzero(self.etab[:, 0] != -1)))
        release(self)

    monkeypatch.setattr(NumbaBackend, "resume_window", spy)
    monkeypatch.setattr(NumbaBackend, "release", count_then_release)
    cfg = {"focus": lambda comp: np.flatnonzero(comp >= 0), "focus_after": 0, "focus_batch": 64}
    res, _ = check_against_oracle(f, lat, -np.ones(d), np.ones(d), seeds, **cfg)
    assert res.incomplete is None and len(res.components) == 2
    assert calls and calls[0][2] is not None, "the pool never drained after holding edges back"
    full = trace_components(
        f, lat, -np.ones(d), np.ones(d), seeds, TraceConfig(full_visited=True, **cfg)
    )
    assert full.edges == res.edges and kept[-1] == full.edges
    assert 2 * kept[0] < kept[-1], f"{kept[0]} edges kept at the end, {kept[-1]} when all are"
