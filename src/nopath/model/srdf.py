"""SRDF files: the link pairs a robot's semantic description says never to check."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from nopath.errors import InputError
from nopath.model.robot import Robot


def read_srdf_disabled(path: Path, robot: Robot) -> set[tuple[str, str]]:
    """The ``<disable_collisions link1= link2=>`` pairs of an SRDF file (names checked)."""

    try:
        root = ET.fromstring(Path(path).read_bytes())
    except OSError as exc:
        raise InputError(f"{path}: cannot read SRDF file ({exc.strerror or exc})") from None
    except ET.ParseError as exc:
        raise InputError(f"{path}: XML syntax error: {exc}") from None
    if root.tag != "robot":
        raise InputError(f"{path}: root element must be <robot>, got <{root.tag}>")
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
