"""Throughput of the fused C-space sdf kernel on the paper's robots and scenes.

For each (robot, scene) of the paper's Table I (geometry = first <visual>, the paper's convention)
this measures configurations per second of ``SignedDistance.sdf`` at 1 and 2 Numba threads
(median of ``--repeats`` timings, the thread counts interleaved so that load on a shared machine
hits both alike) on two config sets: uniform over the joint box, and near the boundary
(|sdf| < 0.05, what tracing evaluates). In the same run, on a smaller sample, a per-pair Python
loop over ``coal.distance`` calls (poses from our vectorised FK), so the ratio compares like with
like on this machine. The first call (compilation, or loading Numba's on-disk cache) is timed
separately.

Run:  .venv/bin/python benchmarks/sdf_throughput.py [--n 1000000] [--coal-n 300]

Reads the paper files from ``../shared/reference/paper_scenes`` (relative to the repository root)
and converts the scene JSON here; the files are reference data and are not copied into the repo.
Targets (issue 2): >= 2 M configs/s on 2 cores for the 4-DOF scenes, >= 50x the coal loop.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

from nopath.cspace import SERIAL_MAX, SignedDistance
from nopath.robot import Robot
from nopath.scene import Scene

PAPER = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"
CASES = [
    ("4DOFBoxRoboticArm.urdf", "scene5updated.json"),
    ("ShoulderJointdummy.urdf", "scene5updated.json"),
    ("SCARA_like_1.urdf", "scene9.json"),
    ("Universaldummy.urdf", "scene10.json"),
    ("PackBotdummy.urdf", "scene11.json"),
]


def paper_scene(path: Path) -> Scene:
    """The paper's scene JSON (boxes / spheres / cylinders; quaternion wins over rpy)."""
    raw = json.loads(path.read_text())
    out = []
    for key, typ in (("boxes", "box"), ("spheres", "sphere"), ("cylinders", "cylinder")):
        for i, item in enumerate(raw.get(key, [])):
            o = {"name": f"{typ}{i}", "type": typ, "center": item["center"]}
            if typ == "box":
                o["size"] = item["size"]
            else:
                o["radius"] = item["radius"]
            if typ == "cylinder":
                o["height"] = item["height"]
            if typ != "sphere":
                if "orientation" in item:
                    q = np.asarray(item["orientation"], dtype=float)
                    o["quaternion"] = list(q / np.linalg.norm(q))
                elif "rpy" in item:
                    o["rpy"] = item["rpy"]
            out.append(o)
    return Scene.from_dict({"obstacles": out}, source=path.name)


def coal_loop_rate(robot: Robot, scene: Scene, Q: np.ndarray) -> float:
    """Configs/s of FK (vectorised) + a Python loop of coal.distance over every pair."""
    import coal

    from nopath.geometry import BOX, CAPSULE, CYLINDER, SPHERE

    def shape(kind, p):
        if kind == SPHERE:
            return coal.Sphere(p[0])
        if kind == CAPSULE:
            return coal.Capsule(p[0], 2 * p[1])
        if kind == BOX:
            return coal.Box(2 * p[0], 2 * p[1], 2 * p[2])
        if kind == CYLINDER:
            return coal.Cylinder(p[0], 2 * p[1])
        raise ValueError(kind)

    shapes = [shape(p.kind, p.params) for p in robot.primitives]
    obs = [(shape(o.kind, o.params), coal.Transform3s(o.R, o.t)) for o in scene.obstacles]
    req = coal.DistanceRequest()
    t0 = time.perf_counter()
    P = robot.primitive_poses(Q)
    best = np.empty(len(Q))
    for i in range(len(Q)):
        m = np.inf
        for k, s in enumerate(shapes):
            T = coal.Transform3s(P[i, k, :3, :3], P[i, k, :3, 3])
            for os_, oT in obs:
                res = coal.DistanceResult()
                m = min(m, coal.distance(s, T, os_, oT, req, res))
        best[i] = m
    return len(Q) / (time.perf_counter() - t0)


def _threading_layer() -> str | None:
    try:
        return numba.threading_layer()
    except ValueError:  # no parallel kernel has run yet
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="configurations per timing")
    ap.add_argument("--coal-n", type=int, default=300, help="configurations for the coal loop")
    ap.add_argument("--repeats", type=int, default=5, help="timings per setting (median kept)")
    ap.add_argument("--near-band", type=float, default=0.05, help="|sdf| below this is 'near'")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args(argv)
    if not PAPER.is_dir():
        print(f"paper scenes not found at {PAPER}; nothing to measure")
        return 0
    threads = [t for t in args.threads if t <= numba.config.NUMBA_NUM_THREADS]
    rows = []
    for urdf, scene_file in CASES:
        robot = Robot.from_urdf(PAPER / "robots" / urdf, geometry="visual")
        scene = paper_scene(PAPER / "scenes" / scene_file)
        sd = SignedDistance(robot, scene)
        rng = np.random.default_rng(0)
        Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.dof))
        t0 = time.perf_counter()
        sd(Q[:16])
        cold_s = time.perf_counter() - t0
        row = {
            "robot": urdf,
            "scene": scene_file,
            "dof": robot.dof,
            "primitives": len(robot.primitives),
            "obstacles": len(scene),
            "first_call_s": cold_s,
            "configs_per_s": {},
        }
        # the parallel kernel (batches >= SERIAL_MAX) compiles / loads on its first call
        t0 = time.perf_counter()
        sd(Q[:SERIAL_MAX])
        row["first_parallel_call_s"] = time.perf_counter() - t0
        # near-boundary configs: filter a uniform sample by |sdf| (at most n of them)
        v_all, _ = sd(Q)
        Qn = Q[np.abs(v_all) < args.near_band]
        sets = {"uniform": Q, "near": Qn}
        row["near_count"] = len(Qn)
        row["configs_per_s"] = {name: {} for name in sets}
        times = {(name, nt): [] for name in sets for nt in threads}
        for _ in range(args.repeats):
            for name, X in sets.items():
                for nt in threads:
                    numba.set_num_threads(nt)
                    t0 = time.perf_counter()
                    sd(X)
                    times[name, nt].append(time.perf_counter() - t0)
        for (name, nt), ts in times.items():
            n = len(sets[name])
            row["configs_per_s"][name][str(nt)] = n / float(np.median(ts)) if n else None
        numba.set_num_threads(threads[0])
        _v, _ = sd(Q[: args.coal_n])
        row["collision_fraction"] = float(np.mean(v_all <= 0))
        row["coal_loop_configs_per_s"] = coal_loop_rate(robot, scene, Q[: args.coal_n])
        for nt in threads:
            row[f"ratio_vs_coal_{nt}t"] = (
                row["configs_per_s"]["uniform"][str(nt)] / row["coal_loop_configs_per_s"]
            )
        rows.append(row)
        rates = "  ".join(
            f"{name} {nt}t {r / 1e6:5.2f}"
            for name, d in row["configs_per_s"].items()
            for nt, r in d.items()
            if r is not None
        )
        print(
            f"{urdf:24s} {scene_file:18s} first {cold_s:5.2f} s  {rates} M/s  "
            f"coal {row['coal_loop_configs_per_s']:7.0f} /s  "
            f"x{row[f'ratio_vs_coal_{threads[-1]}t']:.0f} ({threads[-1]}t)"
        )
    payload = {
        "benchmark": "sdf_throughput",
        "unit": "configs/s (higher is better)",
        "n": args.n,
        "coal_n": args.coal_n,
        "repeats": args.repeats,
        "statistic": "median",
        "near_band": args.near_band,
        "threading_layer": _threading_layer(),
        "rows": rows,
        "stamp": stamp(),
    }
    path = write_result("sdf_throughput", payload)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
