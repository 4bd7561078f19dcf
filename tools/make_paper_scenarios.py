"""Write nopath's built-in versions of the paper's Table I scenarios from the reference data.

The paper's robot URDFs and scene JSONs (``shared/reference/paper_scenes``) are *facts to rebuild
from*. This script reads them at run time and writes, under ``src/nopath/scenarios/``:

* one URDF per robot, in our naming (descriptive link and joint names, unique joint names), with
  only what nopath uses: links, joints (origin, axis, limits) and one ``<collision>`` per link
  holding the paper's geometry, which is each link's **first** ``<visual>`` (that is how the
  paper's code read its URDFs; ``NOTES.md``). Numbers are carried over exactly.
* one scenario YAML per Table I row (and per alternative that ``scenarios.json`` names), with the
  obstacles inline, named for what they are, and a comment line with the start and goal
  clearances measured with nopath's own ``sdf``.

A start or goal that collides under these conventions is not shipped (the script stops), and
no number is tuned. Run from the repository root::

    .venv/bin/python tools/make_paper_scenarios.py            # (re)write the files
    .venv/bin/python tools/make_paper_scenarios.py --check    # fail if the files differ

``tests/test_builtin_scenarios.py`` checks the result against the paper's numbers kept in
``tests/data/paper_facts.json`` (written by ``tools/make_paper_facts.py``, which reuses the
tables below), and that file against the reference, read independently.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import textwrap
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"
OUT = ROOT / "src" / "nopath" / "scenarios"

GEOMETRY_NOTE = (
    "Geometry: each link has one <collision> element, the paper's first <visual> of the same\n"
    "     link (the paper's code read only that element; its <collision> elements and second\n"
    "     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.\n"
    "     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point\n"
    "     solid, which can touch an obstacle like any other solid, so keeping it keeps the\n"
    "     C-space exactly the paper's."
)


@dataclass(frozen=True)
class RobotSpec:
    """How one reference URDF becomes one of our URDFs."""

    ref: str
    """Reference URDF, relative to the reference directory."""
    name: str
    """Our robot name (= file stem)."""
    about: str
    """What the robot is (header comment)."""
    links: tuple[tuple[str, str, str], ...]
    """(reference link name, our link name, comment), in the reference file order."""
    joints: tuple[tuple[str, str], ...]
    """(reference joint name, our joint name), in the reference file order."""


ROBOTS: dict[str, RobotSpec] = {
    "box_arm_4dof": RobotSpec(
        ref="robots/4DOFBoxRoboticArm.urdf",
        name="box_arm_4dof",
        about="A 4-DOF arm of square-section box links: base yaw, then shoulder, elbow and wrist\n"
        "     pitch (all pitch axes are y).",
        links=(
            ("base_link", "base", "fixed base cylinder"),
            ("link1", "shoulder_link", "column turning about z (0.5 m)"),
            ("link2", "upper_arm", "0.5 m"),
            ("link3", "forearm", "0.3 m"),
            ("link4", "wrist", "0.3 m"),
        ),
        joints=(
            ("joint1", "base_yaw"),
            ("joint2", "shoulder_pitch"),
            ("joint3", "elbow_pitch"),
            ("joint4", "wrist_pitch"),
        ),
    ),
    "shoulder_joint_arm": RobotSpec(
        ref="robots/ShoulderJointdummy.urdf",
        name="shoulder_joint_arm",
        about="A two-link arm with a 3-DOF spherical shoulder at the origin (yaw about z, pitch\n"
        "     about y, roll about x, all three joint frames coincide) and an elbow pitch joint.",
        links=(
            ("base_link", "base", "zero-radius sphere: a point solid at the origin"),
            ("link1", "shoulder_yaw_link", "zero-size box: a point solid at the shoulder"),
            ("link2", "shoulder_pitch_link", "zero-size box: a point solid at the shoulder"),
            ("link3", "upper_arm", "0.7 m"),
            ("link4", "forearm", "0.5 m, starting 0.05 m past the elbow"),
        ),
        joints=(
            ("joint1", "shoulder_yaw"),
            ("joint2", "shoulder_pitch"),
            ("joint3", "shoulder_roll"),
            ("joint4", "elbow_pitch"),
        ),
    ),
    "scara_arm": RobotSpec(
        ref="robots/SCARA_like_1.urdf",
        name="scara_arm",
        about="A SCARA-like arm: three yaw joints (shoulder, elbow, wrist) and a prismatic quill\n"
        "     along z that carries a flat gripper plate on a fixed joint.",
        links=(
            ("base_link", "base", "column cylinder (z from 0.55 m to 1.65 m)"),
            ("link1", "upper_arm", "0.5 m box along y"),
            ("link2", "forearm", "0.5 m box along y"),
            (
                "dummy_link",
                "wrist",
                "zero-size box: a point solid 0.25 m off the wrist axis (it turns with the wrist)",
            ),
            ("link3", "quill", "0.4 m vertical shaft on the prismatic joint"),
            ("ee", "gripper", "0.3 m x 0.3 m plate, 0.45 m below the quill frame"),
        ),
        joints=(
            ("joint1", "shoulder_yaw"),
            ("joint2", "elbow_yaw"),
            ("joint3", "wrist_yaw"),
            ("joint4", "quill_slide"),
            ("joint5", "gripper_mount"),
        ),
    ),
    "universal_arm": RobotSpec(
        ref="robots/Universaldummy.urdf",
        name="universal_arm",
        about="A UR5-inspired 5-DOF arm of box links: shoulder pan (z), then shoulder lift, elbow\n"
        "     and two wrist joints, all pitching about y.",
        links=(
            ("base_link", "base", "fixed base cylinder"),
            ("dummy_link_1", "shoulder_link", "zero-size box: a point solid beside the pan axis"),
            ("link1", "upper_arm", "0.75 m, offset 0.15 m along y"),
            ("link2", "forearm", "0.5 m"),
            ("link3", "wrist_1_link", "0.45 m box along y"),
            ("link4", "wrist_2_link", "0.45 m"),
        ),
        joints=(
            ("joint1", "shoulder_pan"),
            ("joint2", "shoulder_lift"),
            ("joint3", "elbow"),
            ("joint4", "wrist_1"),
            ("joint5", "wrist_2"),
        ),
    ),
}

_PACKBOT_LINKS = (
    ("base_link", "base", "fixed chassis cylinder"),
    ("dummy", "turret", "zero-size box: a point solid on the turret axis, 0.6 m above the base"),
    ("link1", "lower_arm", "1.0 m"),
    ("link2", "middle_arm", "1.25 m"),
    ("link3", "upper_arm", "1.25 m"),
    ("link4", "head", "0.3 m cube"),
)
_PACKBOT_JOINTS = (
    ("joint1", "turret_yaw"),
    ("joint2", "shoulder_pitch"),
    ("joint3", "elbow_pitch"),
    ("joint4", "upper_elbow_pitch"),
    ("joint5", "head_pitch"),
)
ROBOTS["packbot_arm"] = RobotSpec(
    ref="robots/PackBotdummy.urdf",
    name="packbot_arm",
    about="A PackBot-510-inspired 5-DOF arm: turret yaw (z) and four pitch joints (y), with the\n"
    "     wide joint limits of the paper's PackBotdummy.urdf (+-3 rad, head +-1 rad).",
    links=_PACKBOT_LINKS,
    joints=_PACKBOT_JOINTS,
)
ROBOTS["packbot_arm_tight_limits"] = RobotSpec(
    ref="robots/PackBot.urdf",
    name="packbot_arm_tight_limits",
    about="The PackBot-inspired arm of packbot_arm.urdf with the tighter joint limits of the\n"
    "     paper's PackBot.urdf (its first visuals, hence its geometry, equal PackBotdummy.urdf's).",
    links=_PACKBOT_LINKS,
    joints=_PACKBOT_JOINTS,
)
# Universal.urdf (the Universal row's urdf_alternative) is not rebuilt: with its extra fixed
# joint the Universal goal collides (sdf -0.15 m against the second post), so there is no
# collision-free "universal-alt" to ship.


@dataclass(frozen=True)
class SceneSpec:
    """Our obstacle names for one reference scene, in the reference order (boxes, spheres,
    cylinders), and a comment describing the layout."""

    names: tuple[str, ...]
    about: str


_FRAME = ("frame_left", "frame_right", "frame_bottom", "frame_top")
_FRAME_ABOUT = (
    "A rectangular frame (window 0.3 m x 0.3 m, 0.4 m deep along x); left = +y, right = -y."
)
_BOX = ("box_wall_near", "box_wall_far", "box_lid_far", "box_lid_near", "box_back", "sphere_front")
_BOX_ABOUT = (
    "An open box: side walls at x = -0.5 m (near the robot) and -0.9 m (far), back wall at\n"
    "    # y = -0.5 m, two lid plates with a slot between them, open towards +y and downwards;\n"
    "    # the sphere stands in front of the open side."
)
_TABLE = (
    "table_top",
    "table_leg_front_left",
    "table_leg_back_left",
    "table_leg_front_right",
    "table_leg_back_right",
)
_TABLE_ABOUT = "A table over the robot; front = +x (x = 2.0 m), back = -x, left = +y."

SCENES: dict[str, SceneSpec] = {
    "scenes/scene5updated.json": SceneSpec(_FRAME, _FRAME_ABOUT),
    "scenes/scene5updated2.json": SceneSpec(_FRAME, _FRAME_ABOUT),
    "scenes/scene9.json": SceneSpec(_BOX, _BOX_ABOUT),
    "scenes/scene9updated.json": SceneSpec(_BOX, _BOX_ABOUT),
    "scenes/scene10.json": SceneSpec(
        (
            "gate_post_left",
            "gate_post_right",
            "post_far_left",
            "post_far_right",
            "gate_beam",
            "ball_left",
        ),
        "Posts on the floor; the beam (yaw -1 rad) lies across the two gate posts, making a\n"
        "    # gate; left = +y, right = -y. The ball rests on the floor.",
    ),
    "scenes/scene11.json": SceneSpec(_TABLE, _TABLE_ABOUT),
    "scenes/scene11updated.json": SceneSpec(_TABLE, _TABLE_ABOUT),
}


@dataclass(frozen=True)
class ScenarioSpec:
    """One built-in scenario: a Table I row of ``scenarios.json`` and the variant used."""

    row: str
    """The ``name`` of the row in ``scenarios.json``."""
    robot: str
    """Our robot (key of :data:`ROBOTS`)."""
    urdf_key: str
    """``"urdf"`` or ``"urdf_alternative"``: which reference URDF of the row."""
    goal_key: str
    """``"goal"`` or ``"goal_alternative"``."""
    rays: int
    description: str


_PACKBOT = (
    "{lead}A PackBot-510-inspired 5-DOF arm (turret yaw and four pitch joints; 1.0, 1.25 and "
    "1.25 m box links and a 0.3 m cube head) stands under a table whose 3.0 m x 1.5 m top spans "
    "z = {top} m. It starts folded under the table top and must reach over the table's back "
    "edge to hold its head above the table top{goal}. The paper reports this goal infeasible "
    '(Table I, "{row}"): the arm cannot get out from under the table.{extra}'
)

SCENARIOS: dict[str, ScenarioSpec] = {
    "4dof-link2": ScenarioSpec(
        row="4DOF(link 2)",
        robot="box_arm_4dof",
        urdf_key="urdf",
        goal_key="goal",
        rays=100,
        description=(
            "A 4-DOF arm (base yaw, then shoulder, elbow and wrist pitch; box links 0.5, 0.5, "
            "0.3 and 0.3 m long) starts upright and must reach a pose whose upper arm lies "
            "horizontally at z = 0.65 m inside the window of a rectangular frame centred at "
            "x = 0.3 m (four boxes around a 0.3 m x 0.3 m window, 0.4 m deep). The paper reports "
            'this goal infeasible (Table I, "4DOF(link 2)"), the frame being the culprit.'
        ),
    ),
    "4dof-link3": ScenarioSpec(
        row="4DOF(link 3)",
        robot="box_arm_4dof",
        urdf_key="urdf",
        goal_key="goal",
        rays=100,
        description=(
            "The arm and goal of 4dof-link2 with the frame moved 0.4 m further out (centred at "
            'x = 0.7 m; the paper\'s "robot base moved"), so that at the goal the forearm, not '
            "the upper arm, lies inside the frame's window. The paper reports this goal "
            'infeasible (Table I, "4DOF(link 3)"), the frame being the culprit.'
        ),
    ),
    "shoulder-joint": ScenarioSpec(
        row="Shoulder-Joint",
        robot="shoulder_joint_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=100,
        description=(
            "A two-link arm with a 3-DOF spherical shoulder at the origin (yaw, pitch, roll) "
            "carrying a 0.7 m upper arm, and an elbow pitch joint carrying a 0.5 m forearm, "
            "starts upright. The goal bends the elbow by 1.52 rad so that the forearm points "
            "into the window of the rectangular frame at x = 0.3 m (the scene of 4dof-link2). "
            'The paper reports this goal infeasible (Table I, "Shoulder-Joint"). The choice of '
            "scene for this row was reconstructed from the paper's code history (medium "
            "confidence)."
        ),
    ),
    "scara-small": ScenarioSpec(
        row="SCARA(small)",
        robot="scara_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=100,
        description=(
            "A SCARA-like arm on a column (shoulder, elbow and wrist yaw, then a prismatic "
            "quill carrying a 0.3 m square gripper plate) must put its quill through the slot "
            "between the two lid plates of an open box (side walls at x = -0.5 and -0.9 m, back "
            "wall at y = -0.5 m, open towards +y) with the quill at its lowest. A sphere of "
            "radius 0.15 m stands in front of the box's open side. The paper reports this goal "
            'infeasible (Table I, "SCARA(small)"), the sphere in front of the box making it so.'
        ),
    ),
    "scara-big": ScenarioSpec(
        row="SCARA(big)",
        robot="scara_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=100,
        description=(
            "The arm, box and goal of scara-small with a bigger sphere in front of the box "
            "(radius 0.25 m instead of 0.15 m, centre moved to [-0.7, 0.2, 0.77]). The paper "
            'reports this goal infeasible (Table I, "SCARA(big)") and, by its account, the '
            "bigger sphere shrinks the free region around the goal and so the boundary to "
            "trace."
        ),
    ),
    "universal": ScenarioSpec(
        row="Universal",
        robot="universal_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=10,
        description=(
            "A UR5-inspired 5-DOF arm (shoulder pan, shoulder lift, elbow and two wrist pitch "
            "joints; box links) stands among obstacles on the floor: a gate of two 0.5 m posts "
            "bridged by a beam 0.8-1.2 m in front of it, two more posts further out and a ball "
            "of radius 0.2 m. From upright, the goal reaches forward and down so that the "
            "wrist passes through the gate under its beam, 0.17 m above the floor. The paper "
            'reports this goal infeasible (Table I, "Universal"). Robot: the paper\'s '
            "Universaldummy.urdf (with its alternative Universal.urdf this goal collides)."
        ),
    ),
    "packbot-near": ScenarioSpec(
        row="Packbot (near)",
        robot="packbot_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=0,
        description=_PACKBOT.format(
            lead="",
            top="1.6-1.8",
            goal=" (upper elbow at 1.9 rad)",
            row="Packbot (near)",
            extra=" Wide joint limits (the paper's PackBotdummy.urdf).",
        ),
    ),
    "packbot-near-alt": ScenarioSpec(
        row="Packbot (near)",
        robot="packbot_arm",
        urdf_key="urdf",
        goal_key="goal_alternative",
        rays=0,
        description=_PACKBOT.format(
            lead=(
                "Variant of packbot-near with the row's alternative goal: upper elbow at 1.55 "
                "instead of 1.9 rad (the goal of packbot-far; the paper's code switched to it "
                "later). "
            ),
            top="1.6-1.8",
            goal="",
            row="Packbot (near)",
            extra=" Wide joint limits (the paper's PackBotdummy.urdf).",
        ),
    ),
    "packbot-near-alt2": ScenarioSpec(
        row="Packbot (near)",
        robot="packbot_arm_tight_limits",
        urdf_key="urdf_alternative",
        goal_key="goal",
        rays=0,
        description=_PACKBOT.format(
            lead=(
                "Variant of packbot-near with the row's alternative robot, the paper's "
                "PackBot.urdf: same geometry, tighter joint limits (+-1.57, +-1.27, +-2.57, "
                "+-2.57, +-0.1); the start lies on the upper limits of the shoulder and upper "
                "elbow joints. "
            ),
            top="1.6-1.8",
            goal=" (upper elbow at 1.9 rad)",
            row="Packbot (near)",
            extra="",
        ),
    ),
    "packbot-far": ScenarioSpec(
        row="Packbot (far)",
        robot="packbot_arm",
        urdf_key="urdf",
        goal_key="goal",
        rays=0,
        description=_PACKBOT.format(
            lead=(
                "The table of packbot-near raised by 0.2 m (legs at y = +-0.65 m) and the goal "
                "adapted (with the 1.9 rad goal of packbot-near the arm would cut into the "
                "raised table top). "
            ),
            top="1.8-2.0",
            goal=" (upper elbow at 1.55 rad)",
            row="Packbot (far)",
            extra=" Wide joint limits (the paper's PackBotdummy.urdf).",
        ),
    ),
    "packbot-far-alt": ScenarioSpec(
        row="Packbot (far)",
        robot="packbot_arm_tight_limits",
        urdf_key="urdf_alternative",
        goal_key="goal",
        rays=0,
        description=_PACKBOT.format(
            lead=(
                "Variant of packbot-far with the row's alternative robot, the paper's "
                "PackBot.urdf: same geometry, tighter joint limits (+-1.57, +-1.27, +-2.57, "
                "+-2.57, +-0.1); the start lies on the upper limits of the shoulder and upper "
                "elbow joints. "
            ),
            top="1.8-2.0",
            goal=" (upper elbow at 1.55 rad)",
            row="Packbot (far)",
            extra="",
        ),
    ),
}


# ---------------------------------------------------------------------- formatting


def _num(v: float) -> str:
    """Shortest exact text of a float: ``0``, ``-1.57``, ``0.25`` (round-trips exactly)."""
    v = float(v)
    if v.is_integer():
        return str(int(v))
    return repr(v)


def _nums(text: str | list) -> str:
    vals = text.split() if isinstance(text, str) else text
    return " ".join(_num(float(x)) for x in vals)


def _flow(vals) -> str:
    return "[" + ", ".join(_num(float(x)) for x in vals) + "]"


# ---------------------------------------------------------------------- URDF


def _origin_xml(elem, indent: str) -> list[str]:
    o = elem.find("origin")
    if o is None:
        return []
    attrs = []
    for key in ("xyz", "rpy"):
        if o.get(key) is not None:
            attrs.append(f'{key}="{_nums(o.get(key))}"')
    return [f"{indent}<origin {' '.join(attrs)}/>"]


def _shape_xml(shape) -> str:
    attrs = {
        "box": ("size",),
        "sphere": ("radius",),
        "cylinder": ("radius", "length"),
        "capsule": ("radius", "length"),
    }[shape.tag]
    text = " ".join(f'{a}="{_nums(shape.get(a))}"' for a in attrs)
    return f"<{shape.tag} {text}/>"


def robot_urdf(
    spec: RobotSpec, ref_dir: Path, writer: str = "tools/make_paper_scenarios.py"
) -> str:
    """Our URDF text for one robot, rebuilt from the reference file's numbers; ``writer`` is the
    script named in the header comment."""
    root = ET.parse(ref_dir / spec.ref).getroot()
    link_elems = root.findall("link")
    joint_elems = root.findall("joint")
    ref_links = [le.get("name") for le in link_elems]
    ref_joints = [je.get("name") for je in joint_elems]
    if ref_links != [a for a, _, _ in spec.links]:
        raise SystemExit(f"{spec.ref}: links are {ref_links}, the table expects others")
    if ref_joints != [a for a, _ in spec.joints]:
        raise SystemExit(f"{spec.ref}: joints are {ref_joints}, the table expects others")
    rename = {a: b for a, b, _ in spec.links}
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- {spec.name}: nopath's rebuild of the paper's {Path(spec.ref).name}",
        f"     (reference/paper_scenes), written by {writer}.",
        f"     {spec.about}",
        f"     {GEOMETRY_NOTE}",
        "     Load it with geometry: collision. -->",
        f'<robot name="{spec.name}">',
    ]
    for le, (_, ours, comment) in zip(link_elems, spec.links, strict=True):
        lines.append(f'  <link name="{ours}">')
        lines.append(f"    <!-- {comment} -->")
        visual = le.find("visual")
        if visual is not None:
            lines.append("    <collision>")
            lines += _origin_xml(visual, "      ")
            lines.append(f"      <geometry>{_shape_xml(visual.find('geometry')[0])}</geometry>")
            lines.append("    </collision>")
        lines.append("  </link>")
    for je, (_, ours) in zip(joint_elems, spec.joints, strict=True):
        jtype = je.get("type")
        lines.append(f'  <joint name="{ours}" type="{jtype}">')
        lines.append(f'    <parent link="{rename[je.find("parent").get("link")]}"/>')
        lines.append(f'    <child link="{rename[je.find("child").get("link")]}"/>')
        lines += _origin_xml(je, "    ")
        if jtype != "fixed":
            ax = je.find("axis")
            if ax is not None:
                lines.append(f'    <axis xyz="{_nums(ax.get("xyz"))}"/>')
            lim = je.find("limit")
            attrs = " ".join(
                f'{a}="{_num(float(lim.get(a)))}"'
                for a in ("lower", "upper", "effort", "velocity")
                if lim.get(a) is not None
            )
            lines.append(f"    <limit {attrs}/>")
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- scenario YAML


def scene_obstacles(scene_file: str, ref_dir: Path) -> list[str]:
    """Flow-style YAML obstacle entries for one reference scene, in the reference order."""
    data = json.loads((ref_dir / scene_file).read_text())
    spec = SCENES[scene_file]
    items = []
    for b in data.get("boxes", []):
        items.append(("box", b))
    for s in data.get("spheres", []):
        items.append(("sphere", s))
    for c in data.get("cylinders", []):
        items.append(("cylinder", c))
    if len(items) != len(spec.names):
        raise SystemExit(f"{scene_file}: {len(items)} obstacles, {len(spec.names)} names")
    out = []
    for name, (typ, o) in zip(spec.names, items, strict=True):
        fields = [f"name: {name}", f"type: {typ}", f"center: {_flow(o['center'])}"]
        if typ == "box":
            fields.append(f"size: {_flow(o['size'])}")
        else:
            fields.append(f"radius: {_num(o['radius'])}")
        if typ == "cylinder":
            fields.append(f"height: {_num(o['height'])}")
        if typ != "sphere":
            # The paper's reader: the quaternion (w, x, y, z) wins when both are present.
            if "orientation" in o:
                fields.append(f"quaternion: {_flow(o['orientation'])}")
            elif "rpy" in o:
                fields.append(f"rpy: {_flow(o['rpy'])}")
        out.append("    - {" + ", ".join(fields) + "}")
    return out


def scenario_yaml(name: str, spec: ScenarioSpec, row: dict, ref_dir: Path, clearance: str) -> str:
    urdf = row[spec.urdf_key]
    scene_about = SCENES[row["scene"]].about
    desc = textwrap.fill(
        spec.description,
        width=96,
        initial_indent="  ",
        subsequent_indent="  ",
        break_on_hyphens=False,
        break_long_words=False,
    )
    lines = [
        f'# The paper\'s Table I row "{spec.row}" (reference/paper_scenes/scenarios.json):',
        f"# robot {urdf}, scene {row['scene']}, start and {spec.goal_key}.",
        "# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).",
        f"# {clearance}",
        f"name: {name}",
        "description: >",
        desc,
        "robot:",
        f"  urdf: {spec.robot}.urdf",
        "  geometry: collision",
        f"  base_xyz: {_flow(row['base_xyz'])}",
        "# The paper's collision model: robot against obstacles only, no self-collision.",
        "self_collision: false",
        "scene:",
        "  obstacles:",
        f"    # {scene_about}",
        *scene_obstacles(row["scene"], ref_dir),
        f"start: {_flow(row['start'])}",
        f"goal: {_flow(row[spec.goal_key])}",
        "resolution: 0.1",
        f"rays: {spec.rays}",
    ]
    return "\n".join(lines) + "\n"


def clearance_line(path: Path) -> str:
    """``clearance: start X m (obstacle), goal Y m (obstacle)``; stops on a collision."""
    sys.path.insert(0, str(ROOT / "src"))
    from nopath.scenarios import scenario_from_file

    sc = scenario_from_file(path)
    values, ids = sc.sdf(np.stack([sc.start, sc.goal]))
    for label, v in zip(("start", "goal"), values, strict=True):
        if not v > 0:
            raise SystemExit(f"{path.name}: {label} collides (sdf {v:.4f} m); not shipped")
    names = sc.scene.names
    return (
        f"clearance: start {values[0]:.4f} m ({names[ids[0]]}), "
        f"goal {values[1]:.4f} m ({names[ids[1]]})"
    )


def build(ref_dir: Path) -> dict[str, str]:
    """All files (name -> text); scenario files carry a ``clearance: ?`` placeholder."""
    files = {f"{k}.urdf": robot_urdf(spec, ref_dir) for k, spec in ROBOTS.items()}
    rows = {r["name"]: r for r in json.loads((ref_dir / "scenarios.json").read_text())["scenarios"]}
    for name, spec in SCENARIOS.items():
        row = rows[spec.row]
        if ROBOTS[spec.robot].ref != row[spec.urdf_key]:
            raise SystemExit(f"{name}: robot {spec.robot} is not {row[spec.urdf_key]}")
        files[f"{name}.yaml"] = scenario_yaml(name, spec, row, ref_dir, "clearance: ?")
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", type=Path, default=REFERENCE, help="paper_scenes directory")
    ap.add_argument("--out", type=Path, default=OUT, help="output directory")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args(argv)
    if not args.reference.is_dir():
        sys.stderr.write(f"reference data not found: {args.reference}\n")
        return 2
    files = build(args.reference)
    # Clearances are measured with nopath on the files as written (in a scratch directory).
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        for fname, text in files.items():
            (scratch / fname).write_text(text)
        for fname in files:
            if fname.endswith(".yaml"):
                line = clearance_line(scratch / fname)
                files[fname] = files[fname].replace("clearance: ?", line)
    stale = []
    for fname, text in files.items():
        path = args.out / fname
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(fname)
        else:
            path.write_text(text)
    for fname, text in files.items():
        if fname.endswith(".yaml"):
            line = next(t for t in text.splitlines() if t.startswith("# clearance:"))
            sys.stdout.write(f"{fname[:-5]:18s} {line[2:]}\n")
    if stale:
        sys.stderr.write(f"out of date: {', '.join(stale)}\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
