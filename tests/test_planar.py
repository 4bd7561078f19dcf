"""Planar 2-DOF arms among disks: certificates versus a dense-grid flood fill (scipy.ndimage).

The oracle is independent of nopath's lattice and tracer: a regular grid over the joint box,
8-connected flood fill of free cells. It is made rigorous by a margin: with ``m`` at least the
largest workspace motion between adjacent grid nodes (``speed_bound`` times the grid diagonal),

* grid-connected with the disks grown by ``m`` => a collision-free path exists (every grid step
  moves the robot by less than its clearance), and
* grid-disconnected with the disks shrunk by ``m`` => no collision-free path exists (a true path
  keeps clearance >= m in the shrunk scene, so the grid nodes along it are free there).

Cases that are neither are skipped. The certificate must never say ``infeasible`` on a case the
oracle proves connected.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from nopath.certificate import certify_function
from nopath.cspace.signed_distance import SignedDistance
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.scenarios import SCENARIO_DIR

N_GRID = 400
RESOLUTION = 0.05


def _robot() -> Robot:
    return Robot.from_urdf(SCENARIO_DIR / "planar_2dof.urdf")


def _scene(rng: np.random.Generator) -> Scene:
    obstacles = []
    for i in range(int(rng.integers(3, 7))):
        r = float(rng.uniform(0.2, 0.5))
        rho = float(rng.uniform(0.6, 1.9))
        phi = float(rng.uniform(-np.pi, np.pi))
        obstacles.append(
            {
                "name": f"disk_{i}",
                "type": "sphere",
                "center": [rho * np.cos(phi), rho * np.sin(phi), 0.0],
                "radius": r,
            }
        )
    return Scene.from_dict({"obstacles": obstacles})


def _grid_labels(sdf: SignedDistance, margin: float, n: int):
    a = np.linspace(-np.pi, np.pi, n)
    A, B = np.meshgrid(a, a, indexing="ij")
    v, _ = sdf(np.stack([A.ravel(), B.ravel()], axis=1))
    labels, _ = ndimage.label((v > margin).reshape(n, n), structure=np.ones((3, 3)))
    return labels


def _node(q, n: int) -> tuple[int, int]:
    idx = np.round((np.asarray(q) + np.pi) / (2 * np.pi) * (n - 1)).astype(int)
    return int(idx[0]), int(idx[1])


def _classify(sdf, start, goal, speed_bound, n=N_GRID):
    """'connected', 'disconnected' (both proven, see the module docstring) or None."""
    m = speed_bound * 2 * np.pi / (n - 1) * np.sqrt(2.0)
    s, g = _node(start, n), _node(goal, n)
    for q, node in ((start, s), (goal, g)):
        # the nearest grid node must be free in the shrunk and grown scenes alike
        snapped = -np.pi + np.array(node) * (2 * np.pi / (n - 1))
        if sdf(np.stack([q, snapped]))[0].min() <= 2 * m:
            return None
    grown = _grid_labels(sdf, m, n)
    if grown[s] == grown[g] != 0:
        return "connected"
    shrunk = _grid_labels(sdf, -m, n)
    if shrunk[s] != shrunk[g]:
        return "disconnected"
    return None


def test_planar_disks_never_false_infeasible():
    robot = _robot()
    rng = np.random.default_rng(7)
    tally = {"connected": 0, "disconnected": 0, "detected": 0}
    tried = 0
    while min(tally["connected"], tally["disconnected"]) < 5 and tried < 300:
        tried += 1
        scene = _scene(rng)
        sdf = SignedDistance(robot, scene)
        start, goal = rng.uniform(-np.pi, np.pi, size=(2, 2))
        kind = _classify(sdf, start, goal, robot.speed_bound())
        if kind is None:
            continue
        cert = certify_function(
            sdf,
            robot.lower,
            robot.upper,
            start,
            goal,
            resolution=RESOLUTION,
            rays=10,
            seed=int(tried),
            obstacle_names=list(scene.names),
        )
        tally[kind] += 1
        if kind == "connected":
            assert cert.verdict != "infeasible", (
                f"false infeasible: scene {scene.to_dict()}, start {start}, goal {goal}"
            )
        elif cert.verdict == "infeasible":
            tally["detected"] += 1
            assert {c for c in cert.culprits if not c.startswith("limit:")} <= set(scene.names)
    assert tally["connected"] >= 5 and tally["disconnected"] >= 5, tally
    # Disconnections the oracle proves are separated by wide boundaries at this margin; the
    # certificate should find most of them.
    assert tally["detected"] >= tally["disconnected"] // 2, tally


@pytest.mark.parametrize("drop", [None, "disk_upper", "disk_lower"])
def test_builtin_planar_matches_grid(drop):
    from nopath.scenarios import load_scenario

    sc = load_scenario("planar-2dof")
    scene = Scene(tuple(o for o in sc.scene.obstacles if o.name != drop))
    sdf = SignedDistance(sc.robot, scene)
    kind = _classify(sdf, sc.start, sc.goal, sc.robot.speed_bound(), n=900)
    cert = certify_function(
        sdf,
        sc.lower,
        sc.upper,
        sc.start,
        sc.goal,
        resolution=sc.resolution,
        rays=sc.rays,
        obstacle_names=list(scene.names),
    )
    if drop is None:
        assert kind == "disconnected"
        assert cert.verdict == "infeasible"
        assert set(cert.culprits) == {"disk_upper", "disk_lower"}
    else:
        # removing either disk opens the pocket (the paper's actionable-infeasibility claim)
        assert kind == "connected"
        assert cert.verdict != "infeasible"
