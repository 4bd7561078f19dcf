"""How certification grows with the dimension: the 6-DOF built-ins, their sub-problems, and the
real robot descriptions of example-robot-data.

Rows (each one ``nopath.certify`` at its resolution, seed 0, the default witness budget):

* ``ur5-cabinet`` -- the built-in UR5-class arm with its tool in the cabinet, all 6 joints;
* ``ur5-cabinet-locked`` -- the same scene with wrist_3 locked (5 coordinates; exact, its tool
  is axisymmetric), at the built-in resolution and finer ones;
* ``ur5-post`` -- the feasible built-in (6 coordinates);
* ``erd-ur5-post``, ``erd-panda-post`` -- example-robot-data's UR5 (mesh links as hulls) and Panda
  (primitives, fingers locked, SRDF pairs), when that package is installed (``nopath[robots]``);
* ``panda-jar`` -- the 7-DOF built-in (that Panda, a ball held inside a jar), and
  ``panda-jar-own-limits`` -- the same with the Panda's own joint limits (not a default row).

Per row: verdict, seconds (seeding, trace, witness, total), crossing edges, BFS layers, peak
frontier, the tracer's peak memory (its own count of array bytes), the process's peak resident
memory per stage (``Certificate.peak_rss``, where the revision has it), and per layer
(``TraceResult.layer_stats``) the layer's edges, total edges, fn evaluations, seconds and bytes
held. JSON under benchmarks/results/.

Run:  python benchmarks/dimension_scaling.py [ROW ...] [--threads 2] [--budget 600]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

import nopath
from nopath.certificate import CertifyConfig
from nopath.scenarios import load_scenario

ROOT = Path(__file__).resolve().parents[1]
ERD = ROOT / "tests" / "data" / "erd"

#: row name -> (scenario, resolution or None for the scenario's, budget seconds or None)
ROWS = {
    "ur5-cabinet": ("ur5-cabinet", None, "budget"),
    "ur5-cabinet-locked": ("ur5-cabinet-locked", None, None),
    "ur5-cabinet-locked-0.08": ("ur5-cabinet-locked", 0.08, None),
    "ur5-cabinet-locked-0.06": ("ur5-cabinet-locked", 0.06, "budget"),
    "ur5-post": ("ur5-post", None, None),
    "erd-ur5-post": (str(ERD / "erd-ur5-post.yaml"), None, "budget"),
    "erd-panda-post": (str(ERD / "erd-panda-post.yaml"), None, "budget"),
    "panda-jar": ("panda-jar", None, "budget"),
    "panda-jar-own-limits": (str(ERD / "panda-jar-own-limits.yaml"), None, "budget"),
}
DEFAULT_ROWS = [
    "ur5-cabinet-locked",
    "ur5-cabinet-locked-0.08",
    "ur5-post",
    "erd-ur5-post",
    "erd-panda-post",
    "ur5-cabinet",
    "panda-jar",
]


def _row(name: str, budget: float) -> dict:
    scenario, res, limit = ROWS[name]
    try:
        sc = load_scenario(scenario)
    except nopath.InputError as exc:  # example-robot-data or trimesh absent
        return {"row": name, "skipped": str(exc)}
    max_s = budget if limit == "budget" else math.inf
    t0 = time.perf_counter()
    cert = nopath.certify(sc, resolution=res, config=CertifyConfig(max_seconds=max_s))
    wall = time.perf_counter() - t0
    tr = cert.trace
    out = {
        "row": name,
        "scenario": sc.name,
        "dim": cert.dim,
        "verdict": cert.verdict,
        "incomplete": cert.incomplete,
        "culprits": cert.culprits,
        "resolution": cert.resolution,
        "lambda_max": cert.lambda_max,
        "lambda_max_sampled": cert.lambda_max_sampled,
        "max_seconds": None if math.isinf(max_s) else max_s,
        "seconds": {**{k: round(v, 3) for k, v in cert.timings.items()}, "wall": round(wall, 3)},
        "edges": cert.edges,
        "fn_evals": cert.fn_evals,
        "model": cert.model,
        "notes": [n.code for n in cert.notes],
    }
    peak = getattr(cert, "peak_rss", None)  # per stage (older revisions: none)
    if peak is not None:
        out["peak_rss_bytes"] = dict(peak.bytes)
        out["peak_rss_method"] = peak.method
    if tr is not None:
        out.update(
            layers=tr.layers,
            peak_frontier=tr.peak_frontier,
            peak_memory_bytes=tr.peak_memory_bytes,
            layer_stats=[s._asdict() for s in tr.layer_stats],
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rows", nargs="*", help=f"rows (default: {' '.join(DEFAULT_ROWS)})")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--budget", type=float, default=600.0, help="seconds for the budget rows")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.rows) - set(ROWS))
    if unknown:
        ap.error(f"unknown row(s) {', '.join(unknown)}; rows: {', '.join(ROWS)}")
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    nopath.certify("planar-2dof")  # warm the kernels (compilation is not what is measured)
    rows = []
    for name in args.rows or DEFAULT_ROWS:
        row = _row(name, args.budget)
        rows.append(row)
        if "skipped" in row:
            print(f"{name:18s} skipped: {row['skipped']}")
            continue
        mem = row.get("peak_memory_bytes", 0) / 2**20
        rss = row.get("peak_rss_bytes", {}).get("process", 0) / 2**20
        print(
            f"{name:18s} d={row['dim']} lambda={row['resolution']:g} "
            f"(lambda_max {row['lambda_max']:.3g}, sampled {row['lambda_max_sampled']:.3g}) "
            f"{row['verdict']:13s} "
            f"{row['seconds']['total']:8.1f} s  edges {row['edges']:>11,}  "
            f"layers {row.get('layers', 0):4d}  peak frontier {row.get('peak_frontier', 0):>10,}"
            f"  tracer peak {mem:8.1f} MiB  process peak RSS {rss:8.1f} MiB"
            + (f"  ({row['incomplete']})" if row["incomplete"] else "")
        )
    path = write_result(
        "dimension_scaling",
        {"threads": args.threads, "budget_s": args.budget, "rows": rows, "stamp": stamp()},
    )
    print(f"results: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
