"""Mesh links: where a URDF ``<mesh filename=...>`` is found, how it is read, and the convex
hull that stands for the link.

**Where.** ``package://NAME/rest`` is resolved against a search path of directories, in order
(:func:`package_search_path`): the ``package_paths`` the caller gives (a scenario's
``robot.package_paths``, relative to the scenario file), the entries of ``ROS_PACKAGE_PATH``,
``share/`` of every entry of ``AMENT_PREFIX_PATH`` (ROS 2), then the data prefixes of installed
Python packages: ``<sys.prefix>/share`` and every ``cmeel.prefix/share`` on ``sys.path`` (where
``pip install example-robot-data`` puts its robots). In each directory the package is the
directory itself when it is called NAME, else its subdirectory NAME. ``file:///abs/path`` and
plain paths are files; a relative path is relative to the URDF file's directory.

**How.** The file (STL, OBJ, DAE, and whatever else trimesh reads) is loaded with trimesh, the
optional extra ``mesh`` (``pip install 'nopath[mesh]'``; DAE also needs pycollada, in the same
extra), imported only when a mesh is met. Every vertex of every mesh in the file is taken, with
the file's scene transforms; a COLLADA ``<unit meter=...>`` scales them as ROS tools do; then the
URDF's ``scale``.

**What it becomes.** The link is replaced by the convex hull of those vertices (kind
``CONVEX``): the hull's vertices are the mesh vertices that qhull (scipy) keeps, plus any vertex
that lies outside the hull qhull returns (its tolerance may drop nearly coplanar ones), so the
hull contains every vertex of the mesh and hence the mesh. The hull *over-approximates* the
link: a configuration free for the hull is free for the link, so a ``feasible`` path is safe
for the real link, while an ``infeasible`` verdict is a statement about the hull (the real link
may pass where its hull cannot).
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

import numpy as np

from nopath.errors import InputError
from nopath.geometry import CONVEX

#: What to install for mesh links (named in errors).
MESH_EXTRA = "pip install 'nopath[mesh]'"


def package_search_path(package_paths=()) -> list[Path]:
    """Directories searched for the package of a ``package://`` URI, in order (module docs)."""
    out: list[Path] = [Path(p) for p in package_paths]
    for var in ("ROS_PACKAGE_PATH",):
        out += [Path(p) for p in os.environ.get(var, "").split(os.pathsep) if p]
    ament = os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
    out += [Path(p) / "share" for p in ament if p]
    out.append(Path(sys.prefix) / "share")
    for entry in sys.path:
        if entry:
            out.append(Path(entry) / "cmeel.prefix" / "share")
    seen: set[str] = set()
    unique = []
    for p in out:
        key = str(p)
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique


def find_package(name: str, search: list[Path]) -> Path | None:
    """The directory of package ``name`` in the search path (first hit), or None."""
    for d in search:
        if d.name == name and d.is_dir():
            return d
        cand = d / name
        if cand.is_dir():
            return cand
    return None


def resolve_mesh_uri(uri: str, urdf_path: Path, package_paths=(), where: str = "") -> Path:
    """The file a URDF mesh ``filename`` names (see the module docs); InputError naming
    ``where`` (the link) and the path when it does not exist."""
    prefix = f"{urdf_path}: {where}: " if where else f"{urdf_path}: "
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        name, _, sub = rest.partition("/")
        if not name or not sub:
            raise InputError(f"{prefix}malformed package URI {uri!r}")
        search = package_search_path(package_paths)
        pkg = find_package(name, search)
        if pkg is None:
            dirs = ", ".join(str(d) for d in search if d.is_dir()) or "(no existing directory)"
            raise InputError(
                f"{prefix}package {name!r} of mesh {uri!r} not found; searched {dirs}. Give "
                "the directory that holds it in the scenario's robot.package_paths (or "
                "ROS_PACKAGE_PATH)"
            )
        path = pkg / sub
    elif uri.startswith("file://"):
        path = Path(uri[len("file://") :])
        if not path.is_absolute():
            path = urdf_path.parent / path
    elif "://" in uri:
        raise InputError(f"{prefix}unsupported mesh URI scheme in {uri!r}")
    else:
        path = Path(uri)
        if not path.is_absolute():
            path = urdf_path.parent / path
    if not path.is_file():
        raise InputError(f"{prefix}mesh file not found: {path} (from {uri!r})")
    return path


def _trimesh():
    try:
        import trimesh
    except ImportError:
        raise InputError(
            f"mesh geometry needs trimesh, which is not installed: {MESH_EXTRA}"
        ) from None
    return trimesh


def _unit_scale(metadata: dict) -> float:
    """The metre factor of a COLLADA file's ``<unit meter=...>`` (trimesh keeps it as the
    ``units`` metadata ``"<factor> * meters"``); 1 when absent."""
    units = str(metadata.get("units", "meters") or "meters").strip()
    if units in ("meters", "meter", "m"):
        return 1.0
    head, sep, tail = units.partition("*")
    if sep and tail.strip() in ("meters", "meter"):
        try:
            return float(head)
        except ValueError:
            pass
    return 1.0


@functools.lru_cache(maxsize=128)
def _load_vertices(path: str, mtime_ns: int, size: int) -> np.ndarray:
    """Every vertex of the file (N, 3), scene transforms and COLLADA units applied (cached per
    file version)."""
    trimesh = _trimesh()
    try:
        scene = trimesh.load(path, force="scene", process=False)
    except ImportError as exc:  # a format whose reader is missing (DAE without pycollada)
        raise InputError(f"{path}: cannot read this mesh format ({exc}): {MESH_EXTRA}") from None
    except Exception as exc:
        raise InputError(f"{path}: cannot read mesh ({type(exc).__name__}: {exc})") from None
    parts = []
    for node in scene.graph.nodes_geometry:
        T, gname = scene.graph[node]
        geom = scene.geometry[gname]
        v = np.asarray(getattr(geom, "vertices", np.empty((0, 3))), dtype=np.float64)
        if v.size:
            parts.append(v @ T[:3, :3].T + T[:3, 3])
    if not parts:
        raise InputError(f"{path}: the mesh has no vertices")
    V = np.concatenate(parts)
    scale = _unit_scale(scene.metadata)
    for g in scene.geometry.values():
        scale = scale if scale != 1.0 else _unit_scale(getattr(g, "metadata", {}) or {})
    V = V * scale
    if not np.all(np.isfinite(V)):
        raise InputError(f"{path}: the mesh has non-finite vertices")
    V.setflags(write=False)
    return V


def load_mesh_vertices(path: str | Path) -> np.ndarray:
    """Every vertex (N, 3) of a mesh file, in the file's frame and metres (read-only)."""
    p = Path(path)
    st = p.stat()
    return _load_vertices(str(p.resolve()), st.st_mtime_ns, st.st_size)


def hull_vertices(points) -> np.ndarray:
    """Vertices of the convex hull of ``points`` (N, 3): qhull's hull vertices, plus every
    point outside the hull they span (so the hull of the result contains every input point).
    A flat or tiny point set (no 3-D hull) is returned as its distinct points: the support
    function of a point set is that of its hull, so nothing is lost."""
    P = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 3), axis=0)
    if len(P) <= 4:
        return P
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(P)
    except (QhullError, ValueError):
        return P
    keep = np.zeros(len(P), dtype=bool)
    keep[hull.vertices] = True
    eq = hull.equations
    for a in range(0, len(P), 4096):
        b = min(len(P), a + 4096)
        excess = P[a:b] @ eq[:, :3].T + eq[:, 3]
        keep[a:b] |= excess.max(axis=1) > 0.0
    return P[keep]


def mesh_hull(
    link_index: int,
    link_name: str,
    filename: str,
    scale,
    origin: np.ndarray,
    urdf_path: Path,
    package_paths=(),
):
    """The convex-hull primitive of a URDF ``<mesh>`` on link ``link_name``: vertices scaled,
    hulled and centred on their bounding box (the frame moves with them, so the solid is the
    same and its bounding radius small)."""
    from nopath.model.parts import Primitive

    path = resolve_mesh_uri(filename, Path(urdf_path), package_paths, f"link {link_name}")
    try:
        V = load_mesh_vertices(path)
    except InputError as exc:
        raise InputError(f"{urdf_path}: link {link_name}: {exc}") from None
    H = hull_vertices(V * np.asarray(scale, dtype=np.float64))
    centre = 0.5 * (H.min(axis=0) + H.max(axis=0))
    pose = np.array(origin, dtype=np.float64)
    pose[:3, 3] = pose[:3, :3] @ centre + pose[:3, 3]
    return Primitive(link_index, CONVEX, np.zeros(4), pose, vertices=H - centre, source=str(path))
