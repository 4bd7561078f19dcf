"""A user's first run: ``nopath certify SCENARIO`` with no compiled kernels, timed from outside.

Each ``--nopath`` is the ``nopath`` console script of an install (a fresh virtual environment:
``python -m venv v && v/bin/pip install ".[plan]"``); the first is the baseline. Every run gets an
empty ``NUMBA_CACHE_DIR``, so it compiles as a first run does; the runs alternate between the
installs (A B A B ...). Records, per run, when the first line appeared (stdout or stderr) and
the wall time to exit; writes ``benchmarks/results/first_run-<time>.json`` with the medians and
their ratio to the baseline.

    python benchmarks/first_run.py --nopath /tmp/old/bin/nopath /tmp/new/bin/nopath --rounds 2
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_result


def _one(exe: str, scenario: str, threads: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="nopath-first-run-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, NUMBA_NUM_THREADS=str(threads))
        t0 = time.perf_counter()
        p = subprocess.Popen(
            [exe, "certify", scenario],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=env,
        )
        first = None
        lines = []
        for line in iter(p.stdout.readline, ""):
            if first is None:
                first = time.perf_counter() - t0
            lines.append(line.rstrip())
        rc = p.wait()
        total = time.perf_counter() - t0
    return {"first_line_s": first, "total_s": total, "rc": rc, "first_line": lines[0][:200]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nopath", nargs="+", required=True, help="console scripts; first=baseline")
    ap.add_argument("--scenario", default="planar-2dof")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    runs: dict[str, list[dict]] = {exe: [] for exe in args.nopath}
    for _ in range(args.rounds):
        for exe in args.nopath:
            r = _one(exe, args.scenario, args.threads)
            runs[exe].append(r)
            print(f"{exe}: first line {r['first_line_s']:.1f} s, total {r['total_s']:.1f} s")
    base = statistics.median(r["total_s"] for r in runs[args.nopath[0]])
    summary = {}
    for exe, rs in runs.items():
        tot = statistics.median(r["total_s"] for r in rs)
        summary[exe] = {
            "median_first_line_s": statistics.median(r["first_line_s"] for r in rs),
            "median_total_s": tot,
            "total_ratio_to_baseline": tot / base,
        }
        print(f"{exe}: median total {tot:.1f} s ({tot / base:.2f}x the baseline)")
    path = write_result(
        "first_run",
        {
            "scenario": args.scenario,
            "threads": args.threads,
            "units": {"first_line_s": "s", "total_s": "s"},
            "runs": runs,
            "summary": summary,
        },
    )
    print(f"results in {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
