"""``--scene FILE`` (and ``--scene-offset``): certify a scenario's robot among other obstacles;
``--clearance``: a safety margin."""

from __future__ import annotations

import argparse
import math

import numpy as np

from nopath.errors import InputError


def add_scene_arguments(p: argparse.ArgumentParser) -> None:
    """The scene replacement options of the commands that load a scenario, and
    ``--clearance``."""
    add_clearance_argument(p)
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


def add_clearance_argument(p: argparse.ArgumentParser) -> None:
    """``--clearance METRES``: a safety margin every verdict respects."""
    p.add_argument(
        "--clearance",
        type=float,
        default=None,
        metavar="METRES",
        help="safety margin (MoveIt's padding): every pair counts as colliding when closer "
        "than this, so a path keeps at least this much room and 'infeasible' means no path "
        "with this room exists (default: the scenario's clearance, else 0)",
    )


def apply_scene(sc, args):
    """The scenario with ``--scene`` and ``--clearance`` applied (unchanged without them)."""
    clearance = getattr(args, "clearance", None)
    if clearance is not None:
        sc = sc.with_clearance(clearance)
    return _apply_scene_file(sc, args)


def _apply_scene_file(sc, args):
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
