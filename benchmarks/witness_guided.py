"""Time to a verified path on a narrow-passage scene: the certificate-guided search against
plain planners, in one process.

Per seed, in this order: ``nopath.certify(SCENARIO, seed=s)`` with the default config (a short
witness slice, the trace, then — the trace separating nothing — the guided PRM whose samples
include the traced boundary and the endpoints, ``witness_unresolved`` seconds), recording the
verdict and the witness seconds; then plain ``plan_problem`` with ``prm`` and ``rrtconnect`` for
``--time`` seconds each with the same seed. OMPL's PRM grows its roadmap in a second thread, so
its runs are not reproducible; medians over the seeds are what to compare.

Run:  python benchmarks/witness_guided.py [SCENARIO] [--seeds 5] [--time 15] [--threads 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

import nopath
from nopath.evidence.witness import plan_problem


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="scara-small")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time", type=float, default=15.0, help="plain planners' budget (s)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    nopath.certify("planar-2dof")  # warm the kernels
    problem = nopath.load_scenario(args.scenario).problem()
    rows = []
    for seed in range(args.seeds):
        t = time.perf_counter()
        cert = nopath.certify(args.scenario, seed=seed)
        total = time.perf_counter() - t
        w = cert.witness
        row = {
            "seed": seed,
            "certify_verdict": cert.verdict,
            "traced_verdict": cert.traced_verdict,
            "certify_total_s": total,
            "certify_witness_s": cert.timings["witness"],
            "guided": bool(w.get("guided")),
            "found": bool(w.get("found")),
        }
        for planner in ("prm", "rrtconnect"):
            r = plan_problem(problem, planner=planner, time=args.time, seed=seed)
            row[f"{planner}_found"] = bool(r.found)
            row[f"{planner}_s"] = r.time
        rows.append(row)
        found = {k: "found" if row[f"{k}_found"] else "none" for k in ("prm", "rrtconnect")}
        print(
            f"seed {seed}: certify {cert.verdict} in {total:.1f} s "
            f"(witness {row['certify_witness_s']:.1f} s); "
            f"prm {found['prm']} {row['prm_s']:.1f} s; "
            f"rrtconnect {found['rrtconnect']} {row['rrtconnect_s']:.1f} s",
            flush=True,
        )

    def med(key):
        return statistics.median(r[key] for r in rows)

    summary = {
        "certify_feasible": sum(r["certify_verdict"] == "feasible" for r in rows),
        "prm_found": sum(r["prm_found"] for r in rows),
        "rrtconnect_found": sum(r["rrtconnect_found"] for r in rows),
        "median_certify_total_s": med("certify_total_s"),
        "median_certify_witness_s": med("certify_witness_s"),
        "median_prm_s": med("prm_s"),
        "median_rrtconnect_s": med("rrtconnect_s"),
        "seeds": args.seeds,
        "plain_budget_s": args.time,
    }
    out = write_result(
        "witness_guided",
        {
            "scenario": args.scenario,
            "threads": numba.get_num_threads(),
            "rows": rows,
            "summary": summary,
            "stamp": stamp(),
        },
    )
    print(summary)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
