"""Mesh links: loading (STL, OBJ, DAE), ``package://`` resolution, scale, convex hulls, hull
distances against coal, the example mesh arm.

Oracles: coal (in a fresh interpreter per batch, ``tests/data/coal_oracle.py``) on the same
hulls, built by coal's own ``Convex.convexHull`` from the points; the box primitive for a unit
cube written as STL; scipy's qhull for hull containment; independent support functions for the
separating-direction checks of positive clearances.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from _data import ORACLE, PROOFS
from nopath import geometry as g
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.model import meshes
from nopath.model.robot import Robot
from nopath.model.scene import Scene

trimesh = pytest.importorskip("trimesh")
coal = pytest.importorskip("coal")

DATA = Path(__file__).resolve().parent / "data"
ROOT = Path(__file__).resolve().parents[1]
MESH_ARM = ROOT / "examples" / "mesh_arm"


#: Sign agreement with coal is required outside this band (metres), as in test_geometry.
BAND = 1e-9
COAL_TOL = 1e-11


def _cube(lo=-0.5, hi=0.5):
    v = np.array(
        [[hi if i & 1 else lo, hi if i & 2 else lo, hi if i & 4 else lo] for i in range(8)]
    )
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return v, [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]


def write_ascii_stl(path: Path, verts, tris) -> Path:
    lines = ["solid cube"]
    for a, b, c in tris:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [
            f"vertex {float(x)!r} {float(y)!r} {float(z)!r}"
            for x, y, z in (verts[a], verts[b], verts[c])
        ]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid cube"]) + "\n")
    return path


def _urdf(tmp_path: Path, shape: str, name: str = "r.urdf", origin: str = "") -> Path:
    """A one-joint robot whose moving link carries ``shape`` (a <geometry> child)."""
    p = tmp_path / name
    p.write_text(
        '<?xml version="1.0"?><robot name="t"><link name="base"/>'
        f'<link name="body"><collision>{origin}<geometry>{shape}</geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="body"/>'
        '<origin xyz="0.1 0.2 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint>'
        "</robot>"
    )
    return p


# ---------------------------------------------------------------------- loading, hull, scale


def test_unit_cube_stl_equals_the_box_primitive(tmp_path):
    """The hull of a unit cube written as STL is the box: the same sdf against spheres,
    capsules, cylinders and a halfspace (closed forms vs GJK on the hull), the same sign against
    boxes (where the box-box value is only the separating-axis bound, the hull's is the
    distance: never below it), at random configurations and obstacle poses."""
    stl = write_ascii_stl(tmp_path / "cube.stl", *_cube())
    hull = Robot.from_urdf(_urdf(tmp_path, '<mesh filename="cube.stl"/>', "h.urdf"))
    box = Robot.from_urdf(_urdf(tmp_path, '<box size="1 1 1"/>', "b.urdf"))
    (prim,) = hull.primitives
    assert prim.kind == g.CONVEX and len(prim.vertices) == 8 and prim.source == str(stl)
    rng = np.random.default_rng(0)
    Q = rng.uniform(-3, 3, (400, 1))
    kinds = [
        {"type": "sphere", "radius": 0.3},
        {"type": "capsule", "radius": 0.2, "length": 0.5},
        {"type": "cylinder", "radius": 0.25, "height": 0.4},
        {"type": "box", "size": [0.5, 0.3, 0.7]},
    ]
    for kind in kinds:
        both = set()
        for _ in range(6):  # one obstacle per scene: the sdf is that pair's value
            centre = rng.uniform(-1.0, 1.0, 3) + np.array([0.1, 0.2, 0.3])
            o = {"name": "o", "center": centre.tolist(), **kind}
            if kind["type"] != "sphere":
                o["rpy"] = list(rng.uniform(-3, 3, 3))
            scene = Scene.from_dict({"obstacles": [o]})
            vh, _ = SignedDistance(hull, scene)(Q)
            vb, _ = SignedDistance(box, scene)(Q)
            assert np.all((vh > 0) == (vb > 0)), kind["type"]
            if kind["type"] == "box":
                assert np.all(vh[vb > 0] >= vb[vb > 0] - 1e-12)
            else:
                np.testing.assert_allclose(vh[vb > 0], vb[vb > 0], rtol=1e-7, atol=1e-9)
            both |= set((vb > 0).tolist())
        assert both == {True, False}, f"{kind['type']}: both signs wanted"
    floor = Scene.from_dict(
        {"obstacles": [{"name": "f", "type": "halfspace", "normal": [0.3, 0.2, 1], "offset": 0}]}
    )
    np.testing.assert_allclose(
        SignedDistance(hull, floor)(Q)[0], SignedDistance(box, floor)(Q)[0], rtol=0, atol=1e-15
    )


def test_mesh_scale_origin_and_formats(tmp_path):
    """URDF scale and origin apply (the hull frame is centred, the solid is the same); OBJ and
    DAE read the same cube; a COLLADA <unit meter=> scales as ROS tools do."""
    v, t = _cube(0.0, 1.0)  # an off-centre cube: the hull frame moves to its centre
    write_ascii_stl(tmp_path / "c.stl", v, t)
    robot = Robot.from_urdf(
        _urdf(tmp_path, '<mesh filename="c.stl" scale="2 0.5 -1"/>',
              origin='<origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/>')
    )  # fmt: skip
    (p,) = robot.primitives
    world = p.vertices @ p.pose[:3, :3].T + p.pose[:3, 3]
    want = np.array([[0, 0, 0], [2, 0.5, -1]])  # scaled corners, rotated 90 deg about z
    want = np.array([[-y + 0.3, x, z] for x, y, z in want])
    np.testing.assert_allclose(world.min(axis=0), want.min(axis=0), atol=1e-15)
    np.testing.assert_allclose(world.max(axis=0), want.max(axis=0), atol=1e-15)
    np.testing.assert_allclose(p.vertices.min(axis=0), -p.vertices.max(axis=0), atol=1e-15)
    mesh = trimesh.Trimesh(vertices=v, faces=np.array(t), process=False)
    mesh.export(tmp_path / "c.obj")
    np.testing.assert_allclose(np.ptp(meshes.load_mesh_vertices(tmp_path / "c.obj"), 0), 1.0)
    pytest.importorskip("collada")
    dae = trimesh.exchange.dae.export_collada(mesh)
    dae = dae.decode() if isinstance(dae, bytes) else dae
    (tmp_path / "c.dae").write_text(dae)
    (tmp_path / "mm.dae").write_text(
        dae.replace("<up_axis>", '<unit name="millimeter" meter="0.001"/><up_axis>')
    )
    np.testing.assert_allclose(np.ptp(meshes.load_mesh_vertices(tmp_path / "c.dae"), 0), 1.0)
    np.testing.assert_allclose(np.ptp(meshes.load_mesh_vertices(tmp_path / "mm.dae"), 0), 1e-3)


def test_hull_contains_every_vertex():
    """hull_vertices keeps every point that lies outside the hull of the others (near-coplanar
    points qhull may drop included): qhull's hull of the result holds every input point."""
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(1)
    for case in range(20):
        P = rng.normal(size=(300, 3))
        # points a hair outside random faces of the hull (qhull's tolerance territory)
        h = ConvexHull(P)
        f = rng.integers(0, len(h.simplices), 30)
        w = rng.dirichlet(np.ones(3), 30)
        face_pts = np.einsum("nk,nkd->nd", w, P[h.simplices[f]])
        P = np.vstack([P, face_pts + h.equations[f, :3] * 1e-13 * (case % 3)])
        H = meshes.hull_vertices(P)
        eq = ConvexHull(H).equations
        assert np.max(P @ eq[:, :3].T + eq[:, 3]) <= 1e-12, case
        assert len(H) < len(P)
    flat = np.column_stack([rng.normal(size=(50, 2)), np.zeros(50)])
    assert len(meshes.hull_vertices(flat)) == 50  # no 3-D hull: the points themselves
    assert len(meshes.hull_vertices(flat[:3])) == 3


# ---------------------------------------------------------------------- package:// resolution


def test_package_uri_resolution(tmp_path, monkeypatch):
    root = tmp_path / "ws"
    pkg = root / "my_robot"
    (pkg / "meshes").mkdir(parents=True)
    write_ascii_stl(pkg / "meshes" / "cube.stl", *_cube())
    urdf = _urdf(tmp_path, '<mesh filename="package://my_robot/meshes/cube.stl"/>')
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    with pytest.raises(InputError, match=r"link body: package 'my_robot' of 'package:") as info:
        Robot.from_urdf(urdf)
    assert str(urdf) in str(info.value) and "package_paths" in str(info.value)
    # an explicit search path: its subdirectory, or the package directory itself
    for where in (root, pkg):
        (p,) = Robot.from_urdf(urdf, package_paths=[where]).primitives
        assert p.source == str(pkg / "meshes" / "cube.stl")
    # ROS_PACKAGE_PATH, AMENT_PREFIX_PATH (share/)
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"{tmp_path / 'nothing'}:{root}")
    assert Robot.from_urdf(urdf).primitives[0].source == str(pkg / "meshes" / "cube.stl")
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    (tmp_path / "prefix" / "share").mkdir(parents=True)
    (tmp_path / "prefix" / "share" / "my_robot").symlink_to(pkg)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "prefix"))
    assert Robot.from_urdf(urdf).primitives[0].kind == g.CONVEX
    # a file of the package that is not there: the message names the link and the path
    bad = _urdf(tmp_path, '<mesh filename="package://my_robot/meshes/gone.stl"/>', "bad.urdf")
    with pytest.raises(InputError, match=r"link body: mesh file not found: .*gone\.stl"):
        Robot.from_urdf(bad, package_paths=[root])
    # file:// URIs
    uri = f"file://{pkg / 'meshes' / 'cube.stl'}"
    assert Robot.from_urdf(_urdf(tmp_path, f'<mesh filename="{uri}"/>', "f.urdf")).primitives


def test_installed_python_packages_are_searched():
    """pip-installed robot descriptions (cmeel prefixes, e.g. example-robot-data) are on the
    search path."""
    search = [str(p) for p in meshes.package_search_path()]
    assert str(Path(sys.prefix) / "share") in search
    assert any(s.endswith("cmeel.prefix/share") for s in search)


def test_missing_trimesh_names_the_extra(tmp_path, monkeypatch):
    write_ascii_stl(tmp_path / "cube.stl", *_cube())
    meshes._load_vertices.cache_clear()
    monkeypatch.setitem(sys.modules, "trimesh", None)  # import trimesh now raises ImportError
    with pytest.raises(InputError, match=r"needs trimesh.*pip install 'nopath\[mesh\]'"):
        Robot.from_urdf(_urdf(tmp_path, '<mesh filename="cube.stl"/>'))
    meshes._load_vertices.cache_clear()


# ---------------------------------------------------------------------- hull pairs vs coal


def _rotations(n, rng):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def _support(kind, params, V, R, t, u):
    """Independent support values max_{x in solid} u_i.x (rows u unit), for the certificate
    check of positive clearances (hull: max over its points; primitives: closed forms)."""
    loc = np.einsum("nji,nj->ni", R, u)
    base = np.einsum("ni,ni->n", t, u)
    p = params
    if kind == g.CONVEX:
        return base + np.max(loc @ V.T, axis=1)
    if kind == g.SPHERE:
        return base + p[0]
    if kind == g.CAPSULE:
        return base + p[1] * np.abs(loc[:, 2]) + p[0]
    if kind == g.BOX:
        return base + np.abs(loc) @ p[:3]
    if kind == g.CYLINDER:
        return base + p[1] * np.abs(loc[:, 2]) + p[0] * np.hypot(loc[:, 0], loc[:, 1])
    # halfspace {local z <= 0}: bounded only along +n
    return np.where(np.abs(loc[:, 2] - 1) < 1e-15, base, np.inf)


def _inside_value(kind, params, V, R, t, x):
    """< 0 iff x is interior to the solid (hull: its largest facet-plane value, from scipy's
    qhull; primitives: the closed-form signed distance of tests/data/proofs.py)."""
    from scipy.spatial import ConvexHull

    loc = R.T @ (np.asarray(x, float) - t)
    if kind == g.CONVEX:
        eq = ConvexHull(V).equations
        return float(np.max(eq[:, :3] @ loc + eq[:, 3]))
    return float(PROOFS.sd_np(kind, params, R, t, x))


def _common_point(solids, starts) -> float:
    """min over x of the larger inside value of the two solids, searched by Nelder-Mead from
    the starts (a negative result is a point interior to both: a proof of interpenetration)."""
    from scipy.optimize import minimize

    def f(x):
        return max(_inside_value(*s, x) for s in solids)

    best = np.inf
    for x0 in starts:
        res = minimize(f, x0, method="Nelder-Mead",
                       options={"xatol": 1e-13, "fatol": 1e-15, "maxiter": 4000})  # fmt: skip
        best = min(best, f(res.x))
        if best < 0:
            break
    return best


HULL_PARTNERS = {
    "sphere": (g.SPHERE, [0.3, 0, 0, 0]),
    "capsule": (g.CAPSULE, [0.15, 0.3, 0, 0]),
    "box": (g.BOX, [0.3, 0.2, 0.4, 0]),
    "cylinder": (g.CYLINDER, [0.2, 0.35, 0, 0]),
    "halfspace": (g.HALFSPACE, [0, 0, 0, 0]),
    "convex": (g.CONVEX, [0, 0, 0, 0]),
}


@pytest.mark.parametrize("partner", sorted(HULL_PARTNERS))
def test_hull_pairs_agree_with_coal(partner):
    """A hull (of a random point cloud, and the example arm's upper-arm mesh) against every
    kind: 1,500 random and 1,500 near-contact poses each (coal moves B along its witness normal
    onto separations of 1e-6..1e-3 m). Signs agree with coal outside the band wherever coal's
    distance and collide agree; positive distances agree; the clearance never exceeds the
    separation, and a positive clearance is a proven lower bound (below coal's distance, and
    certified by the support gap along GJK's own direction)."""
    kb, pb = HULL_PARTNERS[partner]
    rng = np.random.default_rng(100 + kb)
    arm = meshes.load_mesh_vertices(MESH_ARM / "meshes" / "upper_arm.stl")
    clouds = [rng.normal(size=(40, 3)) * [0.3, 0.2, 0.25], arm - arm.mean(axis=0)]
    for pts in clouds:
        pts_b = rng.normal(size=(30, 3)) * 0.2 if kb == g.CONVEX else None
        n = 1500
        Ra, Rb = _rotations(2 * n, rng), _rotations(2 * n, rng)
        ta = rng.uniform(-1.2, 1.2, (2 * n, 3))
        tb = np.zeros((2 * n, 3))
        if kb == g.HALFSPACE:
            ta = rng.uniform(-0.6, 0.6, (2 * n, 3))
        target = np.full(2 * n, np.nan)
        target[n:] = 10.0 ** rng.uniform(-6, -3, n) * rng.choice([-1.0, 1.0], n)
        r = ORACLE.coal_batch(
            g.CONVEX, np.zeros(4), Ra, ta, kb, pb, Rb, tb, kind_names=g.KIND_NAMES,
            tol=COAL_TOL, max_iter=2000, target=target, points_a=pts, points_b=pts_b,
        )  # fmt: skip
        tb, d, hit = r["tb"], r["d"], r["hit"]
        kw = {"vertices_a": pts, "vertices_b": pts_b}
        sep = g.separation(g.CONVEX, np.zeros(4), Ra, ta, kb, pb, Rb, tb, **kw)
        clr = g.clearance(g.CONVEX, np.zeros(4), Ra, ta, kb, pb, Rb, tb, **kw)
        assert np.all(np.isfinite(sep)) and np.all(clr <= sep)
        ok = (np.abs(d) > BAND) & (np.abs(d) < 1e300) & ((d > 0) != hit)
        for i in np.flatnonzero(ok & ((sep > 0) != (d > 0))):
            # coal and we disagree: our sign must be proven (a common interior point, or a
            # separating direction), independently of both
            solids = [(g.CONVEX, None, pts, Ra[i], ta[i]), (kb, pb, pts_b, Rb[i], tb[i])]
            if sep[i] <= 0:
                starts = [r["p1"][i], r["p2"][i], 0.5 * (r["p1"][i] + r["p2"][i])]
                depth = _common_point(solids, starts)
                assert depth < 0, f"{partner} pose {i}: ours {sep[i]:.3g}, coal {d[i]:.3g}"
            else:
                assert clr[i] > 0, f"{partner} pose {i}: positive only inside the band"
        assert ok.sum() > 0.9 * len(d)
        far = ok & (d > 1e-4)
        np.testing.assert_allclose(sep[far], d[far], rtol=1e-7, atol=1e-8)
        # positive clearances are lower bounds: below coal's distance, and proven by a support
        # gap along GJK's direction (independent support functions)
        pos = clr > 0
        assert np.all(clr[pos] <= d[pos] + 1e-9)
        if kb != g.HALFSPACE and pos.any():
            U = g._gjk_lower_bound_directions(
                g.CONVEX, np.zeros(4), Ra[pos], ta[pos], kb, pb, Rb[pos], tb[pos], **kw
            )
            Vb = pts_b if kb == g.CONVEX else None
            gap = -_support(kb, pb, Vb, Rb[pos], tb[pos], -U) - _support(
                g.CONVEX, None, pts, Ra[pos], ta[pos], U
            )
            proven = gap >= clr[pos] - 1e-12
            # EPA's separating plane may prove more than GJK's direction; those need coal
            assert np.mean(proven) > 0.99 and np.all(clr[pos][~proven] <= d[pos][~proven])


# ---------------------------------------------------------------------- the example mesh arm


def test_example_mesh_arm_certifies():
    """The example arm (examples/mesh_arm: package:// and relative mesh URIs, STL and OBJ,
    hulls on four links) with its gripper in a lidded bin: infeasible, separated by the lid
    and the bin's walls; the report says the mesh links are hulls."""
    from nopath import certify
    from nopath.cli.report import format_certificate

    cert = certify(str(MESH_ARM / "mesh-arm.yaml"))
    assert cert.verdict == "infeasible"
    assert {"lid_left", "lid_right"} <= set(cert.culprits)
    assert cert.model["hull_links"] == ["forearm", "gripper", "pedestal", "upper_arm"]
    text = format_certificate(cert)
    assert "convex hulls" in text and "over-approximate" in text


def test_a_missing_example_robot_data_names_the_extra(tmp_path, monkeypatch):
    """A description from example-robot-data that is not installed: the error says which
    extra installs it."""
    monkeypatch.setattr(meshes, "find_package", lambda name, search: None)
    with pytest.raises(InputError, match=r"pip install 'nopath\[robots\]'"):
        meshes.resolve_mesh_uri(
            "package://example-robot-data/robots/x.urdf", tmp_path / "s.yaml", [], "robot.urdf"
        )
