"""Resolution-free proofs: prove, export and independently verify the infeasible built-ins.

Per scenario, in one process: ``nopath.proof.prove`` on the scenario's problem (default
``ProofConfig``; λ = the scenario's resolution unless ``--resolution``), ``write_proof`` to a
temporary file (its size), then ``nopath.proof.verify.verify_proof`` on that file (coal). The
first scenario's prove includes Numba compilation unless cached: the JSON keeps the cold time of
a 2-D warm-up apart.

Run:  python benchmarks/proofs.py [SCENARIO ...] [--resolution 0.1] [--threads 2]
      (default: planar-2dof shoulder-joint 4dof-link2 4dof-link3)
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

import nopath
from nopath.proof import ProofConfig, prove
from nopath.proof.export import write_proof
from nopath.proof.verify import verify_proof

DEFAULT = ("planar-2dof", "shoulder-joint", "4dof-link2", "4dof-link3")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=list(DEFAULT))
    ap.add_argument("--resolution", type=float, default=None, help="default: the scenario's")
    ap.add_argument("--time-budget", type=float, default=60.0, help="proof seconds per scene")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-verify", action="store_true")
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    t0 = time.perf_counter()
    warm = nopath.load_scenario("planar-2dof")
    prove(warm.problem(), 0.05)
    cold = time.perf_counter() - t0
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.scenarios:
            sc = nopath.load_scenario(name)
            lam = args.resolution or sc.resolution
            t = time.perf_counter()
            p = prove(sc.problem(), lam, config=ProofConfig(time_budget=args.time_budget))
            row = {
                "scenario": name,
                "resolution": lam,
                "proven": p.proven,
                "failed": p.failed,
                "prove_s": time.perf_counter() - t,
                "epsilon_m": p.epsilon,
                "simplices": p.simplices,
                "cells_checked": p.leaves,
                "halvings": p.depth,
                "worst_bound_m": p.worst_margin,
            }
            if p.proven:
                path = Path(tmp) / f"{name}.json"
                write_proof(path, p, sc)
                row["file_mb"] = path.stat().st_size / 1e6
                row["leaves_in_file"] = len(p.data.leaf_simplex)
                if not args.no_verify:
                    r = verify_proof(path)
                    row |= {
                        "verified": r.ok,
                        "verify_s": r.seconds,
                        "verify_cells": r.cells,
                        "verify_worst_bound_m": r.worst_bound,
                        "failed_check": None if r.ok else r.failed.to_dict(),
                    }
            rows.append(row)
            print(
                f"{name:16s} proven={p.proven!s:5s} prove {row['prove_s']:6.1f} s"
                + (
                    f"  verify {row['verify_s']:6.1f} s ok={row['verified']}"
                    if "verify_s" in row
                    else ""
                )
                + (f"  ({p.failed})" if not p.proven else ""),
                flush=True,
            )
    out = write_result(
        "proofs",
        {
            "threads": numba.get_num_threads(),
            "warmup_prove_s_planar_2dof": cold,
            "rows": rows,
            "stamp": stamp(),
        },
    )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
