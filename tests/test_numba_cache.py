"""Numba's on-disk cache and the package's compiled kernels.

Numba keys a cached function by module, qualified name, first line and signature, not by its
target options (numba/numba#6845). Two ``cache=True`` builds of one Python function (say a
parallel and a serial one) therefore share a cache entry, and in a fresh process both load
whichever was saved last. These tests keep every cached kernel of the package on its own entry.
"""

from __future__ import annotations

import importlib
import pkgutil

import pytest
from numba.core.caching import NullCache
from numba.core.registry import CPUDispatcher

import nopath
from nopath.triangulation import _kernels


def _cached_dispatchers():
    """Every ``cache=True`` Numba dispatcher defined at module level in the package."""
    seen = {}
    for info in pkgutil.walk_packages(nopath.__path__, "nopath."):
        try:
            mod = importlib.import_module(info.name)
        except ImportError:  # a module of an extra that is not installed
            continue
        for obj in vars(mod).values():
            if isinstance(obj, CPUDispatcher) and not isinstance(obj._cache, NullCache):
                seen[id(obj)] = obj
    return list(seen.values())


def _cache_key(disp):
    f = disp.py_func
    return f.__module__, f.__qualname__, f.__code__.co_firstlineno


def test_every_cached_kernel_has_its_own_cache_entry():
    dispatchers = _cached_dispatchers()
    assert len(dispatchers) > 20  # the walk found the package's kernels
    by_key = {}
    for disp in dispatchers:
        by_key.setdefault(_cache_key(disp), []).append(disp)
    shared = {k: v for k, v in by_key.items() if len(v) > 1}
    assert not shared, f"cached kernels sharing a Numba cache entry: {sorted(shared)}"


@pytest.mark.parametrize(
    "name", ["lookup_third_vertices", "vertex_points", "expand_candidates", "endpoint_values"]
)
def test_tracer_kernels_have_a_parallel_and_a_serial_build(name):
    par = getattr(_kernels, name)
    ser = getattr(_kernels, name + "_serial")
    assert par.targetoptions.get("parallel") is True
    assert not ser.targetoptions.get("parallel", False)
    assert _cache_key(par) != _cache_key(ser)
    assert par.py_func.__code__ is ser.py_func.__code__  # the same kernel, built twice
