"""Write the paper's Table I numbers, in nopath's names, to ``tests/data/paper_facts.json``.

The paper's reference data (``shared/reference/paper_scenes``, next to the repository) is on a
developer's machine only. ``tests/test_builtin_scenarios.py`` checks that the built-in scenarios
carry the paper's numbers against this project-owned copy of them, so the check runs on every
clone; one reference-only test checks that the copy still matches the reference.

What is written, read from the reference at run time with the correspondence of
``tools/make_paper_scenarios.py`` (which reference robot and scene each built-in uses, and our
names for links, joints and obstacles):

* ``tests/data/paper_facts.json``: per robot, each link's geometry (its **first** ``<visual>``,
  the paper's convention) and each joint's type, parent, child, origin, axis and limits; per
  scene, its obstacles (centre, size, orientation) under our names; per built-in scenario, its
  robot, scene, base position, start and goal; and the scenario left out of the built-ins
  (``universal-alt``) with the same fields.
* ``tests/data/universal_arm_alt.urdf``: our rebuild of the Universal row's alternative robot
  (``Universal.urdf``), which is not a built-in (its goal collides) but whose collision the
  tests check.

Numbers are carried over exactly (shortest round-trip float text). Run from the repository
root::

    .venv/bin/python tools/make_paper_facts.py            # (re)write the files
    .venv/bin/python tools/make_paper_facts.py --check    # fail if the files differ
"""

from __future__ import annotations

import argparse
import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import make_paper_scenarios as mps  # the correspondence tables live there

ROOT = mps.ROOT
REFERENCE = mps.REFERENCE
DATA = ROOT / "tests" / "data"
FACTS = "paper_facts.json"
WRITER = "tools/make_paper_facts.py"

#: Our name for each reference scene used by a built-in.
SCENE_NAMES = {
    "scenes/scene5updated.json": "frame_near",
    "scenes/scene5updated2.json": "frame_far",
    "scenes/scene9.json": "open_box_small_sphere",
    "scenes/scene9updated.json": "open_box_big_sphere",
    "scenes/scene10.json": "gate_and_posts",
    "scenes/scene11.json": "table_low",
    "scenes/scene11updated.json": "table_high",
}

#: The Universal row's alternative robot, rebuilt into tests/data only (not a built-in).
UNIVERSAL_ALT = mps.RobotSpec(
    ref="robots/Universal.urdf",
    name="universal_arm_alt",
    about="The Universal row's alternative robot: the arm of universal_arm.urdf with a fixed\n"
    "     0.55 m elbow offset link inserted before the elbow (the paper's file names both that\n"
    "     fixed joint and the elbow joint3) and cylinders instead of points at the shoulder\n"
    "     and the elbow offset. With it the Universal goal collides, so it is not a built-in;\n"
    "     tests/test_builtin_scenarios.py checks that collision.",
    links=(
        ("base_link", "base", "fixed base cylinder"),
        ("dummy_link_1", "shoulder_link", "cylinder across the shoulder (0.4 m, along y)"),
        ("link1", "upper_arm", "0.75 m, offset 0.15 m along y"),
        ("dummy_link_2", "elbow_offset_link", "cylinder across the elbow offset (0.4 m)"),
        ("link2", "forearm", "0.5 m"),
        ("link3", "wrist_1_link", "0.45 m box along y"),
        ("link4", "wrist_2_link", "0.45 m"),
    ),
    joints=(
        ("joint1", "shoulder_pan"),
        ("joint2", "shoulder_lift"),
        ("joint3", "elbow_offset"),
        ("joint3", "elbow"),
        ("joint4", "wrist_1"),
        ("joint5", "wrist_2"),
    ),
)

#: Built-in scenarios left out, with the reason (the row, robot key and goal key they would use).
LEFT_OUT = {
    "universal-alt": (
        "Universal",
        "urdf_alternative",
        "goal",
        "the goal collides with the row's alternative robot (Universal.urdf)",
    ),
}

_HEADER = [
    "Numbers of the paper's Table I benchmark, taken from the paper's own data",
    "(shared/reference/paper_scenes next to the repository: robots/*.urdf, scenes/*.json,",
    "scenarios.json) by tools/make_paper_facts.py; rerun it instead of editing by hand.",
    "Names are nopath's (as in src/nopath/scenarios); 'reference' fields name the source files.",
    "Link geometry is each link's first <visual> (the paper's convention). Box size and",
    "cylinder length are full extents, quaternion is [w, x, y, z]; metres and radians.",
    "tests/test_builtin_scenarios.py checks the built-in scenarios against these numbers.",
]


def _floats(text: str | None, default: tuple[float, ...]) -> list[float]:
    return [float(x) for x in text.split()] if text is not None else [float(x) for x in default]


def _origin(elem) -> dict:
    o = elem.find("origin")
    get = (lambda k: None) if o is None else o.get
    return {"xyz": _floats(get("xyz"), (0, 0, 0)), "rpy": _floats(get("rpy"), (0, 0, 0))}


def _shape(shape) -> dict:
    out: dict = {"type": shape.tag}
    if shape.tag == "box":
        out["size"] = _floats(shape.get("size"), ())
    elif shape.tag in ("sphere", "cylinder", "capsule"):
        out["radius"] = float(shape.get("radius"))
        if shape.tag != "sphere":
            out["length"] = float(shape.get("length"))
    else:
        raise SystemExit(f"unexpected geometry <{shape.tag}>")
    return out


def robot_facts(spec: mps.RobotSpec, file: str, ref_dir: Path) -> dict:
    """Links (first visual) and joints of one reference URDF, under our names."""
    root = ET.parse(ref_dir / spec.ref).getroot()
    link_elems, joint_elems = root.findall("link"), root.findall("joint")
    if [le.get("name") for le in link_elems] != [a for a, _, _ in spec.links]:
        raise SystemExit(f"{spec.ref}: links differ from the table")
    if [je.get("name") for je in joint_elems] != [a for a, _ in spec.joints]:
        raise SystemExit(f"{spec.ref}: joints differ from the table")
    rename = {a: b for a, b, _ in spec.links}
    links = []
    for le, (_, ours, _) in zip(link_elems, spec.links, strict=True):
        visual = le.find("visual")
        entry: dict = {"name": ours, "shape": None}
        if visual is not None:
            entry["shape"] = _shape(visual.find("geometry")[0])
            entry |= _origin(visual)
        links.append(entry)
    joints = []
    for je, (_, ours) in zip(joint_elems, spec.joints, strict=True):
        jtype = je.get("type")
        entry = {
            "name": ours,
            "type": jtype,
            "parent": rename[je.find("parent").get("link")],
            "child": rename[je.find("child").get("link")],
            **_origin(je),
        }
        if jtype != "fixed":
            ax = je.find("axis")
            entry["axis"] = _floats(None if ax is None else ax.get("xyz"), (1, 0, 0))
            if jtype != "continuous":
                lim = je.find("limit")
                entry["lower"] = float(lim.get("lower"))
                entry["upper"] = float(lim.get("upper"))
        joints.append(entry)
    return {"reference": spec.ref, "file": file, "links": links, "joints": joints}


def scene_facts(scene_file: str, ref_dir: Path) -> dict:
    """Obstacles of one reference scene, under our names, in the reference order."""
    data = json.loads((ref_dir / scene_file).read_text())
    names = mps.SCENES[scene_file].names
    items = [
        (kind, o)
        for kind, key in (("box", "boxes"), ("sphere", "spheres"), ("cylinder", "cylinders"))
        for o in data.get(key, [])
    ]
    if len(items) != len(names):
        raise SystemExit(f"{scene_file}: {len(items)} obstacles, {len(names)} names")
    obstacles = []
    for name, (kind, o) in zip(names, items, strict=True):
        entry: dict = {"name": name, "type": kind, "center": [float(v) for v in o["center"]]}
        if kind == "box":
            entry["size"] = [float(v) for v in o["size"]]
        else:
            entry["radius"] = float(o["radius"])
        if kind == "cylinder":
            entry["height"] = float(o["height"])
        if kind != "sphere":
            # The paper's reader: the quaternion (w, x, y, z) wins when both are present.
            if "orientation" in o:
                entry["quaternion"] = [float(v) for v in o["orientation"]]
            elif "rpy" in o:
                entry["rpy"] = [float(v) for v in o["rpy"]]
        obstacles.append(entry)
    return {"reference": scene_file, "obstacles": obstacles}


def _scenario(row: dict, robot: str, goal_key: str) -> dict:
    return {
        "row": row["name"],
        "robot": robot,
        "scene": SCENE_NAMES[row["scene"]],
        "base_xyz": [float(v) for v in row["base_xyz"]],
        "start": [float(v) for v in row["start"]],
        "goal": [float(v) for v in row[goal_key]],
    }


def build(ref_dir: Path) -> dict[str, str]:
    """File name (under tests/data) -> text."""
    rows = {r["name"]: r for r in json.loads((ref_dir / "scenarios.json").read_text())["scenarios"]}
    robots = {
        k: robot_facts(spec, f"src/nopath/scenarios/{k}.urdf", ref_dir)
        for k, spec in mps.ROBOTS.items()
    }
    alt = UNIVERSAL_ALT
    robots[alt.name] = robot_facts(alt, f"tests/data/{alt.name}.urdf", ref_dir)
    by_ref = {spec.ref: k for k, spec in (*mps.ROBOTS.items(), (alt.name, alt))}
    scenes = {ours: scene_facts(ref, ref_dir) for ref, ours in SCENE_NAMES.items()}
    scenarios = {}
    for name, spec in mps.SCENARIOS.items():
        row = rows[spec.row]
        if by_ref[row[spec.urdf_key]] != spec.robot:
            raise SystemExit(f"{name}: robot {spec.robot} is not {row[spec.urdf_key]}")
        scenarios[name] = _scenario(row, spec.robot, spec.goal_key)
    left_out = {}
    for name, (row_name, urdf_key, goal_key, why) in LEFT_OUT.items():
        row = rows[row_name]
        left_out[name] = _scenario(row, by_ref[row[urdf_key]], goal_key) | {"why": why}
    facts = {
        "_comment": _HEADER,
        "robots": robots,
        "scenes": scenes,
        "scenarios": scenarios,
        "left_out": left_out,
    }
    return {
        FACTS: _dump(facts) + "\n",
        f"{alt.name}.urdf": mps.robot_urdf(alt, ref_dir, writer=WRITER),
    }


def _dump(obj, indent: str = "", lead: int = 0, width: int = 100) -> str:
    """JSON with anything that fits the line on one line (lists of numbers, shapes, obstacles);
    ``lead`` is what the line already holds before ``obj`` (and its trailing comma)."""
    flat = json.dumps(obj, separators=(", ", ": "))
    if lead + len(flat) < width or not isinstance(obj, dict | list):
        return flat
    inner = indent + "  "
    if isinstance(obj, list):
        parts = [inner + _dump(v, inner, len(inner) + 1, width) for v in obj]
        return "[\n" + ",\n".join(parts) + "\n" + indent + "]"
    parts = []
    for k, v in obj.items():
        key = f"{inner}{json.dumps(k)}: "
        parts.append(key + _dump(v, inner, len(key) + 1, width))
    return "{\n" + ",\n".join(parts) + "\n" + indent + "}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", type=Path, default=REFERENCE, help="paper_scenes directory")
    ap.add_argument("--out", type=Path, default=DATA, help="output directory")
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args(argv)
    if not args.reference.is_dir():
        sys.stderr.write(f"reference data not found: {args.reference}\n")
        return 2
    stale = []
    for fname, text in build(args.reference).items():
        path = args.out / fname
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(fname)
        else:
            path.write_text(text)
    if stale:
        sys.stderr.write(f"out of date: {', '.join(stale)}\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
