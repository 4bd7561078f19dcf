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

**Or, as an option, convex pieces.** With a :class:`MeshDecomposition` (``Robot.from_urdf(...,
mesh_decomposition=MeshDecomposition(...))``, a scenario's ``robot.mesh_decomposition``) each
mesh is split by CoACD (``coacd``, the optional extra ``decompose``: ``pip install
'nopath[decompose]'``, imported only then) into approximately convex parts, and the link gets
one CONVEX primitive per part (the hull of that part's vertices, as above). The pieces
*approximate* the mesh, within CoACD's concavity ``threshold``: unlike the hull they need not
contain every point of the mesh (CoACD remeshes and cuts it, and a piece may fall short of a
bump or dent the threshold lets pass), nor are they contained in it. Neither verdict then
transfers to the real link on its own: a ``feasible`` path is collision-free for the pieces, not
automatically for the real link, and an ``infeasible`` verdict is about the pieces. What the
pieces buy is a model of a concave link without its hull's filled-in notches. CoACD runs with
fixed parameters and an explicit ``seed`` (:class:`MeshDecomposition`), so the same file and
options give the same pieces; results are kept in memory for the session, nothing is written to
disk.
"""

from __future__ import annotations

import functools
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nopath._optional import install_hint, require
from nopath.errors import InputError
from nopath.geometry import CONVEX

_PREPROCESS = ("auto", "on", "off")


@dataclass(frozen=True)
class MeshDecomposition:
    """How mesh links are split into convex pieces by CoACD (see the module docs: the pieces
    approximate the mesh, they do not contain it). Fields are passed to ``coacd.run_coacd``
    as they are, every other CoACD parameter keeps its default."""

    threshold: float = 0.05
    """CoACD's concavity threshold (its ``threshold``, 0.01 .. 1): how far, relative to the
    mesh's size, a piece's hull may stray from the mesh. Smaller: more, tighter pieces."""
    max_pieces: int | None = None
    """At most this many pieces per mesh (CoACD's ``max_convex_hull``; None: no limit). A
    limit merges pieces, which can fill notches back in."""
    resolution: int = 2000
    """CoACD's sampling ``resolution`` for its concavity measure (coarser is faster)."""
    mcts_iterations: int = 150
    """CoACD's ``mcts_iterations`` (the search for cutting planes; fewer is faster)."""
    preprocess: str = "auto"
    """CoACD's ``preprocess_mode`` (``auto``: remesh to a manifold only when it is not one;
    ``on``; ``off``)."""
    seed: int = 0
    """CoACD's random ``seed``: fixed, so the pieces are reproducible."""

    def __post_init__(self) -> None:
        t = self.threshold
        if isinstance(t, bool) or not isinstance(t, int | float) or not 0.01 <= t <= 1.0:
            raise InputError(f"mesh_decomposition.threshold: must be in [0.01, 1], got {t!r}")
        object.__setattr__(self, "threshold", float(t))
        m = self.max_pieces
        if m is not None and (isinstance(m, bool) or not isinstance(m, int) or m < 1):
            raise InputError(f"mesh_decomposition.max_pieces: must be an integer >= 1, got {m!r}")
        for name, lo in (("resolution", 20), ("mcts_iterations", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise InputError(
                    f"mesh_decomposition.{name}: must be an integer >= {lo}, got {v!r}"
                )
        if self.preprocess not in _PREPROCESS:
            raise InputError(
                f"mesh_decomposition.preprocess: must be one of {', '.join(_PREPROCESS)}, "
                f"got {self.preprocess!r}"
            )

    @classmethod
    def from_dict(cls, data, where: str = "mesh_decomposition") -> MeshDecomposition:
        """From a mapping of the field names (a scenario's ``robot.mesh_decomposition``; an
        empty mapping or ``true``: every default)."""
        if data is True:
            data = {}
        if not isinstance(data, dict):
            raise InputError(f"{where}: must be a mapping (or true), got {data!r}")
        fields = set(cls.__dataclass_fields__)
        extra = sorted(set(map(str, data)) - fields)
        if extra:
            raise InputError(
                f"{where}: unknown field(s) {', '.join(extra)}; known: {', '.join(sorted(fields))}"
            )
        try:
            return cls(**data)
        except InputError as exc:
            raise InputError(str(exc).replace("mesh_decomposition", where, 1)) from None

    def describe(self) -> str:
        """The mesh model in words, for certificates and reports."""
        limit = "" if self.max_pieces is None else f", at most {self.max_pieces} pieces"
        return f"convex decomposition (coacd, threshold {self.threshold:g}{limit})"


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


#: Packages of robot descriptions that an extra of nopath installs.
_EXTRA_OF_PACKAGE = {"example-robot-data": "robots"}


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
            hint = _EXTRA_OF_PACKAGE.get(name)
            install = f"Install it with pip install 'nopath[{hint}]', or give" if hint else "Give"
            raise InputError(
                f"{prefix}package {name!r} of {uri!r} not found; searched {dirs}. {install} "
                "the directory that holds it in the scenario's robot.package_paths (or "
                "ROS_PACKAGE_PATH)"
            )
        path = pkg / sub
        try:
            inside = path.resolve().is_relative_to(pkg.resolve())
        except (OSError, RuntimeError):  # a symlink loop
            inside = False
        if not inside:
            raise InputError(
                f"{prefix}{uri!r} leaves its package {name!r} ({pkg}): a package URI names a "
                "file inside the package (no '..' above it, no symlink out of it)"
            )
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
    return require("trimesh", "mesh", "mesh geometry")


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
    return _load_mesh(path, mtime_ns, size)[0]


@functools.lru_cache(maxsize=32)
def _load_mesh(path: str, mtime_ns: int, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Every vertex (N, 3) and triangle (M, 3) of the file, all of its meshes in one table
    (scene transforms and COLLADA units applied; a geometry without faces adds vertices only;
    cached per file version)."""
    trimesh = _trimesh()
    try:
        scene = trimesh.load(path, force="scene", process=False)
    except ImportError as exc:  # a format whose reader is missing (DAE without pycollada)
        raise InputError(
            f"{path}: cannot read this mesh format ({exc}): {install_hint('mesh')}"
        ) from None
    except Exception as exc:
        raise InputError(f"{path}: cannot read mesh ({type(exc).__name__}: {exc})") from None
    parts = []
    faces = []
    n = 0
    for node in scene.graph.nodes_geometry:
        T, gname = scene.graph[node]
        geom = scene.geometry[gname]
        v = np.asarray(getattr(geom, "vertices", np.empty((0, 3))), dtype=np.float64)
        if v.size:
            v = v.reshape(-1, 3)
            f = np.asarray(getattr(geom, "faces", np.empty((0, 3))), dtype=np.int64)
            f = f.reshape(-1, 3) if f.size else np.empty((0, 3), dtype=np.int64)
            if np.linalg.det(T[:3, :3]) < 0:  # a mirroring transform turns the faces inside out
                f = f[:, ::-1]
            parts.append(v @ T[:3, :3].T + T[:3, 3])
            faces.append(f + n)
            n += len(v)
    if not parts:
        raise InputError(f"{path}: the mesh has no vertices")
    V = np.concatenate(parts)
    scale = _unit_scale(scene.metadata)
    for g in scene.geometry.values():
        scale = scale if scale != 1.0 else _unit_scale(getattr(g, "metadata", {}) or {})
    V = V * scale
    if not np.all(np.isfinite(V)):
        raise InputError(f"{path}: the mesh has non-finite vertices")
    F = np.ascontiguousarray(np.concatenate(faces))
    V.setflags(write=False)
    F.setflags(write=False)
    return V, F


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
    spatial = require("scipy.spatial", "mesh", "the convex hull of a mesh")
    try:
        hull = spatial.ConvexHull(P)
    except (spatial.QhullError, ValueError):
        return P
    keep = np.zeros(len(P), dtype=bool)
    keep[hull.vertices] = True
    eq = hull.equations
    for a in range(0, len(P), 4096):
        b = min(len(P), a + 4096)
        excess = P[a:b] @ eq[:, :3].T + eq[:, 3]
        keep[a:b] |= excess.max(axis=1) > 0.0
    return P[keep]


def load_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Every vertex (N, 3) and triangle (M, 3, vertex rows) of a mesh file, in the file's frame
    and metres (read-only)."""
    p = Path(path)
    st = p.stat()
    return _load_mesh(str(p.resolve()), st.st_mtime_ns, st.st_size)


def _coacd():
    return require(
        "coacd",
        "decompose",
        "convex decomposition of mesh links",
        alternative="leave out mesh_decomposition: every mesh is then its convex hull",
    )


def decompose_mesh(vertices, faces, options: MeshDecomposition) -> tuple[np.ndarray, ...]:
    """CoACD's convex pieces of the triangle mesh (``vertices`` (N, 3), ``faces`` (M, 3)): the
    vertex table (n_i, 3) of each piece, in the mesh's frame (see the module docs: the pieces
    approximate the mesh). Duplicate vertices are merged first (STL files repeat them per
    triangle) and degenerate triangles dropped."""
    _coacd()  # before the cache: a missing coacd is reported whatever was decomposed before
    if not isinstance(options, MeshDecomposition):
        raise InputError(f"mesh_decomposition: must be a MeshDecomposition, got {options!r}")
    V = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    F = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(F) == 0:
        raise InputError("convex decomposition needs a triangle mesh, the file has no faces")
    return _decompose(V.tobytes(), F.tobytes(), options)


@functools.lru_cache(maxsize=64)
def _decompose(vbytes: bytes, fbytes: bytes, options: MeshDecomposition) -> tuple[np.ndarray, ...]:
    coacd = _coacd()
    V = np.frombuffer(vbytes, dtype=np.float64).reshape(-1, 3)
    F = np.frombuffer(fbytes, dtype=np.int64).reshape(-1, 3)
    U, inverse = np.unique(V, axis=0, return_inverse=True)
    F = inverse.reshape(-1)[F]
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    if len(F) == 0:
        raise InputError("convex decomposition needs a triangle mesh, the file's are degenerate")
    coacd.set_log_level("error")  # CoACD logs every step to stdout otherwise
    try:
        parts = coacd.run_coacd(
            coacd.Mesh(np.ascontiguousarray(U), np.ascontiguousarray(F, dtype=np.int32)),
            threshold=options.threshold,
            max_convex_hull=-1 if options.max_pieces is None else options.max_pieces,
            preprocess_mode=options.preprocess,
            resolution=options.resolution,
            mcts_iterations=options.mcts_iterations,
            seed=options.seed,
        )
    except Exception as exc:  # CoACD's own failures (a mesh it cannot handle)
        raise InputError(f"coacd failed ({type(exc).__name__}: {exc})") from None
    pieces = []
    for pv, _ in parts:
        P = np.array(pv, dtype=np.float64).reshape(-1, 3)
        if len(P) and np.all(np.isfinite(P)):
            P.setflags(write=False)
            pieces.append(P)
    if not pieces:
        raise InputError("coacd returned no convex piece")
    return tuple(pieces)


def _convex_primitive(link_index: int, points, origin: np.ndarray, source: str):
    """The CONVEX primitive of the hull of ``points`` (in the link's ``origin`` frame): hulled
    and centred on its bounding box (the frame moves with the vertices, so the solid is the
    same and its bounding radius small)."""
    from nopath.model.parts import Primitive

    H = hull_vertices(points)
    centre = 0.5 * (H.min(axis=0) + H.max(axis=0))
    pose = np.array(origin, dtype=np.float64)
    pose[:3, 3] = pose[:3, :3] @ centre + pose[:3, 3]
    return Primitive(link_index, CONVEX, np.zeros(4), pose, vertices=H - centre, source=source)


def mesh_primitives(
    link_index: int,
    link_name: str,
    filename: str,
    scale,
    origin: np.ndarray,
    urdf_path: Path,
    package_paths=(),
    decomposition: MeshDecomposition | None = None,
) -> tuple:
    """The CONVEX primitives of a URDF ``<mesh>`` on link ``link_name``: its convex hull
    (:func:`mesh_hull`, ``decomposition`` None) or one per convex piece of its decomposition
    (:func:`decompose_mesh`, URDF scale applied first)."""
    if decomposition is None:
        return (
            mesh_hull(link_index, link_name, filename, scale, origin, urdf_path, package_paths),
        )
    path = resolve_mesh_uri(filename, Path(urdf_path), package_paths, f"link {link_name}")
    s = np.asarray(scale, dtype=np.float64)
    try:
        V, F = load_mesh(path)
    except InputError as exc:
        raise InputError(f"{urdf_path}: link {link_name}: {exc}") from None
    if np.prod(np.sign(s)) < 0:  # a mirroring scale turns the faces inside out
        F = F[:, ::-1]
    try:
        pieces = decompose_mesh(V * s, F, decomposition)
    except InputError as exc:
        raise InputError(f"{urdf_path}: link {link_name}: {path}: {exc}") from None
    return tuple(_convex_primitive(link_index, P, origin, str(path)) for P in pieces)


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
    path = resolve_mesh_uri(filename, Path(urdf_path), package_paths, f"link {link_name}")
    try:
        V = load_mesh_vertices(path)
    except InputError as exc:
        raise InputError(f"{urdf_path}: link {link_name}: {exc}") from None
    return _convex_primitive(link_index, V * np.asarray(scale, dtype=np.float64), origin, str(path))
