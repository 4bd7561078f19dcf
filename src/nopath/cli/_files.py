"""Output files of the commands: refused before any work when they cannot be written."""

from __future__ import annotations

import os
from pathlib import Path

from nopath.errors import InputError


def check_output(flag: str, path: str) -> None:
    """Refuse, before any work, an output file that cannot be written: InputError naming the
    flag (a folder given as the file, a missing or read-only folder)."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{flag}: {path} is a folder; give a file name")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(f"{flag}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(f"{flag}: folder {folder} is not writable")
