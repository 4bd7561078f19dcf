"""Shared helpers for benchmarks: machine/version stamps and JSON result files.

Benchmarks write one JSON file per run under ``benchmarks/results/`` (ignored by git) holding the
measured figures with units, the hardware, thread count and package versions, so that a number
is never separated from the machine that produced it.
"""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path

from nopath.bench.table1 import stamp  # the one machine/version stamp (also used by `nopath bench`)

__all__ = ["RESULTS_DIR", "stamp", "write_result"]

RESULTS_DIR = Path(__file__).resolve().parent / "results"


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
