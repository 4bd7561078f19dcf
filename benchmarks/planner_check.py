"""A long planner run on ``panda-jar`` with a collision checker that shares nothing with nopath.

The 7-DOF built-in ``panda-jar`` (a ball held inside a jar whose lid hole is narrower than the
ball) is infeasible by a geometric argument (see the scene file). This run corroborates it the
way a planner user would: OMPL's RRT-Connect, for a long budget, over the scenario's joint box,
with a validity checker built here from pinocchio's forward kinematics and the closed-form
distance of a sphere to an axis-aligned box. It checks only the held ball against the jar's
boards and the table: a weaker model than the certificate's (more free space), so a path for
the real model is a path here too.

The control run makes the ball smaller than the hole (``--control-radius``, default 0.12 m
against the hole's 0.14 m half-width): the same planner, checker and budget should then find a
path, which shows the negative answer is not the planner's failure on a hard problem. Paths are
re-checked at 1 mrad steps by the same checker. JSON under benchmarks/results/.

Run:  python benchmarks/planner_check.py [--time 600] [--control-time 600] [--seed 0]
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

from nopath.model import meshes
from nopath.scenarios import SCENARIO_DIR

FILE = SCENARIO_DIR / "panda-jar.yaml"


class BallChecker:
    """Signed clearance of the held ball to the scene's boxes, by pinocchio's kinematics."""

    def __init__(self, data: dict, radius: float) -> None:
        import pinocchio as pin

        self.pin = pin
        erd = meshes.find_package("example-robot-data", meshes.package_search_path())
        if erd is None:
            raise SystemExit("example-robot-data is not installed (pip install 'nopath[robots]')")
        urdf = erd / "robots/panda_description/urdf/panda_collision.urdf"
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.frames = self.model.createData()
        (ball,) = data["attached"]
        self.hand = self.model.getFrameId(ball["link"])
        self.offset = np.asarray(ball["center"], float)
        self.radius = float(radius)
        boxes = data["scene"]["obstacles"]
        self.centre = np.array([b["center"] for b in boxes], float)
        self.half = 0.5 * np.array([b["size"] for b in boxes], float)
        self.calls = 0

    def ball_centre(self, q7: np.ndarray) -> np.ndarray:
        q = np.concatenate([q7, [0.02, 0.02]])  # the locked fingers
        self.pin.framesForwardKinematics(self.model, self.frames, q)
        T = self.frames.oMf[self.hand]
        return T.rotation @ self.offset + T.translation

    def clearance(self, q7: np.ndarray) -> float:
        self.calls += 1
        c = self.ball_centre(q7)
        e = np.abs(c - self.centre) - self.half  # (n, 3)
        outside = np.linalg.norm(np.maximum(e, 0.0), axis=1)
        inside = np.minimum(e.max(axis=1), 0.0)
        return float(np.min(outside + inside) - self.radius)


def plan(data: dict, radius: float, seconds: float, seed: int) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    chk = BallChecker(data, radius)
    names = [f"panda_joint{i}" for i in range(1, 8)]
    lo = np.array([data["joint_limits"][n][0] for n in names])
    hi = np.array([data["joint_limits"][n][1] for n in names])
    start, goal = np.asarray(data["start"], float), np.asarray(data["goal"], float)
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    space = ob.RealVectorStateSpace(7)
    bounds = ob.RealVectorBounds(7)
    for i in range(7):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def vec(state) -> np.ndarray:
        return np.array([state[i] for i in range(7)])

    ss.setStateValidityChecker(lambda s: chk.clearance(vec(s)) > 0.0)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.002)  # of the box's extent, about 3 mrad
    s0, g0 = space.allocState(), space.allocState()
    for i in range(7):
        s0[i], g0[i] = float(start[i]), float(goal[i])
    ss.setStartAndGoalStates(s0, g0)
    ss.setPlanner(og.RRTConnect(si))
    t0 = time.perf_counter()
    solved = ss.solve(float(seconds))
    elapsed = time.perf_counter() - t0
    exact = bool(solved) and ss.haveExactSolutionPath()
    out = {"ball_radius": radius, "budget_s": seconds, "seed": seed, "seconds": elapsed,
           "checks": chk.calls, "start_clearance": chk.clearance(start),
           "goal_clearance": chk.clearance(goal), "found": False}  # fmt: skip
    if exact:
        path = ss.getSolutionPath()
        P = np.array([vec(path.getState(i)) for i in range(path.getStateCount())])
        worst = np.inf
        for a, b in itertools.pairwise(P):
            n = max(2, int(np.ceil(np.max(np.abs(b - a)) / 1e-3)) + 1)
            for t in np.linspace(0.0, 1.0, n):
                worst = min(worst, chk.clearance(a + t * (b - a)))
        out.update(found=bool(worst > 0.0), waypoints=len(P), min_clearance=worst)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=600.0, help="seconds for the real ball")
    ap.add_argument("--control-time", type=float, default=600.0, help="seconds for the control")
    ap.add_argument("--control-radius", type=float, default=0.12)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    data = yaml.safe_load(FILE.read_text())
    r = float(data["attached"][0]["radius"])
    rows = []
    for radius, budget in ((args.control_radius, args.control_time), (r, args.time)):
        row = plan(data, radius, budget, args.seed)
        rows.append(row)
        print(f"ball radius {radius:.3f} m: " + (
            f"path found in {row['seconds']:.1f} s, {row['waypoints']} waypoints, re-checked "
            f"(clearance >= {row['min_clearance']:.4f} m)" if row["found"]
            else f"no path in {row['seconds']:.1f} s ({row['checks']:,} checks)"))  # fmt: skip
    path = write_result("planner_check", {"rows": rows, "stamp": stamp()})
    print(f"results: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
