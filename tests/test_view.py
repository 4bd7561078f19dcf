"""The 3-D views' data (nopath.viz.scene3d), the HTML report and their CLI, without a browser.

Oracles: each kind's surface equation written here (not nopath's kinds), NumPy's forward
kinematics of the robot for the poses drawn, a base64 round trip for the page's arrays.
"""

from __future__ import annotations

import base64
import json
import re
import socket

import numpy as np
import pytest

from nopath import certify
from nopath.certificate import CertifyConfig
from nopath.cli.main import main
from nopath.errors import InputError
from nopath.geometry.kinds import BOX, CAPSULE, CYLINDER, SPHERE
from nopath.scenarios import load_scenario
from nopath.viz.report_html import report_html, view_payload
from nopath.viz.scene3d import build_view, check_matches, resample_path, solid_mesh


@pytest.fixture(scope="module")
def planar():
    sc = load_scenario("planar-2dof")
    cert = certify(sc, config=CertifyConfig(stream=True, witness_time=0))
    return sc, cert


def _on_surface(kind: int, p: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Distance of each vertex to the solid's surface, from the kind's own equation."""
    x, y, z = V.T
    if kind == BOX:
        h = p[:3]
        inside = np.max(np.abs(V) / h, axis=1)
        return np.abs(inside - 1.0) * h.min()
    if kind == SPHERE:
        return np.abs(np.linalg.norm(V, axis=1) - p[0])
    r, hz = p[0], p[1]
    rad = np.hypot(x, y)
    if kind == CYLINDER:
        side = np.abs(rad - r) * (np.abs(z) <= hz + 1e-12)
        cap = np.abs(np.abs(z) - hz) * (rad <= r + 1e-12)
        return np.minimum(
            np.where(np.abs(z) <= hz + 1e-12, side, np.inf), np.where(rad <= r + 1e-12, cap, np.inf)
        )
    if kind == CAPSULE:
        zc = np.clip(z, -hz, hz)
        return np.abs(np.sqrt(rad**2 + (z - zc) ** 2) - r)
    raise AssertionError(kind)


@pytest.mark.parametrize(
    "kind, params",
    [
        (BOX, [0.1, 0.2, 0.05, 0]),
        (SPHERE, [0.3, 0, 0, 0]),
        (CYLINDER, [0.05, 0.4, 0, 0]),
        (CAPSULE, [0.07, 0.25, 0, 0]),
    ],
)
def test_drawn_solids_lie_on_the_collision_surface(kind, params):
    p = np.array(params, dtype=float)
    m = solid_mesh(kind, p)
    assert len(m.triangles) >= 12, "a solid needs faces"
    d = _on_surface(kind, p, m.vertices)
    assert np.max(d) < 1e-9, f"vertex off the surface by {np.max(d)}"
    # the drawing reaches the solid's extent along every axis (not a shrunken stand-in)
    extent = m.vertices.max(axis=0)
    expect = {
        BOX: p[:3],
        SPHERE: [p[0]] * 3,
        CYLINDER: [p[0], p[0], p[1]],
        CAPSULE: [p[0], p[0], p[1] + p[0]],
    }
    np.testing.assert_allclose(extent, expect[kind], rtol=0.05)


def test_hull_mesh_covers_the_hull_vertices():
    from nopath.viz.scene3d import hull_mesh

    rng = np.random.default_rng(3)
    V = rng.normal(size=(60, 3))
    m = hull_mesh(V)
    # every point is on or inside the drawn hull: on the inner side of every face plane
    c = V.mean(axis=0)
    A, B, C = (m.vertices[m.triangles[:, k]] for k in range(3))
    n = np.cross(B - A, C - A)
    n *= np.sign(np.einsum("ij,ij->i", n, A - c))[:, None]  # outward
    side = np.einsum("ij,kj->ki", n, V) - np.einsum("ij,ij->i", n, A)
    assert np.max(side) < 1e-9


def test_resample_path_keeps_ends_and_spacing():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    Q = resample_path(P, 31)
    np.testing.assert_allclose(Q[0], P[0])
    np.testing.assert_allclose(Q[-1], P[-1])
    steps = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    np.testing.assert_allclose(steps, 0.1, atol=1e-12)
    # a continuous joint goes the short way round the cut
    R = resample_path(np.array([[3.0], [-3.0]]), 5, periodic=np.array([True]))
    assert np.all(np.abs(R[:, 0]) >= 3.0 - 1e-12), R[:, 0]


def test_view_poses_are_the_robot_forward_kinematics(planar):
    sc, cert = planar
    v = build_view(sc, cert)
    m = v.motions[0]
    assert m.source == "segment" and m.collides, (
        "an infeasible answer animates the colliding segment"
    )
    np.testing.assert_allclose(m.configs[0], sc.start)
    np.testing.assert_allclose(m.configs[-1], sc.goal)
    # planar 2-link arm: the second link's origin is at l1 (cos q0, sin q0) from the first's
    T = sc.robot.fk(m.configs)
    for k in (0, len(m.configs) // 2, len(m.configs) - 1):
        q0 = m.configs[k, 0]
        j1 = T[k, sc.robot.joints[1].child][:3, 3] - T[k, sc.robot.joints[0].child][:3, 3]
        assert abs(np.arctan2(j1[1], j1[0]) - q0) < 1e-9 or np.linalg.norm(j1) < 1e-12
    np.testing.assert_allclose(
        v.start_poses, sc.robot.primitive_poses(sc.start[None])[0][: len(v.robot)]
    )
    assert set(v.culprits) == set(cert.culprits)
    assert {s.name for s in v.obstacles if s.role == "culprit"} == set(cert.culprits) & set(
        sc.scene.names
    )
    assert v.boundary is not None and v.boundary.total == cert.edges
    sep_edges = sum(c.edges for c in cert.components if c.separating)
    assert int(v.boundary.separating.sum()) == sep_edges, "points on separating components"


def test_certificate_of_another_scene_is_refused(planar):
    sc, cert = planar
    other = load_scenario("4dof-link2")
    with pytest.raises(InputError, match="DOF"):
        check_matches(other, cert.to_dict())
    d = cert.to_dict()
    d["goal"] = [g + 0.3 for g in d["goal"]]
    with pytest.raises(InputError, match="another problem"):
        check_matches(sc, d)
    d = cert.to_dict()
    d["culprits"] = ["no_such_box"]
    with pytest.raises(InputError, match="no_such_box"):
        check_matches(sc, d)


def test_payload_round_trips_and_is_offline(planar):
    sc, cert = planar
    v = build_view(sc, cert, text="<b>text</b>")
    pay = view_payload(v)
    for s, d in zip(v.robot, pay["robot"], strict=True):
        V = np.frombuffer(base64.b64decode(d["v"]), dtype="<f4").reshape(-1, 3)
        np.testing.assert_allclose(V, s.mesh.vertices, atol=1e-6)
    poses = np.frombuffer(base64.b64decode(pay["motions"][0]["poses"]), dtype="<f4").reshape(
        len(v.motions[0].configs), len(v.robot), 3, 4
    )
    np.testing.assert_allclose(poses, v.motions[0].poses[..., :3, :], atol=1e-6)
    b = pay["boundary"]
    q = np.frombuffer(base64.b64decode(b["q"]), dtype="<u2").reshape(b["n"], -1)
    lo, hi = np.array(b["lo"]), np.array(b["hi"])
    back = lo + q / 65535 * (hi - lo)
    assert np.max(np.abs(back - v.boundary.points)) <= np.max(hi - lo) / 65535
    page = report_html(v)
    assert "&lt;b&gt;text&lt;/b&gt;" in page, "the certificate text is escaped"
    for url in re.findall(r"""(?:src|href)\s*=\s*["']?([^"' >]+)""", page):
        assert url.startswith("data:"), f"the report loads {url}"
    assert "http://" not in page and "https://" not in page
    for name in cert.culprits:
        assert name in page


def test_hostile_names_cannot_break_out_of_the_page(planar, tmp_path):
    sc, _ = planar
    import dataclasses

    from nopath.model.scene import Obstacle, Scene

    evil = "</script><script>alert(1)</script>"
    obs = [
        dataclasses.replace(o, name=evil if i == 0 else o.name)
        for i, o in enumerate(sc.scene.obstacles)
    ]
    sc2 = dataclasses.replace(
        sc, scene=Scene(tuple(Obstacle(o.name, o.kind, o.params, o.R, o.t) for o in obs))
    )
    c2 = certify(sc2, config=CertifyConfig(stream=True, witness_time=0))
    page = report_html(build_view(sc2, c2))
    assert evil not in page, "a name must not close the script element"
    data = page.split('id="nopath-data">', 1)[1].split("</script>", 1)[0]
    assert evil in json.dumps(json.loads(data)).replace("<\\/", "</").replace("\\/", "/")


def test_notebook_summary(planar):
    _, cert = planar
    h = cert._repr_html_()
    assert "INFEASIBLE" in h and all(n in h for n in cert.culprits)
    assert "at this resolution" in h


def test_report_cli_and_bad_input(tmp_path, capsys):
    out = tmp_path / "r.html"
    assert main(["report", "planar-2dof", "-o", str(out), "--explain-time", "0", "--quiet"]) == 0
    page = out.read_text()
    assert "disk_upper" in page and "nopath-data" in page
    assert main(["report", "planar-2dof", "-o", str(tmp_path / "missing" / "r.html")]) == 2
    assert "does not exist" in capsys.readouterr().err
    # a certificate JSON: its own scenario works, another scenario is refused
    assert main(["certify", "planar-2dof", "--json", "--witness-time", "0"]) == 0
    cj = tmp_path / "c.json"
    cj.write_text(capsys.readouterr().out)
    assert main(["report", str(cj), "-o", str(tmp_path / "c.html"), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["report", str(cj), "--scenario", "4dof-link2", "-o", str(out), "--quiet"]) == 2
    assert "DOF" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["report", str(bad), "-o", str(out)]) == 2
    assert "not valid JSON" in capsys.readouterr().err


def test_report_refuses_a_scenario_with_a_missing_mesh(tmp_path, capsys):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        """<robot name="a"><link name="base"/><link name="l1"><collision><geometry>
        <mesh filename="missing.stl"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>"""
    )
    sc = tmp_path / "s.yaml"
    sc.write_text(f"robot: {{urdf: {urdf}}}\nstart: [0]\ngoal: [0.5]\nscene: {{obstacles: []}}\n")
    assert main(["report", str(sc), "-o", str(tmp_path / "r.html")]) == 2
    err = capsys.readouterr().err
    assert "missing.stl" in err and "Traceback" not in err


def test_view_refuses_a_port_in_use(capsys):
    pytest.importorskip("viser")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        assert main(["view", "planar-2dof", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"port {port}" in err and "--port" in err


def test_view_without_viser_names_the_extra(monkeypatch, capsys):
    import builtins

    real = builtins.__import__

    def no_viser(name, *a, **k):
        if name == "viser" or name.startswith("viser."):
            raise ModuleNotFoundError(f"No module named '{name}'", name=name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_viser)
    assert main(["view", "planar-2dof"]) == 2
    assert "nopath[view]" in capsys.readouterr().err


def test_a_change_draws_the_obstacle_where_it_puts_it(planar):
    # A move of disk_upper by 0.3 along its +y and a shrink by 40 % (brackets made here, with
    # a path): each becomes a toggle whose "changed" solid is the original's mesh moved by
    # 0.3 R[:, 1] (or scaled about its centre by 0.6), the original hidden while it is on.
    from nopath.removal.adjust import Adjustment, Bracket

    sc, cert = planar
    path = np.stack([sc.start, sc.goal])
    move = Bracket("disk_upper", "move", "+y", "bracket", 0.29, 0.3, "m", path=path)
    shrink = Bracket("disk_lower", "shrink", "shrink", "bracket", 0.38, 0.4, "fraction", path=path)
    adjs = [Adjustment("disk_upper", [move], 1.0), Adjustment("disk_lower", [shrink], 1.0)]
    for given in (adjs, [a.to_dict() for a in adjs]):  # objects or their JSON form
        view = build_view(sc, cert, adjustments=given)
        byname = {o.name: o for o in view.obstacles}
        ob = {o.name: o for o in sc.scene.obstacles}
        up = byname["disk_upper (moved 30 cm along +y)"]
        assert up.role == "changed"
        shift = up.mesh.vertices - byname["disk_upper"].mesh.vertices
        assert np.allclose(shift, 0.3 * ob["disk_upper"].R[:, 1], atol=1e-12)
        low = byname["disk_lower (shrunk by 40 %)"]
        c = ob["disk_lower"].t
        scaled = (byname["disk_lower"].mesh.vertices - c) * 0.6 + c
        assert np.allclose(low.mesh.vertices, scaled, atol=1e-12)
        changes = [r for r in view.removals if r.status == "changed"]
        assert [(r.removed, r.shown) for r in changes] == [
            (("disk_upper",), ("disk_upper (moved 30 cm along +y)",)),
            (("disk_lower",), ("disk_lower (shrunk by 40 %)",)),
        ]
        for r in changes:
            assert np.allclose(view.motions[r.motion].configs[[0, -1]], path)
        payload = view_payload(view)
        assert payload["removals"][-1]["shown"] == ["disk_lower (shrunk by 40 %)"]
        assert "change disk_upper" in report_html(view)
