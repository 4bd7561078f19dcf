"""Removal sets on the paper's scenes: every single and pair removal decided, time beside certify.

For each scenario: one certify (witness off, the scenario's resolution, seed 0) and then
``nopath.explain`` of that certificate with ``max_size=2`` (every single obstacle and every pair
not pruned as a superset of a sufficient single). Reports the certify time, the search time, the
number of sets decided per status and whether the search completed, with the machine stamp.
Target (issue): every single and pair removal of a 4-DOF paper scene decided in <= 10 s total.

Run:  python benchmarks/explain.py [SCENARIO ...] [--threads 2] [--repeats 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

import nopath
from nopath.certificate import CertifyConfig

CASES = ["4dof-link2", "4dof-link3", "shoulder-joint", "scara-big", "planar-2dof"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=CASES)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3, help="runs per scenario (median kept)")
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    # warm the kernels once (compilation or cache loading is not what is measured here)
    nopath.explain("planar-2dof", max_size=1)
    rows = []
    for name in args.scenarios:
        runs = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            cert = nopath.certify(name, config=CertifyConfig(witness_time=0))
            t_cert = time.perf_counter() - t0
            exp = nopath.explain(name, certificate=cert, max_size=2, time=120)
            runs.append((t_cert, exp.timings["search"], exp))
        runs.sort(key=lambda r: r[1])
        t_cert, t_search, exp = runs[len(runs) // 2]
        row = {
            "scenario": name,
            "verdict": exp.verdict,
            "certify_s": t_cert,
            "search_s": t_search,
            "search_s_all": [r[1] for r in runs],
            "sets": len(exp.claims),
            "sufficient": [list(c.removed) for c in exp.sufficient],
            "not_sufficient": len(exp.insufficient),
            "undecided": len(exp.undecided),
            "complete": exp.complete,
        }
        rows.append(row)
        print(
            f"{name:16s} certify {t_cert:5.2f} s  removal sets {t_search:5.2f} s "
            f"({row['sets']} sets: {len(exp.sufficient)} sufficient, {row['not_sufficient']} "
            f"not, {row['undecided']} undecided; complete {exp.complete})"
        )
    path = write_result(
        "explain",
        {
            "benchmark": "explain",
            "unit": "seconds (lower is better)",
            "statistic": "median of repeats",
            "repeats": args.repeats,
            "rows": rows,
            "stamp": stamp(args.threads),
        },
    )
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
