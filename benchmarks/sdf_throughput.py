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

A/B mode (``--baseline REV``): the same configurations timed with this tree's kernel and with
the one of git revision REV (a temporary worktree, its own Numba cache), each in a fresh
subprocess, the two alternating over ``--rounds`` rounds (median of ``--repeats`` timings per
round, median over rounds), at each thread count, on uniform and near-boundary configurations
(near: bisected along random segments to |sdf| ~ 0, what tracing evaluates). Default scenes:
the real-robot ones (built-in ur5-cabinet and ur5-post; example-robot-data's UR5 and Panda
from tests/data/erd when ``nopath[robots]`` is installed). A digest of the values and ids of
both sides says whether they are bit-identical.

Run:  python benchmarks/sdf_throughput.py --baseline HEAD [--n 4000] [--rounds 2]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

from nopath.cspace.signed_distance import SERIAL_MAX, SignedDistance
from nopath.errors import InputError
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.scenarios import load_scenario

CASES = ["4dof-link2", "shoulder-joint", "scara-big", "universal", "packbot-far"]
ROOT = Path(__file__).resolve().parents[1]
#: the A/B mode's default scenes (the erd files need ``nopath[robots]``; skipped without it)
AB_CASES = [
    "ur5-cabinet",
    "ur5-post",
    str(ROOT / "tests" / "data" / "erd" / "erd-ur5-post.yaml"),
    str(ROOT / "tests" / "data" / "erd" / "erd-panda-post.yaml"),
]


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


def _ab_sets(sd, n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Uniform configurations and near-boundary ones (bisection along random segments whose
    ends differ in sign, 40 halvings: both ends of each bracket)."""
    lo, hi = sd.lower, sd.upper
    rng = np.random.default_rng(seed)
    uniform = rng.uniform(lo, hi, (n, sd.dof))
    A = rng.uniform(lo, hi, (4 * n, sd.dof))
    B = rng.uniform(lo, hi, (4 * n, sd.dof))
    sa = sd(A)[0] > 0
    m = sa != (sd(B)[0] > 0)
    a, b, sa = A[m][: n // 2], B[m][: n // 2], sa[m][: n // 2]
    for _ in range(40):
        mid = 0.5 * (a + b)
        same = (sd(mid)[0] > 0) == sa
        a = np.where(same[:, None], mid, a)
        b = np.where(same[:, None], b, mid)
    return {"uniform": uniform, "near": np.concatenate([a, b])}


def _ab_worker(path: str, threads: list[int], repeats: int) -> dict:
    """Time this interpreter's ``SignedDistance.sdf`` on the sets saved at ``path`` (.npz with
    the scenario name); returns seconds per configuration and a digest of the results."""
    import hashlib

    data = np.load(path, allow_pickle=False)
    sd = load_scenario(str(data["scenario"])).sdf
    out = {}
    digest = hashlib.sha256()
    for s_ in ("uniform", "near"):
        X = np.ascontiguousarray(data[s_])
        v, i = sd(X[:SERIAL_MAX])  # compile / load the cache; both kernels' paths
        v, i = sd(X)
        digest.update(v.tobytes())
        digest.update(i.tobytes())
        for nt in threads:
            numba.set_num_threads(nt)
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                sd(X)
                ts.append(time.perf_counter() - t0)
            out[f"{s_}/{nt}"] = float(np.median(ts)) / len(X)
    out["digest"] = digest.hexdigest()
    return out


def _ab_main(args) -> int:
    import subprocess
    import tempfile

    threads = [t for t in args.threads if t <= numba.config.NUMBA_NUM_THREADS]
    tmp = Path(tempfile.mkdtemp(prefix="nopath-ab-"))
    base = tmp / "baseline"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), args.baseline],
        check=True,
        capture_output=True,
    )
    rev = subprocess.run(
        ["git", "-C", str(base), "rev-parse", "HEAD"], check=True, capture_output=True, text=True
    ).stdout.strip()
    sides = {"current": ROOT / "src", "baseline": base / "src"}
    rows = []
    try:
        for name in args.scenarios or AB_CASES:
            try:
                sd = load_scenario(name).sdf
            except InputError as exc:  # example-robot-data or trimesh absent
                print(f"{Path(name).stem:16s} skipped: {exc}")
                rows.append({"scenario": name, "skipped": str(exc)})
                continue
            sets = _ab_sets(sd, args.n)
            npz = tmp / "sets.npz"
            np.savez(npz, scenario=np.array(name), **sets)
            runs: dict[str, list[dict]] = {k: [] for k in sides}
            for r in range(args.rounds):
                for side in sides if r % 2 == 0 else list(sides)[::-1]:
                    env = dict(os.environ, PYTHONPATH=str(sides[side]))
                    cmd = [sys.executable, __file__, "--ab-worker", str(npz), "--repeats"]
                    cmd += [str(args.repeats), "--threads", *map(str, threads)]
                    res = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
                    runs[side].append(json.loads(res.stdout.strip().splitlines()[-1]))
            row = {"scenario": Path(name).stem, "sizes": {k: len(v) for k, v in sets.items()}}
            for side, rs in runs.items():
                row[side] = {
                    k: float(np.median([x[k] for x in rs])) * 1e6 for k in rs[0] if "/" in k
                }
                row[f"{side}_digest"] = rs[0]["digest"]
            row["identical"] = row["current_digest"] == row["baseline_digest"]
            rows.append(row)
            cells = []
            for k in row["current"]:
                b, c = row["baseline"][k], row["current"][k]
                cells.append(f"{k}: {b:6.1f} -> {c:5.1f} us (x{b / c:4.1f})")
            print(f"{row['scenario']:16s} " + "  ".join(cells) + f"  identical {row['identical']}")
    finally:
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],
            capture_output=True,
        )
    payload = {
        "benchmark": "sdf_throughput_ab",
        "unit": "microseconds per configuration (lower is better)",
        "baseline": args.baseline,
        "baseline_commit": rev,
        "n": args.n,
        "rounds": args.rounds,
        "repeats": args.repeats,
        "statistic": "median over rounds of the median of repeats",
        "rows": rows,
        "stamp": stamp(),
    }
    path = write_result("sdf_throughput_ab", payload)
    print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="configurations per timing")
    ap.add_argument("--coal-n", type=int, default=300, help="configurations for the coal loop")
    ap.add_argument("--repeats", type=int, default=5, help="timings per setting (median kept)")
    ap.add_argument("--near-band", type=float, default=0.05, help="|sdf| below this is 'near'")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scenarios", nargs="+", default=None, help="scenario names or files")
    ap.add_argument("--baseline", help="A/B mode: compare with this git revision (e.g. HEAD)")
    ap.add_argument("--rounds", type=int, default=2, help="A/B mode: alternating rounds")
    ap.add_argument("--ab-worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.ab_worker:
        print(json.dumps(_ab_worker(args.ab_worker, args.threads, args.repeats)))
        return 0
    if args.baseline:
        if args.n == ap.get_default("n"):
            args.n = 4000
        return _ab_main(args)
    args.scenarios = args.scenarios or CASES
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
