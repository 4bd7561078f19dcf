"""Numba's compile time, counted: :class:`CompileClock` sums the seconds Numba spends compiling
while it is active (nested compiles counted once), and :func:`cold` says whether kernels have no
cache yet (a first run, which compiles them)."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterable

from numba.core import event


class CompileClock(event.Listener):
    """A context manager: ``seconds`` spent in Numba compilation inside the ``with`` block.

    Numba reports each function's compile as a start and an end event, nested for the functions
    it compiles on the way; only the outermost ones are summed, so nothing is counted twice.
    """

    def __init__(self) -> None:
        self.seconds = 0.0
        self._depth = 0
        self._t0 = 0.0
        self._lock = threading.Lock()

    def on_start(self, ev) -> None:
        with self._lock:
            if self._depth == 0:
                self._t0 = time.perf_counter()
            self._depth += 1

    def on_end(self, ev) -> None:
        with self._lock:
            self._depth = max(0, self._depth - 1)
            if self._depth == 0:
                self.seconds += time.perf_counter() - self._t0

    def __enter__(self) -> CompileClock:
        event.register("numba:compile", self)
        return self

    def __exit__(self, *exc) -> None:
        event.unregister("numba:compile", self)


def cold(dispatchers: Iterable) -> bool:
    """True when one of ``dispatchers`` (``@njit(cache=True)`` functions) has no cache index on
    disk yet: calling it compiles it (a first run, or the first after an upgrade)."""
    for d in dispatchers:
        cache = getattr(d, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
        if index is not None and not os.path.exists(index):
            return True
    return False
