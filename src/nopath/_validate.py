"""Input validation shared by the public entry points: vectors and YAML/JSON files.

Every failure is a :class:`nopath.InputError` whose message names the argument (or the file)
and what was wrong with it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from nopath.errors import InputError


def finite_number(x) -> bool:
    """True for an int or float (not a bool) that is finite as a float: ``10**400`` is not (it
    has no float), nor NaN or an infinity. Never raises."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return False
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def as_vector(name: str, value, d: int | None = None) -> np.ndarray:
    """``value`` as a finite 1-D float64 array, of length ``d`` when given."""
    if value is None:
        raise InputError(f"{name} is required")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {value!r}") from None
    if arr.ndim != 1:
        raise InputError(f"{name} must be a 1-D sequence of numbers, got shape {arr.shape}")
    if d is not None and arr.shape[0] != d:
        raise InputError(f"{name} must have {d} entries (one per joint), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def as_points(name: str, value) -> np.ndarray:
    """``value`` as a finite (K, d) float64 array of configurations."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a (K, d) array of numbers, got {value!r}") from None
    if arr.ndim != 2 or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be a finite (K, d) array, got shape {arr.shape}")
    return arr


def read_mapping_file(path: str | Path, what: str) -> object:
    """Parse a ``.yaml``/``.yml`` (pyyaml, safe loader) or ``.json`` file; ``what`` names it."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".yaml", ".yml", ".json"):
        raise InputError(f"{path}: {what} file must end in .yaml, .yml or .json")
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what} file ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: {what} file is not UTF-8 text") from None
    if suffix == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"{path}: JSON syntax error: {exc}") from None
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_error_words(exc)}") from None


def yaml_error_words(exc) -> str:
    """A YAML parse error as one line that names the line and column (1-based), without
    PyYAML's ``"<unicode string>"`` stand-in for the file."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or " ".join(str(exc).split())
    context = getattr(exc, "context", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    extra = f" ({context})" if context else ""
    return f"YAML syntax error at {where}{problem}{extra}"
