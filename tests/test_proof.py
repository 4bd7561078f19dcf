"""Resolution-free proofs (``nopath.proof.prove``): never claimed when a path exists.

Oracles: exact signed distances of boxes in the plane (closed form, written here), explicit
collision-free paths checked with them, and a fine-grid flood fill of free space that is
independent of the prover's lattice, surface and bounds.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nopath import Problem
from nopath.certificate import CertifyConfig, certify_problem
from nopath.proof import ProofConfig, prove
from nopath.proof import simplices as sx

BOX = (np.zeros(2), np.ones(2))


def box_sdf(Q, boxes):
    """Exact signed distance to a union of axis-aligned boxes (centre, half size) in 2-D: the
    minimum of the per-box signed distances (exact outside; inside, minus the depth of the box
    whose depth is smallest, a 1-Lipschitz function with the same zero set)."""
    Q = np.atleast_2d(Q)
    out = np.full(len(Q), np.inf)
    ids = np.zeros(len(Q), dtype=np.int64)
    for k, (c, h) in enumerate(boxes):
        q = np.abs(Q - np.asarray(c)) - np.asarray(h)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(np.max(q, axis=1), 0.0)
        v = outside + inside
        better = v < out
        out = np.where(better, v, out)
        ids = np.where(better, k, ids)
    return out, ids


def problem(boxes, start=(0.1, 0.5), goal=(0.9, 0.5)):
    return Problem.from_function(
        lambda Q: box_sdf(Q, boxes), *BOX, start, goal, lipschitz=1.0, name="boxes"
    )


def segments_free(path, boxes, step=1e-4):
    """The polyline avoids every box (1-Lipschitz distance, dense samples)."""
    pts = np.concatenate(
        [
            np.linspace(a, b, int(np.linalg.norm(b - a) / step) + 2)
            for a, b in itertools.pairwise(path)
        ]
    )
    # consecutive samples are at most `step` apart: clearance > step at each covers the gaps
    return bool(np.all(box_sdf(pts, boxes)[0] > step))


def test_wall_across_the_box_is_proven():
    boxes = [((0.5, 0.5), (0.1, 0.6))]  # a wall 0.2 thick across the whole box
    p = prove(problem(boxes), 0.1, seed=0)
    assert p.proven, p.failed
    assert p.worst_margin < 0 and p.epsilon > 0
    assert p.data is not None and 1 <= p.data.leaves <= p.leaves


def slit_wall(gap):
    """A wall x in [0.4, 0.6] across the box with a slit of width ``gap`` around y = 0.5."""
    half = (0.5 - gap / 2 + 0.2) / 2  # each piece reaches 0.2 beyond the box
    return [((0.5, 0.5 - gap / 2 - half), (0.1, half)), ((0.5, 0.5 + gap / 2 + half), (0.1, half))]


@pytest.mark.parametrize("gap", [0.01, 0.03])
def test_passage_narrower_than_the_lattice_is_not_proven(gap):
    boxes = slit_wall(gap)
    start, goal = (0.1, 0.45), (0.9, 0.55)
    path = np.array([start, (0.35, 0.5), (0.65, 0.5), goal])
    assert segments_free(path, boxes)  # the oracle: a path through the slit
    prob = problem(boxes, start, goal)
    cert = certify_problem(prob, 0.1, 50, 0, CertifyConfig(witness_time=0, witness_unresolved=0))
    p = prove(prob, 0.1, seed=0, config=ProofConfig(time_budget=30))
    assert not p.proven, "a proof was claimed across an open slit"
    assert cert.verdict in ("infeasible", "not_separated", "unknown")


def test_thin_wall_a_path_can_pass_around_is_not_proven():
    # a wall 0.02 thick (under λ) from the bottom up to y = 0.9: the path goes over the top
    boxes = [((0.5, 0.45), (0.01, 0.45))]
    path = np.array([[0.1, 0.5], [0.45, 0.95], [0.55, 0.95], [0.9, 0.5]])
    assert segments_free(path, boxes)
    p = prove(problem(boxes), 0.1, seed=0, config=ProofConfig(time_budget=30))
    assert not p.proven


def test_proof_refused_without_a_bound():
    prob = Problem.from_function(
        lambda Q: box_sdf(Q, [((0.5, 0.5), (0.1, 0.6))]), *BOX, (0.1, 0.5), (0.9, 0.5)
    )
    p = prove(prob, 0.1)
    assert not p.proven and p.failed.startswith("no_bound")


def test_free_segment_is_not_proven():
    boxes = [((0.5, 0.9), (0.1, 0.05))]
    p = prove(problem(boxes), 0.1)
    assert not p.proven and p.failed.startswith("segment_free")


def test_budget_ends_cleanly():
    boxes = [((0.5, 0.5), (0.1, 0.6))]
    p = prove(problem(boxes), 0.002, config=ProofConfig(time_budget=1e-4))
    assert not p.proven and "budget" in p.failed


def _flood_connected(boxes, start, goal, h=0.004):
    """Independent oracle: 4-connected flood over grid points with a verified free ball (exact
    distance > h, so the segment to each 4-neighbour is free); True = a path exists."""
    n = round(1 / h) + 1
    g = np.linspace(0, 1, n)
    X, Y = np.meshgrid(g, g, indexing="ij")
    v = box_sdf(np.stack([X.ravel(), Y.ravel()], axis=1), boxes)[0].reshape(n, n)
    free = v > h
    si, sj = (round(c / h) for c in start)
    gi, gj = (round(c / h) for c in goal)
    if not (free[si, sj] and free[gi, gj]):
        return None
    seen = np.zeros_like(free)
    stack = [(si, sj)]
    seen[si, sj] = True
    while stack:
        i, j = stack.pop()
        if (i, j) == (gi, gj):
            return True
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < n and 0 <= b < n and free[a, b] and not seen[a, b]:
                seen[a, b] = True
                stack.append((a, b))
    return False


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.floats(0.2, 0.8), st.floats(0.0, 1.0), st.floats(0.005, 0.12), st.floats(0.05, 0.5)
        ),
        min_size=1,
        max_size=4,
    ),
    st.integers(0, 3),
)
def test_never_proven_when_a_path_exists(spec, seed):
    boxes = [((x, y), (hx, hy)) for x, y, hx, hy in spec]
    start, goal = (0.04, 0.5), (0.96, 0.5)
    if box_sdf(np.array([start, goal]), boxes)[0].min() <= 0.01:
        return
    connected = _flood_connected(boxes, start, goal)
    if connected is None:
        return
    p = prove(problem(boxes, start, goal), 0.1, seed=seed, config=ProofConfig(time_budget=20))
    if connected:
        assert not p.proven, f"proof claimed although the grid connects start and goal: {boxes}"


def test_child_template_partitions_the_parent():
    # the 2^d halves of a simplex: disjoint interiors, total volume of the parent
    for d in (2, 3, 4):
        rng = np.random.default_rng(d)
        P = sx.permutations(d)
        b = rng.integers(-3, 3, (1, d))
        p = P[rng.integers(0, len(P), 1)]
        cb, cp = sx.children(b, p)
        pts = rng.random((4000, d)) + b[0]  # points of the parent's cube
        pb, pp = sx.locate(pts)
        in_parent = np.all(pb == b[0], axis=1) & np.all(pp == p[0], axis=1)
        fb, fp = sx.locate(2 * pts[in_parent])
        keys = {(tuple(x), tuple(y)) for x, y in zip(cb[0], cp[0], strict=True)}
        assert all((tuple(x), tuple(y)) in keys for x, y in zip(fb, fp, strict=True))


def test_a_robot_passage_narrower_than_the_lattice_is_never_proven(tmp_path):
    """planar-2dof with disks of radius 0.42 instead of 0.45: the forearm can just slip out
    (clearance about 0.5 mm), the trace is still separated at λ = 0.05 and 0.2, and no proof
    may be claimed. Oracle: the witness path, sampled densely and measured with coal."""
    pytest.importorskip("coal")
    pytest.importorskip("ompl")
    import shutil

    import nopath
    from nopath.proof.verify import _Distances
    from nopath.scenarios.files import SCENARIO_DIR

    text = (SCENARIO_DIR / "planar-2dof.yaml").read_text()
    shutil.copy(SCENARIO_DIR / "planar_2dof.urdf", tmp_path)
    path = tmp_path / "slip.yaml"
    path.write_text(text.replace("radius: 0.45}", "radius: 0.42}"))
    sc = nopath.load_scenario(path)
    prob = sc.problem()
    plan = nopath.plan(prob, time=10.0, seed=0)
    if not plan.found:
        pytest.skip("the witness planner found no path in 10 s (the oracle is missing)")
    pts = np.concatenate(
        [np.linspace(a, b, 4000, endpoint=False) for a, b in itertools.pairwise(plan.path)]
        + [plan.path[-1:]]
    )
    dist = _Distances(__import__("coal"), sc, sc.sdf.dynamic_pairs)
    value, _, _ = dist.evaluate(pts)
    assert np.all(value > 0), "the oracle path touches an obstacle"
    for lam in (0.05, 0.2):
        p = prove(prob, lam, seed=0, config=ProofConfig(time_budget=30))
        assert not p.proven, f"a proof was claimed at λ = {lam} although a path exists"


def test_the_box_box_upper_bound_is_at_least_coals_distance():
    """nopath's box-box value when apart is a separating-axis gap, a *lower* bound of the
    distance; the cover needs an upper one (``_k.box_box_distance_above``: two points of the
    boxes). Oracle: coal's distance of random separated pairs; the gap falls short of it where
    the boxes are apart along a diagonal, so the replacement matters."""
    coal = pytest.importorskip("coal")
    from scipy.spatial.transform import Rotation

    from nopath.geometry.sat import box_box_sat
    from nopath.proof import _kernels as k

    rng = np.random.default_rng(7)
    n = 400
    RA = Rotation.random(n, random_state=1).as_matrix()
    RB = Rotation.random(n, random_state=2).as_matrix()
    hA, hB = rng.uniform(0.05, 0.4, (n, 3)), rng.uniform(0.05, 0.4, (n, 3))
    tA = np.zeros((n, 3))
    tB = rng.normal(size=(n, 3))
    tB *= (rng.uniform(0.3, 1.5, n) / np.linalg.norm(tB, axis=1))[:, None] + 0.7
    up = k.box_box_distance_above(RA, tA, hA, RB, tB, hB, 24)
    req = coal.DistanceRequest()
    checked, short = 0, 0
    for i in range(n):
        res = coal.DistanceResult()
        d = coal.distance(
            coal.Box(*(2 * hA[i])), coal.Transform3s(RA[i], tA[i]),
            coal.Box(*(2 * hB[i])), coal.Transform3s(RB[i], tB[i]), req, res,
        )  # fmt: skip
        if d <= 1e-3:
            continue
        checked += 1
        assert up[i] >= d - 1e-9
        assert up[i] <= d + 5e-3 * (1 + d)
        gap = box_box_sat(tuple(hA[i]), tuple(RA[i].ravel()), tuple(tA[i]), tuple(hB[i]),
                          tuple(RB[i].ravel()), tuple(tB[i]), np.inf)  # fmt: skip
        assert gap <= d + 1e-9
        short += gap < d - 1e-3
    assert checked > 200 and short > 20


def _slit_wall_5d(gap: float | None):
    """A wall x0 in [0.25, 0.75] across the unit box of R^5, with a square hole of side ``gap``
    about (0.5, 0.5, 0.5, 0.5) in the other coordinates (None: no hole). The wall less the hole
    is the union of the 8 boxes that lie beyond the hole along one coordinate each."""
    # the wall reaches 1.5 beyond the box, past the grown box the proof surface is traced in
    if gap is None:
        return [((0.5, 0.5, 0.5, 0.5, 0.5), (0.25, 2.0, 2.0, 2.0, 2.0))]
    boxes = []
    reach = 0.5 - gap / 2 + 1.5
    for k in range(1, 5):
        for side in (-1, 1):
            c = [0.5, 0.5, 0.5, 0.5, 0.5]
            h = [0.25, 2.0, 2.0, 2.0, 2.0]
            c[k] = 0.5 + side * (gap / 2 + reach / 2)
            h[k] = reach / 2
            boxes.append((tuple(c), tuple(h)))
    return boxes


def _problem_5d(boxes, start, goal):
    lo, hi = np.zeros(5), np.ones(5)
    return Problem.from_function(
        lambda Q: box_sdf(Q, boxes), lo, hi, start, goal, lipschitz=1.0, name="wall5"
    )


def test_a_5d_slit_narrower_than_the_lattice_is_never_proven():
    """5-D: the wall with no hole is proven (so the prover does reach a verdict here); with a
    hole a fifth of the lattice spacing wide, which the straight path through it shows free
    (dense samples of the exact distance), it is not."""
    start = (0.1, 0.47, 0.53, 0.5, 0.5)
    goal = (0.9, 0.53, 0.47, 0.5, 0.5)
    cfg = ProofConfig(time_budget=60)
    solid = prove(_problem_5d(_slit_wall_5d(None), start, goal), 0.2, seed=0, config=cfg)
    assert solid.proven, solid.failed
    boxes = _slit_wall_5d(0.04)
    path = np.array([start, (0.2, 0.5, 0.5, 0.5, 0.5), (0.8, 0.5, 0.5, 0.5, 0.5), goal])
    assert segments_free(path, boxes, step=2e-4)
    p = prove(_problem_5d(boxes, start, goal), 0.2, seed=0, config=cfg)
    assert not p.proven, "a proof was claimed across an open 5-D slit"
    assert not p.failed.startswith("budget"), p.failed  # an answer, not a timeout
