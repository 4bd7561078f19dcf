"""Table I of the paper, measured here: ``nopath bench`` with results in ``benchmarks/results/``.

Same arguments as ``nopath bench`` (see ``nopath.bench``); writes ``table1.json`` (figures with
units, machine and version stamp) and ``table1.md`` (our columns beside the paper's).

    .venv/bin/python benchmarks/table1.py 4dof-link2 4dof-link3 --trials 3 --threads 2
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from nopath.cli.bench import add_bench_arguments, run_bench_command
from nopath.errors import InputError

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(
        prog="table1.py", description="The paper's Table I, measured on this machine."
    )
    add_bench_arguments(parser)
    parser.set_defaults(out=str(RESULTS_DIR))
    args = parser.parse_args(argv)
    args.command_line = shlex.join(["python", "benchmarks/table1.py", *argv])
    try:
        return run_bench_command(args)
    except InputError as exc:
        print(f"table1.py: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
