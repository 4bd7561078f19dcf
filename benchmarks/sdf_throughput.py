"""Throughput of the fused C-space sdf kernel on the paper's robots and scenes.

For each built-in paper scenario (nopath's rebuild of the paper's Table I robots and scenes)
this measures configurations per second of ``SignedDistance.sdf`` at 1 and 2 Numba threads
(median of ``--repeats`` timings, the thread counts interleaved so that load on a shared machine
hits both alike) on two config sets: uniform over the joint box, and near the boundary
(|sdf| < 0.05, what tracing evaluates); both for the paper's collision model (robot against
obstacles) and with self-collision on (every non-adjacent link pair as well), in the same run.
In the same run, on a smaller sample, a per-pair Python loop over ``coal.distance`` calls (poses
from our vectorised FK, obstacle pairs only), so the ratio compares like with like on this
machine. The first call (compilation, or loading Numba's on-disk cache) is timed separately.

Run:  python benchmarks/sdf_throughput.py [--n 1000000] [--coal-n 300]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

from nopath.cspace.signed_distance import SERIAL_MAX, SignedDistance
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.scenarios import load_scenario

CASES = ["4dof-link2", "shoulder-joint", "scara-big", "universal", "packbot-far"]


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
    ap.add_argument("--scenarios", nargs="+", default=CASES, help="built-in scenario names")
    args = ap.parse_args(argv)
    threads = [t for t in args.threads if t <= numba.config.NUMBA_NUM_THREADS]
    rows = []
    for name in args.scenarios:
        sc = load_scenario(name)
        robot, scene = sc.robot, sc.scene
        models = {
            "paper": SignedDistance(robot, scene, self_collision=False),
            "self_collision": SignedDistance(robot, scene, self_collision=True),
        }
        rng = np.random.default_rng(0)
        Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.dof))
        t0 = time.perf_counter()
        models["paper"](Q[:16])
        cold_s = time.perf_counter() - t0
        row = {
            "scenario": name,
            "dof": robot.dof,
            "primitives": len(robot.primitives),
            "obstacles": len(scene),
            "self_pairs": len(models["self_collision"].obstacle_names) - len(scene),
            "first_call_s": cold_s,
            "configs_per_s": {},
        }
        # the parallel kernel (batches >= SERIAL_MAX) compiles / loads on its first call
        t0 = time.perf_counter()
        models["paper"](Q[:SERIAL_MAX])
        row["first_parallel_call_s"] = time.perf_counter() - t0
        # near-boundary configs (of the paper's model): a uniform sample filtered by |sdf|
        v_all, _ = models["paper"](Q)
        Qn = Q[np.abs(v_all) < args.near_band]
        sets = {"uniform": Q, "near": Qn}
        row["near_count"] = len(Qn)
        times = {(m, s_, nt): [] for m in models for s_ in sets for nt in threads}
        for _ in range(args.repeats):
            for m, sd in models.items():
                for s_, X in sets.items():
                    for nt in threads:
                        numba.set_num_threads(nt)
                        t0 = time.perf_counter()
                        sd(X)
                        times[m, s_, nt].append(time.perf_counter() - t0)
        for m in models:
            row["configs_per_s"][m] = {s_: {} for s_ in sets}
        for (m, s_, nt), ts in times.items():
            n = len(sets[s_])
            row["configs_per_s"][m][s_][str(nt)] = n / float(np.median(ts)) if n else None
        numba.set_num_threads(threads[-1])
        nt = str(threads[-1])
        on = row["configs_per_s"]["self_collision"]["uniform"][nt]
        off = row["configs_per_s"]["paper"]["uniform"][nt]
        row[f"self_collision_cost_{nt}t"] = off / on
        row["collision_fraction"] = float(np.mean(v_all <= 0))
        row["coal_loop_configs_per_s"] = coal_loop_rate(robot, scene, Q[: args.coal_n])
        row[f"ratio_vs_coal_{nt}t"] = off / row["coal_loop_configs_per_s"]
        rows.append(row)
        print(
            f"{name:16s} first {cold_s:5.2f} s  uniform {nt}t: paper {off / 1e6:5.2f} M/s, "
            f"self-collision on {on / 1e6:5.2f} M/s ({row['self_pairs']} pairs, "
            f"x{off / on:.2f} slower)  coal {row['coal_loop_configs_per_s']:7.0f} /s  "
            f"x{row[f'ratio_vs_coal_{nt}t']:.0f}"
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
