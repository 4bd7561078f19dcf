"""Scale-out on Dask (the ``dask`` extra: ``pip install 'nopath[dask]'``).

The queries of a scene are cut into chunks of consecutive queries, one Dask task each. A task
runs :func:`answer_chunk` on a worker: the worker loads the scenario once, keeps its own
:class:`~nopath.batch.cache.TraceCache` for it (per worker, per scenario), and answers its
chunks with it, so every worker traces each component it meets once and reuses it for every
later chunk of that scene. A task that fails is retried (``retries``, Dask's own; a task lost
with its worker is rescheduled by Dask as well). Each answer is :func:`~nopath.batch.runner.
answer`, as in a serial run: the same certificates.

Each worker process runs one chunk at a time (nopath's kernels use the cores themselves), so
start workers with one thread each and as many processes as there are cores to fill.
``distributed`` is imported only when a cluster is asked for.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence

from nopath._optional import require
from nopath.batch.cache import TraceCache
from nopath.batch.queries import Query
from nopath.batch.runner import BatchOptions, answer
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.scenarios import load_scenario

#: The optional dependency group that brings ``distributed``.
EXTRA = "dask"

#: Most queries in one task when the chunk size is chosen automatically.
MAX_CHUNK = 100


class BatchError(RuntimeError):
    """A batch could not finish on the cluster (a task failed after its retries, or the
    scheduler could not be reached); the message says which queries and why."""


def require_distributed():
    """The ``distributed`` module, or an InputError naming the extra to install."""
    return require("distributed", EXTRA, "--dask and --workers")


@contextlib.contextmanager
def dask_client(address: str | None = None, workers: int | None = None) -> Iterator:
    """A ``distributed.Client`` of the scheduler at ``address``, or of a local cluster of
    ``workers`` processes (one thread each) made and closed here."""
    distributed = require_distributed()
    if (address is None) == (workers is None):
        raise InputError("give either a scheduler address or a number of local workers")
    if address is not None:
        try:
            client = distributed.Client(address, timeout=30)
        except (OSError, TimeoutError) as exc:
            raise BatchError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"--workers must be an integer >= 1, got {workers!r}")
    cluster = distributed.LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


# ---------------------------------------------------------------------------- on a worker
_STATE: dict[tuple, tuple[Problem, TraceCache]] = {}
_RUN_LOCK = threading.Lock()


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return "local"


def answer_chunk(scenario: str, options: BatchOptions, queries: Sequence[Query]) -> list:
    """Answer a chunk of queries on a worker: ``[(id, result record), ...]`` in order. The
    worker's problem and trace cache for ``scenario`` are made on its first chunk and kept."""
    key = (_worker_name(), scenario)
    with _RUN_LOCK:
        state = _STATE.get(key)
        if state is None:
            problem = load_scenario(scenario).problem()
            cache = TraceCache()
            cache.bind(problem)
            state = _STATE[key] = (problem, cache)
        problem, cache = state
        return [(q.id, answer(problem, cache, options, q)) for q in queries]


# ---------------------------------------------------------------------------- on the client
def chunk_size(n_queries: int, threads: int) -> int:
    """Queries per task: about four tasks per worker thread, at most :data:`MAX_CHUNK`."""
    return max(1, min(MAX_CHUNK, math.ceil(n_queries / (4 * max(1, threads)))))


def run_dask(
    scenario: str,
    queries: Sequence[Query],
    options: BatchOptions,
    client,
    emit: Callable[[Query, dict], None],
    *,
    chunk: int | None = None,
    retries: int = 2,
) -> None:
    """Answer ``queries`` of ``scenario`` (a built-in name or a path the workers can read) on
    the cluster of ``client``; ``emit(query, record)`` for each, chunk by chunk as the tasks
    finish (lines of one chunk in order)."""
    distributed = require_distributed()
    queries = list(queries)
    if not queries:
        return
    if chunk is None:
        chunk = chunk_size(len(queries), sum(client.nthreads().values()))
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InputError(f"chunk must be an integer >= 1, got {chunk!r}")
    parts = [queries[i : i + chunk] for i in range(0, len(queries), chunk)]
    tag = uuid.uuid4().hex[:8]
    futures = {
        client.submit(
            answer_chunk,
            scenario,
            options,
            part,
            key=f"nopath-batch-{tag}-{i}",
            retries=retries,
            pure=False,
        ): part
        for i, part in enumerate(parts)
    }
    by_id = {q.id: q for q in queries}
    try:
        for fut in distributed.as_completed(list(futures)):
            part = futures[fut]
            try:
                out = fut.result()
            except Exception as exc:
                raise BatchError(
                    f"queries {part[0].id!r} to {part[-1].id!r} failed on the cluster after "
                    f"{retries} retries: {type(exc).__name__}: {exc}"
                ) from None
            for qid, rec in out:
                emit(by_id[qid], rec)
    finally:
        client.cancel(list(futures))
