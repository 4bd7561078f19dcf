"""``nopath verify PROOF``: re-check an exported proof independently (coal, own geometry)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from nopath.errors import InputError
from nopath.proof.verify import VerifyReport, verify_proof


def add_verify_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("proof", metavar="PROOF", help="a proof file (nopath certify --proof)")
    parser.add_argument(
        "--scenario",
        metavar="SCENARIO",
        default=None,
        help="built-in name or scenario file the proof is about (default: the one the file names)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="processes that check the cover (default: the machine's cores, at most 8)",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def format_report(report: VerifyReport, path: str) -> str:
    """The verdict first, then each check, then what the verification trusts."""
    lines = []
    model = ", ".join(f"{k}={v}" for k, v in sorted(report.model.items())) or "-"
    if report.ok:
        lines.append(
            f"PROOF HOLDS: no collision-free path from start to goal in {report.scenario}, "
            "at any resolution."
        )
    else:
        bad = report.failed
        lines.append(f"PROOF DOES NOT HOLD ({bad.name}): {bad.detail}")
    lines += ["", f"Checks of {path}"]
    for c in report.checks:
        lines.append(f"  {'ok  ' if c.ok else 'FAIL'} {c.name:<8s} {c.detail}")
    worst = "-" if report.worst_bound != report.worst_bound else f"{report.worst_bound:+.4g} m"
    lines += [
        f"  cells           {report.cells} (worst upper bound of the signed distance {worst})",
        f"  model           {model}; {report.pairs} configuration-dependent pairs",
        f"  time            {report.seconds:.1f} s, coal {report.coal_version}",
        "",
        "Independent of nopath's tracer, prover and geometry kernels: the lattice, the "
        "refinement, forward kinematics and lever arms are recomputed here and every distance "
        "comes from coal. It trusts coal's signed distances and the scenario file: the claim "
        "is about that robot, scene and collision model, nothing else.",
    ]
    return "\n".join(lines)


def run_verify_command(args) -> int:
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    quiet = args.quiet or args.json
    workers = args.workers if args.workers is not None else min(8, os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    report = verify_proof(
        args.proof, args.scenario, progress=None if quiet else progress, workers=workers
    )
    if args.json:
        print(json.dumps(report.to_dict(), indent=1))
    else:
        print(format_report(report, args.proof))
    return 0 if report.ok else 1
