"""Mesh links as convex pieces (CoACD, ``mesh_decomposition``): the option, its scenario field,
what the certificate and report say, and the prover and verifier on such a model.

Oracles: the geometry of an L-shaped slab (the union of two 1 x 0.2 x 0.2 bars meeting at the
origin) worked out by hand: a sphere of radius 0.1 centred at (0.45, 0.45, 0.1), in the notch of
the L, is 0.25 - 0.1 = 0.15 from both bars, and lies wholly inside the L's convex hull (the
hull's nearest faces, z = 0 and z = 0.2, are 0.1 from its centre, so the hull's signed distance
to it is -(0.1 + 0.1) = -0.2); the L's bounding box [0, 1] x [0, 1] x [0, 0.2]; CoACD's own
determinism with a fixed seed (the in-memory cache cleared between runs).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from nopath import geometry as g
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.model import meshes
from nopath.model.meshes import MeshDecomposition
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.scenarios import load_scenario

pytest.importorskip("trimesh")

#: Coarse CoACD settings: a fraction of a second for the L.
FAST = {"threshold": 0.1, "resolution": 500, "mcts_iterations": 30}
#: How far CoACD's pieces may stray from the L (it samples and remeshes; metres, L of size 1).
PIECE_TOL = 0.01

NOTCH = {"name": "ball", "type": "sphere", "radius": 0.1, "center": [0.45, 0.45, 0.1]}


def _l_mesh():
    """The L: the polygon (0,0) (1,0) (1,0.2) (0.2,0.2) (0.2,1) (0,1) extruded over z in
    [0, 0.2]; outward-facing triangles (a fan from (0, 0), which sees every vertex)."""
    P = np.array([(0, 0), (1, 0), (1, 0.2), (0.2, 0.2), (0.2, 1), (0, 1)], dtype=float)
    V = np.vstack([np.c_[P, np.zeros(6)], np.c_[P, np.full(6, 0.2)]])
    F = []
    for k in range(1, 5):
        F += [(0, k + 1, k), (6, 6 + k, 7 + k)]  # bottom (normal -z), top (+z)
    for i in range(6):
        j = (i + 1) % 6
        F += [(i, j, 6 + j), (i, 6 + j, 6 + i)]
    return V, F


def _write_stl(path: Path, verts, tris) -> Path:
    lines = ["solid l"]
    for tri in tris:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in verts[list(tri)]]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid l"]) + "\n")
    return path


def _l_robot_files(tmp_path: Path) -> Path:
    """A robot whose first link turns about z through the origin and is the L; a second
    joint carries a link without geometry (a configuration space needs 2 dimensions)."""
    _write_stl(tmp_path / "l.stl", *_l_mesh())
    urdf = tmp_path / "l.urdf"
    urdf.write_text(
        '<?xml version="1.0"?><robot name="l"><link name="base"/>'
        '<link name="body"><collision><geometry><mesh filename="l.stl"/></geometry>'
        "</collision></link>"
        '<joint name="j" type="revolute"><parent link="base"/><child link="body"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint><link name="empty"/>'
        '<joint name="k" type="revolute"><parent link="body"/><child link="empty"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    return urdf


def _sdf(robot, obstacle, q=0.0) -> float:
    v, _ = SignedDistance(robot, Scene.from_dict({"obstacles": [obstacle]}))(np.array([[q, 0.0]]))
    return float(v[0])


def test_the_pieces_leave_the_notch_free_the_hull_does_not(tmp_path):
    pytest.importorskip("coacd")
    urdf = _l_robot_files(tmp_path)
    hull = Robot.from_urdf(urdf)
    dec = Robot.from_urdf(urdf, mesh_decomposition=MeshDecomposition(**FAST))
    assert len(hull.primitives) == 1 and hull.mesh_decomposition is None
    assert len(dec.primitives) >= 2
    assert all(p.kind == g.CONVEX and p.link == 1 for p in dec.primitives)
    assert all(p.source == str(tmp_path / "l.stl") for p in dec.primitives)
    # the sphere in the notch: inside the hull (-0.2), 0.15 from the L itself
    assert _sdf(hull, NOTCH) == pytest.approx(-0.2, abs=1e-9)
    assert _sdf(dec, NOTCH) == pytest.approx(0.15, abs=PIECE_TOL)
    # a sphere centred in the horizontal bar collides with both; one beyond the bar's end is
    # 0.1 from both
    inside = {**NOTCH, "center": [0.6, 0.1, 0.1]}
    beyond = {**NOTCH, "center": [1.2, 0.1, 0.1]}
    assert _sdf(hull, inside) < 0 and _sdf(dec, inside) < 0
    assert _sdf(hull, beyond) == pytest.approx(0.1, abs=1e-9)
    assert _sdf(dec, beyond) == pytest.approx(0.1, abs=PIECE_TOL)
    # turned by pi/2 about z, (x, y) -> (-y, x): the notch's image is (-0.45, 0.45)
    turned = {**NOTCH, "center": [-0.45, 0.45, 0.1]}
    assert _sdf(dec, turned, q=math.pi / 2) == pytest.approx(0.15, abs=PIECE_TOL)


def test_every_piece_lies_in_the_bounding_box_of_the_mesh(tmp_path):
    pytest.importorskip("coacd")
    robot = Robot.from_urdf(_l_robot_files(tmp_path), mesh_decomposition=FAST)
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 0.2])
    covered = []
    for p in robot.primitives:
        W = p.vertices @ p.pose[:3, :3].T + p.pose[:3, 3]  # in the link frame
        assert np.all(W >= lo - PIECE_TOL) and np.all(W <= hi + PIECE_TOL)
        covered.append((W.min(axis=0), W.max(axis=0)))
    # together they reach every corner region of the box the L spans
    mins = np.min([c[0] for c in covered], axis=0)
    maxs = np.max([c[1] for c in covered], axis=0)
    np.testing.assert_allclose(mins, lo, atol=PIECE_TOL)
    np.testing.assert_allclose(maxs, hi, atol=PIECE_TOL)


def test_the_pieces_are_reproducible(tmp_path):
    """A fixed seed and parameters: CoACD itself returns the same pieces (cache cleared)."""
    pytest.importorskip("coacd")
    urdf = _l_robot_files(tmp_path)
    opts = MeshDecomposition(**FAST)
    meshes._decompose.cache_clear()
    a = Robot.from_urdf(urdf, mesh_decomposition=opts)
    meshes._decompose.cache_clear()
    b = Robot.from_urdf(urdf, mesh_decomposition=opts)
    assert len(a.primitives) == len(b.primitives)
    for p, q in zip(a.primitives, b.primitives, strict=True):
        np.testing.assert_array_equal(p.vertices, q.vertices)
        np.testing.assert_array_equal(p.pose, q.pose)


def test_missing_coacd_names_the_extra(tmp_path, monkeypatch):
    urdf = _l_robot_files(tmp_path)
    monkeypatch.setitem(sys.modules, "coacd", None)  # import coacd now raises ImportError
    with pytest.raises(InputError, match=r"needs coacd.*pip install 'nopath\[decompose\]'"):
        Robot.from_urdf(urdf, mesh_decomposition=MeshDecomposition())
    # the hull model does not need it
    assert len(Robot.from_urdf(urdf).primitives) == 1


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"threshold": 0.0}, r"threshold: must be in \[0.01, 1\]"),
        ({"threshold": "fine"}, "threshold"),
        ({"max_pieces": 0}, r"max_pieces: must be an integer >= 1"),
        ({"resolution": 2.5}, "resolution: must be an integer"),
        ({"seed": -1}, "seed: must be an integer >= 0"),
        ({"preprocess": "maybe"}, "preprocess: must be one of auto, on, off"),
        ({"thresh": 0.1}, "unknown field"),
    ],
)
def test_options_are_validated(fields, match):
    with pytest.raises(InputError, match=match):
        MeshDecomposition.from_dict(fields)


def test_options_defaults_and_description():
    assert MeshDecomposition.from_dict({}) == MeshDecomposition.from_dict(True)
    d = MeshDecomposition(threshold=0.1, max_pieces=4)
    assert d.describe() == "convex decomposition (coacd, threshold 0.1, at most 4 pieces)"
    with pytest.raises(Exception, match=r"frozen|cannot assign"):
        d.threshold = 0.2  # type: ignore[misc]


_SCENARIO = """name: l-notch
robot:
  urdf: l.urdf
  {decomposition}
scene:
  obstacles:
    - {{name: ball, type: sphere, radius: 0.1, center: [0.45, 0.45, 0.1]}}
start: [0.0, 0.0]
goal: [1.5, 0.0]
resolution: 0.05
"""


def _scenario(tmp_path, decomposition=""):
    _l_robot_files(tmp_path)
    path = tmp_path / "l.yaml"
    path.write_text(_SCENARIO.format(decomposition=decomposition))
    return load_scenario(path)


def test_scenario_option_round_trips_into_the_certificate(tmp_path):
    """robot.mesh_decomposition reaches the robot; the certificate's model names the mesh
    model, and the report says the pieces approximate the links. The ball sits in the L's
    notch at the start and the L cannot turn past it either way (its bars sweep through the
    ball's direction, 45 degrees, going to the goal's -41 or the other way round): infeasible
    for the pieces; the hull model's start collides."""
    pytest.importorskip("coacd")
    from nopath import certify
    from nopath.cli.report import format_certificate

    fields = "mesh_decomposition: {threshold: 0.1, resolution: 500, mcts_iterations: 30}"
    sc = _scenario(tmp_path, fields)
    assert sc.robot.mesh_decomposition == MeshDecomposition(**FAST)
    cert = certify(sc)
    assert cert.model["meshes"] == "convex decomposition (coacd, threshold 0.1)"
    assert cert.model["decomposed_links"] == ["body"]
    assert "hull_links" not in cert.model
    assert cert.verdict == "infeasible"
    text = format_certificate(cert)
    assert "approximate" in text and "not automatically for the real links" in text
    assert "over-approximate" not in text
    # the same file without the option: the hull model, whose start is in collision
    (tmp_path / "hull").mkdir()
    hull = _scenario(tmp_path / "hull")
    assert hull.robot.mesh_decomposition is None
    assert hull.sdf.model["hull_links"] == ["body"] and "meshes" not in hull.sdf.model
    with pytest.raises(InputError, match="start"):
        hull.check_endpoints()


def test_scenario_option_errors_name_the_field(tmp_path):
    with pytest.raises(InputError, match=r"robot\.mesh_decomposition.*threshold"):
        _scenario(tmp_path, "mesh_decomposition: {threshold: 5}")
    with pytest.raises(InputError, match=r"robot\.mesh_decomposition: must be a mapping"):
        _scenario(tmp_path, "mesh_decomposition: 0.1")


def test_prover_proves_and_verifier_checks_the_pieces_as_hulls(tmp_path):
    """The prover bounds the pieces like hulls (CONVEX primitives) and proves the notch
    scenario; the verifier re-checks it with coal's hull of each piece's vertices, exactly as
    for a hull model."""
    pytest.importorskip("coacd")
    pytest.importorskip("coal")
    from nopath.proof import prove
    from nopath.proof.export import write_proof
    from nopath.proof.verify import verify_proof

    fields = "mesh_decomposition: {threshold: 0.1, resolution: 500, mcts_iterations: 30}"
    sc = _scenario(tmp_path, fields)
    p = prove(sc.problem(), 0.05)
    assert p.proven, p.failed
    path = write_proof(tmp_path / "l.proof.npz", p, sc)
    r = verify_proof(path, sc)
    assert r.ok, r.failed
    pairs = next(c for c in r.checks if c.name == "pairs")
    assert "convex hulls" in pairs.detail
