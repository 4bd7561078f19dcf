"""Proof files: the JSON that ``nopath certify X --proof FILE`` writes and ``nopath verify``
reads, and the digest that ties a proof to one robot, scene and collision model.

Layout (``docs/proofs.md`` §"The proof file"): a zip archive holding ``header.json``, whose
fields say what is claimed and about what (scenario, digest, base pose, box, start, goal, the
lattice, the depth ``epsilon``, the margin, the pairs, the refinement's counts), and one
``.npy`` member per array (:data:`ARRAYS`: the surface's simplices, their vertices' values and
pairs, and a bit mask of the cells the cover halved), LZMA-compressed.
"""

from __future__ import annotations

import hashlib
import io
import json
import tokenize
import zipfile
from pathlib import Path

import numpy as np

from nopath._atomic import atomic_path
from nopath._validate import finite_number
from nopath._version import __version__
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.proof.prover import _CODE_BITS, Proof
from nopath.proof.simplices import perm_index

FORMAT = "nopath-proof"
VERSION = 2

#: What a proof file claims, in words (also in the file).
CLAIM = (
    "No continuous path from start to goal inside the joint-limit box avoids collision, for "
    "the collision model named by the digest (every point of a closed, odd-parity surface "
    "around the goal or the start is in collision). The claim does not depend on the lattice "
    "resolution."
)


#: Added to the claim when some joints are continuous (the proof is then about the torus).
CLAIM_TORUS = (
    " The continuous joints {names} turn freely: no path avoids collision, however many times it "
    "goes round them."
)


def _hex(a) -> list:
    return [float(x).hex() for x in np.asarray(a, dtype=np.float64).reshape(-1)]


def _mimic(j) -> list:
    m = j.mimic
    return [] if m is None else [[m.joint, _hex([m.multiplier, m.offset])]]


def _hull(p) -> list:
    return [] if p.vertices is None else [_hex(p.vertices)]


def model_digest(sd: SignedDistance, lower, upper, start, goal) -> str:
    """sha256 over the exact robot (joints, primitives, base pose, the continuous joints the
    scenario bounded), obstacles, collision model pairs, box, start and goal (floats as hex,
    so any change of any number changes the digest)."""
    robot, scene = sd.robot, sd.scene
    doc = {
        "links": list(robot.link_names),
        "joints": [
            [
                j.name,
                j.type,
                j.parent,
                j.child,
                _hex(j.origin),
                _hex(j.axis),
                j.q_index,
                _hex([j.lower, j.upper]),
                # a mimic joint's coupling, a hull's vertices: appended only where present,
                # so the digests of models without them are unchanged
                *_mimic(j),
            ]
            for j in robot.joints
        ],
        "primitives": [
            [p.link, int(p.kind), _hex(p.params), _hex(p.pose), *_hull(p)] for p in robot.primitives
        ],
        "obstacles": [
            [o.name, int(o.kind), _hex(o.params), _hex(o.R), _hex(o.t)] for o in scene.obstacles
        ],
        "pairs": [list(map(int, p)) for p in sd.dynamic_pairs],
        "model": sd.model,
        "bounded_continuous": list(robot.bounded_continuous),
        "base": _hex(robot.base_pose),
        "box": [_hex(lower), _hex(upper)],
        "endpoints": [_hex(start), _hex(goal)],
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


#: Arrays of a proof file: dtype and shape, in terms of ``d`` (the dimension), ``N`` (the
#: surface's simplices), ``V`` (their vertices) and ``B`` (bytes of the refinement mask).
ARRAYS = {
    "simplex_base": ("<i4", ("N", "d")),
    "simplex_perm": ("<u2", ("N",)),
    "values": ("<f8", ("V",)),
    "vertex_pair": ("<i4", ("V",)),
    "split_mask": ("|u1", ("B",)),
}

#: What the arrays mean (also in the header, for a reader without this module).
LAYOUT = {
    "simplex_base": "(N, d) base vertex of each simplex of the surface, rows sorted "
    "lexicographically by (base, perm)",
    "simplex_perm": "(N,) rank of the simplex's permutation among itertools.permutations(range(d))",
    "values": "(V,) fn at each vertex of those simplices (clipped into [lower, upper]), "
    "vertices in lexicographic order of their integer coordinates",
    "vertex_pair": "(V,) index into pairs of each value's pair (-1: none)",
    "split_mask": "bits (numpy.packbits, big-endian within a byte): N bits, the simplices the "
    "cover halved; then per level L >= 1, for each cell halved at level L-1 in order, 2^d bits "
    "for its children (child numbers in order) halved in turn. Cells at a level are ordered by "
    "their parent's place and then their child number",
}


def _canonical(data) -> dict:
    """The proof's arrays in the file's canonical order (``LAYOUT``)."""
    d = data.bases.shape[1]
    rank = perm_index(data.perms)
    order = np.lexsort((rank, *data.bases.T[::-1]))
    new_index = np.empty(len(order), dtype=np.int64)
    new_index[order] = np.arange(len(order))
    vorder = np.lexsort(data.vertices.T[::-1])
    # the halved cells, level by level, in the order the masks list them
    bits = []
    n = len(order)
    root = new_index[data.split_simplex]
    level, code = data.split_level, data.split_code
    top = int(level.max()) + 1 if len(level) else 0
    mask0 = np.zeros(n, dtype=bool)
    mask0[root[level == 0]] = True
    bits.append(mask0)
    prev_root = np.flatnonzero(mask0)
    prev_code = np.zeros(len(prev_root), dtype=np.int64)
    counts = [len(prev_root)]
    for L in range(1, top):
        at = level == L
        r, c = root[at], code[at]
        parent = c & ((1 << (_CODE_BITS * (L - 1))) - 1)
        q = (c >> (_CODE_BITS * (L - 1))) & ((1 << _CODE_BITS) - 1)
        pos = _find_pairs(prev_root, prev_code, r, parent)
        if np.any(pos < 0):  # pragma: no cover - the prover halves only cells it reached
            raise AssertionError("a halved cell whose parent was not halved")
        m = np.zeros((len(prev_root), 2**d), dtype=bool)
        m[pos, q] = True
        bits.append(m.ravel())
        rows, qs = np.nonzero(m)
        prev_root = prev_root[rows]
        prev_code = prev_code[rows] | (qs.astype(np.int64) << (_CODE_BITS * (L - 1)))
        counts.append(len(prev_root))
    return {
        "simplex_base": data.bases[order].astype(np.int32),
        "simplex_perm": rank[order].astype(np.uint16),
        "values": data.values[vorder].astype(np.float64),
        "vertex_pair": data.vertex_pairs[vorder].astype(np.int32),
        "split_mask": np.packbits(np.concatenate(bits)),
        "_halved": counts,
    }


def _find_pairs(keys_a, keys_b, a, b) -> np.ndarray:
    """Index of each ``(a[i], b[i])`` among the pairs ``(keys_a, keys_b)`` (-1 if absent)."""

    def pack(x, y):
        z = np.stack([x, y], axis=1).astype(">u8")
        return np.ascontiguousarray(z).view("V16").ravel()

    k = pack(keys_a, keys_b)
    order = np.argsort(k, kind="stable")
    ks = k[order]
    q = pack(a, b)
    pos = np.minimum(np.searchsorted(ks, q), max(len(ks) - 1, 0))
    hit = (len(ks) > 0) & (ks[pos] == q) if len(ks) else np.zeros(len(q), bool)
    return np.where(hit, order[pos], -1)


def proof_document(proof: Proof, scenario, source: str) -> dict:
    """The document of a proven :class:`Proof` of ``scenario``'s problem: the header's fields
    and, under ``"arrays"``, the arrays (``ARRAYS``)."""
    if not proof.proven or proof.data is None:
        raise InputError(f"only a proven proof can be exported ({proof.failed})")
    data = proof.data
    sd = scenario.sdf
    prob = scenario.problem()
    robot = sd.robot
    pairs = []
    for a, b, is_self in data.pairs:
        prim = robot.primitives[a]
        other = robot.primitives[b] if is_self else sd.scene.obstacles[b]
        pairs.append(
            {
                "robot_primitive": int(a),
                "link": robot.link_names[prim.link],
                "self": bool(is_self),
                "other": int(b),
                "other_name": robot.link_names[other.link] if is_self else other.name,
            }
        )
    lat = data.lattice
    arrays = _canonical(data)
    halved = arrays.pop("_halved")
    continuous = [n for n, p in zip(prob.joint_names, prob.periodic, strict=True) if p]
    claim = CLAIM + (CLAIM_TORUS.format(names=", ".join(continuous)) if continuous else "")
    return {
        "format": FORMAT,
        "version": VERSION,
        "claim": claim,
        "nopath_version": __version__,
        "scenario": {"source": source, "name": scenario.name},
        "digest": model_digest(sd, prob.lower, prob.upper, prob.start, prob.goal),
        "model": prob.model,
        "joint_names": list(prob.joint_names),
        "base_pose": np.asarray(robot.base_pose).tolist(),
        "bounded_continuous": list(robot.bounded_continuous),
        "continuous": continuous,
        "cut": (np.zeros(len(prob.lower)) if data.cut is None else data.cut).tolist(),
        "mimic": [
            {"joint": j.name, "follows": j.mimic.joint, "multiplier": j.mimic.multiplier}
            for j in robot.mimic_joints
        ],
        "lower": data.lower.tolist(),
        "upper": data.upper.tolist(),
        "start": prob.start.tolist(),
        "goal": prob.goal.tolist(),
        "path": data.path.tolist(),
        "lattice": {
            "dim": lat.dim,
            "resolution": lat.resolution,
            "offset": lat.offset.tolist(),
            "convention": "x = resolution * M @ y + offset, M upper triangular, "
            "M^T M = 2 (I - J / (d + 1)); Freudenthal-Kuhn simplices in y",
        },
        "epsilon": data.epsilon,
        "margin": data.margin,
        "values_at": "vertex clipped into [lower, upper]",
        "refinement": {
            "halved": halved,
            "leaves": int(data.leaves),
            "code_bits": _CODE_BITS,
        },
        "pairs": pairs,
        "summary": proof.to_dict(),
        "layout": LAYOUT,
        "arrays": arrays,
    }


#: Most bytes one array of a proof file may expand to when read (a proof file is untrusted
#: input: a member claiming more is refused before it is read).
MAX_ARRAY_BYTES = 1 << 32


def write_proof(path, proof: Proof, scenario, source: str | None = None) -> Path:
    """Write a proven :class:`Proof` of ``scenario`` to ``path``; returns the path.

    The file is a zip archive (``.npz``-like): ``header.json`` (the claim, digest, model,
    lattice, refinement and summary) and one ``.npy`` member per array (``ARRAYS``),
    compressed. It is written to a temporary file beside ``path`` and renamed, so a
    half-written proof never looks complete. ``source`` is how ``nopath verify`` finds the
    scenario again (default: its built-in name or file path).
    """
    src = source or _source_of(scenario)
    doc = proof_document(proof, scenario, src)
    arrays = doc.pop("arrays")
    doc["arrays"] = {k: {"dtype": v.dtype.str, "shape": list(v.shape)} for k, v in arrays.items()}
    p = Path(path)
    with atomic_path(p) as tmp, zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_LZMA) as z:
        z.writestr("header.json", json.dumps(doc, indent=1) + "\n")
        for name, a in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(a), allow_pickle=False)
            z.writestr(f"{name}.npy", buf.getvalue())
    return p


def read_proof(path) -> dict:
    """The document of a proof file: the header's fields, arrays decoded under ``"arrays"``.

    Raises :class:`InputError` for a missing or damaged file, a version-1 (JSON) file, or an
    array whose declared type or shape does not match the header."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            head = f.read(4)
    except FileNotFoundError:
        raise InputError(f"no such proof file: {p}") from None
    except OSError as e:
        raise InputError(f"{p}: cannot read the proof file ({e})") from None
    if head[:1] == b"{":  # the JSON of version 1
        try:
            old = json.loads(p.read_text())
        except (OSError, ValueError, UnicodeDecodeError) as e:
            raise InputError(f"{p}: not a proof file ({e})") from None
        if isinstance(old, dict) and old.get("format") == FORMAT:
            raise InputError(
                f"{p}: proof format version {old.get('version')!r} (JSON, written by an earlier "
                f"nopath); this nopath reads version {VERSION}: prove again with "
                "'nopath certify ... --proof FILE'"
            )
        got = old.get("format") if isinstance(old, dict) else None
        raise InputError(f"{p}: not a nopath proof file (format {got!r})")
    try:
        with zipfile.ZipFile(p) as z:
            header = json.loads(z.read("header.json").decode("utf-8"))
            if not isinstance(header, dict) or header.get("format") != FORMAT:
                got = header.get("format") if isinstance(header, dict) else None
                raise InputError(f"{p}: not a nopath proof file (format {got!r})")
            if header.get("version") != VERSION:
                raise InputError(
                    f"{p}: proof format version {header.get('version')!r}, this nopath reads "
                    f"version {VERSION}"
                )
            declared = header.get("arrays")
            if not isinstance(declared, dict):
                raise InputError(f"{p}: the header lists no arrays")
            arrays = {}
            for name, (dtype, _) in ARRAYS.items():
                info = declared.get(name)
                member = f"{name}.npy"
                if not isinstance(info, dict) or member not in z.namelist():
                    raise InputError(f"{p}: array {name} is missing")
                size = z.getinfo(member).file_size
                if size > MAX_ARRAY_BYTES:
                    raise InputError(f"{p}: array {name} is larger than {MAX_ARRAY_BYTES} bytes")
                shape = info.get("shape")
                if not (isinstance(shape, list) and all(_count(n) for n in shape)):
                    raise InputError(f"{p}: array {name}: the header's shape {shape!r} is no shape")
                with z.open(member) as f:
                    arrays[name] = _read_npy(f, p, name, dtype, shape, size)
    except InputError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, UnicodeDecodeError, OSError, EOFError) as e:
        raise InputError(f"{p}: not a proof file ({type(e).__name__}: {e})") from None
    check_header(header, p)
    header["arrays"] = arrays
    return header


def _read_npy(f, p, name: str, dtype: str, shape: list, size: int) -> np.ndarray:
    """One ``.npy`` member, its own header checked against the proof header's type and shape
    before anything is allocated: the bytes it claims must fit the member (``size``), so a
    file cannot make the reader allocate more than it holds."""
    try:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            got_shape, fortran, dt = np.lib.format.read_array_header_1_0(f)
        elif version == (2, 0):
            got_shape, fortran, dt = np.lib.format.read_array_header_2_0(f)
        else:
            raise ValueError(f"npy format version {version}")
    except (ValueError, SyntaxError, TypeError, KeyError, tokenize.TokenError) as e:
        # NumPy reads the .npy header with ast.literal_eval: damaged bytes raise any of these
        raise InputError(f"{p}: array {name}: not a NumPy array ({type(e).__name__})") from None
    if dt.str != dtype or list(got_shape) != list(shape) or dt.hasobject:
        raise InputError(
            f"{p}: array {name} is {dt.str} {list(got_shape)}, the header says {dtype} {shape}"
        )
    nbytes = int(np.prod(shape, dtype=object)) * dt.itemsize
    if nbytes > size:
        raise InputError(
            f"{p}: array {name} claims {nbytes} bytes, more than the {size} the file holds"
        )
    raw = f.read(nbytes)
    if len(raw) != nbytes:
        raise InputError(f"{p}: array {name} is cut short ({len(raw)} of {nbytes} bytes)")
    a = np.frombuffer(raw, dtype=dt)
    return (a.reshape(shape, order="F" if fortran else "C")).copy()


def _vector(v, n: int | None = None) -> bool:
    return isinstance(v, list) and (n is None or len(v) == n) and all(finite_number(x) for x in v)


def check_header(h: dict, where) -> None:
    """InputError naming ``where`` and the field for a header whose fields have the wrong type
    or shape (a proof file is untrusted input: nothing downstream may meet a string where it
    reads a number, or a number it cannot convert)."""

    def bad(field: str, why: str):
        raise InputError(f"{where}: proof header field {field}: {why}")

    lat = h.get("lattice")
    if not isinstance(lat, dict):
        bad("lattice", "missing or not a mapping")
    d = lat.get("dim")
    if isinstance(d, bool) or not isinstance(d, int) or not 1 <= d <= 64:
        bad("lattice.dim", f"must be an integer 1..64, got {d!r}")
    if not (finite_number(lat.get("resolution")) and lat["resolution"] > 0):
        bad("lattice.resolution", f"must be a finite number > 0, got {lat.get('resolution')!r}")
    if not _vector(lat.get("offset"), d):
        bad("lattice.offset", f"must be {d} finite numbers")
    if "cut" in h and not _vector(h["cut"], d):
        bad("cut", f"must be {d} finite numbers")
    for key in ("lower", "upper", "start", "goal"):
        if not _vector(h.get(key), d):
            bad(key, f"must be {d} finite numbers")
    path = h.get("path")
    if not (isinstance(path, list) and path and all(_vector(q, d) for q in path)):
        bad("path", f"must be a list of configurations of {d} finite numbers")
    for key in ("epsilon", "margin"):  # their values are the verifier's to judge
        if not finite_number(h.get(key)):
            bad(key, f"must be a finite number, got {h.get(key)!r}")
    pose = h.get("base_pose")
    if pose is not None and not (isinstance(pose, list) and all(_vector(r, 4) for r in pose)):
        bad("base_pose", "must be a 4 x 4 list of finite numbers")
    names = h.get("joint_names")
    if not (isinstance(names, list) and all(isinstance(n, str) for n in names)):
        bad("joint_names", "must be a list of names")
    for key in ("scenario", "model", "refinement", "summary"):
        if not isinstance(h.get(key), dict):
            bad(key, "missing or not a mapping")
    sc = h["scenario"]
    for key in ("source", "name"):
        if key in sc and not isinstance(sc[key], str):
            bad(f"scenario.{key}", "must be a string")
    if not isinstance(h.get("digest"), str):
        bad("digest", "must be a string")
    ref = h["refinement"]
    if not (isinstance(ref.get("halved"), list) and all(_count(v) for v in ref["halved"])):
        bad("refinement.halved", "must be a list of counts")
    for key in ("leaves", "code_bits"):
        if not _count(ref.get(key)):
            bad(f"refinement.{key}", f"must be an integer >= 0, got {ref.get(key)!r}")
    pairs = h.get("pairs")
    if not isinstance(pairs, list):
        bad("pairs", "must be a list")
    for i, pr in enumerate(pairs):
        if not isinstance(pr, dict):
            bad(f"pairs[{i}]", "must be a mapping")
        for key in ("robot_primitive", "other"):
            if not _count(pr.get(key)):
                bad(f"pairs[{i}].{key}", f"must be an index >= 0, got {pr.get(key)!r}")
        if not isinstance(pr.get("self"), bool):
            bad(f"pairs[{i}].self", "must be true or false")
        for key in ("link", "other_name"):
            if key in pr and not isinstance(pr[key], str):
                bad(f"pairs[{i}].{key}", "must be a name")
    for key in ("bounded_continuous", "continuous", "mimic"):
        if key in h and not isinstance(h[key], list):
            bad(key, "must be a list")


def _count(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**62


def _source_of(scenario) -> str:
    from nopath.scenarios.files import SCENARIO_DIR

    src = Path(str(scenario.source))
    if src.is_file() and src.resolve() == (SCENARIO_DIR / f"{scenario.name}.yaml").resolve():
        return scenario.name  # a built-in: found by name on any installation
    if src.is_file():
        return str(src.resolve())
    return scenario.name
