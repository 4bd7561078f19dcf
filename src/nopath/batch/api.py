"""Many queries of one scene: :func:`certify_many` traces each boundary component once.

Each query runs the certification pipeline of :func:`nopath.certify` stage by stage (segment,
domain, parity walks with free anchors and loops round continuous joints, attribution,
verdict), on ``problem.with_endpoints(start, goal)``; only the trace stage is the shared
:class:`~nopath.batch.cache.TraceCache`. A query whose walks cross only components traced
completely before is answered by parity alone; a query that crosses new ones traces them (to
completion) and the cache grows.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import numpy as np

from nopath.batch.cache import TraceCache
from nopath.certificate import Certificate, CertifyConfig, certify_problem
from nopath.cspace.evaluate import evaluate
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.scenarios import Scenario, as_problem

#: When a batch query searches a witness path (``witness=``):
#: ``"never"`` (the default) no search; ``"infeasible"`` only after an ``infeasible`` trace
#: (a verified path then wins: the separation was an artefact of the resolution);
#: ``"always"`` as :func:`nopath.certify` does (a short slice before tracing, the rest after an
#: ``infeasible`` trace, the guided search after a trace that separates nothing).
WITNESS_POLICIES = ("never", "infeasible", "always")


def batch_config(config: CertifyConfig | None, witness: str) -> CertifyConfig:
    """The per-query :class:`CertifyConfig` of a batch: ``config`` under a witness policy.

    InputError for a policy not in :data:`WITNESS_POLICIES` and for ``stream=True`` (a cached
    answer has no streamed edges).
    """
    cfg = config if config is not None else CertifyConfig()
    if not isinstance(cfg, CertifyConfig):
        raise InputError(f"config must be a nopath.CertifyConfig, got {type(cfg).__name__}")
    if witness not in WITNESS_POLICIES:
        raise InputError(f"witness must be one of {', '.join(WITNESS_POLICIES)}, got {witness!r}")
    if cfg.stream:
        raise InputError(
            "stream=True is not available in a batch (cached answers keep no streamed edges): "
            "certify that query alone"
        )
    if witness == "never":
        return dataclasses.replace(cfg, witness_time=0.0)
    if witness == "infeasible":
        return dataclasses.replace(cfg, witness_first=0.0, witness_unresolved=0.0)
    return cfg


def query_problems(problem: Problem, pairs: Iterable) -> list[Problem]:
    """``problem`` with each (start, goal) of ``pairs``, validated up front; InputError names the
    query (by index) on a bad pair or an endpoint outside the limits or in collision."""
    out = []
    for i, pair in enumerate(pairs):
        try:
            start, goal = pair
        except (TypeError, ValueError):
            raise InputError(f"query {i}: expected a (start, goal) pair, got {pair!r}") from None
        try:
            out.append(problem.with_endpoints(start, goal))
        except InputError as exc:
            raise InputError(f"query {i}: {exc}") from None
    return out


def iter_certify(
    problem: Problem | Scenario | str | Path,
    pairs: Iterable,
    resolution: float | None = None,
    rays: int | None = 0,
    seed: int = 0,
    config: CertifyConfig | None = None,
    *,
    witness: str = "never",
    cache: TraceCache | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[Certificate]:
    """:func:`certify_many`, one certificate at a time (every pair is validated first)."""
    prob = as_problem(problem)
    cfg = batch_config(config, witness)
    cache = TraceCache() if cache is None else cache
    if not isinstance(cache, TraceCache):
        raise InputError(f"cache must be a nopath.TraceCache, got {type(cache).__name__}")
    cache.bind(prob)
    queries = query_problems(prob, pairs)
    return _run(queries, resolution, rays, seed, cfg, cache, progress)


def _run(queries, resolution, rays, seed, cfg, cache, progress) -> Iterator[Certificate]:
    n = len(queries)
    for i, q in enumerate(queries):
        yield certify_problem(q, resolution, rays, seed, cfg, tracer=cache)
        if progress is not None:
            progress(i + 1, n)


def certify_many(
    problem: Problem | Scenario | str | Path,
    pairs: Iterable,
    resolution: float | None = None,
    rays: int | None = 0,
    seed: int = 0,
    config: CertifyConfig | None = None,
    *,
    witness: str = "never",
    cache: TraceCache | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[Certificate]:
    """Certify many (start, goal) pairs of one scene; one :class:`Certificate` per pair, in order.

    The obstacle boundary is traced once and shared (:class:`~nopath.batch.cache.TraceCache`):
    each verdict and its culprits are those of ``nopath.certify(problem.with_endpoints(start,
    goal), ...)`` with the same resolution and seed and ``settle=False`` whenever that call's
    trace is not cut by a budget (budgets bound each query's *new* tracing here). With its
    default ``settle=True`` a separate call gives the same verdict and a subset of the culprits
    (those of the first whole separating component).

    Args:
        problem: a :class:`~nopath.cspace.Problem`, a scenario, a built-in name or a file.
        pairs: (start, goal) configurations, each a sequence of one number per joint; all are
            validated before any work (InputError naming the query).
        resolution, seed: as in :func:`nopath.certify` (one lattice for every query).
        rays: ray seeds per inside midpoint; default 0 (ray seeds only add parallel fronts,
            and in a batch they would trace components no segment crosses). None: the
            problem's own.
        config: further options (:class:`~nopath.CertifyConfig`); ``early_stop`` and ``settle``
            are not used (a component is traced to completion so later queries can reuse it) and
            ``stream`` must be off.
        witness: when to search a witness path (:data:`WITNESS_POLICIES`); default
            ``"never"``. ``config.witness_time`` is the budget per query.
        cache: a :class:`~nopath.batch.cache.TraceCache` to reuse across calls (the same
            obstacle region); default a new one.
        progress: called as ``progress(done, total)`` after each query.
    """
    return list(
        iter_certify(
            problem,
            pairs,
            resolution,
            rays,
            seed,
            config,
            witness=witness,
            cache=cache,
            progress=progress,
        )
    )


def random_free_pairs(problem: Problem, n: int, seed: int = 0) -> list[tuple]:
    """``n`` (start, goal) pairs drawn uniformly in the joint box with both ends free (fn > 0);
    for benchmarks and tests."""
    rng = np.random.default_rng(seed)
    d = problem.dim
    lo, hi = problem.lower, problem.upper
    free: list[np.ndarray] = []
    while len(free) < 2 * n:
        Q = lo + rng.random((max(64, 4 * n), d)) * (hi - lo)
        vals, _ = evaluate(problem.fn, Q)
        free.extend(Q[vals > 0])
    return [(free[2 * i], free[2 * i + 1]) for i in range(n)]
