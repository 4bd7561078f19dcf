"""Budgets that hold: how far past ``max_seconds``, ``max_memory`` and ``proof_time`` a run goes,
on the 6-D ``ur5-cabinet`` and the 7-D ``panda-jar`` (the robots extra) and, for the proof
budget, the 5-D ``ur5-cabinet-locked``.

For each budget: the stage's measured time (or the tracer's memory growth, the process's peak
resident memory in the trace stage minus its peak before it) against the budget, and the
overrun in percent. One process, one thread count (``--threads``), machine stamped.

    NUMBA_NUM_THREADS=2 python benchmarks/budgets.py --threads 2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numba
from _common import write_result

import nopath
from nopath.certificate import CertifyConfig


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, nargs="+", default=[2.0, 5.0, 10.0])
    ap.add_argument("--memory-gb", type=float, nargs="+", default=[0.25, 0.5])
    ap.add_argument("--proof-seconds", type=float, nargs="+", default=[5.0, 10.0])
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    rows = []
    for name in ("ur5-cabinet", "panda-jar"):
        try:
            problem = nopath.load_scenario(name).problem()
        except nopath.InputError as exc:  # panda-jar without the robots extra
            print(f"{name}: skipped ({exc})")
            continue
        nopath.certify(problem, config=CertifyConfig(max_seconds=0.5, witness_time=0))  # warm
        for s in args.seconds:
            c = nopath.certify(problem, config=CertifyConfig(max_seconds=s, witness_time=0))
            got = c.timings["trace"]
            rows.append(_row(name, "max_seconds", s, got, c))
        for gb in args.memory_gb:
            cfg = CertifyConfig(max_memory_bytes=int(gb * 2**30), witness_time=0)
            c = nopath.certify(problem, config=cfg)
            b = c.peak_rss.bytes
            growth = (b["trace"] - b.get("seeding", 0)) / 2**30
            rows.append(_row(name, "max_memory_gb", gb, growth, c))
    for name in ("ur5-cabinet-locked",):
        problem = nopath.load_scenario(name).problem()
        for s in args.proof_seconds:
            cfg = CertifyConfig(witness_time=0, prove=True, proof_time=s)
            c = nopath.certify(problem, config=cfg)
            rows.append(_row(name, "proof_time", s, c.timings["proof"], c))
    for r in rows:
        print(
            f"{r['scenario']:<20s} {r['budget']:<14s} {r['limit']:>6g}  measured "
            f"{r['measured']:.3f}  overrun {r['overrun_percent']:+.1f} %  ({r['verdict']}, "
            f"{r['incomplete'] or r['proof'] or '-'})"
        )
    worst = max((r["overrun_percent"] for r in rows), default=0.0)
    print(f"largest overrun: {worst:+.1f} %")
    path = write_result(
        "budgets",
        {"threads": args.threads, "rows": rows, "max_overrun_percent": worst,
         "units": {"measured": "s, or GB for max_memory_gb"}},
    )  # fmt: skip
    print(f"results in {path}")
    return 0


def _row(name, budget, limit, measured, cert) -> dict:
    proof = None
    if cert.proof is not None:
        proof = "proven" if cert.proof.proven else cert.proof.failed.split(":")[0]
    return {
        "scenario": name,
        "budget": budget,
        "limit": limit,
        "measured": measured,
        "overrun_percent": 100.0 * (measured - limit) / limit,
        "verdict": cert.verdict,
        "incomplete": cert.incomplete,
        "proof": proof,
    }


if __name__ == "__main__":
    sys.exit(main())
