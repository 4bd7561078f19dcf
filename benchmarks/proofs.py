"""Resolution-free proofs: prove, export and independently verify the infeasible built-ins.

Per scenario, in a fresh process (so that its peak memory is its own): ``nopath.proof.prove``
on the scenario's problem (default ``ProofConfig`` but the time budget; λ = the scenario's
resolution unless ``--resolution``), ``write_proof`` to a temporary file (its size), then
``nopath.proof.verify.verify_proof`` on that file (coal) with ``--workers`` processes. Each
process first proves planar-2dof once (Numba's compilation or cache loading), timed apart.

Peak memory: the process's peak resident set after proving (``ru_maxrss``), and the peak of
the verifier's worker processes (``RUSAGE_CHILDREN``; with ``--workers 1`` the verifier runs in
the process itself and its peak is the process's).

Run:  python benchmarks/proofs.py [SCENARIO ...] [--time-budget 300] [--threads 2]
      (default: planar-2dof, tests/data/two_balls_circle.yaml (continuous shoulder),
      shoulder-joint 4dof-link2 4dof-link3 scara-big packbot-far-alt ur5-cabinet-locked)
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

#: A 2-DOF arm whose shoulder turns freely between two balls: the proof on the torus.
TORUS = str(Path(__file__).resolve().parents[1] / "tests" / "data" / "two_balls_circle.yaml")

DEFAULT = (
    "planar-2dof",
    TORUS,
    "shoulder-joint",
    "4dof-link2",
    "4dof-link3",
    "scara-big",
    "packbot-far-alt",
    "ur5-cabinet-locked",
)


def _mib(kib: int) -> float:
    return kib / 1024.0


def one(name: str, args) -> dict:
    """Prove, write and verify one scenario in this process; the row."""
    import numba

    import nopath
    from nopath.proof import ProofConfig, prove
    from nopath.proof.export import write_proof
    from nopath.proof.verify import verify_proof

    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    t0 = time.perf_counter()
    prove(nopath.load_scenario("planar-2dof").problem(), 0.05)
    warm = time.perf_counter() - t0
    sc = nopath.load_scenario(name)
    lam = args.resolution or sc.resolution
    t = time.perf_counter()
    p = prove(sc.problem(), lam, config=ProofConfig(time_budget=args.time_budget))
    row = {
        "scenario": name,
        "dof": sc.dof,
        "resolution": lam,
        "warmup_s": warm,
        "proven": p.proven,
        "failed": p.failed,
        "prove_s": time.perf_counter() - t,
        "epsilon_m": p.epsilon,
        "simplices": p.simplices,
        "cells_checked": p.leaves,
        "halvings": p.depth,
        "worst_bound_m": p.worst_margin,
        "attempts": list(p.attempts),
        "prove_peak_mib": _mib(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss),
    }
    if p.proven:
        with tempfile.TemporaryDirectory() as tmp:
            path = write_proof(Path(tmp) / f"{Path(name).stem}.proof.npz", p, sc)
            row["file_mb"] = path.stat().st_size / 1e6
            row["cells_halved_in_file"] = len(p.data.split_simplex)
            if not args.no_verify:
                r = verify_proof(path, workers=args.workers)
                row |= {
                    "verified": r.ok,
                    "verify_s": r.seconds,
                    "verify_workers": args.workers,
                    "verify_over_prove": r.seconds / row["prove_s"],
                    "verify_cells": r.cells,
                    "verify_worst_bound_m": r.worst_bound,
                    "failed_check": None if r.ok else r.failed.to_dict(),
                    "process_peak_mib": _mib(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss),
                    "verify_workers_peak_mib": _mib(
                        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
                    ),
                }
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=list(DEFAULT))
    ap.add_argument("--resolution", type=float, default=None, help="default: the scenario's")
    ap.add_argument("--time-budget", type=float, default=300.0, help="proof seconds per scene")
    ap.add_argument("--threads", type=int, default=2, help="Numba threads of the prover")
    ap.add_argument("--workers", type=int, default=2, help="verifier processes")
    ap.add_argument("--no-verify", action="store_true")
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:  # a child: one scenario, the row as JSON on stdout's last line
        print(json.dumps(one(args.scenarios[0], args)))
        return 0
    from _common import stamp, write_result

    rows = []
    for name in args.scenarios:
        cmd = [sys.executable, __file__, name, "--one", "--time-budget", str(args.time_budget)]
        cmd += ["--threads", str(args.threads), "--workers", str(args.workers)]
        if args.resolution:
            cmd += ["--resolution", str(args.resolution)]
        if args.no_verify:
            cmd.append("--no-verify")
        out = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if out.returncode != 0:
            print(f"{name}: failed\n{out.stderr[-2000:]}", file=sys.stderr)
            continue
        row = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append(row)
        label = Path(name).stem if name.endswith(".yaml") else name
        line = f"{label:18s} proven={row['proven']!s:5s} prove {row['prove_s']:6.1f} s"
        if "verify_s" in row:
            line += (
                f"  verify {row['verify_s']:6.1f} s ({row['verify_over_prove']:.2f}x) "
                f"ok={row['verified']}  file {row['file_mb'] * 1e3:.0f} kB"
            )
        if not row["proven"]:
            line += f"  ({row['failed']})"
        print(line, flush=True)
    out = write_result(
        "proofs",
        {
            "threads": args.threads,
            "verify_workers": args.workers,
            "time_budget_s": args.time_budget,
            "rows": rows,
            "stamp": stamp(),
        },
    )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
