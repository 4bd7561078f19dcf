"""Witness planner before and after sampled motion checks and restarts, on the infeasible
set's problems, in one process.

Per problem, in this order, both with the same seed and budget:

* **before**: ``plan_problem`` with every motion certified (``motion_spacing_m=None``), one
  seed for the whole budget (the planner until 2026-12-24);
* **after**: ``plan_attempts`` with the defaults (motions sampled at ``motion_spacing_m``,
  restarts with new seeds, certified motions after a refused path).

Both count a path only after the certified re-check. The problems are those of
``infeasible_set/labels.jsonl`` with the given labels (default: ``unknown``, the ones the
labelling run found no path for). Needs ``infeasible_set/run/problems/`` (``build.py``).

Run:  python benchmarks/witness_restarts.py [--time 20] [--labels unknown] [--limit N]
      [--threads 1]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

from nopath.evidence.witness import PlanConfig, plan_attempts, plan_problem
from nopath.scenarios import as_problem

HERE = Path(__file__).resolve().parent / "infeasible_set"


def _arm(fn, *args, **kwargs) -> dict:
    t = time.perf_counter()
    res = fn(*args, **kwargs)
    res = res[0] if isinstance(res, tuple) else res  # plan_attempts: (result, next attempt)
    return {
        "found": bool(res.found),
        "seconds": time.perf_counter() - t,
        "evaluations": int(res.evaluations),
        "reason": res.reason,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=20.0, help="budget per arm and problem (s)")
    ap.add_argument("--labels", default="unknown", help="comma-separated labels to run")
    ap.add_argument("--limit", type=int, default=0, help="first N problems only (0: all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--run", default=str(HERE / "run"), help="build.py's output directory")
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    wanted = set(args.labels.split(","))
    ids = [
        d["id"]
        for d in map(json.loads, (HERE / "labels.jsonl").read_text().splitlines())
        if d["label"] in wanted
    ]
    if args.limit:
        ids = ids[: args.limit]
    rows = []
    for pid in ids:
        prob = as_problem(Path(args.run) / "problems" / f"{pid}.yaml")
        certified = PlanConfig(motion_spacing_m=None)
        row = {"id": pid}
        row["before"] = _arm(plan_problem, prob, time=args.time, seed=args.seed, config=certified)
        row["after"] = _arm(plan_attempts, prob, time=args.time, seed=args.seed)
        rows.append(row)
        b, a = row["before"], row["after"]
        print(
            f"{pid}: before {'path' if b['found'] else 'none'} {b['seconds']:.1f} s, "
            f"after {'path' if a['found'] else 'none'} {a['seconds']:.1f} s",
            flush=True,
        )

    def found(arm):
        return sum(r[arm]["found"] for r in rows)

    both = [r for r in rows if r["before"]["found"] and r["after"]["found"]]
    summary = {
        "problems": len(rows),
        "found_before": found("before"),
        "found_after": found("after"),
        "found_by_both": len(both),
        "median_ratio_after_over_before_where_both": (
            statistics.median(r["after"]["seconds"] / r["before"]["seconds"] for r in both)
            if both
            else None
        ),
        "total_seconds_before": sum(r["before"]["seconds"] for r in rows),
        "total_seconds_after": sum(r["after"]["seconds"] for r in rows),
    }
    print(json.dumps(summary, indent=2))
    out = write_result(
        "witness_restarts",
        {
            "summary": summary,
            "rows": rows,
            "args": vars(args),
            "threads": numba.get_num_threads(),
            "stamp": stamp(),
        },
    )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
