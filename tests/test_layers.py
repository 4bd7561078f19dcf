"""The package's rooms and their order: no import cycles, no import from a lower stage upward.

Every ``import`` and ``from ... import`` in ``src/nopath`` is parsed (lazy imports inside
functions included). Each module belongs to a room (a subpackage, or a base module); a room may
import only rooms at or below its own level. The order is the pipeline's, low to high, and
``docs/architecture.md`` explains it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "nopath"

#: Room -> level. Lower levels never import higher ones; rooms on one level never import each
#: other (they are independent).
LEVELS = {
    "base": 0,  # errors, notes, tolerances, _validate, _optional, _compile
    "geometry": 1,
    "model": 2,
    "triangulation": 2,
    "cspace": 3,
    "scenarios": 4,
    "evidence": 5,
    "proof": 5,
    "certificate": 6,
    "removal": 7,
    "batch": 7,
    "bench": 8,
    "viz": 8,
    "cli": 9,
    "api": 10,  # nopath/__init__.py: the public face re-exports every room
}
BASE = {
    "errors",
    "notes",
    "tolerances",
    "_validate",
    "_version",
    "_optional",
    "_compile",
    "_atomic",
}


def _room(module: str) -> str:
    parts = module.split(".")
    assert parts[0] == "nopath", module
    if len(parts) == 1 or parts[1] == "__main__":  # python -m nopath: the command, at the top
        return "api"
    head = parts[1]
    if head in BASE:
        return "base"
    assert head in LEVELS, f"module {module} is in no known room"
    return head


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[str, int]]:
    tree = ast.parse(path.read_text())
    mod = _module_name(path)
    package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.startswith("nopath")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("nopath"):
                # "from nopath.a import b": b may be a module (nopath.a.b) or a name in nopath.a;
                # the cycle check resolves which, the room check reads either the same way
                out += [(f"{target}.{a.name}", node.lineno) for a in node.names]
    return out


MODULES = sorted(p for p in SRC.rglob("*.py"))


def test_every_module_is_in_a_room():
    assert MODULES
    for p in MODULES:
        _room(_module_name(p))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_upward_import(path):
    src_room = _room(_module_name(path))
    for target, line in _imports(path):
        try:
            dst_room = _room(target)
        except AssertionError:
            pytest.fail(f"{path.relative_to(SRC)}:{line} imports {target}, which is in no room")
        if dst_room == src_room:
            continue
        assert LEVELS[dst_room] < LEVELS[src_room], (
            f"{path.relative_to(SRC)}:{line}: {src_room} (level {LEVELS[src_room]}) imports "
            f"{target} ({dst_room}, level {LEVELS[dst_room]})"
        )


def test_no_import_cycle_between_modules():
    graph: dict[str, set[str]] = {}
    names = {_module_name(p) for p in MODULES}
    for p in MODULES:
        src = _module_name(p)
        deps = set()
        for target, _ in _imports(p):
            # "nopath.a.b.c" is the module nopath.a.b.c, or a member c of the module nopath.a.b
            deps.add(target if target in names else target.rsplit(".", 1)[0])
        graph[src] = {d for d in deps if d in names and d != src}
    # The package faces (__init__) re-export their room; a cycle through a face is still one.
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                cyc = [*stack[stack.index(m) :], m]
                pytest.fail("import cycle: " + " -> ".join(cyc))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)


def test_no_reference_outside_the_repository():
    for p in MODULES:
        assert "shared/DESIGN" not in p.read_text(), f"{p} cites a file outside the repository"
