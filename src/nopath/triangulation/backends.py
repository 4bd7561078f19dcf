"""The built-in tracer backends, registered by name (see :mod:`nopath.triangulation.backend`).

``"numba"`` (the default) and ``"reference"``. Another backend registers itself with
:func:`~nopath.triangulation.backend.register_backend` and is then run by the conformance suite
like these two.
"""

from __future__ import annotations

from nopath.triangulation._numba_backend import NumbaBackend
from nopath.triangulation._reference_backend import ReferenceBackend
from nopath.triangulation.backend import backend_names, register_backend

register_backend("numba", NumbaBackend)
register_backend("reference", ReferenceBackend)

__all__ = ["NumbaBackend", "ReferenceBackend", "backend_names"]
