"""Tracer throughput on unit spheres, against GUDHI's single-core C++ tracer measured here.

f(x) = |x|² − 1 (a cheap vectorised NumPy function, so this measures the tracer), seed at
(1, 0, …, 0), box [−2, 2]^d. For each row: crossing edges, cold time (first call in a fresh
process with an empty Numba cache dir, i.e. including compilation), warm time (best of
``--repeats`` in-process), edges/s, ratio to GUDHI's edges/s, fn evaluations per edge,
tracemalloc peak of the warm call (all large arrays are allocated from Python, so it sees
them) and the peak frontier. A second table shows peak memory following the frontier, not
the total edge count, over several λ at d = 4 (and the full visited set for contrast).

    .venv/bin/python benchmarks/trace_throughput.py --threads 2
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

#: GUDHI Coxeter-triangulation manifold tracing, single core, measured on this machine
#: (DESIGN.md §9): d -> (λ, edges, seconds).
GUDHI = {
    3: (0.05, 16_234, 0.64),
    4: (0.1, 101_486, 8.0),
    5: (0.2, 129_946, 18.6),
    6: (0.35, 66_920, 10.5),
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


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=2, help="numba threads (default 2)")
    p.add_argument("--repeats", type=int, default=3, help="warm repeats, best is kept")
    p.add_argument("--no-cold", action="store_true", help="skip the fresh-process cold runs")
    p.add_argument("--cold-probe", nargs=2, metavar=("D", "LAMBDA"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)

    import numba

    numba.set_num_threads(args.threads)
    if args.cold_probe:
        d, lam = int(args.cold_probe[0]), float(args.cold_probe[1])
        _, el = run_once(d, lam)
        print(json.dumps({"cold_s": el}))
        return 0

    from _common import stamp, write_result

    import nopath  # noqa: F401 - for the version stamp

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
    path = write_result(
        "trace_throughput",
        {
            "units": {
                "warm_s": "s",
                "cold_s": "s",
                "edges_per_s": "1/s",
                "peak_tracemalloc_mb": "MiB",
                "fn_evals_per_edge": "1",
            },
            "direction": {
                "edges_per_s": "higher",
                "fn_evals_per_edge": "lower",
                "peak_tracemalloc_mb": "lower",
            },
            "function": "|x|^2 - 1, seed (1,0,...), box [-2,2]^d, lattice seed 0",
            "rows": rows,
            "memory_scaling_d4": scaling,
            "stamp": stamp(threads=args.threads),
        },
    )
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    raise SystemExit(main())
