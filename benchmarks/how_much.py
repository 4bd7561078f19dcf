"""How much to change: single removals decided, and brackets with seconds, per scene.

For each scenario: ``nopath.explain(..., max_size=1)`` (every single obstacle or joint-limit
culprit decided: sufficient with a verified path, not enough with a certificate, or undecided),
then, unless ``--no-brackets``, ``nopath.adjust`` of every member that alone opens a path, with
``--member-time`` seconds each (all its directions together). Reports per scene the explain
seconds and counts (and how many sets the first trace decided without tracing again), the
limit culprits named, and per member its best bracket, its shrink and the seconds spent. One
process, one thread count, machine and versions stamped; the kernels are warmed first.

Targets (issue 24): a 4-DOF scene within 30 s; ``ur5-cabinet``'s single removals all decided
within 5 min.

Run:  NUMBA_NUM_THREADS=2 python benchmarks/how_much.py [SCENARIO ...] [--member-time 60]
      python benchmarks/how_much.py ur5-cabinet ur5-cabinet-locked --no-brackets --time 600
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_result

import nopath
from nopath.removal import AdjustConfig
from nopath.removal.adjust import adjust_sufficient

CASES = ["4dof-link2", "4dof-link3", "scara-big", "packbot-far-alt", "ur5-cabinet-locked"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=CASES)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--time", type=float, default=300.0, help="explain budget per scene (s)")
    ap.add_argument("--member-time", type=float, default=60.0, help="adjust seconds per member")
    ap.add_argument("--no-brackets", action="store_true", help="explain only")
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    nopath.explain("planar-2dof", max_size=1)  # warm: compiling is not what is measured
    rows = []
    for name in args.scenarios:
        sc = nopath.load_scenario(name)
        t0 = time.perf_counter()
        exp = nopath.explain(sc, max_size=1, time=args.time)
        t_explain = time.perf_counter() - t0
        row = {
            "scenario": name,
            "dof": sc.dof,
            "verdict": exp.verdict,
            "explain_seconds": t_explain,
            "certify_seconds": exp.timings["certify"],
            "complete": exp.complete,
            "limit_culprits": [c for c in exp.culprits if c.startswith("limit:")],
            "sufficient": [list(c.removed) for c in exp.sufficient],
            "not_enough": len(exp.insufficient),
            "undecided": [list(c.removed) for c in exp.undecided],
            "decided_from_first_trace": sum("reused" in c.evidence for c in exp.insufficient),
            "members": [],
        }
        print(
            f"{name}: explain {t_explain:.1f} s ({len(exp.sufficient)} sufficient, "
            f"{len(exp.insufficient)} not enough ({row['decided_from_first_trace']} from the "
            f"first trace), {len(exp.undecided)} undecided)",
            flush=True,
        )
        if not args.no_brackets:
            t1 = time.perf_counter()
            for a in adjust_sufficient(sc, exp, time=args.member_time, config=AdjustConfig()):
                best, shrink = a.best, a.shrink
                row["members"].append(
                    {
                        "member": a.member,
                        "best": None if best is None else best.to_dict(),
                        "shrink": None if shrink is None else shrink.to_dict(),
                        "seconds": a.seconds,
                    }
                )
                print("   ", best.words() if best else f"{a.member}: none", f"({a.seconds:.0f} s)")
            row["brackets_seconds"] = time.perf_counter() - t1
        rows.append(row)
    path = write_result(
        "how_much",
        {
            "threads": args.threads,
            "time": args.time,
            "member_time": args.member_time,
            "rows": rows,
        },
    )
    print(f"results: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
