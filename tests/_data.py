"""The helper modules of ``tests/data`` (not a package: loaded from their files), shared by the
test modules: ``ORACLE`` (coal in a fresh interpreter) and ``PROOFS`` (the second oracle)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"


def load(name: str):
    """The module ``tests/data/<name>.py``."""
    spec = importlib.util.spec_from_file_location(name, DATA / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


ORACLE = load("coal_oracle")
PROOFS = load("proofs")
