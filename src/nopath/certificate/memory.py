"""The process's peak resident memory per stage of a certification.

On Linux the kernel keeps the resident set's high-water mark (``VmHWM`` in
``/proc/self/status``), and writing ``5`` to ``/proc/self/clear_refs`` resets it to the current
resident set. :class:`StageMemory` resets it before a stage and reads it after, so each stage
gets its own peak (method ``"per_stage"``). Where the reset is not possible (another OS, a
``/proc`` that refuses the write), it reads ``resource.getrusage``'s ``ru_maxrss`` after each
stage instead: the process's peak since it started, so a stage's value is an upper bound that
includes every earlier stage (method ``"cumulative"``).

The reset is process-wide: after a certification, ``VmHWM``, ``ru_maxrss`` (and so
``/usr/bin/time -v``) report the peak since the last reset, not since the process started. The
``process`` entry keeps the peak seen since the first measurement in this process (the
high-water mark read before the first reset covers the process's life up to then). Two
certifications running at once in threads of one process reset each other's marks; their
per-stage figures are then lower bounds.
"""

from __future__ import annotations

import sys
import threading
from dataclasses import dataclass, field

PER_STAGE = "per_stage"
CUMULATIVE = "cumulative"
UNAVAILABLE = "unavailable"

#: What each method means, as the report says it.
METHODS: dict[str, str] = {
    PER_STAGE: "per stage: high-water mark reset before each",
    CUMULATIVE: "cumulative: the process's peak up to the end of each stage, no reset here",
    UNAVAILABLE: "the resident memory cannot be read on this system",
}

_STATUS = "/proc/self/status"
_CLEAR_REFS = "/proc/self/clear_refs"
_LOCK = threading.Lock()
_seen = [0]  # the largest peak read in this process (survives the resets)


@dataclass(frozen=True)
class PeakMemory:
    """Peak resident set size per stage of one certification."""

    method: str
    """How the peaks were measured: a key of :data:`METHODS`."""
    bytes: dict[str, int] = field(default_factory=dict)
    """Peak resident bytes per stage (the keys of ``Certificate.timings`` that ran), ``total``
    (the certification's peak) and ``process`` (the process's peak so far); empty when
    ``method`` is ``"unavailable"``."""

    def to_dict(self) -> dict:
        return {"method": self.method, "bytes": {k: int(v) for k, v in self.bytes.items()}}


def _vm_hwm() -> int | None:
    """``VmHWM`` in bytes, or None when it cannot be read."""
    try:
        with open(_STATUS) as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _reset() -> bool:
    """Reset the high-water mark to the current resident set; False when not possible."""
    try:
        with open(_CLEAR_REFS, "w") as fh:
            fh.write("5")
    except OSError:
        return False
    return True


def _max_rss() -> int | None:
    """``ru_maxrss`` in bytes (kilobytes on Linux, bytes on macOS), None without ``resource``."""
    try:
        import resource
    except ImportError:
        return None
    peak = int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    return peak if sys.platform == "darwin" else peak * 1024


def _pick_method() -> str:
    """Try the reset (the mark read before it is kept as the process's peak so far)."""
    hwm = _vm_hwm()
    if hwm is not None:
        with _LOCK:
            _seen[0] = max(_seen[0], hwm)
        if _reset():
            return PER_STAGE
    return CUMULATIVE if _max_rss() is not None else UNAVAILABLE


class StageMemory:
    """Measures the peak resident memory of the stages of one certification.

    ``begin()`` before a stage, ``end(name)`` after it; a stage measured twice keeps the larger
    peak. Between stages, whatever ran is counted in ``total`` only.
    """

    def __init__(self, method: str | None = None):
        self.method = method or _pick_method()
        self.peaks: dict[str, int] = {}
        self.total = 0

    def _read(self) -> int:
        """The current mark (bytes), folded into ``total`` and the process's peak."""
        if self.method == PER_STAGE:
            v = _vm_hwm()
        elif self.method == CUMULATIVE:
            v = _max_rss()
        else:
            v = None
        v = int(v or 0)
        self.total = max(self.total, v)
        with _LOCK:
            _seen[0] = max(_seen[0], v)
        return v

    def begin(self) -> None:
        """Start a stage: count what ran since the last stage, then reset the mark."""
        self._read()
        if self.method == PER_STAGE and not _reset():
            self.method = CUMULATIVE  # cannot happen after a first success; stay honest
            self.peaks.clear()

    def end(self, stage: str) -> None:
        """End ``stage``: its peak is the mark now."""
        v = self._read()
        if self.method != UNAVAILABLE:
            self.peaks[stage] = max(self.peaks.get(stage, 0), v)

    def result(self) -> PeakMemory:
        """The peaks so far, with ``total`` and ``process``."""
        self._read()
        if self.method == UNAVAILABLE:
            return PeakMemory(UNAVAILABLE)
        with _LOCK:
            process = _seen[0]
        return PeakMemory(self.method, {**self.peaks, "total": self.total, "process": process})
