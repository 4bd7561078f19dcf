"""Tracer throughput: unit spheres against GUDHI, robot scenes with a per-stage profile, A/B.

**Spheres** (default): f(x) = |x|² − 1 (a cheap vectorised NumPy function, so this measures the
tracer), seed at (1, 0, …, 0), box [−2, 2]^d. For each row: crossing edges, cold time (first
call in a fresh process with an empty Numba cache dir, i.e. including compilation), warm time
(best of ``--repeats`` in-process), edges/s, ratio to GUDHI's edges/s, fn evaluations per edge,
tracemalloc peak of the warm call (all large arrays are allocated from Python, so it sees them)
and the peak frontier. A second table shows peak memory following the frontier, not the total
edge count, over several λ at d = 4 (and the full visited set for contrast).

**Scenes** (``--scenes``): ``nopath.certify(scene, witness_time=0)`` (the traced function is the
robot's signed distance, clamped to the joint-limit box), warm, ``--repeats`` times. Per run:
trace wall and CPU seconds, edges/s, fn evaluations per edge, and the trace's wall time split
by stage. The stages are measured by wrapping the tracer's compiled kernels, ``fn`` and the
layer recording with ``perf_counter`` (about a microsecond a call): ``triangles`` (pass A: the
third vertex of every triangle and its vertex-cache lookup), ``fused_AB`` (the main pass of a
tracer that does passes A and B in one), ``candidates`` (pass B: each triangle's other crossing
edge and its visited-set probe), ``vertex_insert`` (new vertices into the cache, their
coordinates), ``fn``, ``dedup_unions`` (pass C), ``endpoint_values``, ``record``, ``tables``
(hash-table rebuilds), ``slot_offsets``, ``stop_rule`` (union-find roots for the stop rule) and
``python`` (the rest: the per-layer Python of the layer loop). Pass B on the slots whose sign
pass A read may run beside ``fn`` (``fn`` in a helper thread, ``expand_candidates_nogil``
here): that kernel is not wrapped, its time hides inside ``fn``'s (or ``python`` where it
outlasts ``fn``), and only the rest of pass B, after ``fn``, counts as ``candidates``. Each row
also gives the dense-lattice flood fill (``nopath.grid_connectivity``) of 4-DOF scenes, timed
in the same process. ``--long SCENE`` runs one certify with ``--max-seconds`` (``packbot-near``).

**A/B** (``--ab REV``): the scene runs for git revision ``REV`` (checked out with
``git worktree add`` into a temporary directory) and for this tree, each in its own fresh
process with its own ``PYTHONPATH``, interleaved (``--rounds`` rounds, the order alternating),
so that machine-load drift hits both alike; medians per side and the median of the per-round
ratios.

    PYTHONPATH=src .venv/bin/python benchmarks/trace_throughput.py --threads 2
    PYTHONPATH=src .venv/bin/python benchmarks/trace_throughput.py --scenes 4dof-link2 scara-big
    PYTHONPATH=src .venv/bin/python benchmarks/trace_throughput.py --ab HEAD~1 --rounds 5 \\
        --scenes 4dof-link2 4dof-link3 scara-big universal packbot-far --no-spheres
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

#: GUDHI Coxeter-triangulation manifold tracing, single core, measured on this machine
#: (DESIGN.md §9): d -> (λ, edges, seconds).
GUDHI = {
    3: (0.05, 16_234, 0.64),
    4: (0.1, 101_486, 8.0),
    5: (0.2, 129_946, 18.6),
    6: (0.35, 66_920, 10.5),
}

#: The paper's robot scenes profiled by default (packbot-near: see ``--long``).
SCENES = ("4dof-link2", "4dof-link3", "scara-big", "universal", "packbot-far")

#: Kernel (or method) name -> profile stage; ``_serial`` builds count with their parallel twin.
#: Names of earlier tracers are kept so that an A/B run profiles both sides.
STAGES = {
    "lookup_third_vertices": "triangles",
    "count_third_vertex_misses": "triangles",
    "count_misses": "triangles",
    "expand_slots": "fused_AB",
    "expand_candidates": "candidates",
    "resolve_waiting": "candidates",
    "insert_missing": "vertex_insert",
    "insert_vertex_keys": "vertex_insert",
    "vertex_rows": "vertex_insert",
    "vertex_points": "vertex_insert",
    "insert_candidates": "dedup_unions",
    "insert_seed_edges": "dedup_unions",
    "endpoint_values": "endpoint_values",
    "rebuild_vertex_cache": "tables",
    "rebuild_edge_table": "tables",
    "rebuild_table": "tables",
    "count_live": "tables",
    "count_live_edges": "tables",
    "gather_done": "tables",
    "clear_keys": "tables",
    "store_values": "vertex_insert",
    "slot_offsets": "slot_offsets",
    "slot_triangles": "slot_offsets",
    "roots": "stop_rule",
}


def sphere(X: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", X, X) - 1.0


def run_once(d: int, lam: float, full_visited: bool = False):
    from nopath.triangulation.lattice import Lattice
    from nopath.triangulation.trace import TraceConfig, trace_components

    lat = Lattice.create(d, lam, seed=0)
    seed = np.zeros((1, d))
    seed[0, 0] = 1.0
    cfg = TraceConfig(full_visited=full_visited)
    t = time.perf_counter()
    res = trace_components(sphere, lat, -2.0 * np.ones(d), 2.0 * np.ones(d), seed, cfg)
    return res, time.perf_counter() - t


def measured(d: int, lam: float, repeats: int, full_visited: bool = False) -> dict:
    best = np.inf
    for _ in range(repeats):
        res, el = run_once(d, lam, full_visited)
        best = min(best, el)
    tracemalloc.start()
    res, _ = run_once(d, lam, full_visited)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {
        "d": d,
        "lambda": lam,
        "edges": res.edges,
        "warm_s": best,
        "edges_per_s": res.edges / best,
        "fn_evals": res.fn_evals,
        "fn_evals_per_edge": res.fn_evals / res.edges,
        "peak_tracemalloc_mb": peak / 2**20,
        "peak_frontier": res.peak_frontier,
        "layers": res.layers,
        "complete": res.incomplete is None,
        "full_visited": full_visited,
    }


def cold_probe(d: int, lam: float, threads: int) -> float:
    """First call in a fresh process with an empty Numba cache (includes compilation)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        out = subprocess.run(
            [sys.executable, __file__, "--cold-probe", str(d), str(lam), "--threads", str(threads)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
    return float(json.loads(out.stdout.strip().splitlines()[-1])["cold_s"])


# --------------------------------------------------------------------------------------------
# per-stage profile of certify's trace
# --------------------------------------------------------------------------------------------
class StageProfile:
    """Wall seconds per stage of the tracer, by wrapping its kernels, ``fn`` and ``record``.

    The tracer calls its kernels as ``_kernels.<name>(...)`` at call time, so replacing the
    module attributes reaches every call; nothing is left wrapped after :meth:`close`.
    """

    def __init__(self):
        from nopath.triangulation import _kernels as kernels

        try:  # the driver and backends (this tree)
            from nopath.triangulation._numba_backend import NumbaBackend as tracer_cls
            from nopath.triangulation.backend import Evaluator as evaluator_cls
        except ImportError:  # one tracer class (revisions before the backend protocol)
            from nopath.triangulation import trace as tracer

            tracer_cls, evaluator_cls = tracer._Tracer, tracer._Evaluator

        self.seconds: dict[str, float] = collections.defaultdict(float)
        self.calls: dict[str, int] = collections.defaultdict(int)
        self.depth = 0
        self._undo = []
        for name in dir(kernels):
            stage = STAGES.get(name.removesuffix("_serial"))
            if stage is not None:
                self._wrap(kernels, name, stage)
        self._wrap(evaluator_cls, "__call__", "fn")
        self._wrap(tracer_cls, "record", "record")

    def _wrap(self, owner, name: str, stage: str) -> None:
        inner = getattr(owner, name)
        prof = self

        def timed(*args, **kwargs):
            if prof.depth:  # a stage inside another (fn inside record when refining)
                return inner(*args, **kwargs)
            prof.depth += 1
            t = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                prof.seconds[stage] += time.perf_counter() - t
                prof.calls[stage] += 1
                prof.depth -= 1

        setattr(owner, name, timed)
        self._undo.append((owner, name, inner))

    def reset(self) -> None:
        self.seconds.clear()
        self.calls.clear()

    def close(self) -> None:
        for owner, name, inner in reversed(self._undo):
            setattr(owner, name, inner)
        self._undo = []


def _traced_certify(scene: str, max_seconds: float | None, prof: StageProfile | None):
    """certify(scene, witness_time=0) with its trace_components call timed (wall and CPU)."""
    import nopath
    import nopath.certificate.pipeline as pipeline
    from nopath.certificate import CertifyConfig

    inner = pipeline.trace_components
    got = {}

    def timed(*args, **kwargs):
        w, c = time.perf_counter(), time.process_time()
        res = inner(*args, **kwargs)
        got.update(wall=time.perf_counter() - w, cpu=time.process_time() - c, res=res)
        return res

    pipeline.trace_components = timed
    try:
        if prof is not None:
            prof.reset()
        cfg = {"witness_time": 0}
        if max_seconds is not None:
            cfg["max_seconds"] = max_seconds
        cert = nopath.certify(scene, config=CertifyConfig(**cfg))
    finally:
        pipeline.trace_components = inner
    res = got["res"]
    row = {
        "scene": scene,
        "verdict": cert.verdict,
        "incomplete": res.incomplete,
        "stopped": res.stopped,
        "edges": int(res.edges),
        "fn_evals": int(res.fn_evals),
        "fn_evals_per_edge": res.fn_evals / max(res.edges, 1),
        "layers": int(res.layers),
        "peak_frontier": int(res.peak_frontier),
        "peak_memory_mb": res.peak_memory_bytes / 2**20,
        "trace_s": got["wall"],
        "trace_cpu_s": got["cpu"],
        "edges_per_s": res.edges / got["wall"],
        "components": len(res.components),
    }
    if prof is not None:
        stages = dict(prof.seconds)
        stages["python"] = got["wall"] - sum(stages.values())
        row["stages_s"] = stages
        row["stage_calls"] = dict(prof.calls)
    return row


def _flood_fill_s(scene: str) -> float | None:
    """Wall seconds of the dense-lattice flood fill of a 4-DOF scene (None for others)."""
    import nopath
    from nopath.scenarios import load_scenario

    sc = load_scenario(scene)
    if sc.dof != 4:
        return None
    t = time.perf_counter()
    nopath.grid_connectivity(scene)
    return time.perf_counter() - t


def profile_scene(scene: str, repeats: int, flood: bool, max_seconds: float | None) -> dict:
    """Warm-up call, then ``repeats`` profiled calls (and as many flood fills, interleaved)."""
    prof = StageProfile()
    try:
        _traced_certify(scene, max_seconds, None)  # compile / load the cache, warm the tables
        if flood:
            _flood_fill_s(scene)
        runs, floods = [], []
        for _ in range(repeats):
            runs.append(_traced_certify(scene, max_seconds, prof))
            if flood:
                f = _flood_fill_s(scene)
                if f is None:
                    flood = False
                else:
                    floods.append(f)
    finally:
        prof.close()
    return summarise(scene, runs, floods)


def summarise(scene: str, runs: list[dict], floods: list[float]) -> dict:
    """Medians over runs (stage seconds per stage), the runs themselves, flood-fill times."""
    med = {k: statistics.median(r[k] for r in runs) for k in ("trace_s", "trace_cpu_s")}
    first = runs[0]
    stages = sorted({s for r in runs for s in r.get("stages_s", {})})
    stage_med = {
        s: statistics.median(r.get("stages_s", {}).get(s, 0.0) for r in runs) for s in stages
    }
    out = {
        "scene": scene,
        "verdict": first["verdict"],
        "incomplete": first["incomplete"],
        "stopped": first["stopped"],
        "edges": first["edges"],
        "fn_evals": first["fn_evals"],
        "fn_evals_per_edge": first["fn_evals_per_edge"],
        "layers": first["layers"],
        "peak_memory_mb": first["peak_memory_mb"],
        "trace_s": med["trace_s"],
        "trace_cpu_s": med["trace_cpu_s"],
        "edges_per_s": first["edges"] / med["trace_s"],
        "stages_s": stage_med,
        "stage_share": {s: v / med["trace_s"] for s, v in stage_med.items()},
        "runs": runs,
    }
    if floods:
        out["flood_fill_s"] = statistics.median(floods)
        out["flood_fill_runs_s"] = floods
    return out


# --------------------------------------------------------------------------------------------
# A/B against another revision, interleaved in fresh processes
# --------------------------------------------------------------------------------------------
def _worker(args) -> int:
    spec = json.loads(args.worker)
    row = profile_scene(spec["scene"], spec["repeats"], spec["flood"], spec["max_seconds"])
    print(json.dumps(row))
    return 0


def _run_worker(src: Path, scene: str, args, repeats: int) -> dict:
    spec = {
        "scene": scene,
        "repeats": repeats,
        "flood": not args.no_flood,
        "max_seconds": args.max_seconds,
    }
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS=str(args.threads))
    out = subprocess.run(
        [sys.executable, __file__, "--worker", json.dumps(spec), "--threads", str(args.threads)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        raise RuntimeError(f"worker for {scene} under {src} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


@contextlib.contextmanager
def _checkout(rev: str):
    """``git worktree add`` of ``rev`` in a temporary directory (removed afterwards)."""
    repo = Path(__file__).resolve().parent.parent
    sha = subprocess.run(
        ["git", "-C", str(repo), "rev-parse", rev], capture_output=True, text=True, check=True
    ).stdout.strip()
    tmp = Path(tempfile.mkdtemp(prefix="trace-ab-"))
    path = tmp / "base"
    subprocess.run(
        ["git", "-C", str(repo), "worktree", "add", "--detach", str(path), sha],
        capture_output=True,
        check=True,
    )
    try:
        yield sha, path
    finally:
        subprocess.run(
            ["git", "-C", str(repo), "worktree", "remove", "--force", str(path)],
            capture_output=True,
            check=False,
        )
        with contextlib.suppress(OSError):
            tmp.rmdir()


def ab_compare(args) -> dict:
    here = Path(__file__).resolve().parent.parent / "src"
    head = subprocess.run(
        ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    dirty = bool(
        subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    rows = []
    with _checkout(args.ab) as (sha, base_tree):
        sides = {"base": base_tree / "src", "new": here}
        for scene in args.scenes:
            got: dict[str, list[dict]] = {"base": [], "new": []}
            for r in range(args.rounds):
                order = ("base", "new") if r % 2 == 0 else ("new", "base")
                for side in order:
                    row = _run_worker(sides[side], scene, args, args.repeats)
                    got[side].append(row)
                    print(
                        f"  {scene} round {r} {side:4s}: trace {row['trace_s']:.3f} s, "
                        f"{row['edges_per_s'] / 1e6:.3f} M edges/s"
                        + (f", flood {row['flood_fill_s']:.3f} s" if "flood_fill_s" in row else ""),
                        flush=True,
                    )
            rows.append(_ab_row(scene, got))
    return {"base_rev": args.ab, "base_sha": sha, "new_sha": head, "new_dirty": dirty, "rows": rows}


def _ab_row(scene: str, got: dict[str, list[dict]]) -> dict:
    def med(side, key):
        vals = [r[key] for r in got[side] if r.get(key) is not None]
        return statistics.median(vals) if vals else None

    pairs = list(zip(got["base"], got["new"], strict=True))
    row = {
        "scene": scene,
        "base": {k: med("base", k) for k in ("trace_s", "trace_cpu_s", "flood_fill_s")},
        "new": {k: med("new", k) for k in ("trace_s", "trace_cpu_s", "flood_fill_s")},
        "speedup_wall": statistics.median(b["trace_s"] / n["trace_s"] for b, n in pairs),
        "speedup_cpu": statistics.median(b["trace_cpu_s"] / n["trace_cpu_s"] for b, n in pairs),
        "same_edges": all(b["edges"] == n["edges"] for b, n in pairs),
        "same_verdict": all(b["verdict"] == n["verdict"] for b, n in pairs),
        "edges": {"base": got["base"][0]["edges"], "new": got["new"][0]["edges"]},
        "fn_evals": {"base": got["base"][0]["fn_evals"], "new": got["new"][0]["fn_evals"]},
        "stages_s": {
            side: {
                s: statistics.median(r["stages_s"].get(s, 0.0) for r in got[side])
                for s in sorted({s for r in got[side] for s in r["stages_s"]})
            }
            for side in ("base", "new")
        },
        "rounds": got,
    }
    for side in ("base", "new"):
        row[side]["edges_per_s"] = row["edges"][side] / row[side]["trace_s"]
        f = row[side]["flood_fill_s"]
        row[side]["trace_vs_flood"] = None if f is None else row[side]["trace_s"] / f
    return row


# --------------------------------------------------------------------------------------------
def _print_profile(rows: list[dict]) -> None:
    for r in rows:
        flood = f", flood fill {r['flood_fill_s']:.3f} s" if "flood_fill_s" in r else ""
        print(
            f"\n{r['scene']}: {r['verdict']} ({r['stopped'] or r['incomplete'] or 'complete'}), "
            f"{r['edges']:,} edges, {r['layers']} layers, trace {r['trace_s']:.3f} s wall / "
            f"{r['trace_cpu_s']:.3f} s CPU, {r['edges_per_s'] / 1e6:.3f} M edges/s, "
            f"{r['fn_evals_per_edge']:.3f} fn/edge{flood}"
        )
        for s, v in sorted(r["stages_s"].items(), key=lambda x: -x[1]):
            print(f"    {s:16s} {v:8.3f} s {100 * r['stage_share'][s]:5.1f} %")


def _print_ab(ab: dict) -> None:
    print(f"\nA/B: base {ab['base_rev']} ({ab['base_sha'][:10]}) vs new {ab['new_sha'][:10]}"
          + (" + uncommitted changes" if ab["new_dirty"] else ""))  # fmt: skip
    print(
        f"{'scene':14s} {'base s':>8s} {'new s':>8s} {'wall x':>7s} {'cpu x':>6s} "
        f"{'base Me/s':>9s} {'new Me/s':>9s} {'flood s':>8s} {'same':>5s}"
    )
    for r in ab["rows"]:
        fl = r["new"]["flood_fill_s"]
        print(
            f"{r['scene']:14s} {r['base']['trace_s']:8.3f} {r['new']['trace_s']:8.3f} "
            f"{r['speedup_wall']:7.2f} {r['speedup_cpu']:6.2f} "
            f"{r['base']['edges_per_s'] / 1e6:9.3f} {r['new']['edges_per_s'] / 1e6:9.3f} "
            f"{(f'{fl:8.3f}' if fl is not None else '       -')} "
            f"{r['same_edges'] and r['same_verdict']!s:>5s}"
        )


def spheres(args) -> dict:
    rows = []
    for d, (lam, g_edges, g_s) in GUDHI.items():
        row = measured(d, lam, args.repeats)
        row["cold_s"] = None if args.no_cold else cold_probe(d, lam, args.threads)
        row["gudhi_edges"] = g_edges
        row["gudhi_s"] = g_s
        row["gudhi_edges_per_s"] = g_edges / g_s
        row["ratio_to_gudhi"] = row["edges_per_s"] / row["gudhi_edges_per_s"]
        rows.append(row)

    scaling = [measured(4, lam, 1) for lam in (0.2, 0.1, 0.07, 0.05)]
    scaling.append(measured(4, 0.07, 1, full_visited=True))

    print(f"trace throughput, unit sphere, box [-2,2]^d, numba threads = {args.threads}")
    hdr = (
        f"{'d':>2} {'λ':>5} {'edges':>8} {'cold s':>7} {'warm s':>7} {'edges/s':>10} "
        f"{'GUDHI e/s':>10} {'ratio':>6} {'fn/edge':>7} {'peak MB':>8} {'frontier':>8}"
    )
    print(hdr)
    for r in rows:
        cold = f"{r['cold_s']:7.2f}" if r["cold_s"] is not None else f"{'-':>7}"
        print(
            f"{r['d']:>2} {r['lambda']:>5} {r['edges']:>8} {cold} {r['warm_s']:7.3f} "
            f"{r['edges_per_s']:10.0f} {r['gudhi_edges_per_s']:10.0f} "
            f"{r['ratio_to_gudhi']:6.1f} {r['fn_evals_per_edge']:7.2f} "
            f"{r['peak_tracemalloc_mb']:8.1f} {r['peak_frontier']:>8}"
        )
    print("\nmemory follows the frontier (d = 4):")
    print(
        f"{'λ':>5} {'visited':>8} {'edges':>8} {'frontier':>8} {'peak MB':>8} "
        f"{'B/frontier edge':>15} {'B/edge':>7}"
    )
    for r in scaling:
        mb = r["peak_tracemalloc_mb"] * 2**20
        kind = "full" if r["full_visited"] else "reduced"
        print(
            f"{r['lambda']:>5} {kind:>8} {r['edges']:>8} {r['peak_frontier']:>8} "
            f"{r['peak_tracemalloc_mb']:8.1f} {mb / r['peak_frontier']:15.0f} "
            f"{mb / r['edges']:7.0f}"
        )
    return {"rows": rows, "memory_scaling_d4": scaling}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=2, help="numba threads (default 2)")
    p.add_argument("--repeats", type=int, default=3, help="warm repeats (spheres: best is kept)")
    p.add_argument("--no-cold", action="store_true", help="skip the fresh-process cold runs")
    p.add_argument("--no-spheres", action="store_true", help="skip the unit-sphere tables")
    p.add_argument("--scenes", nargs="*", default=None, help=f"robot scenes (default {SCENES})")
    p.add_argument("--no-scenes", action="store_true", help="skip the robot scenes")
    p.add_argument("--no-flood", action="store_true", help="skip the 4-DOF flood fills")
    p.add_argument("--max-seconds", type=float, default=None, help="certify's max_seconds")
    p.add_argument("--long", nargs="*", default=[], help="scenes run once with --max-seconds")
    p.add_argument("--ab", metavar="REV", help="also run git revision REV, interleaved")
    p.add_argument("--rounds", type=int, default=3, help="A/B rounds (fresh process each)")
    p.add_argument("--cold-probe", nargs=2, metavar=("D", "LAMBDA"), help=argparse.SUPPRESS)
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)

    import numba

    numba.set_num_threads(args.threads)
    if args.cold_probe:
        d, lam = int(args.cold_probe[0]), float(args.cold_probe[1])
        _, el = run_once(d, lam)
        print(json.dumps({"cold_s": el}))
        return 0
    if args.worker:
        return _worker(args)

    from _common import stamp, write_result

    import nopath  # noqa: F401 - for the version stamp

    if args.scenes is None:
        args.scenes = [] if args.no_scenes else list(SCENES)
    payload: dict = {
        "units": {
            "warm_s": "s",
            "cold_s": "s",
            "trace_s": "s",
            "trace_cpu_s": "s",
            "stages_s": "s",
            "flood_fill_s": "s",
            "edges_per_s": "1/s",
            "peak_tracemalloc_mb": "MiB",
            "fn_evals_per_edge": "1",
        },
        "direction": {
            "edges_per_s": "higher",
            "trace_s": "lower",
            "fn_evals_per_edge": "lower",
            "peak_tracemalloc_mb": "lower",
        },
        "function": "|x|^2 - 1, seed (1,0,...), box [-2,2]^d, lattice seed 0",
        "scenes_function": "certify(scene, CertifyConfig(witness_time=0)): the robot's sdf",
        "load_average_start": list(os.getloadavg()),
    }
    if not args.no_spheres:
        payload.update(spheres(args))
    if args.scenes and not args.ab:
        prof = [profile_scene(s, args.repeats, not args.no_flood, args.max_seconds)
                for s in args.scenes]  # fmt: skip
        _print_profile(prof)
        payload["scenes"] = prof
    if args.long:
        longs = [profile_scene(s, 1, False, args.max_seconds) for s in args.long]
        _print_profile(longs)
        payload["long"] = longs
    if args.ab:
        ab = ab_compare(args)
        _print_ab(ab)
        payload["ab"] = ab
    payload["load_average_end"] = list(os.getloadavg())
    path = write_result("trace_throughput", {**payload, "stamp": stamp(threads=args.threads)})
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    raise SystemExit(main())
