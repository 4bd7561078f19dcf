"""The paper's Table I benchmark as built-in scenarios: loading, free start/goal, limits, names,
and the conversion check: do the built-in files carry the paper's numbers?

The paper's own URDFs and scene JSONs (``shared/reference/paper_scenes``, next to the repository
on a developer's machine only) are facts to rebuild from. Their numbers, in our names, are kept
in ``tests/data/paper_facts.json`` (written by ``tools/make_paper_facts.py``), so that on every
clone each built-in robot file, scenario and scene is compared with them: robot structure,
limits and solids exactly, solid poses and signed distance to 1e-12 on random configurations.
The checks that need the reference itself (the facts file is what the reference says, read
independently of the tool; the paper's alternative Universal robot) are skipped without it.
"""

from __future__ import annotations

import functools
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nopath.cspace.signed_distance import SignedDistance
from nopath.geometry import BOX, CAPSULE, CYLINDER, SPHERE
from nopath.model.robot import Joint, Primitive, Robot
from nopath.model.scene import Scene
from nopath.scenarios import SCENARIO_DIR, builtin_names, load_scenario

REPO = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
FACTS_FILE = DATA / "paper_facts.json"
FACTS_TOOL = REPO / "tools" / "make_paper_facts.py"
REFERENCE = REPO.parent / "shared" / "reference" / "paper_scenes"

#: Built-in name -> (row name in scenarios.json, which robot of the row, which goal of the row).
PAPER = {
    "4dof-link2": ("4DOF(link 2)", "urdf", "goal"),
    "4dof-link3": ("4DOF(link 3)", "urdf", "goal"),
    "shoulder-joint": ("Shoulder-Joint", "urdf", "goal"),
    "scara-small": ("SCARA(small)", "urdf", "goal"),
    "scara-big": ("SCARA(big)", "urdf", "goal"),
    "universal": ("Universal", "urdf", "goal"),
    "packbot-near": ("Packbot (near)", "urdf", "goal"),
    "packbot-near-alt": ("Packbot (near)", "urdf", "goal_alternative"),
    "packbot-near-alt2": ("Packbot (near)", "urdf_alternative", "goal"),
    "packbot-far": ("Packbot (far)", "urdf", "goal"),
    "packbot-far-alt": ("Packbot (far)", "urdf_alternative", "goal"),
}

# Joint limits per robot, from the table in reference/paper_scenes/NOTES.md.
_BOX_ARM = ([-1.57, 0.0, -1.57, -1.57], [1.57, 1.57, 1.57, 1.57])
_SHOULDER = ([0.0, 0.0, -0.785, 0.0], [1.57, 1.57, 0.785, 1.57])
_SCARA = ([-1.8326, -2.7489, -3.0, -0.06], [1.8326, 2.7489, 3.0, 0.1])
_UNIVERSAL = ([-1.57, -1.57, 0.0, -3.0, -3.0], [1.57, 1.57, 1.57, 3.0, 3.0])
_PACKBOT_WIDE = ([-3.0, -3.0, -3.0, -3.0, -1.0], [3.0, 3.0, 3.0, 3.0, 1.0])
_PACKBOT_TIGHT = ([-1.57, -1.27, -2.57, -2.57, -0.1], [1.57, 1.27, 2.57, 2.57, 0.1])
LIMITS = {
    "4dof-link2": _BOX_ARM,
    "4dof-link3": _BOX_ARM,
    "shoulder-joint": _SHOULDER,
    "scara-small": _SCARA,
    "scara-big": _SCARA,
    "universal": _UNIVERSAL,
    "packbot-near": _PACKBOT_WIDE,
    "packbot-near-alt": _PACKBOT_WIDE,
    "packbot-near-alt2": _PACKBOT_TIGHT,
    "packbot-far": _PACKBOT_WIDE,
    "packbot-far-alt": _PACKBOT_TIGHT,
}
# Rays per inside midpoint, from the paper's text (NOTES.md): 100 for the 4-DOF scenes, 10 for
# Universal, none for PackBot.
RAYS = {name: 100 for name in PAPER} | {"universal": 10} | {n: 0 for n in PAPER if "packbot" in n}

_GENERIC_WORDS = {"obstacle", "obs", "object", "box", "sphere", "cylinder", "capsule", "shape"}
_CLEARANCE = re.compile(
    r"# clearance: start (?P<s>[0-9.]+) m \((?P<sn>\w+)\), goal (?P<g>[0-9.]+) m \((?P<gn>\w+)\)"
)

needs_reference = pytest.mark.skipif(
    not (REFERENCE / "scenarios.json").is_file(),
    reason=f"reference-only check: the paper's data folder {REFERENCE} is absent (the built-ins "
    "are still checked against tests/data/paper_facts.json)",
)

#: Robot files that carry the paper's robots, by their key in paper_facts.json. The last one is
#: the Universal row's alternative robot, rebuilt for the tests only (it is not a built-in).
ROBOT_FILES = {
    "box_arm_4dof": SCENARIO_DIR / "box_arm_4dof.urdf",
    "shoulder_joint_arm": SCENARIO_DIR / "shoulder_joint_arm.urdf",
    "scara_arm": SCENARIO_DIR / "scara_arm.urdf",
    "universal_arm": SCENARIO_DIR / "universal_arm.urdf",
    "packbot_arm": SCENARIO_DIR / "packbot_arm.urdf",
    "packbot_arm_tight_limits": SCENARIO_DIR / "packbot_arm_tight_limits.urdf",
    "universal_arm_alt": DATA / "universal_arm_alt.urdf",
}


def test_registry_lists_the_paper_scenarios():
    missing = sorted(set(PAPER) - set(builtin_names()))
    assert not missing, f"built-in scenarios missing: {missing}"


@pytest.mark.parametrize("name", sorted(PAPER))
def test_loads_with_collision_free_start_and_goal(name):
    sc = load_scenario(name)
    lower, upper = LIMITS[name]
    assert sc.name == name
    assert sc.dof == len(lower), f"{name}: dof {sc.dof}, expected {len(lower)}"
    np.testing.assert_array_equal(sc.lower, lower, err_msg=f"{name}: lower limits")
    np.testing.assert_array_equal(sc.upper, upper, err_msg=f"{name}: upper limits")
    np.testing.assert_array_equal(sc.robot.base_pose, np.eye(4), err_msg=f"{name}: base pose")
    assert sc.resolution == 0.1, f"{name}: resolution {sc.resolution}"
    assert sc.rays == RAYS[name], f"{name}: rays {sc.rays}, expected {RAYS[name]}"
    assert "infeasible" in sc.description, f"{name}: description should state the paper's claim"
    values, ids = sc.sdf(np.stack([sc.start, sc.goal]))
    assert values[0] > 0, f"{name}: start collides (sdf {values[0]})"
    assert values[1] > 0, f"{name}: goal collides (sdf {values[1]})"
    # The clearance comment in the file must say what nopath measures.
    text = (SCENARIO_DIR / f"{name}.yaml").read_text()
    m = _CLEARANCE.search(text)
    assert m, f"{name}.yaml: no '# clearance: ...' comment line"
    names = sc.scene.names
    assert abs(float(m["s"]) - values[0]) <= 6e-5, f"{name}: start clearance {values[0]:.5f}"
    assert abs(float(m["g"]) - values[1]) <= 6e-5, f"{name}: goal clearance {values[1]:.5f}"
    assert (m["sn"], m["gn"]) == (names[ids[0]], names[ids[1]]), f"{name}: nearest obstacles"


def test_degrees_of_freedom():
    dofs = {name: load_scenario(name).dof for name in PAPER}
    five = {n for n in PAPER if n.startswith(("universal", "packbot"))}
    assert all(dofs[n] == 4 for n in set(PAPER) - five), dofs
    assert all(dofs[n] == 5 for n in five), dofs


@pytest.mark.parametrize("name", sorted(PAPER))
def test_names_are_unique_and_descriptive(name):
    sc = load_scenario(name)
    names = sc.scene.names
    assert len(set(names)) == len(names), f"{name}: duplicate obstacle names {names}"
    for n in names:
        assert re.fullmatch(r"[a-z]+(_[a-z]+)*", n), f"{name}: obstacle name {n!r}"
        assert not set(n.split("_")) <= _GENERIC_WORDS, f"{name}: generic obstacle name {n!r}"
    robot = sc.robot
    assert len(set(robot.joint_names)) == len(robot.joint_names), robot.joint_names
    for n in (*robot.link_names, *(j.name for j in robot.joints)):
        assert not re.search(r"(link|joint)_?\d", n), f"{name}: numbered robot name {n!r}"


# ---------------------------------------------------------------------- conversion check


@functools.cache
def _facts() -> dict:
    if not FACTS_FILE.is_file():
        pytest.fail(f"{FACTS_FILE} is missing; regenerate it with tools/make_paper_facts.py")
    return json.loads(FACTS_FILE.read_text())


def _fact(section: str, key: str) -> dict:
    entry = _facts()[section].get(key)
    if entry is None:
        pytest.fail(f"{FACTS_FILE.name}: no {section}.{key}; regenerate the file")
    return entry


def _pose(xyz, rpy) -> np.ndarray:
    """URDF origin: translation xyz, rotation Rz(yaw) Ry(pitch) Rx(roll) (written out here)."""
    r, p, y = (float(v) for v in rpy)
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = Rz @ Ry @ Rx
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def _robot_from_facts(key: str, base_xyz=(0.0, 0.0, 0.0)) -> Robot:
    """The robot ``key`` of paper_facts.json, built from its numbers without any URDF reader."""
    f = _fact("robots", key)
    names = [link["name"] for link in f["links"]]
    index = {n: i for i, n in enumerate(names)}
    joints = []
    q = 0
    for j in f["joints"]:
        moving = j["type"] != "fixed"
        axis = np.asarray(j.get("axis", [1.0, 0.0, 0.0]), dtype=float)
        axis = axis / np.linalg.norm(axis)
        if j["type"] == "continuous":
            lower, upper = -math.pi, math.pi
        else:
            lower, upper = (j["lower"], j["upper"]) if moving else (0.0, 0.0)
        ends = index[j["parent"]], index[j["child"]]
        origin = _pose(j["xyz"], j["rpy"])
        joints.append(
            Joint(j["name"], j["type"], *ends, origin, axis, lower, upper, q if moving else -1)
        )
        q += moving
    prims = []
    for i, link in enumerate(f["links"]):
        shape = link["shape"]
        if shape is None:
            continue
        params = np.zeros(4)
        kind = {"box": BOX, "sphere": SPHERE, "cylinder": CYLINDER, "capsule": CAPSULE}
        if shape["type"] == "box":
            params[:3] = 0.5 * np.asarray(shape["size"], dtype=float)
        else:
            params[0] = shape["radius"]
            params[1] = 0.5 * shape.get("length", 0.0)
        prims.append(Primitive(i, kind[shape["type"]], params, _pose(link["xyz"], link["rpy"])))
    return Robot(
        name=key,
        source=f"{FACTS_FILE.name}: robots.{key}",
        link_names=tuple(names),
        joints=tuple(joints),
        primitives=tuple(prims),
        base_pose=_pose(base_xyz, (0.0, 0.0, 0.0)),
    )


def _scene_from_facts(key: str) -> Scene:
    return Scene.from_dict(
        {"obstacles": _fact("scenes", key)["obstacles"]}, source=f"{FACTS_FILE.name}: {key}"
    )


def _scene_from_paper_json(path: Path) -> Scene:
    """The paper's scene JSON read literally (boxes, spheres, cylinders; quaternion over rpy)."""
    data = json.loads(path.read_text())
    items = []
    for kind, entries in (("box", "boxes"), ("sphere", "spheres"), ("cylinder", "cylinders")):
        for k, o in enumerate(data.get(entries, [])):
            item = {"name": f"{kind}{k}", "type": kind, "center": o["center"]}
            if kind == "box":
                item["size"] = o["size"]
            else:
                item["radius"] = o["radius"]
            if kind == "cylinder":
                item["height"] = o["height"]
            if kind != "sphere":
                if "orientation" in o:
                    item["quaternion"] = o["orientation"]
                elif "rpy" in o:
                    item["rpy"] = o["rpy"]
            items.append(item)
    return Scene.from_dict({"obstacles": items}, source=str(path))


def _row(name: str) -> dict:
    rows = json.loads((REFERENCE / "scenarios.json").read_text())["scenarios"]
    return next(r for r in rows if r["name"] == PAPER[name][0])


def _same_solid(a, b) -> bool:
    return (
        a.kind == b.kind
        and np.array_equal(a.params, b.params)
        and np.allclose(a.R, b.R, rtol=0, atol=1e-15)
        and np.array_equal(a.t, b.t)
    )


def _configurations(robot: Robot, n: int = 2000, extra=()) -> np.ndarray:
    rng = np.random.default_rng(20240613)
    Q = robot.lower + (robot.upper - robot.lower) * rng.random((n, robot.dof))
    return np.vstack([Q, *extra]) if len(extra) else Q


def _assert_same_robot(ours: Robot, ref: Robot, what: str, names: bool = True) -> None:
    """Same links, joints (type, ends, origin, axis, limits) and solids (kind, size, pose);
    the same solid poses on random configurations to 1e-12."""
    if names:
        assert ours.link_names == ref.link_names, f"{what}: link names"
        assert [j.name for j in ours.joints] == [j.name for j in ref.joints], f"{what}: joints"
    assert len(ours.link_names) == len(ref.link_names), f"{what}: number of links"
    assert len(ours.joints) == len(ref.joints), f"{what}: number of joints"
    for a, b in zip(ours.joints, ref.joints, strict=True):
        assert (a.type, a.parent, a.child) == (b.type, b.parent, b.child), f"{what}: {a.name}"
        np.testing.assert_allclose(a.origin, b.origin, rtol=0, atol=1e-14, err_msg=a.name)
        assert (a.lower, a.upper) == (b.lower, b.upper), f"{what}: {a.name} limits"
        if a.moving:
            np.testing.assert_allclose(a.axis, b.axis, rtol=0, atol=1e-15, err_msg=a.name)
    assert [(p.link, p.kind) for p in ours.primitives] == [
        (p.link, p.kind) for p in ref.primitives
    ], f"{what}: solids (link, kind)"
    for p, r in zip(ours.primitives, ref.primitives, strict=True):
        link = ours.link_names[p.link]
        np.testing.assert_array_equal(p.params, r.params, err_msg=f"{what}: {link} size")
        np.testing.assert_allclose(p.pose, r.pose, rtol=0, atol=1e-14, err_msg=f"{what}: {link}")
    np.testing.assert_array_equal(ours.base_pose, ref.base_pose, err_msg=f"{what}: base pose")
    Q = _configurations(ours)
    np.testing.assert_allclose(
        ours.primitive_poses(Q),
        ref.primitive_poses(Q),
        rtol=0,
        atol=1e-12,
        err_msg=f"{what}: solid poses differ",
    )


def test_paper_facts_cover_the_builtins():
    facts = _facts()
    assert isinstance(facts.get("_comment"), list), "paper_facts.json: no _comment on its source"
    assert sorted(facts["scenarios"]) == sorted(PAPER), "paper_facts.json: scenarios"
    assert sorted(facts["robots"]) == sorted(ROBOT_FILES), "paper_facts.json: robots"
    for name, f in (*facts["scenarios"].items(), *facts["left_out"].items()):
        assert f["robot"] in facts["robots"], f"{name}: unknown robot {f['robot']}"
        assert f["scene"] in facts["scenes"], f"{name}: unknown scene {f['scene']}"
    for name, f in facts["scenarios"].items():
        assert f["row"] == PAPER[name][0], f"{name}: Table I row {f['row']}"
    for key, f in facts["robots"].items():
        # the package may be installed (not editable): the same file by name and content
        ours = ROBOT_FILES[key]
        assert Path(f["file"]).name == ours.name, f"{key}: {f['file']}"
        if (REPO / f["file"]).is_file():
            assert (REPO / f["file"]).read_bytes() == ours.read_bytes(), f"{key}: {f['file']}"
    left_out = sorted(set(facts["left_out"]) & set(builtin_names()))
    assert not left_out, f"left out of the built-ins but shipped: {left_out}"


@pytest.mark.parametrize("key", sorted(ROBOT_FILES))
def test_robot_file_carries_the_paper_numbers(key):
    path = ROBOT_FILES[key]
    assert path.is_file(), f"{path} is missing"
    _assert_same_robot(Robot.from_urdf(path), _robot_from_facts(key), path.name)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_builtin_carries_the_paper_numbers(name):
    f = _fact("scenarios", name)
    sc = load_scenario(name)
    np.testing.assert_array_equal(sc.start, f["start"], err_msg=f"{name}: start")
    np.testing.assert_array_equal(sc.goal, f["goal"], err_msg=f"{name}: goal")
    assert Path(sc.robot.source).name == f"{f['robot']}.urdf", f"{name}: {sc.robot.source}"
    ref_robot = _robot_from_facts(f["robot"], base_xyz=f["base_xyz"])
    _assert_same_robot(sc.robot, ref_robot, name)

    ref_scene = _scene_from_facts(f["scene"])
    assert sc.scene.names == ref_scene.names, f"{name}: obstacles"
    for o, r in zip(sc.scene.obstacles, ref_scene.obstacles, strict=True):
        assert _same_solid(o, r), f"{name}: obstacle {o.name} is not the paper's"

    # The scenario's model is the paper's: robot against these obstacles, no self-collision.
    Q = _configurations(sc.robot, extra=(sc.start, sc.goal))
    v_ours, id_ours = sc.sdf(Q)
    v_ref, id_ref = SignedDistance(ref_robot, ref_scene, self_collision=False).sdf(Q)
    err = np.max(np.abs(v_ours - v_ref))
    assert err <= 1e-12, f"{name}: sdf differs from the paper's by up to {err:.3g} m"
    bad = np.count_nonzero(id_ours != id_ref)
    assert bad == 0, f"{name}: nearest obstacle differs on {bad} of {len(Q)} configurations"
    assert np.any(v_ours <= 0) and np.any(v_ours > 0), f"{name}: samples never cross C_obs"


def test_universal_alternative_goal_collides():
    """Why there is no ``universal-alt``: with the Universal row's alternative robot (the paper's
    Universal.urdf, rebuilt as tests/data/universal_arm_alt.urdf: an extra fixed joint doubles
    the shoulder-elbow offset) the goal collides, while the start stays free."""
    f = _fact("left_out", "universal-alt")
    u = _fact("scenarios", "universal")
    assert "universal-alt" not in builtin_names()
    assert (f["row"], f["scene"], f["start"], f["goal"]) == (
        u["row"],
        u["scene"],
        u["start"],
        u["goal"],
    ), "universal-alt should differ from universal by its robot only"
    robot = Robot.from_urdf(ROBOT_FILES[f["robot"]])
    scene = _scene_from_facts(f["scene"])
    values, ids = SignedDistance(robot, scene, self_collision=False).sdf(
        np.array([f["start"], f["goal"]])
    )
    assert values[0] > 0 and values[1] < 0, f"expected a free start and a colliding goal: {values}"
    assert scene.names[ids[1]] == "gate_post_right", f"goal hits {scene.names[ids[1]]}"
    # The built-in universal robot reaches the same goal without collision.
    assert load_scenario("universal").sdf(np.array([u["goal"]]))[0][0] > 0


@needs_reference
def test_paper_facts_are_rebuilt_from_the_reference():
    """tests/data/paper_facts.json and universal_arm_alt.urdf are what the tool writes today."""
    if not FACTS_TOOL.is_file():
        pytest.fail(f"{FACTS_TOOL} is missing: cannot compare the facts with the reference")
    run = subprocess.run(
        [sys.executable, str(FACTS_TOOL), "--check", "--reference", str(REFERENCE)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, (
        f"tests/data differs from the reference ({run.stderr.strip()}); "
        "rerun tools/make_paper_facts.py and review the diff"
    )


@needs_reference
@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_facts_match_the_reference(name):
    """The facts file against the reference read independently of the tool: the robot with
    ``Robot.from_urdf(geometry="visual")`` (first visual per link), the scene JSON literally."""
    row_name, urdf_key, goal_key = PAPER[name]
    row = _row(name)
    f = _fact("scenarios", name)
    assert f["row"] == row_name, name
    assert _fact("robots", f["robot"])["reference"] == row[urdf_key], f"{name}: robot file"
    assert _fact("scenes", f["scene"])["reference"] == row["scene"], f"{name}: scene file"
    assert f["base_xyz"] == row["base_xyz"], f"{name}: base"
    assert f["start"] == row["start"], f"{name}: start"
    assert f["goal"] == row[goal_key], f"{name}: goal"

    ref_robot = Robot.from_urdf(REFERENCE / row[urdf_key], geometry="visual")
    _assert_same_robot(_robot_from_facts(f["robot"]), ref_robot, name, names=False)

    ours, ref = _scene_from_facts(f["scene"]), _scene_from_paper_json(REFERENCE / row["scene"])
    assert len(ours) == len(ref), f"{name}: obstacle count"
    for o, r in zip(ours.obstacles, ref.obstacles, strict=True):
        assert _same_solid(o, r), f"{name}: obstacle {o.name} is not the paper's {r.name}"
        hits = [k for k, x in enumerate(ref.obstacles) if _same_solid(o, x)]
        assert len(hits) == 1, f"{name}: obstacle {o.name} matches reference {hits}"


@needs_reference
def test_universal_alternative_urdf_is_left_out(tmp_path):
    """The paper's Universal.urdf itself: its goal collides, and our rebuild of it is the same
    robot (so test_universal_alternative_goal_collides checks the paper's fact)."""
    assert "universal-alt" not in builtin_names()
    row = next(
        r
        for r in json.loads((REFERENCE / "scenarios.json").read_text())["scenarios"]
        if r["name"] == "Universal"
    )
    text = (REFERENCE / row["urdf_alternative"]).read_text()
    # The file repeats the joint name "joint3" (the fixed one, then the revolute one); nopath
    # rejects that, so rename the second occurrence in a scratch copy.
    k = text.rindex('name="joint3"')
    fixed = text[:k] + 'name="joint3_revolute"' + text[k + len('name="joint3"') :]
    (tmp_path / "universal_alt.urdf").write_text(fixed)
    robot = Robot.from_urdf(tmp_path / "universal_alt.urdf", geometry="visual")
    scene = _scene_from_paper_json(REFERENCE / row["scene"])
    values, _ = SignedDistance(robot, scene, self_collision=False).sdf(
        np.array([row["start"], row["goal"]])
    )
    assert values[0] > 0 and values[1] < 0, f"expected a free start and a colliding goal: {values}"
    rebuilt = Robot.from_urdf(ROBOT_FILES["universal_arm_alt"])
    _assert_same_robot(rebuilt, robot, "universal_arm_alt.urdf", names=False)
