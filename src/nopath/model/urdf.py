"""URDF files: links, joints and geometry, read with the standard library's XML parser.

We looked for a URDF parser to depend on instead; the maintained ones pull in scene-graph or C++
stacks for features we do not use, while nopath needs only joints (mimic joints included), links
and their shapes, and reading those ourselves lets every error name the file and the element at
fault. ``<mesh>`` shapes are read by :mod:`nopath.model.meshes` (trimesh, the optional extra
``mesh``) and become their convex hulls, or, as an option, convex pieces of a decomposition
(:class:`nopath.model.meshes.MeshDecomposition`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from nopath.errors import InputError
from nopath.model.kinds import URDF_TAGS
from nopath.model.parts import _JOINT_CODES, _UNSUPPORTED_JOINTS, Joint, Mimic, Primitive
from nopath.model.transforms import pose_from_xyz_rpy


def base_pose_arg(base_pose) -> np.ndarray:
    """A (4, 4) pose from None (identity), a (4, 4) matrix or a pair (xyz, rpy)."""
    if base_pose is None:
        return np.eye(4)
    if isinstance(base_pose, tuple | list) and len(base_pose) == 2:
        xyz = np.asarray(base_pose[0], dtype=np.float64)
        rpy = np.asarray(base_pose[1], dtype=np.float64)
        if xyz.shape != (3,) or rpy.shape != (3,):
            raise InputError("base_pose: (xyz, rpy) must be two 3-vectors")
        if not (np.all(np.isfinite(xyz)) and np.all(np.isfinite(rpy))):
            raise InputError("base_pose: non-finite value")
        return pose_from_xyz_rpy(xyz, rpy)
    T = np.asarray(base_pose, dtype=np.float64)
    if T.shape != (4, 4):
        raise InputError(f"base_pose: must be a (4, 4) matrix or (xyz, rpy), got shape {T.shape}")
    return T


class _Ctx:
    """Error-message context: the file being read (and where its meshes are looked for)."""

    def __init__(self, path: Path, package_paths=(), mesh_decomposition=None) -> None:
        self.path = path
        self.package_paths = tuple(package_paths)
        self.mesh_decomposition = mesh_decomposition

    def error(self, where: str, msg: str) -> InputError:
        return InputError(f"{self.path}: {where}: {msg}")


def _floats(ctx: _Ctx, where: str, text: str | None, n: int, default=None) -> np.ndarray:
    if text is None:
        if default is None:
            raise ctx.error(where, "missing")
        return np.asarray(default, dtype=np.float64)
    parts = text.split()
    what = "a number" if n == 1 else f"{n} numbers"
    try:
        vals = np.array([float(p) for p in parts], dtype=np.float64)
    except ValueError:
        raise ctx.error(where, f"must be {what}, got {text!r}") from None
    if vals.shape != (n,):
        raise ctx.error(where, f"must be {what}, got {text!r}")
    if not np.all(np.isfinite(vals)):
        raise ctx.error(where, f"must be finite, got {text!r}")
    return vals


def _origin(ctx: _Ctx, where: str, elem) -> np.ndarray:
    o = elem.find("origin")
    if o is None:
        return np.eye(4)
    xyz = _floats(ctx, f"{where} origin xyz", o.get("xyz"), 3, (0.0, 0.0, 0.0))
    rpy = _floats(ctx, f"{where} origin rpy", o.get("rpy"), 3, (0.0, 0.0, 0.0))
    return pose_from_xyz_rpy(xyz, rpy)


def _size(ctx: _Ctx, where: str, elem, attr: str) -> float:
    v = _floats(ctx, f"{where} {attr}", elem.get(attr), 1)[0]
    if v < 0:
        raise ctx.error(f"{where} {attr}", f"must be >= 0, got {v}")
    return float(v)


def _primitives(ctx: _Ctx, link_name: str, link_index: int, elem, tag: str) -> tuple:
    """The solids of one ``<collision>``/``<visual>`` element: one, or one per convex piece of
    a decomposed mesh."""
    where = f"link {link_name} <{tag}>"
    geom = elem.find("geometry")
    if geom is None or len(geom) == 0:
        raise ctx.error(where, "missing <geometry> shape")
    if len(geom) > 1:
        raise ctx.error(where, "<geometry> must hold exactly one shape")
    shape = geom[0]
    if shape.tag == "mesh":
        from nopath.model.meshes import mesh_primitives

        filename = shape.get("filename")
        if not filename:
            raise ctx.error(f"{where} mesh", "missing filename")
        scale = _floats(ctx, f"{where} mesh scale", shape.get("scale"), 3, (1.0, 1.0, 1.0))
        return mesh_primitives(
            link_index,
            link_name,
            filename,
            scale,
            _origin(ctx, where, elem),
            ctx.path,
            ctx.package_paths,
            ctx.mesh_decomposition,
        )
    spec = URDF_TAGS.get(shape.tag)
    if spec is None:
        raise ctx.error(where, f"unknown geometry <{shape.tag}>")
    params = spec.read_urdf(_Shape(ctx, f"{where} {shape.tag}", shape))
    return (Primitive(link_index, spec.code, params, _origin(ctx, where, elem)),)


class _Shape:
    """The checked reader of one URDF shape element (``where``: e.g. ``link l <collision>
    box``) that a kind's :attr:`~nopath.model.kinds.spec.KindSpec.read_urdf` reads with."""

    def __init__(self, ctx: _Ctx, where: str, elem) -> None:
        self.ctx = ctx
        self.where = where
        self.elem = elem

    def floats(self, attr: str, n: int) -> np.ndarray:
        """Attribute ``attr`` as n finite numbers, (n,) float64."""
        return _floats(self.ctx, f"{self.where} {attr}", self.elem.get(attr), n)

    def size(self, attr: str) -> float:
        """Attribute ``attr`` as one number >= 0."""
        return _size(self.ctx, self.where, self.elem, attr)

    def raw(self, attr: str) -> str | None:
        """Attribute ``attr`` as written, for messages."""
        return self.elem.get(attr)

    def error(self, attr: str, msg: str) -> InputError:
        """An error about attribute ``attr``."""
        return self.ctx.error(f"{self.where} {attr}", msg)


def parse_urdf(path: Path, geometry: str, package_paths=(), mesh_decomposition=None):
    """Read a URDF file: (robot name, source, link names, joints, primitives).

    ``package_paths``: extra directories for ``package://`` mesh URIs (see
    :func:`nopath.model.meshes.package_search_path`); ``mesh_decomposition``: None (each mesh
    is its convex hull) or a :class:`~nopath.model.meshes.MeshDecomposition`. Raises InputError
    naming the file and the element at fault (see :mod:`nopath.model.robot` for what is
    supported).
    """
    if geometry not in ("collision", "visual"):
        raise InputError(f"geometry must be 'collision' or 'visual', got {geometry!r}")
    ctx = _Ctx(path, package_paths, mesh_decomposition)
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read URDF file ({exc.strerror or exc})") from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise InputError(f"{path}: XML syntax error: {exc}") from None
    if root.tag != "robot":
        raise ctx.error("root element", f"must be <robot>, got <{root.tag}>")
    link_names, link_elems = _links(ctx, root)
    joints = _joints(ctx, root, link_names)
    prims: list[Primitive] = []
    for i, le in enumerate(link_elems):
        if geometry == "visual":
            v = le.find("visual")
            elems = [] if v is None else [v]
        else:
            elems = le.findall("collision")
        for e in elems:
            prims.extend(_primitives(ctx, link_names[i], i, e, geometry))
    return (
        root.get("name", path.stem),
        str(path),
        tuple(link_names),
        tuple(joints),
        tuple(prims),
    )


def _links(ctx: _Ctx, root) -> tuple[list[str], list]:
    link_names: list[str] = []
    link_elems = []
    for le in root.findall("link"):
        name = le.get("name")
        if not name:
            raise ctx.error(f"<link> #{len(link_names)}", "missing name")
        if name in link_names:
            raise ctx.error(f"link {name}", "duplicate link name")
        link_names.append(name)
        link_elems.append(le)
    if not link_names:
        raise ctx.error("<robot>", "no <link> elements")
    return link_names, link_elems


def _joints(ctx: _Ctx, root, link_names: list[str]) -> list[Joint]:
    """Every <joint>, moving joints numbered in file order; tree checks naming the file."""
    index = {n: i for i, n in enumerate(link_names)}
    joints: list[Joint] = []
    seen: set[str] = set()
    for je in root.findall("joint"):
        name = je.get("name")
        if not name:
            raise ctx.error(f"<joint> #{len(joints)}", "missing name")
        if name in seen:
            raise ctx.error(f"joint {name}", "duplicate joint name")
        seen.add(name)
        q_index = sum(1 for j in joints if j.independent)
        joints.append(_joint(ctx, je, name, index, link_names, q_index))
    # Tree checks with messages naming the file (Robot re-checks without the element names).
    child_of: dict[int, str] = {}
    for j in joints:
        if j.child in child_of:
            raise ctx.error(
                f"joint {j.name}",
                f"link {link_names[j.child]!r} is already the child of joint {child_of[j.child]}",
            )
        child_of[j.child] = j.name
    by_name = {j.name: j for j in joints}
    for j in joints:
        if j.mimic is None:
            continue
        master = by_name.get(j.mimic.joint)
        if master is None:
            raise ctx.error(f"joint {j.name} <mimic>", f"unknown joint {j.mimic.joint!r}")
        if not master.moving:
            raise ctx.error(f"joint {j.name} <mimic>", f"joint {master.name!r} is fixed")
        seen_chain = {j.name}
        while master.mimic is not None:  # chains of mimic joints must end at a coordinate
            if master.name in seen_chain:
                raise ctx.error(f"joint {j.name} <mimic>", "mimic joints form a cycle")
            seen_chain.add(master.name)
            nxt = by_name.get(master.mimic.joint)
            if nxt is None or not nxt.moving:
                raise ctx.error(f"joint {master.name} <mimic>", "master is unknown or fixed")
            master = nxt
    return joints


def _joint(ctx: _Ctx, je, name: str, index: dict, link_names: list[str], q_index: int) -> Joint:
    where = f"joint {name}"
    jtype = je.get("type")
    if jtype in _UNSUPPORTED_JOINTS:
        raise ctx.error(where, f"joint type {jtype!r} is not supported")
    if jtype not in _JOINT_CODES:
        raise ctx.error(
            where,
            f"unknown joint type {jtype!r} (expected revolute, continuous, prismatic, fixed)",
        )
    mimic = None
    me = je.find("mimic")
    if me is not None:
        if jtype == "fixed":
            raise ctx.error(f"{where} <mimic>", "a fixed joint cannot mimic another")
        master = me.get("joint")
        if not master:
            raise ctx.error(f"{where} <mimic>", "missing joint=...")
        mult = float(_floats(ctx, f"{where} mimic multiplier", me.get("multiplier"), 1, (1.0,))[0])
        off = float(_floats(ctx, f"{where} mimic offset", me.get("offset"), 1, (0.0,))[0])
        mimic = Mimic(master, mult, off)
        q_index = -1
    ends = []
    for tag in ("parent", "child"):
        e = je.find(tag)
        lname = None if e is None else e.get("link")
        if lname is None:
            raise ctx.error(where, f"missing <{tag} link=...>")
        if lname not in index:
            raise ctx.error(where, f"unknown {tag} link {lname!r}")
        ends.append(index[lname])
    if ends[0] == ends[1]:
        raise ctx.error(where, f"parent and child are the same link {link_names[ends[0]]!r}")
    origin = _origin(ctx, where, je)
    ax_e = je.find("axis")
    axis = _floats(
        ctx, f"{where} axis xyz", None if ax_e is None else ax_e.get("xyz"), 3, (1.0, 0.0, 0.0)
    )
    nrm = float(np.linalg.norm(axis))
    if jtype == "fixed":
        axis = axis / nrm if nrm > 0 else np.array([1.0, 0.0, 0.0])
        return Joint(name, jtype, ends[0], ends[1], origin, axis, 0.0, 0.0, -1)
    if nrm == 0.0:
        raise ctx.error(f"{where} axis xyz", "must be nonzero")
    lower, upper = _limits(ctx, where, je, jtype)
    return Joint(name, jtype, ends[0], ends[1], origin, axis / nrm, lower, upper, q_index, mimic)


def _limits(ctx: _Ctx, where: str, je, jtype: str) -> tuple[float, float]:
    if jtype == "continuous":
        # URDF: a continuous joint has no limits (lower/upper, if given, are ignored).
        return -math.pi, math.pi
    lim = je.find("limit")
    if lim is None:
        raise ctx.error(where, f"missing <limit> (required for {jtype} joints)")
    lower = float(_floats(ctx, f"{where} limit lower", lim.get("lower"), 1)[0])
    upper = float(_floats(ctx, f"{where} limit upper", lim.get("upper"), 1)[0])
    if lower > upper:
        raise ctx.error(where, f"limit lower {lower} > upper {upper}")
    return lower, upper
