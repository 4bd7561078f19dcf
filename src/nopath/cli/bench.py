"""``nopath bench``: argument parsing, printing and files (the measuring is :mod:`nopath.bench`)."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from nopath.bench.table1 import (
    BenchConfig,
    format_markdown,
    run_bench,
    write_outputs,
)
from nopath.errors import InputError


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``nopath bench`` arguments to ``parser`` (see :func:`run_bench_command`)."""
    parser.add_argument(
        "scenarios",
        metavar="SCENARIO",
        nargs="*",
        help="built-in names or scenario files (default: the paper's eight and their -alt "
        "variants)",
    )
    parser.add_argument("--trials", type=int, default=5, help="warm trials per scenario (5)")
    parser.add_argument(
        "--resolution", type=float, default=None, help="lattice resolution (default: scenario's)"
    )
    parser.add_argument("--rays", type=int, default=None, help="rays (default: scenario's)")
    parser.add_argument(
        "--out", default=".", help="directory for table1.json and table1.md (default: .)"
    )
    parser.add_argument("--threads", type=int, default=None, help="numba threads")
    parser.add_argument(
        "--witness-time", type=float, default=10.0, help="witness planner budget, s (10)"
    )
    parser.add_argument("--planner", default="rrtconnect", help="witness planner (rrtconnect)")
    parser.add_argument("--svm-time", type=float, default=60.0, help="SVM-proof budget, s (60)")
    parser.add_argument(
        "--max-seconds", type=float, default=900.0, help="tracing budget per certify, s (900)"
    )
    parser.add_argument(
        "--max-edges", type=int, default=50_000_000, help="edge budget per certify (5e7)"
    )
    parser.add_argument("--no-grid", action="store_true", help="skip the dense-lattice check")
    parser.add_argument("--no-svm", action="store_true", help="skip the SVM-proof baseline")
    parser.add_argument("--no-plan", action="store_true", help="skip the witness planner")
    parser.add_argument(
        "--self-collision",
        choices=("on", "off"),
        default=None,
        help="force self-collision on or off (default: each scenario's model)",
    )


def _set_threads(threads: int | None) -> None:
    if threads is None:
        return
    import numba

    top = numba.config.NUMBA_NUM_THREADS
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= top:
        raise InputError(f"--threads must be an integer in 1..{top}, got {threads!r}")
    numba.set_num_threads(threads)


def run_bench_command(args) -> int:
    """Handler of ``nopath bench``: run, write table1.json/.md, print the table; returns 0."""
    config = BenchConfig(
        trials=args.trials,
        resolution=args.resolution,
        rays=args.rays,
        witness_time=args.witness_time,
        svm_time=args.svm_time,
        max_seconds=args.max_seconds,
        max_edges=args.max_edges,
        grid=not args.no_grid,
        svm=not args.no_svm,
        plan=not args.no_plan,
        planner=getattr(args, "planner", "rrtconnect"),
        self_collision=None
        if getattr(args, "self_collision", None) is None
        else args.self_collision == "on",
        threads=args.threads,
    )
    _set_threads(config.threads)

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    command = getattr(args, "command_line", None) or shlex.join(
        ["nopath", *sys.argv[1:]] if Path(sys.argv[0]).name == "nopath" else sys.argv
    )
    payload = run_bench(args.scenarios, config, log=log, command=command)
    jpath, mpath = write_outputs(payload, args.out)
    print(format_markdown(payload))
    log(f"wrote {jpath} and {mpath}")
    return 0
