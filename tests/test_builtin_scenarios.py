"""The paper's Table I benchmark as built-in scenarios: loading, free start/goal, limits, names,
and the conversion check against the paper's own URDFs and scene JSONs.

The conversion check rebuilds each scenario directly from the reference data (the robot from the
paper's URDF read with ``geometry="visual"`` = first ``<visual>`` per link, the paper's
convention; the obstacles from its scene JSON) and asks for the same signed distance, to 1e-12,
with consistent obstacle ids, on random configurations. It is skipped when the reference data
(``shared/reference/paper_scenes`` next to the repository) is absent.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from nopath.cspace import SignedDistance
from nopath.robot import Robot
from nopath.scenario import SCENARIO_DIR, builtin_names, load_scenario
from nopath.scene import Scene

REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"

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
    reason=f"paper reference data not found at {REFERENCE}",
)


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


@needs_reference
@pytest.mark.parametrize("name", sorted(PAPER))
def test_matches_the_paper_reference(name):
    _, urdf_key, goal_key = PAPER[name]
    row = _row(name)
    sc = load_scenario(name)
    ref_robot = Robot.from_urdf(REFERENCE / row[urdf_key], geometry="visual")
    ref_scene = _scene_from_paper_json(REFERENCE / row["scene"])

    np.testing.assert_array_equal(sc.start, row["start"], err_msg=f"{name}: start")
    np.testing.assert_array_equal(sc.goal, row[goal_key], err_msg=f"{name}: goal")
    np.testing.assert_array_equal(sc.lower, ref_robot.lower, err_msg=f"{name}: lower limits")
    np.testing.assert_array_equal(sc.upper, ref_robot.upper, err_msg=f"{name}: upper limits")
    assert [j.type for j in sc.robot.joints] == [j.type for j in ref_robot.joints], name

    # Same solids on the robot, in the same order (kind and size exactly).
    ours, ref = sc.robot.primitives, ref_robot.primitives
    assert [p.kind for p in ours] == [p.kind for p in ref], f"{name}: robot primitive kinds"
    for p, r in zip(ours, ref, strict=True):
        np.testing.assert_array_equal(p.params, r.params, err_msg=f"{name}: primitive sizes")

    # Obstacles: each of ours is exactly one of the paper's; ids map through that bijection.
    assert len(sc.scene) == len(ref_scene), f"{name}: obstacle count"
    to_ref = np.full(len(sc.scene), -1)
    for i, o in enumerate(sc.scene.obstacles):
        hits = [k for k, r in enumerate(ref_scene.obstacles) if _same_solid(o, r)]
        assert len(hits) == 1, f"{name}: obstacle {o.name} matches reference {hits}"
        to_ref[i] = hits[0]
    assert sorted(to_ref) == list(range(len(ref_scene))), f"{name}: not a bijection {to_ref}"

    rng = np.random.default_rng(20240613)
    Q = sc.lower + (sc.upper - sc.lower) * rng.random((2000, sc.dof))
    Q = np.vstack([Q, sc.start, sc.goal])
    np.testing.assert_allclose(
        sc.robot.primitive_poses(Q),
        ref_robot.primitive_poses(Q),
        rtol=0,
        atol=1e-12,
        err_msg=f"{name}: robot solid poses differ from the paper's URDF",
    )
    v_ours, id_ours = sc.sdf(Q)
    v_ref, id_ref = SignedDistance(ref_robot, ref_scene, self_collision=False).sdf(Q)
    err = np.max(np.abs(v_ours - v_ref))
    assert err <= 1e-12, f"{name}: sdf differs from the paper's by up to {err:.3g} m"
    bad = np.count_nonzero(to_ref[id_ours] != id_ref)
    assert bad == 0, f"{name}: nearest obstacle differs on {bad} of {len(Q)} configurations"
    assert np.any(v_ours <= 0) and np.any(v_ours > 0), f"{name}: samples never cross C_obs"


@needs_reference
def test_universal_alternative_urdf_is_left_out(tmp_path):
    """Why there is no ``universal-alt``: with the row's alternative robot (Universal.urdf, whose
    extra fixed joint doubles the shoulder-elbow offset) the goal collides."""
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
