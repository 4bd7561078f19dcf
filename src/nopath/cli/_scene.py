"""``--scene FILE`` (and ``--scene-offset``): certify a scenario's robot among other obstacles."""

from __future__ import annotations

import argparse
import math

import numpy as np

from nopath.errors import InputError


def add_scene_arguments(p: argparse.ArgumentParser) -> None:
    """The scene replacement options of the commands that load a scenario."""
    p.add_argument(
        "--scene",
        metavar="FILE",
        help="replace the scenario's obstacles by this scene file: nopath's own, or a MoveIt "
        "planning scene (PlanningScene YAML as MotionBenchMaker writes it, or a .scene file)",
    )
    p.add_argument(
        "--scene-offset",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="move the --scene MoveIt objects by this translation into the robot's base frame "
        "(a MotionBenchMaker problem's base_offset position)",
    )


def apply_scene(sc, args):
    """The scenario with ``--scene`` applied (unchanged without it)."""
    from nopath.notes import Note
    from nopath.scenarios import read_scene_file

    path = getattr(args, "scene", None)
    shift = getattr(args, "scene_offset", None)
    if path is None:
        if shift is not None:
            raise InputError("--scene-offset goes with --scene")
        return sc
    offset = None
    if shift is not None:
        if not all(math.isfinite(v) for v in shift):
            raise InputError(f"--scene-offset must be finite numbers, got {shift}")
        offset = np.eye(4)
        offset[:3, 3] = shift
    notes: list = []
    scene = read_scene_file(path, sc.robot, offset=offset, notes=notes)
    notes.insert(0, Note("scene_replaced", f"obstacles replaced by those of {path} (--scene)"))
    return sc.with_scene(scene, tuple(notes))
