"""Calling a configuration-space function: one normal form for its answer."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Fn = Callable[[np.ndarray], object]


def evaluate(fn: Fn, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Call ``fn`` on ``Q`` (N, d) and normalise its answer to ``(values (N,), ids (N,) int64)``.

    ``fn`` may return values alone (ids are then -1) or a ``(values, ids)`` pair.
    """
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    out = fn(Q)
    if isinstance(out, tuple):
        values, ids = out
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    else:
        values = np.asarray(out, dtype=np.float64).reshape(-1)
        ids = np.full(values.shape, -1, dtype=np.int64)
    if values.shape[0] != Q.shape[0] or ids.shape[0] != Q.shape[0]:
        raise ValueError(
            f"fn returned {values.shape[0]} values for {Q.shape[0]} configurations; "
            "it must return one value per row of Q"
        )
    return values, ids
