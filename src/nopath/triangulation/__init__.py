"""The Coxeter triangulation and the frontier tracer of an implicit hypersurface.

Knows nothing about robots: it traces the zero set of any ``fn(Q) -> values | (values, ids)``.
"""

from nopath.triangulation.lattice import Lattice, LatticeBox
from nopath.triangulation.trace import (
    LayerStats,
    TraceConfig,
    TracedComponent,
    TraceProgress,
    TraceResult,
    trace_components,
)

__all__ = [
    "Lattice",
    "LatticeBox",
    "LayerStats",
    "TraceConfig",
    "TraceProgress",
    "TraceResult",
    "TracedComponent",
    "trace_components",
]
