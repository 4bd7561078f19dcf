"""MoveIt planning scenes (YAML and .scene text) and SRDF planning groups and states.

Oracles: MotionBenchMaker's own scene files (tests/data/motion_bench_maker, third-party,
BSD-3-Clause) read here with PyYAML and scipy's rotations, independently of nopath's reader;
hand-written .scene files; the example-robot-data Panda's SRDF.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from nopath.cli.main import main
from nopath.errors import InputError
from nopath.geometry.kinds import BOX, CYLINDER, SPHERE
from nopath.model.moveit import moveit_scene_from_dict, read_moveit_scene
from nopath.scenarios import load_scenario

MBM = Path(__file__).resolve().parent / "data" / "motion_bench_maker"
SCENES = sorted(MBM.glob("scenes/*/scene_*.yaml"))


def test_every_family_scene_is_there():
    families = {p.parent.name for p in SCENES}
    assert families == {"bookshelf", "box", "cage", "table"}, families


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_motionbenchmaker_scene_matches_its_yaml(path):
    offset = np.array([0.1, -0.2, -0.75])
    T = np.eye(4)
    T[:3, 3] = offset
    scene = read_moveit_scene(path, offset=T).scene
    raw = yaml.safe_load(path.read_text())["world"]["collision_objects"]
    expect = []
    for ob in raw:
        for k, (prim, pose) in enumerate(zip(ob["primitives"], ob["primitive_poses"], strict=True)):
            name = ob["id"].strip() if len(ob["primitives"]) == 1 else f"{ob['id'].strip()}#{k}"
            expect.append((name, prim, pose))
    assert len(scene) == len(expect), "one obstacle per primitive"
    for o, (name, prim, pose) in zip(scene.obstacles, expect, strict=True):
        assert o.name == name
        np.testing.assert_allclose(o.t, np.add(pose["position"], offset), atol=1e-12)
        R = Rotation.from_quat(pose["orientation"]).as_matrix()  # scipy: x, y, z, w
        np.testing.assert_allclose(o.R, R, atol=1e-9)
        dims = np.array(prim["dimensions"], dtype=float)
        if prim["type"] == "box":
            assert o.kind == BOX
            np.testing.assert_allclose(o.params[:3], dims / 2)
        elif prim["type"] == "cylinder":  # MoveIt: [height, radius]
            assert o.kind == CYLINDER
            np.testing.assert_allclose(o.params[:2], [dims[1], dims[0] / 2])
        else:
            assert prim["type"] == "sphere" and o.kind == SPHERE
            np.testing.assert_allclose(o.params[0], dims[0])


def test_ros2_echo_style_and_object_pose():
    d = {
        "name": "echoed",
        "robot_state": {"joint_state": {"name": []}},
        "world": {
            "collision_objects": [
                {
                    "header": {"frame_id": "world"},
                    "id": "post",
                    "pose": {
                        "position": {"x": 1.0, "y": 0.0, "z": 0.0},
                        "orientation": {
                            "x": 0.0,
                            "y": 0.0,
                            "z": 0.7071067811865476,
                            "w": 0.7071067811865476,
                        },
                    },
                    "primitives": [
                        {"type": 1, "dimensions": [0.2, 0.4, 1.0]},
                        {"type": 3, "dimensions": [0.5, 0.1]},
                    ],
                    "primitive_poses": [
                        {
                            "position": {"x": 0.5, "y": 0.0, "z": 0.0},
                            "orientation": {"x": 0, "y": 0, "z": 0, "w": 1},
                        },
                        {
                            "position": {"x": 0.0, "y": 0.0, "z": 1.0},
                            "orientation": {"x": 0, "y": 0, "z": 0, "w": 1},
                        },
                    ],
                    "operation": 0,
                    "subframe_names": [],
                }
            ]
        },
    }
    ms = moveit_scene_from_dict(d, "echo")
    a, b = ms.scene.obstacles
    assert (a.name, b.name) == ("post#0", "post#1")
    # the object is turned 90 degrees about z: its local +x is the world +y
    np.testing.assert_allclose(a.t, [1.0, 0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(a.R @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    assert b.kind == CYLINDER and np.allclose(b.params[:2], [0.1, 0.25])
    assert any("robot_state" in s for s in ms.ignored)
    assert any("subframe_names" in s for s in ms.ignored)


OLD_SCENE = """\
my scene
* box1
1
box
0.2 0.4 0.6
1 2 3
0 0 0 1
0.5 0.5 0.5 1
* ball
1
sphere
0.25
0 0 1
0 0 0 1
0 0 0 0
.
"""

NEW_SCENE = """\
my scene
* pillar
1 0 0
0 0 0.7071067811865476 0.7071067811865476
2
cylinder
0.1 2.0
0 0 1
0 0 0 1
0 0 0 0
box
0.2 0.2 0.2
0.5 0 0
0 0 0 1
1 0 0 1
1
tip
0 0 2
0 0 0 1
.
"""


def test_scene_text_old_and_new_formats(tmp_path):
    old = tmp_path / "old.scene"
    old.write_text(OLD_SCENE)
    ms = read_moveit_scene(old)
    assert ms.name == "my scene" and ms.scene.names == ("box1", "ball")
    box, ball = ms.scene.obstacles
    np.testing.assert_allclose(box.t, [1, 2, 3])
    np.testing.assert_allclose(box.params[:3], [0.1, 0.2, 0.3])
    assert ball.kind == SPHERE and ball.params[0] == 0.25
    new = tmp_path / "new.scene"
    new.write_text(NEW_SCENE)
    ms = read_moveit_scene(new)
    cyl, cube = ms.scene.obstacles
    assert (cyl.name, cube.name) == ("pillar#0", "pillar#1")
    assert cyl.kind == CYLINDER and np.allclose(cyl.params[:2], [0.1, 1.0])
    np.testing.assert_allclose(cyl.t, [1, 0, 1], atol=1e-12)
    np.testing.assert_allclose(cube.t, [1, 0.5, 0], atol=1e-12)  # shape pose turned with the object
    assert any("subframe" in s for s in ms.ignored)


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda o: o.pop("id"), ["id"]),
        (lambda o: o["primitives"][0].update(dimensions=[0.1, -0.2, 0.3]), ["Cube1", "dimensions"]),
        (lambda o: o["primitives"][0].update(type="cone"), ["Cube1", "cone"]),
        (
            lambda o: o["primitive_poses"][0].update(orientation=[0, 0, 0, 0]),
            ["Cube1", "orientation"],
        ),
        (lambda o: o["primitive_poses"][0].update(position=[0, "x", 0]), ["Cube1", "position"]),
        (lambda o: o.update(meshes=[{"vertices": []}]), ["Cube1", "meshes"]),
        (lambda o: o["header"].update(frame_id="panda_hand"), ["Cube1", "frame_id", "panda_hand"]),
        (
            lambda o: o["primitive_poses"].append(o["primitive_poses"][0]),
            ["Cube1", "primitive_poses"],
        ),
    ],
)
def test_malformed_objects_name_the_object_and_field(change, words):
    d = yaml.safe_load((MBM / "scenes" / "cage" / "scene_cage.yaml").read_text())
    change(d["world"]["collision_objects"][0])
    with pytest.raises(InputError) as e:
        moveit_scene_from_dict(d, "cage")
    for w in words:
        assert w in str(e.value), str(e.value)


def test_scene_text_errors_name_the_line(tmp_path):
    bad = tmp_path / "bad.scene"
    bad.write_text(OLD_SCENE.replace("0.2 0.4 0.6", "0.2 oops 0.6"))
    with pytest.raises(InputError, match="line 5"):
        read_moveit_scene(bad)
    cone = tmp_path / "cone.scene"
    cone.write_text(OLD_SCENE.replace("box\n0.2 0.4 0.6", "cone\n0.2 0.4"))
    with pytest.raises(InputError, match="cones are not supported"):
        read_moveit_scene(cone)
    cut = tmp_path / "cut.scene"
    cut.write_text(OLD_SCENE[:40])
    with pytest.raises(InputError, match="ends early"):
        read_moveit_scene(cut)


# ------------------------------------------------------------------- scenarios and the CLI

PANDA = "package://example-robot-data/robots/panda_description"


def _erd():
    from nopath.model import meshes

    return meshes.find_package("example-robot-data", meshes.package_search_path())


def _panda_scenario(tmp_path, body: str) -> Path:
    if _erd() is None:
        pytest.skip("example-robot-data is not installed (pip install 'nopath[robots]')")
    p = tmp_path / "panda.yaml"
    p.write_text(
        textwrap.dedent(
            f"""\
            name: panda-cage
            robot:
              urdf: {PANDA}/urdf/panda_collision.urdf
              srdf: {PANDA}/srdf/panda.srdf
            """
        )
        + textwrap.dedent(body)
    )
    return p


def test_scenario_with_group_state_and_moveit_scene(tmp_path):
    cage = MBM / "scenes" / "cage" / "scene_cage.yaml"
    p = _panda_scenario(
        tmp_path,
        f"""\
        group: arm
        robot_state: {{panda_finger_joint1: 0.02}}
        scene: {{moveit: {cage}, offset: {{position: [0, 0, -0.18], orientation: [0, 0, 0, 1]}}}}
        start: default
        goal: [0, 0, 0, -1.5, 0, 1.5, 0.7]
        """,
    )
    sc = load_scenario(p)
    assert sc.robot.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert dict(sc.robot.locked) == {"panda_finger_joint1": 0.02}
    # the SRDF's group_state "default", read here with ElementTree
    import xml.etree.ElementTree as ET

    from nopath.model.meshes import resolve_mesh_uri

    srdf = resolve_mesh_uri(f"{PANDA}/srdf/panda.srdf", p, [], "srdf")
    state = next(
        s for s in ET.parse(srdf).getroot().iter("group_state") if s.get("name") == "default"
    )
    vals = {e.get("name"): float(e.get("value")) for e in state.iter("joint")}
    np.testing.assert_allclose(sc.start, [vals[n] for n in sc.robot.joint_names])
    assert len(sc.scene) == 8
    base = next(o for o in sc.scene.obstacles if o.name == "base")
    np.testing.assert_allclose(base.t, [0.8, 0.0, 0.44 - 0.18])
    codes = {n.code for n in sc.notes}
    assert {"planning_group", "moveit_scene"} <= codes


def test_group_errors(tmp_path):
    p = _panda_scenario(
        tmp_path, "group: legs\nscene: {obstacles: []}\nstart: default\ngoal: default\n"
    )
    with pytest.raises(InputError, match=r"no group 'legs'.*arm"):
        load_scenario(p)
    p = _panda_scenario(
        tmp_path, "group: arm\nscene: {obstacles: []}\nstart: default\ngoal: default\n"
    )
    with pytest.raises(InputError, match="panda_finger_joint1 is outside group arm"):
        load_scenario(p)
    p = _panda_scenario(
        tmp_path,
        "group: arm\nrobot_state: {panda_finger_joint1: 0.02}\nscene: {obstacles: []}\n"
        "start: extended\ngoal: default\n",
    )
    with pytest.raises(InputError, match="no group_state 'extended'"):
        load_scenario(p)


def test_chain_group(tmp_path):
    if _erd() is None:
        pytest.skip("example-robot-data is not installed (pip install 'nopath[robots]')")
    from nopath.model.meshes import resolve_mesh_uri
    from nopath.model.robot import Robot
    from nopath.model.srdf import read_srdf_groups

    urdf = resolve_mesh_uri(f"{PANDA}/urdf/panda_collision.urdf", tmp_path / "x", [], "urdf")
    robot = Robot.from_urdf(urdf)
    srdf = tmp_path / "chain.srdf"
    srdf.write_text(
        '<robot name="panda"><group name="arm"><chain base_link="panda_link0" '
        'tip_link="panda_link8"/></group><group name="wrist"><joint name="panda_joint7"/>'
        '<link name="panda_link6"/></group><group name="both"><group name="wrist"/>'
        '<joint name="panda_joint1"/></group></robot>'
    )
    g = read_srdf_groups(srdf, robot)
    assert g["arm"] == tuple(f"panda_joint{i}" for i in range(1, 8)), "panda_joint8 is fixed"
    assert g["wrist"] == ("panda_joint6", "panda_joint7")
    assert g["both"] == ("panda_joint1", "panda_joint6", "panda_joint7")


def test_cli_scene_flag(tmp_path, capsys):
    cage = MBM / "scenes" / "cage" / "scene_cage.yaml"
    rc = main(["certify", "planar-2dof", "--scene", str(cage), "--json", "--witness-time", "0"])
    import json

    from nopath.cli.main import EXIT_CODES

    d = json.loads(capsys.readouterr().out)
    assert rc == EXIT_CODES[d["verdict"]]
    codes = [n["code"] for n in d["notes"]]
    assert "scene_replaced" in codes and "moveit_scene" in codes
    assert main(["certify", "planar-2dof", "--scene-offset", "0", "0", "1"]) == 2
    assert "--scene-offset goes with --scene" in capsys.readouterr().err
    assert main(["certify", "planar-2dof", "--scene", str(tmp_path / "none.yaml")]) == 2
    assert "none.yaml" in capsys.readouterr().err
