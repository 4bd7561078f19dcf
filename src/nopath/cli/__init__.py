"""The ``nopath`` command line: argument parsing, text reports and files over the public API."""

from nopath.cli.main import main

__all__ = ["main"]
