"""Shared helpers for benchmarks: machine/version stamps and JSON result files.

Benchmarks write one JSON file per run under ``benchmarks/results/`` (ignored by git) holding the
measured figures with units, the hardware, thread count and package versions, so that a number
is never separated from the machine that produced it.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import sys
from pathlib import Path

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _versions() -> dict[str, str]:
    out: dict[str, str] = {"python": sys.version.split()[0]}
    for name in ("nopath", "numpy", "numba", "llvmlite", "scipy", "coal", "pinocchio", "ompl"):
        mod = sys.modules.get(name)
        if mod is None:
            continue
        out[name] = str(getattr(mod, "__version__", "unknown"))
    return out


def stamp(threads: int | None = None) -> dict:
    """Machine and software stamp for a benchmark result (call after importing what you time)."""
    try:
        import numba

        nb_threads = numba.get_num_threads()
    except Exception:  # pragma: no cover - numba is a hard dependency
        nb_threads = None
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "threads": threads if threads is not None else nb_threads,
        "platform": platform.platform(),
        "versions": _versions(),
    }


def write_result(name: str, payload: dict, out_dir: Path | None = None) -> Path:
    """Write ``payload`` (plus a stamp if missing) to ``<out_dir>/<name>-<timestamp>.json``."""
    out_dir = Path(out_dir) if out_dir is not None else RESULTS_DIR
    out_dir.mkdir(parents=True, exist_ok=True)
    payload = dict(payload)
    payload.setdefault("stamp", stamp())
    ts = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    path = out_dir / f"{name}-{ts}.json"
    path.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n")
    return path
