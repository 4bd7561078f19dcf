"""Actionable answers: the smallest obstacle sets whose removal restores a path, each claim
with its evidence (:func:`explain`)."""

from nopath.removal.explain import STATUSES, ExplainConfig, Explanation, RemovalClaim, explain

__all__ = ["STATUSES", "ExplainConfig", "Explanation", "RemovalClaim", "explain"]
