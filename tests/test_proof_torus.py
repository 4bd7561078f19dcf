"""Proofs with continuous joints: the configuration space is a torus in those coordinates.

A surface that separates the cut box need not separate the torus (a path may go round), so
the prover must also show that every loop once round a continuous coordinate crosses its
surface an even number of times, and the verifier checks that again. The oracle is a grid
flood fill on the torus with a Lipschitz margin (written here, on exact clearances of circles
and segments), which proves "disconnected" or "connected" without nopath.
"""

from __future__ import annotations

import copy
import functools
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _flood import flood
from nopath import load_scenario
from nopath.cspace.problem import Problem
from nopath.proof import ProofConfig, prove
from nopath.proof.prover import gf2_subset

DATA = Path(__file__).parent / "data"
BOX = ([-math.pi, -1.0], [math.pi, 1.0])


_flood = functools.partial(flood, n=(241, 121), periodic=(True, False))


def _wrapped(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _pocket_band(X):
    """On the cylinder [-pi, pi) x [-1, 1]: a band |angle| <= 0.4 across every height and a
    ring of width 0.2 round (2.2, 0), both off the cut; 1-Lipschitz."""
    a = _wrapped(X[:, 0])
    vals = np.stack([np.abs(a) - 0.4, np.abs(np.hypot(a - 2.2, X[:, 1]) - 0.45) - 0.1])
    return vals.min(axis=0), vals.argmin(axis=0)


def _two_bands(X):
    """Bands |angle| <= 0.4 and |angle| >= 2.9: two arcs of the circle, cut apart."""
    a = _wrapped(X[:, 0])
    vals = np.stack([np.abs(a) - 0.4, 2.9 - np.abs(a)])
    return vals.min(axis=0), vals.argmin(axis=0)


def _problem(fn, start, goal, periodic=(True, False)):
    return Problem.from_function(
        fn, *BOX, start, goal, periodic=list(periodic), lipschitz=1.0, names=["a", "b"]
    )


def _angles(proof):
    """Cartesian angles (first coordinate) of the proof surface's simplices' vertices."""
    d = proof.data
    from nopath.proof import simplices as sx

    V = sx.vertices(d.bases, d.perms).reshape(-1, 2)
    return d.lattice.to_cartesian(V)[:, 0]


def test_a_pocket_off_the_cut_is_proven_on_the_cylinder():
    start, goal = [-2.0, 0.0], [2.2, 0.0]
    assert _flood(lambda X: _pocket_band(X)[0], *BOX, start, goal, lip=1.0) == "disconnected"
    p = prove(_problem(_pocket_band, start, goal), 0.05, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    # the surface is the ring's: every vertex near (2.2, 0), none at the cut
    a = _angles(p)
    assert np.all(np.abs(a - 2.2) < 0.75) and np.all(np.abs(a) < math.pi)


def _ring_on_the_cut(X):
    """A ring of width 0.2 round (pi, 0), on the cut of the cylinder; 1-Lipschitz."""
    a = _wrapped(X[:, 0] - math.pi)
    return np.abs(np.hypot(a, X[:, 1]) - 0.45) - 0.1, np.zeros(len(X), np.int64)


def test_a_pocket_on_the_cut_is_proven_in_a_turned_box():
    start, goal = [0.0, 0.0], [3.0, 0.1]
    assert _flood(lambda X: _ring_on_the_cut(X)[0], *BOX, start, goal, lip=1.0) == "disconnected"
    p = prove(_problem(_ring_on_the_cut, start, goal), 0.05, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    # refused where the ring crosses the cut, proven with the box turned by half a turn
    assert any("the cut of a circle" in a["outcome"] for a in p.attempts if "cut_turned" not in a)
    assert p.attempts[-1]["cut_turned"] == round(math.pi, 6)
    assert p.data.cut.tolist() == [math.pi, 0.0]
    assert p.data.lower[0] == 0.0 and p.data.upper[0] == 2 * math.pi
    a = _angles(p)
    assert np.all(np.abs(a - math.pi) < 0.75)
    # the parity path runs from the start taken into the turned box (0 -> 0, 3.0 -> 3.0)
    np.testing.assert_array_equal(p.data.path, [start, goal])
    # the same ring with the goal outside it: never proven, turned or not
    out = prove(_problem(_ring_on_the_cut, start, [2.0, 0.0]), 0.05)
    assert not out.proven
    assert _flood(lambda X: _ring_on_the_cut(X)[0], *BOX, start, [2.0, 0.0], lip=1.0) == (
        "connected"
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_band_is_never_a_proof_on_the_cylinder(seed):
    # each sheet of the band separates the cut box, but on the cylinder the path goes round
    start, goal = [-1.5, 0.0], [1.2, 0.5]
    assert _flood(lambda X: _pocket_band(X)[0], *BOX, start, goal, lip=1.0) == "connected"
    p = prove(_problem(_pocket_band, start, goal), 0.05, seed, ProofConfig(time_budget=60))
    assert not p.proven
    assert any("even number" in a["outcome"] for a in p.attempts)
    # without the identification the same function is proven: the loops make the difference
    flat = prove(_problem(_pocket_band, start, goal, (False, False)), 0.05, seed)
    assert flat.proven, flat.failed


def test_two_bands_are_proven_by_one_sheet_of_each():
    start, goal = [-1.5, 0.2], [1.5, -0.3]
    assert _flood(lambda X: _two_bands(X)[0], *BOX, start, goal, lip=1.0) == "disconnected"
    p = prove(_problem(_two_bands, start, goal), 0.05, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    # the arc of the start (angle < 0) is bounded by the sheet of each band on that side
    a = _angles(p)
    near0, nearpi = np.abs(np.abs(a) - 0.4) < 0.3, np.abs(np.abs(a) - 2.9) < 0.3
    assert np.all(near0 | nearpi) and near0.any() and nearpi.any()
    assert np.all(np.abs(a) < math.pi)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.lists(st.integers(0, 1), min_size=3, max_size=3), max_size=7),
    st.lists(st.integers(0, 1), min_size=3, max_size=3),
)
def test_gf2_subset_finds_a_subset_exactly_when_one_exists(vectors, target):
    got = gf2_subset([np.array(v) for v in vectors], np.array(target))
    exists = any(
        np.array_equal(np.sum([vectors[i] for i in c], axis=0) % 2, target)
        for k in range(1, len(vectors) + 1)
        for c in itertools.combinations(range(len(vectors)), k)
    )
    exists = exists and any(target)
    if not exists:
        assert got is None
    else:
        assert got is not None and len(set(got)) == len(got)
        total = np.sum([vectors[i] for i in got], axis=0) % 2
        assert np.array_equal(total, target)


# ---------------------------------------------------------------------- the continuous arm


def _segment_point(a, b, c):
    ab = b - a
    t = np.clip(np.sum((c - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - c, axis=1)


def _arm_clearance(centres):
    """Exact clearance of continuous_arm.urdf (capsules of radius 0.05 along 1.0 m and 0.8 m
    links in the plane) from balls of radius 0.2 at ``centres`` (x, y)."""

    def clear(Q):
        o = np.zeros((len(Q), 2))
        e = np.stack([np.cos(Q[:, 0]), np.sin(Q[:, 0])], axis=1)
        t = e + 0.8 * np.stack([np.cos(Q[:, 0] + Q[:, 1]), np.sin(Q[:, 0] + Q[:, 1])], axis=1)
        out = np.full(len(Q), np.inf)
        for c in centres:
            C = np.broadcast_to(np.asarray(c, float), (len(Q), 2))
            out = np.minimum(out, np.minimum(_segment_point(o, e, C), _segment_point(e, t, C)))
        return out - 0.25

    return clear


def test_the_arm_between_two_balls_is_proven_and_verified(tmp_path):
    pytest.importorskip("coal")
    from nopath.proof.export import read_proof, write_proof
    from nopath.proof.verify import verify_proof

    sc = load_scenario(DATA / "two_balls_circle.yaml")
    assert sc.periodic.tolist() == [True, False]
    centres = [(o.t[0], o.t[1]) for o in sc.sdf.scene.obstacles]
    clear = _arm_clearance(centres)
    # the points of the arm move at most 1.8 per radian of the shoulder, 0.8 of the elbow
    assert _flood(clear, sc.lower, sc.upper, sc.start, sc.goal, lip=2.0) == "disconnected"
    p = prove(sc.problem(), 0.05, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    path = write_proof(tmp_path / "two.proof.npz", p, sc)
    doc = read_proof(path)
    assert doc["continuous"] == ["shoulder"] and "turn freely" in doc["claim"]
    r = verify_proof(path, sc)
    assert r.ok, r.failed
    checks = {c.name: c for c in r.checks}
    assert checks["loops"].ok and "shoulder" in checks["digest"].detail

    # Drop the sheet on the far side of the start (the one only the loop crosses): what is
    # left is closed and crossed once by the segment, a proof on the cut box, not on the circle
    a = doc["arrays"]
    bad = copy.deepcopy(doc)
    keep = _side_of(doc, sc.start[0])
    _keep_simplices(bad, keep)
    r = verify_proof(bad, sc)
    failed = {c.name for c in r.checks if not c.ok}
    assert failed == {"loops"}, [c for c in r.checks if not c.ok]
    assert len(bad["arrays"]["simplex_base"]) < len(a["simplex_base"])

    # the file must name the continuous joints the scenario has
    bad = copy.deepcopy(doc)
    bad["continuous"] = []
    r = verify_proof(bad, sc)
    assert not r.ok and "digest" in {c.name for c in r.checks if not c.ok}


def test_a_proof_in_a_turned_box_verifies_and_its_cut_is_bound(tmp_path):
    # the arm between two balls proven in the box turned by -1.8 rad ([-4.94, 1.34]): the goal
    # (2.5) is taken into it as 2.5 - 2 pi, and the parity segment goes the other way round
    pytest.importorskip("coal")
    import dataclasses

    from nopath.proof.export import read_proof, write_proof
    from nopath.proof.prover import _turned
    from nopath.proof.verify import verify_proof

    sc = load_scenario(DATA / "two_balls_circle.yaml")
    cut = np.array([-1.8, 0.0])
    p = prove(_turned(sc.problem(), cut), 0.05, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    p = dataclasses.replace(p, data=dataclasses.replace(p.data, cut=cut))
    assert p.data.path[-1][0] == pytest.approx(2.5 - 2 * math.pi)
    doc = read_proof(write_proof(tmp_path / "turned.proof.npz", p, sc))
    assert doc["cut"] == [-1.8, 0.0] and doc["goal"] == sc.goal.tolist()
    r = verify_proof(doc, sc)
    assert r.ok, r.failed
    for change in (
        lambda d: d.__setitem__("cut", [-1.7, 0.0]),  # the box is not the turned one
        lambda d: d.__setitem__("cut", [-1.8, 0.5]),  # a bounded joint turned
        lambda d: d["path"][0].__setitem__(0, d["path"][0][0] + 1e-6),  # not the start
        lambda d: d["path"][-1].__setitem__(0, d["path"][-1][0] + 2 * math.pi),  # out of the box
    ):
        bad = copy.deepcopy(doc)
        change(bad)
        r = verify_proof(bad, sc)
        assert "digest" in {c.name for c in r.checks if not c.ok}, bad["cut"]


def _side_of(doc, angle):
    """(N,) bool: the simplices whose vertices all lie at shoulder angles above ``angle``."""
    from nopath.proof.verify import coxeter, permutations, simplex_vertices

    a, lat = doc["arrays"], doc["lattice"]
    d = int(lat["dim"])
    V = simplex_vertices(a["simplex_base"].astype(np.int64), permutations(d)[a["simplex_perm"]])
    X = lat["resolution"] * V @ coxeter(d).T + np.asarray(lat["offset"])
    return np.all(X[..., 0] > angle, axis=1)


def _keep_simplices(doc, keep):
    """Keep only the simplices ``keep`` of an unrefined proof, with the vertex table (the
    simplices' vertices in lexicographic order) and the mask made to match."""
    from nopath.proof.verify import permutations, simplex_vertices

    a = doc["arrays"]
    d = len(a["simplex_base"][0])
    assert not np.unpackbits(a["split_mask"]).any(), "the test needs a proof with no halving"

    def table(base, perm):
        V = simplex_vertices(base.astype(np.int64), permutations(d)[perm]).reshape(-1, d)
        return np.unique(V, axis=0)

    old = table(a["simplex_base"], a["simplex_perm"])
    a["simplex_base"] = a["simplex_base"][keep]
    a["simplex_perm"] = a["simplex_perm"][keep]
    new = table(a["simplex_base"], a["simplex_perm"])
    idx = [int(np.flatnonzero(np.all(old == row, axis=1))[0]) for row in new]
    a["values"] = a["values"][idx]
    a["vertex_pair"] = a["vertex_pair"][idx]
    a["split_mask"] = np.packbits(np.zeros(int(keep.sum()), np.uint8))
    doc["refinement"]["leaves"] = int(keep.sum())


def test_the_arm_round_one_ball_is_never_proven():
    # wrap_around.yaml: one ball, and the path goes round through +-pi
    sc = load_scenario(DATA / "wrap_around.yaml")
    centres = [(o.t[0], o.t[1]) for o in sc.sdf.scene.obstacles]
    assert _flood(_arm_clearance(centres), sc.lower, sc.upper, sc.start, sc.goal, lip=2.0) == (
        "connected"
    )
    for lam in (0.05, 0.1):
        p = prove(sc.problem(), lam, config=ProofConfig(time_budget=60))
        assert not p.proven, p.to_dict()


def test_the_report_says_the_proof_holds_on_the_torus(capsys):
    from nopath.cli.main import main

    rc = main(["certify", str(DATA / "two_balls_circle.yaml"), "--prove"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "INFEASIBLE, PROVEN" in out
    assert "the continuous joints turning freely (on the torus)" in out
