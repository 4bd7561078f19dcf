"""Files written whole or not at all: :func:`atomic_path`."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; write there. On a normal exit it is renamed to
    ``path`` (atomic on one file system), on an error or a kill it never becomes ``path``, so a
    half-written file never looks complete. The temporary file is removed if it is left."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, p)
    finally:
        if tmp.exists():
            tmp.unlink()
