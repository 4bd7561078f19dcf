"""Why a certificate is ``unknown``: every reason, with what it means for the arm.

``Certificate.incomplete`` is one of these codes (or None). Codes are part of the public API
(tools and tests check codes, never the English); :data:`UNKNOWN_REASONS` gives each its
meaning and the report prints it. The three budget codes are the tracer's own stop reasons
(``TraceResult.incomplete``), passed through unchanged.
"""

from __future__ import annotations

MAX_EDGES = "max_edges"
MAX_SECONDS = "max_seconds"
MAX_MEMORY = "max_memory"
UNATTRIBUTED_CROSSINGS = "unattributed_crossings"
ENDPOINT_WITHIN_ONE_CELL = "endpoint_within_one_cell"
SAMPLED_PARITY_UNCONFIRMED = "sampled_parity_unconfirmed"
CONTINUOUS_JOINT_WRAP = "continuous_joint_wrap"

#: Every reason a certificate can be ``unknown``, with its meaning.
UNKNOWN_REASONS: dict[str, str] = {
    MAX_EDGES: (
        "the tracing budget of crossing edges (max_edges) ran out before the traced obstacle "
        "boundary was complete"
    ),
    MAX_SECONDS: (
        "the tracing time budget (max_seconds) ran out before the traced obstacle boundary "
        "was complete"
    ),
    MAX_MEMORY: (
        "tracing stopped before its next allocation would pass the memory budget (max_memory_bytes)"
    ),
    UNATTRIBUTED_CROSSINGS: (
        "a crossing of the start-goal segment (or of a loop round a continuous joint) lies in "
        "a lattice cell with no traced boundary edge, so it belongs to no traced component"
    ),
    ENDPOINT_WITHIN_ONE_CELL: (
        "the start or goal configuration lies within one lattice cell of an obstacle and no "
        "verified free segment joins it to a free lattice vertex, so parity cannot be counted"
    ),
    SAMPLED_PARITY_UNCONFIRMED: (
        "the paper's sampled parity says start and goal are separated, but the "
        "piecewise-linear parity that decides verdicts does not confirm it"
    ),
    CONTINUOUS_JOINT_WRAP: (
        "the separating boundary reaches the cut of a continuous joint or is crossed an odd "
        "number of times by a loop round one: the arm may get round the other way"
    ),
}


def check_reason(reason: str | None) -> str | None:
    """``reason`` itself when it is None or a code of :data:`UNKNOWN_REASONS`; ValueError
    otherwise (a reason without a meaning is a bug, not a user error)."""
    if reason is not None and reason not in UNKNOWN_REASONS:
        raise ValueError(
            f"unknown-verdict reason {reason!r} is not in nopath.certificate.reasons "
            f"(known: {', '.join(UNKNOWN_REASONS)})"
        )
    return reason


def meaning(reason: str) -> str:
    """The one-line meaning of a reason code (ValueError for a code not in the registry)."""
    check_reason(reason)
    return UNKNOWN_REASONS[reason]
