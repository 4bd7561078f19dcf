"""Many queries, many machines: one trace of a scene's obstacle boundary answers many (start,
goal) queries (:func:`certify_many`, :class:`TraceCache`), serially or on a Dask cluster
(``nopath batch``)."""

from nopath.batch.api import WITNESS_POLICIES, certify_many, iter_certify, random_free_pairs
from nopath.batch.cache import CacheStats, TraceCache

__all__ = [
    "WITNESS_POLICIES",
    "CacheStats",
    "TraceCache",
    "certify_many",
    "iter_certify",
    "random_free_pairs",
]
