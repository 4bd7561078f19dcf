"""Removal sets whose answers are known by construction, each sufficient path checked here.

The analytic problems are point robots in the plane among named regions built from half-planes,
annuli and discs, so which obstacle sets block the way is plain geometry. Every region function
below is 1-Lipschitz and, where positive, a lower bound of the distance to the region (a max of
such bounds for an intersection, a min for a union), so an independent dense check of a path is a
few lines: sample each segment finer than its smallest value along it. The planar arm case is
checked with exact segment-to-disc distances; the paper's 4-DOF scenes with coal.
"""

from __future__ import annotations

import importlib.util
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath.certificate import CertifyConfig
from nopath.errors import InputError
from nopath.notes import codes

HAS_OMPL = importlib.util.find_spec("ompl") is not None
requires_ompl = pytest.mark.skipif(not HAS_OMPL, reason="needs OMPL (nopath[plan])")
DATA = Path(__file__).resolve().parent / "data"
LO, HI = [-1.0, -1.0], [1.0, 1.0]


def annulus(r, half):
    return lambda X: np.abs(np.linalg.norm(X, axis=1) - r) - half


def wedge(theta, half_angle):
    """The wedge {angle within half_angle of theta} (half_angle < 90 deg) as the intersection
    of two half-planes through the origin: max of their signed distances."""
    a1, a2 = theta - half_angle, theta + half_angle
    n1 = np.array([math.sin(a1), -math.cos(a1)])  # outward normal of the lower edge
    n2 = np.array([-math.sin(a2), math.cos(a2)])  # outward normal of the upper edge
    return lambda X: np.maximum(X @ n1, X @ n2)


def inter(*fs):
    return lambda X: np.max([f(X) for f in fs], axis=0)


def slab_x(x0, half):
    return lambda X: np.abs(X[:, 0] - x0) - half


def half_y(above: bool, y0: float):
    """{y >= y0} (above) or {y <= y0}."""
    return (lambda X: y0 - X[:, 1]) if above else (lambda X: X[:, 1] - y0)


def disc(c, r):
    c = np.asarray(c, float)
    return lambda X: np.linalg.norm(X - c, axis=1) - r


def _problem(members, start, goal):
    union = nopath.ObstacleUnion.of(members)
    return union, union.problem(LO, HI, start, goal, lipschitz=1.0, resolution=0.04, rays=8)


def _certified_free(clear, path, lip: float) -> bool:
    """True iff every point of the straight-segment path is free, by bisection: an interval
    [a, b] is free when one end's clearance bound exceeds lip * |b - a| (a ball of that radius
    around the end is free). Independent of nopath: the test's own geometry and walk."""
    path = np.asarray(path, float)
    A, B = path[:-1], path[1:]
    for _ in range(60):
        if len(A) == 0:
            return True
        va, vb = clear(A), clear(B)
        if np.any(va <= 0) or np.any(vb <= 0):
            return False
        open_ = np.maximum(va, vb) <= lip * np.linalg.norm(B - A, axis=1)
        A, B = A[open_], B[open_]
        M = 0.5 * (A + B)
        A, B = np.concatenate([A, M]), np.concatenate([M, B])
    return False


def _check_path_independently(members: dict, removed, path):
    """Every point of the path is outside every remaining region (1-Lipschitz lower bounds)."""
    live = [f for n, f in members.items() if n not in removed]
    if not live:
        return  # nothing left to hit

    def clear(P):
        return np.min([f(P) for f in live], axis=0)

    assert _certified_free(clear, path, 1.0), f"path not free after removing {removed}"


def _sets(exp, status):
    claims = {"sufficient": exp.sufficient, "not_sufficient": exp.insufficient}[status]
    return {frozenset(c.removed) for c in claims}


@requires_ompl
def test_a_pocket_closed_by_three_obstacles_opens_with_any_one():
    # Three overlapping sectors of an annulus close the goal in; removing any one leaves a 100
    # degree gap.
    members = {
        f"arc{i}": inter(annulus(0.5, 0.08), wedge(i * 2 * math.pi / 3, math.radians(70)))
        for i in range(3)
    }
    _, prob = _problem(members, start=[0.85, 0.85], goal=[0.0, 0.0])
    exp = nopath.explain(prob, max_size=2, time=60)
    assert exp.verdict == "infeasible"
    assert _sets(exp, "sufficient") == {frozenset([f"arc{i}"]) for i in range(3)}
    assert exp.complete and not exp.undecided and not exp.insufficient
    for c in exp.sufficient:
        assert c.evidence["verified"]
        _check_path_independently(members, c.removed, c.path)


@requires_ompl
def test_a_corridor_blocked_by_two_overlapping_walls_opens_only_with_both():
    members = {"wall_a": slab_x(0.0, 0.1), "wall_b": slab_x(0.08, 0.1)}
    _, prob = _problem(members, start=[-0.7, 0.0], goal=[0.7, 0.0])
    exp = nopath.explain(prob, max_size=2, time=60)
    # the walls span the whole box in q1: both q1 limits close the separating surface, and
    # widening them never opens a path (the slabs are unbounded in q1)
    assert {"limit:q1:lower", "limit:q1:upper"} <= set(exp.culprits)
    limit_sets = {s for s in _sets(exp, "not_sufficient") if any(n.startswith("limit:") for n in s)}
    assert not any(any(n.startswith("limit:") for n in c.removed) for c in exp.sufficient), (
        "widening a limit cannot get round an unbounded slab"
    )
    assert frozenset(["limit:q1:lower"]) in limit_sets
    assert _sets(exp, "not_sufficient") - limit_sets == {
        frozenset(["wall_a"]),
        frozenset(["wall_b"]),
    }
    assert _sets(exp, "sufficient") == {frozenset(["wall_a", "wall_b"])}
    for c in exp.insufficient:  # the other wall still separates, re-certified
        if any(n.startswith("limit:") for n in c.removed):
            continue
        (other,) = set(members) - set(c.removed)
        walls = [n for n in c.evidence["culprits"] if not n.startswith("limit:")]
        assert c.evidence["verdict"] == "infeasible" and walls == [other]
        assert c.evidence["resolution_dependent"]
    _check_path_independently(members, exp.sufficient[0].removed, exp.sufficient[0].path)


@requires_ompl
def test_two_walls_in_series_need_one_obstacle_from_each():
    # Wall 1 at x = -0.4 is the union of an upper and a lower half (overlapping around y = 0);
    # wall 2 at x = +0.4 likewise. One half of a wall gone opens that wall, not the other.
    members = {
        "w1_up": inter(slab_x(-0.4, 0.08), half_y(True, -0.1)),
        "w1_down": inter(slab_x(-0.4, 0.08), half_y(False, 0.1)),
        "w2_up": inter(slab_x(0.4, 0.08), half_y(True, -0.1)),
        "w2_down": inter(slab_x(0.4, 0.08), half_y(False, 0.1)),
    }
    _, prob = _problem(members, start=[-0.8, 0.0], goal=[0.8, 0.0])
    exp = nopath.explain(prob, max_size=2, time=120)
    expected = {frozenset([a, b]) for a in ("w1_up", "w1_down") for b in ("w2_up", "w2_down")}
    assert _sets(exp, "sufficient") == expected
    assert all(frozenset([n]) in _sets(exp, "not_sufficient") for n in members)
    assert {frozenset(["w1_up", "w1_down"]), frozenset(["w2_up", "w2_down"])} <= _sets(
        exp, "not_sufficient"
    )
    for c in exp.sufficient:
        _check_path_independently(members, c.removed, c.path)


@requires_ompl
def test_an_obstacle_on_the_separating_boundary_whose_removal_alone_does_not_help():
    # A ring encloses the goal; a blob sits across the ring's outer edge, so its surface is part
    # of the separating boundary (a culprit), yet the ring alone still closes the pocket.
    members = {"ring": annulus(0.5, 0.08), "blob": disc([0.6, 0.0], 0.12)}
    _, prob = _problem(members, start=[-0.85, -0.85], goal=[0.0, 0.0])
    cert = nopath.certify(prob, config=CertifyConfig(witness_time=0))
    # the segment from the start does not pass the blob: aim it through the blob instead
    _, prob = _problem(members, start=[0.9, 0.0], goal=[0.0, 0.0])
    # both separating surfaces traced to their end (settle=False): the ring's inner one, and
    # the outer one of ring and blob; the default stops at the first whole one, the inner
    early = nopath.certify(prob, config=CertifyConfig(witness_time=0))
    assert early.verdict == "infeasible" and set(early.culprits) == {"ring"}
    cert = nopath.certify(prob, config=CertifyConfig(witness_time=0, settle=False))
    assert cert.verdict == "infeasible" and set(cert.culprits) == {"ring", "blob"}
    exp = nopath.explain(prob, certificate=cert, max_size=2, time=60)
    assert _sets(exp, "sufficient") == {frozenset(["ring"])}
    assert _sets(exp, "not_sufficient") == {frozenset(["blob"])}
    assert exp.insufficient[0].evidence["culprits"] == ["ring"]
    assert exp.timings["certify"] == 0.0  # the given certificate was used


@requires_ompl
def test_the_planar_arm_opens_without_either_disk_checked_with_exact_geometry():
    exp = nopath.explain("planar-2dof", max_size=2, time=60)
    assert _sets(exp, "sufficient") == {frozenset(["disk_upper"]), frozenset(["disk_lower"])}
    assert _sets(exp, "not_sufficient") == {frozenset(["crate"])}
    disks = {"disk_upper": np.array([1.4, 0.6]), "disk_lower": np.array([1.4, -0.6])}
    for c in exp.sufficient:
        (gone,) = c.removed
        (centre,) = [v for k, v in disks.items() if k != gone]

        def clear(Q, centre=centre):
            # exact: link capsules (radius 0.05) against the remaining disk (radius 0.45)
            s, e = Q[:, 0], Q[:, 0] + Q[:, 1]
            elbow = np.stack([np.cos(s), np.sin(s)], axis=1)
            tip = elbow + 0.8 * np.stack([np.cos(e), np.sin(e)], axis=1)
            out = []
            for p0, p1 in ((np.zeros_like(elbow), elbow), (elbow, tip)):
                d = p1 - p0
                t = np.einsum("ni,ni->n", centre - p0, d) / np.einsum("ni,ni->n", d, d)
                t = np.clip(t, 0, 1)
                out.append(np.linalg.norm(p0 + t[:, None] * d - centre, axis=1) - 0.5)
            return np.minimum(*out)

        # any arm point moves at most sqrt(1.8^2 + 0.8^2) < 2 m per radian of joint motion
        assert _certified_free(clear, c.path, 2.0), gone


@requires_ompl
def test_paper_4dof_sufficient_sets_checked_with_coal():
    sc = nopath.load_scenario("4dof-link3")
    exp = nopath.explain(sc, max_size=2, time=60)
    assert exp.verdict == "infeasible" and exp.sufficient
    for c in exp.sufficient:
        keep = [o for o in sc.scene.obstacles if o.name not in c.removed]
        d = _coal_walk(sc.robot, keep, np.asarray(c.path), sc.sdf.lipschitz)
        assert d is not None, c.removed


def _samples(path, lip, move):
    """Configurations along ``path`` (K, d) so that consecutive ones move any robot point by
    less than ``move`` (``lip`` bounds a point's speed per unit of joint motion)."""
    pts = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(2, int(np.ceil(np.linalg.norm(b - a) * lip / move)) + 1)
        pts.append(a + np.linspace(0, 1, n)[1:, None] * (b - a))
    return np.vstack(pts)


def _coal_walk(robot, obstacles, path, lip, coarse=1e-2, fine=2e-4):
    """coal's certificate that ``path`` is free, in two batches: samples ``coarse`` apart (in
    a point's motion); an interval whose either end has a coal clearance above ``coarse`` is
    free (no point moves that far within it). The others are sampled ``fine`` apart, and every
    sample must have a clearance above ``fine``. Returns the smallest clearance seen, or None
    when a sample is not clear enough."""
    Q = _samples(path, lip, coarse)
    d = robot_distance_along(robot, obstacles, Q)
    if not np.all(d > fine):
        return None
    open_ = np.flatnonzero(~((d[:-1] > coarse) | (d[1:] > coarse)))
    if open_.size == 0:
        return float(d.min())
    R = np.vstack([_samples(Q[i : i + 2], lip, fine) for i in open_])
    r = robot_distance_along(robot, obstacles, R)
    return float(min(d.min(), r.min())) if np.all(r > fine) else None


def robot_distance_along(robot, obstacles, Q):
    """coal's distance from the robot to the obstacles at each configuration of Q (N, dof), min
    over primitive pairs (poses from our forward kinematics, checked against pinocchio in
    test_robot; every coal batch runs in a fresh interpreter, see tests/data/coal_oracle.py)."""
    import sys

    sys.path.insert(0, str(DATA))
    from coal_oracle import coal_batch

    from nopath.geometry import KIND_NAMES

    poses = robot.primitive_poses(Q)  # (N, P, 4, 4)
    N = len(Q)
    rows = []
    for k, prim in enumerate(robot.primitives):
        for o in obstacles:
            rows.append((k, prim, o))
    ka = np.concatenate([np.full(N, prim.kind) for _, prim, _ in rows])
    pa = np.concatenate([np.tile(prim.params, (N, 1)) for _, prim, _ in rows])
    Ra = np.concatenate([poses[:, k, :3, :3] for k, _, _ in rows])
    ta = np.concatenate([poses[:, k, :3, 3] for k, _, _ in rows])
    kb = np.concatenate([np.full(N, o.kind) for _, _, o in rows])
    pb = np.concatenate([np.tile(o.params, (N, 1)) for _, _, o in rows])
    Rb = np.concatenate([np.tile(o.R, (N, 1, 1)) for _, _, o in rows])
    tb = np.concatenate([np.tile(o.t, (N, 1)) for _, _, o in rows])
    out = coal_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, kind_names=KIND_NAMES, tol=1e-9, max_iter=2000)
    return out["d"].reshape(len(rows), N).min(axis=0)


def test_nothing_to_explain_and_input_errors():
    union = nopath.ObstacleUnion.of({"ball": disc([0.0, 0.8], 0.1)})
    prob = union.problem(LO, HI, [-0.5, 0.0], [0.5, 0.0], lipschitz=1.0, resolution=0.05)
    exp = nopath.explain(prob)
    assert exp.verdict == "not_separated" and not exp.claims
    assert "nothing_to_remove" in codes(exp.notes)
    plain = nopath.Problem.from_function(disc([0, 0.8], 0.1), LO, HI, [-0.5, 0], [0.5, 0])
    with pytest.raises(InputError, match="cannot be removed"):
        nopath.explain(plain)
    with pytest.raises(InputError, match="max_size"):
        nopath.explain(prob, max_size=0)
    with pytest.raises(InputError, match="unknown obstacle"):
        prob.without(["nope"])


@requires_ompl
def test_explanations_are_deterministic_and_serialise():
    a = nopath.explain("4dof-link3", seed=2).to_dict()
    b = nopath.explain("4dof-link3", seed=2).to_dict()
    for x in (a, b):
        x.pop("timings")
        for group in ("sufficient", "insufficient", "undecided"):
            for c in x[group]:
                c.pop("seconds")
                if c["evidence"].get("planner") == "prm":
                    # the guided PRM grows its roadmap in a thread: same status, own path
                    c["evidence"] = {"planner": "prm", "verified": c["evidence"]["verified"]}
                    c.pop("path")
    assert a == b
    import json

    assert json.loads(json.dumps(a)) == a


def rect(lo, hi):
    """The axis-aligned rectangle [lo, hi]: max of the per-axis slab distances (1-Lipschitz,
    a lower bound of the distance where positive)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    c, h = (lo + hi) / 2, (hi - lo) / 2
    return lambda X: np.max(np.abs(X - c) - h, axis=1)


@requires_ompl
def test_a_pocket_closed_by_joint_limits_names_them_and_widening_opens_it():
    # The goal sits in the pocket {x0 > 0.5, x1 < 0.5} of the box [-1, 1]^2: a post from far
    # below the box up to x1 = 0.5 at x0 = 0.5, and a beam at x1 = 0.5 from the post to x0 =
    # 1.2 (0.2 beyond the box). The separating curve runs from the lower face of q1 up the post
    # and along the beam out through the upper face of q0: those two faces are culprits, the
    # other two are not. Widening q0's upper limit by the default quarter of its range (to
    # 1.5) opens a way round the beam's end; widening q1's lower limit (to -1.5) does not, the
    # post reaching down to -3.
    members = {
        "post": rect([0.45, -3.0], [0.55, 0.55]),
        "beam": rect([0.45, 0.45], [1.2, 0.55]),
    }
    _, prob = _problem(members, start=[-0.5, 0.0], goal=[0.8, -0.5])
    exp = nopath.explain(prob, max_size=1, time=60)
    assert exp.verdict == "infeasible"
    limits = [c for c in exp.culprits if c.startswith("limit:")]
    assert limits == ["limit:q0:upper", "limit:q1:lower"], exp.culprits
    assert set(exp.culprits) - set(limits) == {"post", "beam"}
    # removing either member opens it too
    want = {frozenset(["limit:q0:upper"]), frozenset(["post"]), frozenset(["beam"])}
    assert _sets(exp, "sufficient") == want
    assert frozenset(["limit:q1:lower"]) in _sets(exp, "not_sufficient")
    (claim,) = [c for c in exp.sufficient if c.removed == ("limit:q0:upper",)]
    assert claim.evidence["widened_to"] == {"limit:q0:upper": 1.5}
    # the path goes round the beam's end, outside the old box, and misses both members
    assert np.max(claim.path[:, 0]) > 1.2
    _check_path_independently(members, (), claim.path)


@requires_ompl
def test_a_removal_that_leaves_a_separating_ring_is_decided_without_tracing():
    # The goal at the centre of two rings (radii 0.4 and 0.7): either ring alone separates, so
    # removing one, or the far disc, is not enough, and removing both opens the way (truth by
    # construction). The first trace stops once the inner ring is whole: a set without the
    # inner ring leaves it as it was, which is recognised without a new trace (the claim says
    # so); a set with it is traced again. A search that traces every set again agrees.
    members = {
        "inner": annulus(0.4, 0.05),
        "outer": annulus(0.7, 0.05),
        "far": disc([-0.85, 0.85], 0.08),
    }
    _, prob = _problem(members, start=[0.9, 0.0], goal=[0.0, 0.0])
    fast = nopath.explain(prob, max_size=2, time=120)
    assert fast.verdict == "infeasible" and fast.complete
    assert _sets(fast, "sufficient") == {frozenset(["inner", "outer"])}
    singles = {frozenset([n]) for n in members}
    assert _sets(fast, "not_sufficient") == singles | {
        frozenset(["inner", "far"]),
        frozenset(["outer", "far"]),
    }
    for c in fast.insufficient:
        assert ("reused" in c.evidence) is ("inner" not in c.removed), c
    (both,) = fast.sufficient
    _check_path_independently(members, ("inner", "outer"), both.path)
    slow = nopath.explain(prob, certificate=fast.certificate, max_size=2, time=120)
    assert {(c.removed, c.status) for c in slow.claims} == {
        (c.removed, c.status) for c in fast.claims
    }
    assert not any("reused" in c.evidence for c in slow.claims)
    # the removed ring's culprits are gone from the kept ring's claim
    (outer,) = [c for c in fast.insufficient if c.removed == ("outer",)]
    assert outer.evidence["culprits"] == ["inner"]
    (inner,) = [c for c in fast.insufficient if c.removed == ("inner",)]
    assert inner.evidence["culprits"] == ["outer"]


def test_removing_an_obstacle_keeps_every_value_it_did_not_give():
    # The reuse above rests on this: without obstacle X, fn is the same number wherever X was
    # not the nearest obstacle (bit for bit), on a robot scenario with self-collision on.
    prob = nopath.load_scenario("4dof-link2").problem()
    rng = np.random.default_rng(3)
    Q = rng.uniform(prob.lower, prob.upper, size=(20_000, prob.dim))
    v, ids = prob.fn(Q)
    for name in [n for n in prob.names if not n.startswith("self:")]:
        k = prob.names.index(name)
        v2, ids2 = prob.without([name]).fn(Q)
        keep = ids != k
        assert np.array_equal(v2[keep], v[keep]) and np.array_equal(ids2[keep], ids[keep]), name
        assert np.all(v2[~keep] >= v[~keep]), name
        assert np.any(keep) and np.any(~keep), name
