"""Running a batch of queries of one scenario: in this process, or on a Dask cluster.

Both ways answer each query with :func:`answer` (one certification with the scene's trace
cache), so their results are the same certificates; only the order in which lines arrive and
the work counts (``fn_evals``, timings) depend on which process traced what.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from nopath.batch.api import batch_config
from nopath.batch.cache import TraceCache
from nopath.batch.queries import Query, result_record
from nopath.certificate import CertifyConfig, certify_problem
from nopath.cspace.problem import Problem


@dataclass(frozen=True)
class BatchOptions:
    """How every query of a batch is certified (the same on every worker)."""

    resolution: float | None = None
    """Lattice resolution (None: the scenario's)."""
    rays: int | None = 0
    """Ray seeds per inside midpoint (0: none; they only add parallel fronts)."""
    seed: int = 0
    """Lattice offset (and ray) seed."""
    witness: str = "never"
    """Witness policy (:data:`nopath.batch.WITNESS_POLICIES`)."""
    config: CertifyConfig = field(default_factory=CertifyConfig)
    """Budgets and the witness budget per query."""
    after: Callable[[Problem, object], dict] | None = None
    """Called as ``after(problem, certificate)`` for every certified query (``problem`` with
    the query's endpoints); the keys of its dict join the result line (``nopath batch
    --explain``). None: nothing. Must pickle to run on Dask."""

    def __post_init__(self) -> None:
        batch_config(self.config, self.witness)  # InputError for a bad policy or stream


def answer(problem: Problem, cache: TraceCache, options: BatchOptions, query: Query) -> dict:
    """The result line of one query: its certificate (``problem`` with the query's endpoints,
    the trace stage from ``cache``) with its id."""
    cfg = batch_config(options.config, options.witness)
    problem = problem.with_endpoints(query.start, query.goal)
    cert = certify_problem(
        problem,
        options.resolution,
        options.rays,
        options.seed,
        cfg,
        tracer=cache,
    )
    record = result_record(query.id, cert)
    if options.after is not None:
        record.update(options.after(problem, cert))
    return record


def run_serial(
    problem: Problem,
    queries: Iterable[Query],
    options: BatchOptions,
    emit: Callable[[Query, dict], None],
    cache: TraceCache | None = None,
) -> TraceCache:
    """Answer the queries in order in this process, ``emit(query, record)`` after each one;
    returns the cache (made here unless given)."""
    cache = TraceCache() if cache is None else cache
    cache.bind(problem)
    for q in queries:
        emit(q, answer(problem, cache, options, q))
    return cache
