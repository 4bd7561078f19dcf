"""Proof files: the JSON that ``nopath certify X --proof FILE`` writes and ``nopath verify``
reads, and the digest that ties a proof to one robot, scene and collision model.

Layout (``docs/proofs.md`` §"The proof file"): top-level fields say what is claimed and about
what (scenario, digest, box, start, goal, the lattice, the depth ``epsilon``, the pairs); the
arrays (simplices, vertices and their values, cells) are stored under ``"arrays"`` as
``{"dtype", "shape", "zlib_base64"}`` (little-endian bytes, zlib-compressed, base64).
"""

from __future__ import annotations

import base64
import hashlib
import json
import zlib
from pathlib import Path

import numpy as np

from nopath._version import __version__
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.proof.prover import Proof

FORMAT = "nopath-proof"
VERSION = 1

#: What a proof file claims, in words (also in the file).
CLAIM = (
    "No continuous path from start to goal inside the joint-limit box avoids collision, for "
    "the collision model named by the digest (every point of a closed, odd-parity surface "
    "around the goal or the start is in collision). The claim does not depend on the lattice "
    "resolution."
)


def _hex(a) -> list:
    return [float(x).hex() for x in np.asarray(a, dtype=np.float64).reshape(-1)]


def _mimic(j) -> list:
    m = j.mimic
    return [] if m is None else [[m.joint, _hex([m.multiplier, m.offset])]]


def _hull(p) -> list:
    return [] if p.vertices is None else [_hex(p.vertices)]


def model_digest(sd: SignedDistance, lower, upper, start, goal) -> str:
    """sha256 over the exact robot (joints, primitives), obstacles, collision model pairs, box,
    start and goal (floats as hex, so any change of any number changes the digest)."""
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
        "box": [_hex(lower), _hex(upper)],
        "endpoints": [_hex(start), _hex(goal)],
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _pack(a: np.ndarray) -> dict:
    a = np.ascontiguousarray(a)
    dt = a.dtype.newbyteorder("<")
    raw = a.astype(dt, copy=False).tobytes()
    return {
        "dtype": dt.str,
        "shape": list(a.shape),
        "zlib_base64": base64.b64encode(zlib.compress(raw, 6)).decode("ascii"),
    }


def unpack(entry: dict) -> np.ndarray:
    """One ``"arrays"`` entry of a proof file -> the array."""
    try:
        raw = zlib.decompress(base64.b64decode(entry["zlib_base64"]))
        return np.frombuffer(raw, dtype=np.dtype(entry["dtype"])).reshape(entry["shape"]).copy()
    except (KeyError, ValueError, TypeError, zlib.error) as e:
        raise InputError(f"proof file: a damaged array ({e})") from None


def proof_document(proof: Proof, scenario, source: str) -> dict:
    """The JSON document of a proven :class:`Proof` of ``scenario``'s problem."""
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
    return {
        "format": FORMAT,
        "version": VERSION,
        "claim": CLAIM,
        "nopath_version": __version__,
        "scenario": {"source": source, "name": scenario.name},
        "digest": model_digest(sd, prob.lower, prob.upper, prob.start, prob.goal),
        "model": prob.model,
        "joint_names": list(prob.joint_names),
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
        "values_at": "vertex clipped into [lower, upper]",
        "pairs": pairs,
        "summary": proof.to_dict(),
        "arrays": {
            "simplex_base": _pack(data.bases.astype(np.int32)),
            "simplex_perm": _pack(data.perms.astype(np.int8)),
            "vertices": _pack(data.vertices.astype(np.int32)),
            "values": _pack(data.values.astype(np.float64)),
            "vertex_pair": _pack(data.vertex_pairs.astype(np.int32)),
            "leaf_simplex": _pack(data.leaf_simplex.astype(np.int32)),
            "leaf_level": _pack(data.leaf_level.astype(np.int8)),
            "leaf_code": _pack(data.leaf_code.astype(np.int64)),
            "leaf_bound": _pack(data.leaf_bound.astype(np.float64)),
        },
    }


def write_proof(path, proof: Proof, scenario, source: str | None = None) -> Path:
    """Write a proven :class:`Proof` of ``scenario`` to ``path`` (JSON); returns the path.

    ``source`` is how ``nopath verify`` finds the scenario again (default: its built-in name
    or file path).
    """
    src = source or _source_of(scenario)
    doc = proof_document(proof, scenario, src)
    p = Path(path)
    p.write_text(json.dumps(doc, indent=1) + "\n")
    return p


def read_proof(path) -> dict:
    """The document of a proof file, arrays decoded (``doc["arrays"][name]`` is an ndarray)."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"no such proof file: {p}") from None
    except (OSError, ValueError) as e:
        raise InputError(f"{p}: not a proof file ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"{p}: not a nopath proof file (format {doc.get('format')!r})")
    if doc.get("version") != VERSION:
        raise InputError(f"{p}: proof format version {doc.get('version')!r}, expected {VERSION}")
    doc["arrays"] = {k: unpack(v) for k, v in doc.get("arrays", {}).items()}
    return doc


def _source_of(scenario) -> str:
    from nopath.scenarios.files import SCENARIO_DIR

    src = Path(str(scenario.source))
    if src.is_file() and src.resolve() == (SCENARIO_DIR / f"{scenario.name}.yaml").resolve():
        return scenario.name  # a built-in: found by name on any installation
    if src.is_file():
        return str(src.resolve())
    return scenario.name
