"""The witness planner's motion checks: compiled (one call a motion) against the NumPy walk,
in one process, the same seeds and budgets.

Per scenario and seed, ``plan_problem`` runs with ``PlanConfig(compiled_walk=False)`` then
with the default, alternating, for ``--time`` seconds each on an infeasible scene (the
planner runs out its budget, so the configurations it evaluates a second measure the
checks' speed). Reports per scenario the medians of configurations evaluated a second and
their ratio.

Run:  python benchmarks/motion_checks.py [SCENARIO ...] [--time 3] [--seeds 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_result

import nopath
from nopath.evidence.witness import PlanConfig, plan_problem

CASES = ["4dof-link2", "4dof-link3", "scara-big", "ur5-cabinet-locked"]


def _rate(prob, seconds: float, seed: int, compiled: bool) -> float:
    t = time.perf_counter()
    res = plan_problem(prob, time=seconds, seed=seed, config=PlanConfig(compiled_walk=compiled))
    return res.evaluations / (time.perf_counter() - t)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=CASES)
    ap.add_argument("--time", type=float, default=3.0, help="planner seconds per run")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    rows = []
    for name in args.scenarios:
        prob = nopath.load_scenario(name).problem()
        for compiled in (False, True):  # warm: compiling is not what is measured
            plan_problem(prob, time=0.2, seed=0, config=PlanConfig(compiled_walk=compiled))
        numpy_rates, compiled_rates = [], []
        for seed in range(args.seeds):
            numpy_rates.append(_rate(prob, args.time, seed, False))
            compiled_rates.append(_rate(prob, args.time, seed, True))
        a, b = statistics.median(numpy_rates), statistics.median(compiled_rates)
        ratios = [c / n for n, c in zip(numpy_rates, compiled_rates, strict=True)]
        row = {
            "scenario": name,
            "numpy_per_s": numpy_rates,
            "compiled_per_s": compiled_rates,
            "median_ratio": statistics.median(ratios),
        }
        rows.append(row)
        print(
            f"{name}: {a:,.0f} configurations/s with the NumPy walk, {b:,.0f} compiled "
            f"({row['median_ratio']:.2f}x, median of {args.seeds} pairs)",
            flush=True,
        )
    path = write_result("motion_checks", {"time": args.time, "threads": args.threads, "rows": rows})
    print(f"results: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
