"""Names of joint-limit faces, as culprits and removal candidates: ``limit:<joint>:lower`` and
``limit:<joint>:upper`` (one convention for attribution, explain, adjust, reports and views)."""

from __future__ import annotations

PREFIX = "limit:"


def limit_name(joint: str, side: str) -> str:
    """The culprit name of a joint-limit face: ``limit:<joint>:lower`` or ``...:upper``."""
    return f"{PREFIX}{joint}:{side}"


def parse_limit(name: str) -> tuple[str, str] | None:
    """(joint, side) of a joint-limit culprit name, or None for any other name."""
    if not str(name).startswith(PREFIX):
        return None
    joint, _, side = str(name)[len(PREFIX) :].rpartition(":")
    return (joint, side) if joint and side in ("lower", "upper") else None


def is_limit(name: str) -> bool:
    """True for a joint-limit face name (``limit:...``), False for an obstacle."""
    return parse_limit(name) is not None


def limit_words(name: str) -> str:
    """``shoulder_pitch upper`` for ``limit:shoulder_pitch:upper`` (the name itself otherwise)."""
    p = parse_limit(name)
    return f"{p[0]} {p[1]}" if p else str(name)
