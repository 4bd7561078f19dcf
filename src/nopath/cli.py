"""The ``nopath`` command line: thin argument parsing over the public API.

Every user mistake becomes one line on stderr and exit status 2 (never a traceback).
"""

from __future__ import annotations

import argparse
import sys

from nopath import __version__
from nopath.errors import InputError


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="nopath",
        description=(
            "Certify that a robot arm cannot reach a goal configuration without collision, "
            "and name the obstacles that cause it."
        ),
    )
    parser.add_argument("--version", action="version", version=f"nopath {__version__}")
    parser.add_subparsers(dest="command", metavar="COMMAND")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nopath`` console script; returns the process exit status."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.handler(args)
    except InputError as exc:
        print(f"nopath: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
