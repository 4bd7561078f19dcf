"""No function in ``src/nopath`` is longer than :data:`MAX_LINES` lines, Numba kernels aside.

A function is measured from its ``def`` line to its last line (docstring and comments
included, decorators not). Numba kernels (decorated with ``njit``/``jit``/... or anything from
``numba``) are exempt: splitting a compiled kernel costs calls inside its hot loop. The only
other exemptions are the names in :data:`ALLOWED`, each a function of
``src/nopath/triangulation/`` (being rewritten); the list is meant to shrink to empty.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "nopath"

MAX_LINES = 120

#: ``"path/relative/to/src/nopath.py::Qualified.name"`` of the long functions tolerated for
#: now; only functions of ``triangulation/`` may be listed.
ALLOWED: frozenset[str] = frozenset()

_NUMBA_DECORATORS = {"njit", "jit", "vectorize", "guvectorize", "cfunc", "stencil", "generated_jit"}


def _is_numba(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    for deco in node.decorator_list:
        target = deco.func if isinstance(deco, ast.Call) else deco
        names = {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
        names |= {n.attr for n in ast.walk(target) if isinstance(n, ast.Attribute)}
        if names & _NUMBA_DECORATORS or "numba" in names or "nb" in names:
            return True
    return False


def _functions(tree: ast.AST, prefix: str = ""):
    """``(qualified name, node)`` of every function, methods and nested functions included."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            name = f"{prefix}{node.name}"
            yield name, node
            yield from _functions(node, f"{name}.")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node, f"{prefix}{node.name}.")
        else:
            yield from _functions(node, prefix)


def _long_functions() -> dict[str, int]:
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        for name, node in _functions(ast.parse(path.read_text(), filename=str(path))):
            n = node.end_lineno - node.lineno + 1
            if n > MAX_LINES and not _is_numba(node):
                out[f"{rel}::{name}"] = n
    return out


def test_no_function_over_the_limit():
    long = {k: n for k, n in _long_functions().items() if k not in ALLOWED}
    assert not long, f"functions over {MAX_LINES} lines (split them): " + ", ".join(
        f"{k} ({n})" for k, n in sorted(long.items())
    )


def test_allowlist_names_only_long_triangulation_functions():
    outside = sorted(k for k in ALLOWED if not k.startswith("triangulation/"))
    assert not outside, f"only triangulation/ functions may be allowed: {outside}"
    stale = sorted(ALLOWED - set(_long_functions()))
    assert not stale, f"allowed but no longer over {MAX_LINES} lines (remove them): {stale}"


def test_the_walk_sees_methods_and_exempts_only_numba():
    tree = ast.parse(
        "import numba\n"
        "from numba import njit\n"
        "class A:\n"
        "    def m(self):\n"
        "        def inner():\n"
        "            pass\n"
        "@njit(cache=True)\n"
        "def k(): pass\n"
        "@numba.njit\n"
        "def k2(): pass\n"
        "@property\n"
        "def p(): pass\n"
    )
    found = {name: _is_numba(node) for name, node in _functions(tree)}
    assert found == {"A.m": False, "A.m.inner": False, "k": True, "k2": True, "p": False}
