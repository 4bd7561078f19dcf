"""Frontier tracing of the zero set of ``fn`` over the Coxeter triangulation (paper, Alg. 2–3).

Multi-source breadth-first search over *crossing edges* (``docs/architecture.md`` §3): two
crossing edges are adjacent iff they share a triangle. Each seed locates its simplex; that
simplex's crossing edges form layer 0 under the seed's label. Layer ``k+1`` is every crossing
edge adjacent to layer ``k`` that is not in layers ``k−1`` or ``k`` (the reduced visited set: in
a BFS, neighbours of layer ``k`` lie in layers ``k−1..k+1``), so memory follows the frontier,
not the manifold. When two searches meet on an edge (or an edge finds a visited neighbour under
another label) their labels are united (union-find over seed indices).

Domain rule: a vertex is in the box iff its Cartesian point lies in the closed box
``[lower, upper]``; an edge is traced iff both endpoints are in the box. ``fn`` is never
evaluated outside the box. A triangle of a traced edge whose third vertex lies outside the box
always has a crossing edge leaving the box (sign rule), so that is what sets
``reaches_boundary``, and the faces of the box that vertex lies beyond set
``TracedComponent.faces``.

Who does what: :mod:`nopath.triangulation.driver` holds the frontier policy (layers, focus,
early stop, budgets, progress); a backend (:mod:`nopath.triangulation.backend`, chosen by
``TraceConfig.backend``) does the array work behind a typed protocol. The default backend
(``"numba"``) batches every layer in compiled passes and expands a large layer in chunks of at
most ``TraceConfig.layer_chunk_slots`` triangles, with the budgets checked between chunks;
chunking does not change the result. ``"reference"`` does the same in plain NumPy, slowly.

With ``TraceConfig.focus`` the search is best-first instead: found edges wait in a pool
(:mod:`nopath.triangulation._focus`) and each layer expands the part nearest to the targets; a
pool that drains gives the same edges, components and unions (only the order differs).
"""

from __future__ import annotations

import time

import numpy as np

from nopath.errors import InputError
from nopath.triangulation import backends as _backends  # noqa: F401 (registers the built-in backends)
from nopath.triangulation.backend import create_backend
from nopath.triangulation.driver import drive
from nopath.triangulation.lattice import Lattice, LatticeBox
from nopath.triangulation.results import (
    LayerStats,
    TraceConfig,
    TracedComponent,
    TraceProgress,
    TraceResult,
    default_max_memory_bytes,
    physical_memory_bytes,
)

__all__ = [
    "LayerStats",
    "TraceConfig",
    "TraceProgress",
    "TraceResult",
    "TracedComponent",
    "default_max_memory_bytes",
    "physical_memory_bytes",
    "trace_components",
]


def trace_components(
    fn, lattice: Lattice, lower, upper, seeds, config: TraceConfig | None = None
) -> TraceResult:
    """Trace the zero-set components of ``fn`` reached from ``seeds`` inside ``[lower, upper]``.

    ``fn(Q)`` takes (N, d) float64 configurations and returns (N,) float64 values, or a pair
    (values (N,), obstacle_ids (N,) int). A vertex is inside iff ``f <= 0``. ``seeds`` is
    (K, d), typically points on or near the zero set. Same inputs give an identical result
    (whatever ``TraceConfig.backend`` does the array work). A budget (``max_edges``,
    ``max_seconds``, ``max_memory_bytes``) that runs out stops the trace cleanly with
    ``incomplete`` set; the components then hold what was traced.
    """
    t0 = time.perf_counter()
    cfg = config if config is not None else TraceConfig()
    if not isinstance(lattice, Lattice):
        raise InputError(f"lattice must be a nopath.triangulation.Lattice, got {type(lattice)!r}")
    box = LatticeBox.create(lattice, lower, upper)
    seeds = np.asarray(seeds, dtype=np.float64)
    if seeds.ndim != 2 or seeds.shape[1] != lattice.dim:
        raise InputError(f"seeds must have shape (K, {lattice.dim}), got {seeds.shape}")
    if not np.all(np.isfinite(seeds)):
        raise InputError("seeds must be finite")
    if seeds.shape[0] >= 1 << 31:  # labels share an int64 with the layer in the visited table
        raise InputError(f"at most 2^31 - 1 seeds, got {seeds.shape[0]}")
    backend = create_backend(cfg.backend, fn, lattice, box, cfg, seeds.shape[0])
    return drive(backend, seeds, cfg, t0)
