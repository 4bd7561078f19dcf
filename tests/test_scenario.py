"""Scenario files: strict validation, the built-in registry and ``nopath.certify``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import nopath
from nopath.scenarios import SCENARIO_DIR, builtin_names, load_scenario

URDF = str(SCENARIO_DIR / "planar_2dof.urdf")


def _base() -> dict:
    return {
        "name": "t",
        "robot": {"urdf": URDF},
        "scene": {
            "obstacles": [
                {"name": "ball", "type": "sphere", "center": [1.4, 0.6, 0], "radius": 0.45}
            ]
        },
        "start": [1.8, -0.5],
        "goal": [0.0, 0.0],
    }


def _write(tmp_path, data, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return p


def test_builtin_registry():
    assert "planar-2dof" in builtin_names()
    sc = load_scenario("planar-2dof")
    assert sc.dof == 2 and sc.name == "planar-2dof"
    assert sc.scene.names == ("disk_upper", "disk_lower", "crate")
    values, _ = sc.sdf(np.stack([sc.start, sc.goal]))
    assert np.all(values > 0)


def test_lambda_max_formula():
    sc = load_scenario("planar-2dof")
    c = math.sqrt(2 * 4 / (6 * 3))  # d = 2
    assert sc.lambda_max() == pytest.approx(sc.scene.rho_min / (c * sc.robot.speed_bound()))


def test_scenario_file_roundtrip(tmp_path):
    sc = load_scenario(_write(tmp_path, _base()))
    assert sc.dof == 2 and sc.scene.names == ("ball",)
    assert sc.resolution == 0.1 and sc.rays == 100


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("robot"), "robot: missing"),
        (lambda d: d.pop("goal"), "goal: missing"),
        (lambda d: d.update(colour="red"), "unknown field"),
        (lambda d: d["robot"].update(geometry="mesh"), "robot.geometry"),
        (lambda d: d["robot"].update(urdf="nowhere.urdf"), "robot.urdf: file not found"),
        (lambda d: d["robot"].update(extra=1), "robot: unknown field"),
        (lambda d: d.update(start=[0.0]), "start: must be 2 numbers"),
        (lambda d: d.update(goal=[0.0, 9.0]), "goal\\[1\\]: 9.0 is outside the joint limits"),
        (lambda d: d.update(resolution=-0.1), "resolution"),
        (lambda d: d.update(rays=1.5), "rays"),
        (lambda d: d["scene"]["obstacles"][0].update(radius=-1), "obstacles\\[0\\].radius"),
        (lambda d: d.update(scene=3), "scene: must be"),
    ],
)
def test_scenario_validation(tmp_path, mutate, message):
    data = _base()
    mutate(data)
    path = _write(tmp_path, data)
    with pytest.raises(nopath.InputError, match=message) as exc:
        load_scenario(path)
    assert "s.yaml" in str(exc.value)


def test_unknown_name_lists_builtins():
    with pytest.raises(nopath.InputError, match="planar-2dof"):
        load_scenario("not-a-scenario")


def test_certify_scenario_and_determinism():
    # The witness search is time-bounded (its outcome may depend on the machine's load), so the
    # determinism claim is about the certificate itself.
    cfg = nopath.CertifyConfig(witness_time=0)
    a = nopath.certify("planar-2dof", seed=5, config=cfg).to_dict()
    b = nopath.certify(load_scenario("planar-2dof"), seed=5, config=cfg).to_dict()
    a.pop("timings")
    b.pop("timings")
    assert a == b
    assert a["verdict"] == "infeasible"
    assert a["lambda_max"] is not None


PLANAR3 = str(Path(__file__).resolve().parent / "data" / "planar3.urdf")


def test_locked_joints(tmp_path):
    """``locked`` fixes joints at a value: the configuration has the others, start and goal
    list only those, the model reports them; equal to the robot's with_locked."""
    data = _base()
    data["robot"] = {"urdf": PLANAR3}
    data["locked"] = {"j2": 0.4}
    data["start"] = [1.8, -0.5]
    data["goal"] = {"j1": -1.0, "j3": 0.2}
    sc = load_scenario(_write(tmp_path, data))
    assert sc.robot.joint_names == ("j1", "j3") and sc.robot.locked == (("j2", 0.4),)
    assert sc.problem().model["locked"] == {"j2": 0.4}
    full = nopath.Robot.from_urdf(PLANAR3)
    Q = np.random.default_rng(0).uniform(sc.lower, sc.upper, (20, 2))
    np.testing.assert_array_equal(sc.robot.fk(Q), full.with_locked({"j2": 0.4}).fk(Q))
    data["goal"] = {"j1": -1.0, "j2": 0.4, "j3": 0.2}
    with pytest.raises(nopath.InputError, match=r"goal: unknown joint\(s\) j2"):
        load_scenario(_write(tmp_path, data))


@pytest.mark.parametrize(
    ("locked", "message"),
    [
        ([0.1], "locked: must be a map"),
        ({"j9": 0.0}, r"locked\.j9: unknown joint"),
        ({"j2": "x"}, r"locked\.j2: must be a finite number"),
        ({"j2": 9.0}, r"locked\.j2: 9\.0 is outside the joint limits"),
    ],
)
def test_locked_validation(tmp_path, locked, message):
    data = _base()
    data["robot"] = {"urdf": PLANAR3}
    data["locked"] = locked
    with pytest.raises(nopath.InputError, match=message):
        load_scenario(_write(tmp_path, data))


def test_package_paths_validation(tmp_path):
    data = _base()
    data["robot"]["package_paths"] = "meshes"
    with pytest.raises(nopath.InputError, match=r"robot\.package_paths: must be a list"):
        load_scenario(_write(tmp_path, data))
    data["robot"]["package_paths"] = ["no_such_dir"]
    with pytest.raises(nopath.InputError, match=r"robot\.package_paths: not a directory"):
        load_scenario(_write(tmp_path, data))
    (tmp_path / "pkgs").mkdir()
    data["robot"]["package_paths"] = ["pkgs"]
    assert load_scenario(_write(tmp_path, data)).dof == 2


# ---------------------------------------------------------------------- attached solids


def _held(tmp_path, attached, obstacles):
    data = _base()
    data["scene"] = {"obstacles": obstacles}
    data["attached"] = attached
    return load_scenario(_write(tmp_path, data))


def test_attached_solid_distance_by_hand(tmp_path):
    """A ball held at the forearm's tip (0.1 m beyond its 0.8 m link, radius 0.1) against a
    0.1 m ball obstacle on the x axis: at q = 0 the held ball's centre is at x = 1.9, so the
    gap is 2.3 - 1.9 - 0.2 = 0.2 m, where the bare arm's capsule (tip at x = 1.85) has 0.35 m.
    At (0.3, -0.3) the forearm is parallel to x, 0.3 rad up: the held ball is nearest."""
    obstacle = [{"name": "post", "type": "sphere", "center": [2.3, 0.0, 0.0], "radius": 0.1}]
    bare = _held(tmp_path, [], obstacle)
    held = _held(
        tmp_path,
        [
            {
                "name": "ball",
                "link": "forearm",
                "type": "sphere",
                "center": [0.9, 0, 0],
                "radius": 0.1,
            }
        ],
        obstacle,
    )
    q0 = np.array([[0.0, 0.0]])
    assert bare.sdf(q0)[0][0] == pytest.approx(0.35, abs=1e-9)
    assert held.sdf(q0)[0][0] == pytest.approx(0.2, abs=1e-9)
    q1 = np.array([[0.3, -0.3]])
    gap = math.hypot(2.3 - math.cos(0.3) - 0.9, math.sin(0.3)) - 0.2
    assert held.sdf(q1)[0][0] == pytest.approx(gap, abs=1e-9)
    assert [n.code for n in held.notes] == ["attached_solid"]
    names = [p.name for p in held.robot.primitives]
    links = [p.link for p in held.robot.primitives]
    assert names.count("ball") == 1 and links == sorted(links)  # after the forearm's capsule


def test_attached_box_matches_the_same_solid_in_the_urdf(tmp_path):
    """An attached, rotated box gives the signed distance of the same box written into the
    link's <collision> in the URDF, at random configurations."""
    rpy = [0.3, -0.2, 0.7]
    box = {"name": "tray", "link": "forearm", "type": "box", "center": [0.7, 0.1, 0.05],
           "size": [0.3, 0.2, 0.04], "rpy": rpy}  # fmt: skip
    obstacles = [
        {"name": "ball", "type": "sphere", "center": [1.4, 0.6, 0], "radius": 0.45},
        {"name": "wall", "type": "box", "center": [-1.2, 0.3, 0], "size": [0.2, 1.0, 0.5]},
    ]
    held = _held(tmp_path, [box], obstacles)
    text = Path(URDF).read_text()
    extra = (
        '<collision><origin xyz="0.7 0.1 0.05" rpy="0.3 -0.2 0.7"/>'
        '<geometry><box size="0.3 0.2 0.04"/></geometry></collision>'
    )
    head, tail = text.split('<link name="forearm">', 1)
    (tmp_path / "arm.urdf").write_text(head + '<link name="forearm">' + extra + tail)
    data = _base()
    data["robot"] = {"urdf": str(tmp_path / "arm.urdf")}
    data["scene"] = {"obstacles": obstacles}
    written = load_scenario(_write(tmp_path, data, "w.yaml"))
    Q = np.random.default_rng(3).uniform(-math.pi, math.pi, (200, 2))
    np.testing.assert_allclose(held.sdf(Q)[0], written.sdf(Q)[0], atol=1e-12)


@pytest.mark.parametrize(
    ("attached", "message"),
    [
        ({"name": "a"}, "attached: must be a list"),
        (
            [{"name": "a", "type": "sphere", "center": [0, 0, 0], "radius": 0.1}],
            r"attached\[0\]\.link: must name a robot link",
        ),
        (
            [{"name": "a", "link": "hand", "type": "sphere", "center": [0, 0, 0], "radius": 0.1}],
            r"attached\[0\]\.link: must name a robot link, got 'hand'; links: base",
        ),
        (
            [
                {
                    "name": "a",
                    "link": "forearm",
                    "type": "halfspace",
                    "normal": [0, 0, 1],
                    "offset": 0,
                }
            ],
            r"attached\[0\]\.type: a half-space cannot be attached",
        ),
        (
            [{"name": "a", "link": "forearm", "type": "sphere", "center": [0, 0, 0]}],
            r"attached\[0\]\.radius: missing",
        ),
        (
            [{"name": "a", "link": "forearm", "type": "sphere", "center": [0, 0], "radius": 0.1}],
            r"attached\[0\]\.center",
        ),
        (
            [{"name": "a", "link": "forearm", "type": "sphere", "center": [0, 0, 0], "radius": 0.1}]
            * 2,
            r"attached\[1\]\.name: duplicate name 'a'",
        ),
        (
            [
                {
                    "name": "post",
                    "link": "forearm",
                    "type": "sphere",
                    "center": [0, 0, 0],
                    "radius": 0.1,
                }
            ],
            r"attached: name\(s\) also used by an obstacle: post",
        ),
    ],
)
def test_attached_validation(tmp_path, attached, message):
    obstacle = [{"name": "post", "type": "sphere", "center": [2.3, 0.0, 0.0], "radius": 0.1}]
    with pytest.raises(nopath.InputError, match=message):
        _held(tmp_path, attached, obstacle)
