"""SRDF files: the link pairs a robot's semantic description says never to check, its planning
groups (the joints each moves) and its named group states."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from nopath.errors import InputError
from nopath.model.robot import Robot


def read_srdf_disabled(path: Path, robot: Robot) -> set[tuple[str, str]]:
    """The ``<disable_collisions link1= link2=>`` pairs of an SRDF file (names checked)."""

    root = _srdf_root(path)
    out = set()
    for i, e in enumerate(root.iter("disable_collisions")):
        a, b = e.get("link1"), e.get("link2")
        if not a or not b:
            raise InputError(f"{path}: <disable_collisions> #{i}: needs link1 and link2")
        for x in (a, b):
            if x not in robot.link_names:
                raise InputError(
                    f"{path}: <disable_collisions> #{i}: unknown link {x!r} of {robot.name}"
                )
        out.add((a, b))
    return out


def _srdf_root(path: Path):
    try:
        root = ET.fromstring(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"{path}: cannot read SRDF file ({exc.strerror or exc})") from None
    except ET.ParseError as exc:
        raise InputError(f"{path}: XML syntax error: {exc}") from None
    if root.tag != "robot":
        raise InputError(f"{path}: root element must be <robot>, got <{root.tag}>")
    return root


def _chain_joints(path: Path, robot: Robot, group: str, base: str, tip: str) -> list[str]:
    """The joints on the kinematic path from link ``base`` down to link ``tip``."""
    for link in (base, tip):
        if link not in robot.link_names:
            raise InputError(f"{path}: group {group!r}: <chain> names unknown link {link!r}")
    names = robot.link_names
    parent_joint = {names[j.child]: j for j in robot.joints}
    out: list[str] = []
    link = tip
    while link != base:
        j = parent_joint.get(link)
        if j is None:
            raise InputError(
                f"{path}: group {group!r}: <chain> tip {tip!r} is not below base {base!r}"
            )
        out.append(j.name)
        link = names[j.parent]
    return out[::-1]


def read_srdf_groups(path: Path, robot: Robot) -> dict[str, tuple[str, ...]]:
    """Every ``<group>`` of an SRDF file as the robot's joints it moves, in the robot's order.

    A group lists ``<joint>`` s, ``<link>`` s (each adds the joint above the link), ``<chain
    base_link= tip_link=>`` s (the joints between them) and other ``<group>`` s (their joints,
    recursively). Fixed joints are dropped; names are checked against ``robot``.
    """
    root = _srdf_root(path)
    raw = {}
    for g in root.findall("group"):
        name = g.get("name")
        if not name:
            raise InputError(f"{path}: a <group> has no name")
        raw[name] = g
    by_name = {j.name: j for j in robot.joints}
    parent_joint = {robot.link_names[j.child]: j.name for j in robot.joints}
    done: dict[str, tuple[str, ...]] = {}

    def resolve(name: str, stack: tuple[str, ...]) -> tuple[str, ...]:
        if name in done:
            return done[name]
        if name in stack:
            raise InputError(f"{path}: groups form a cycle: {' -> '.join((*stack, name))}")
        if name not in raw:
            raise InputError(f"{path}: unknown group {name!r}; groups: {', '.join(raw) or 'none'}")
        joints: list[str] = []
        for e in raw[name]:
            if e.tag == "joint":
                jn = e.get("name", "")
                if jn not in by_name:
                    raise InputError(f"{path}: group {name!r}: unknown joint {jn!r}")
                joints.append(jn)
            elif e.tag == "link":
                ln = e.get("name", "")
                if ln not in robot.link_names:
                    raise InputError(f"{path}: group {name!r}: unknown link {ln!r}")
                if ln in parent_joint:
                    joints.append(parent_joint[ln])
            elif e.tag == "chain":
                joints += _chain_joints(
                    path, robot, name, e.get("base_link", ""), e.get("tip_link", "")
                )
            elif e.tag == "group":
                joints += resolve(e.get("name", ""), (*stack, name))
        wanted = set(joints)
        done[name] = tuple(j.name for j in robot.joints if j.name in wanted and j.moving)
        return done[name]

    return {name: resolve(name, ()) for name in raw}


def read_srdf_states(path: Path) -> dict[str, tuple[str, dict[str, float]]]:
    """Every ``<group_state name= group=>`` of an SRDF file: name -> (group, {joint: value})."""
    root = _srdf_root(path)
    out: dict[str, tuple[str, dict[str, float]]] = {}
    for s in root.findall("group_state"):
        name, group = s.get("name"), s.get("group", "")
        if not name:
            raise InputError(f"{path}: a <group_state> has no name")
        vals: dict[str, float] = {}
        for e in s.findall("joint"):
            jn, v = e.get("name", ""), e.get("value", "")
            try:
                vals[jn] = float(v.split()[0])
            except (ValueError, IndexError):
                raise InputError(
                    f"{path}: group_state {name!r}: joint {jn!r} value {v!r} is not a number"
                ) from None
        out[name] = (group, vals)
    return out
