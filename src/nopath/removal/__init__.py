"""Actionable answers: the smallest obstacle sets whose removal restores a path, each claim
with its evidence (:func:`explain`), and how much one obstacle must move or one limit widen
(:func:`adjust`)."""

from nopath.removal.adjust import AdjustConfig, Adjustment, Bracket, adjust
from nopath.removal.explain import STATUSES, ExplainConfig, Explanation, RemovalClaim, explain

__all__ = [
    "STATUSES",
    "AdjustConfig",
    "Adjustment",
    "Bracket",
    "ExplainConfig",
    "Explanation",
    "RemovalClaim",
    "adjust",
    "explain",
]
