"""Hostile and broken input, fuzzed: every case is an answer or an InputError naming the file.

A mutation corpus made from the project's own files (built-in scenarios and URDFs, an SRDF,
query lines, a certificate JSON, a proof file) is mutated by hypothesis: structural mutations
(a leaf replaced by NaN, infinities, huge or negative numbers, wrong types, deep nesting; a key
or element deleted or duplicated; a joint tree closed into a cycle; limits swapped) and byte
mutations (truncation, deletion, insertion). Reading a mutated file must either succeed or raise
:class:`nopath.InputError` whose message names the file; any other exception (a traceback for
the user), a hang or a memory blow-up fails the test.

The default run draws ``NOPATH_FUZZ_EXAMPLES`` examples per input kind (default 60); a longer
run is ``NOPATH_FUZZ_EXAMPLES=2000 python -m pytest tests/test_fuzz.py``.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nopath
from nopath.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
BUILTIN = ROOT / "src" / "nopath" / "scenarios"
DATA = Path(__file__).resolve().parent / "data"
EXAMPLES = int(os.environ.get("NOPATH_FUZZ_EXAMPLES", "60"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,  # the same cases on every run (the seed is the test's name)
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

#: Values a hostile file puts where a number, name or list belongs.
HOSTILE = [
    float("nan"),
    float("inf"),
    float("-inf"),
    1e308,
    -1e308,
    10**400,
    0,
    -1,
    "",
    "x",
    "nan",
    "1e999",
    None,
    True,
    [],
    {},
    [1, 2],
    {"a": 1},
]


def _deep(n: int = 300):
    v: list = []
    for _ in range(n):
        v = [v]
    return v


HOSTILE_VALUES = st.sampled_from(HOSTILE) | st.builds(_deep, st.integers(50, 400))


def _clean(fn, *paths: Path):
    """Run ``fn``; an InputError must name one of ``paths`` (its name at least); nothing else
    may escape."""
    try:
        return fn()
    except InputError as exc:
        msg = str(exc)
        named = any(p.name in msg or str(p) in msg for p in paths)
        assert named, f"the error names none of {[str(p) for p in paths]}: {msg}"
        assert "Traceback" not in msg
        return None


# ------------------------------------------------------------------ structural mutations
def _paths(obj, prefix=()):
    """Every (path, value) of a nested dict/list."""
    yield prefix, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, (*prefix, i))


def _edit(obj, path, value=None, delete=False):
    """A copy of ``obj`` with the entry at ``path`` set to ``value`` (or deleted)."""
    if not path:
        return obj if delete else value
    obj = copy.deepcopy(obj)
    cur = obj
    for k in path[:-1]:
        cur = cur[k]
    if delete:
        del cur[path[-1]]
    else:
        cur[path[-1]] = value
    return obj


def _set(obj, path, value):
    return _edit(obj, path, value)


def _delete(obj, path):
    return _edit(obj, path, delete=True)


@st.composite
def _mutated_data(draw, data):
    """``data`` with 1-3 structural mutations."""
    out = data
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, _ in _paths(out)]
        path = draw(st.sampled_from(paths))
        op = draw(st.sampled_from(["replace", "replace", "delete", "duplicate"]))
        if op == "replace":
            out = _set(out, path, draw(HOSTILE_VALUES))
        elif op == "delete":
            out = _delete(out, path)
        else:  # a list entry duplicated (duplicate obstacle names and the like)
            parent = path[:-1]
            holder = out
            for k in parent:
                holder = holder[k]
            if isinstance(holder, list) and path:
                out = _set(out, parent, [*holder, copy.deepcopy(holder[path[-1]])])
    return out


def _dump_yaml(data) -> str:
    try:
        return yaml.safe_dump(data, default_flow_style=None)
    except (yaml.YAMLError, RecursionError, ValueError):
        return json.dumps(data, default=str)


#: Bytes a byte mutation inserts (YAML tags and anchors, brackets, control characters).
JUNK = ["{", "}", "[", "]", ":", "\t", "!!python/object/apply:os.system ['true']", "&a", "*a"]
JUNK += ["<", ">", '"', "\x00", "nan", "-", "\n  - ", "<<: *a", "!!binary AAAA", "? [a]"]


@st.composite
def _byte_mutation(draw, text: str) -> str:
    n = len(text)
    op = draw(st.sampled_from(["truncate", "delete", "insert"]))
    i = draw(st.integers(0, n))
    if op == "truncate":
        return text[:i]
    j = draw(st.integers(i, min(n, i + 40)))
    if op == "delete":
        return text[:i] + text[j:]
    junk = draw(st.sampled_from(JUNK))
    return text[:i] + junk + text[i:]


# ------------------------------------------------------------------ scenario files
SCENARIOS = ["planar-2dof", "4dof-link2", "scara-small", "shoulder-joint"]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """A copy of the built-in scenarios (their URDFs beside them) to mutate in."""
    root = tmp_path_factory.mktemp("corpus")
    for f in BUILTIN.iterdir():
        if f.suffix in (".yaml", ".urdf"):
            shutil.copy(f, root / f.name)
    for f in ("self_post.yaml", "post_arm.urdf"):
        shutil.copy(DATA / f, root / f)
    return root


def _scenario_data(corpus, name):
    return yaml.safe_load((corpus / f"{name}.yaml").read_text())


@FUZZ
@given(st.data())
def test_mutated_scenario_yaml(corpus, data):
    name = data.draw(st.sampled_from(SCENARIOS))
    base = _scenario_data(corpus, name)
    path = corpus / "fuzzed.yaml"
    if data.draw(st.booleans()):
        text = _dump_yaml(data.draw(_mutated_data(base)))
    else:
        text = data.draw(_byte_mutation((corpus / f"{name}.yaml").read_text()))
    path.write_text(text)
    sc = _clean(lambda: nopath.load_scenario(path), path)
    if sc is not None:  # what loads must hold finite, ordered limits and endpoints inside them
        assert np.all(np.isfinite(sc.lower)) and np.all(np.isfinite(sc.upper))
        assert np.all(sc.lower <= sc.upper)
        assert np.all(np.isfinite(sc.start)) and np.all(np.isfinite(sc.goal))
        assert math.isfinite(sc.resolution) and sc.resolution > 0


# ------------------------------------------------------------------ URDF files
URDFS = {"planar-2dof": "planar_2dof.urdf", "4dof-link2": "box_arm_4dof.urdf"}
URDF_HOSTILE = ["nan", "inf", "-inf", "1e999", "-1", "0", "", "a b c", "0 0", "1e308 1e308 1e308"]


@st.composite
def _mutated_urdf(draw, text: str) -> str:
    root = ET.fromstring(text)
    elems = list(root.iter())
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["attr", "attr", "delete", "duplicate", "cycle", "swap"]))
        e = draw(st.sampled_from(elems))
        if op == "attr" and e.attrib:
            key = draw(st.sampled_from(sorted(e.attrib)))
            e.set(key, draw(st.sampled_from(URDF_HOSTILE)))
        elif op == "delete":
            for parent in root.iter():
                if e in list(parent):
                    parent.remove(e)
                    break
        elif op == "duplicate" and e is not root:
            root.append(copy.deepcopy(e))
        elif op == "cycle":  # the first joint's parent becomes the last joint's child
            joints = root.findall("joint")
            if len(joints) >= 2:
                first, last = joints[0].find("parent"), joints[-1].find("child")
                if first is not None and last is not None:
                    first.set("link", last.get("link", ""))
        elif op == "swap":  # joint limits lower > upper
            for lim in root.iter("limit"):
                lo, hi = lim.get("lower"), lim.get("upper")
                if lo is not None and hi is not None:
                    lim.set("lower", hi)
                    lim.set("upper", lo)
                    break
    return ET.tostring(root, encoding="unicode")


@FUZZ
@given(st.data())
def test_mutated_urdf(corpus, data):
    name = data.draw(st.sampled_from(sorted(URDFS)))
    text = (corpus / URDFS[name]).read_text()
    urdf = corpus / "fuzzed.urdf"
    if data.draw(st.booleans()):
        urdf.write_text(data.draw(_mutated_urdf(text)))
    else:
        urdf.write_text(data.draw(_byte_mutation(text)))
    sc_path = corpus / "fuzzed_urdf.yaml"
    sc_text = (corpus / f"{name}.yaml").read_text().replace(URDFS[name], "fuzzed.urdf")
    sc_path.write_text(sc_text)
    _clean(lambda: nopath.load_scenario(sc_path), urdf, sc_path)


# ------------------------------------------------------------------ SRDF files
SRDF = (
    '<robot name="post_arm"><group name="arm"><joint name="shoulder"/><joint name="elbow"/>'
    '</group><group_state name="home" group="arm"><joint name="shoulder" value="0"/>'
    '<joint name="elbow" value="-2"/></group_state>'
    '<disable_collisions link1="forearm" link2="base" reason="Never"/></robot>'
)


@FUZZ
@given(st.data())
def test_mutated_srdf(corpus, data):
    srdf = corpus / "fuzzed.srdf"
    if data.draw(st.booleans()):
        srdf.write_text(data.draw(_mutated_urdf(SRDF)))
    else:
        srdf.write_text(data.draw(_byte_mutation(SRDF)))
    text = (corpus / "self_post.yaml").read_text()
    text = text.replace(
        "robot: {urdf: post_arm.urdf}", "robot: {urdf: post_arm.urdf, srdf: fuzzed.srdf}"
    )
    text = text.replace("start: {shoulder: 0.0, elbow: -2.0}", "start: home")
    path = corpus / "fuzzed_srdf.yaml"
    path.write_text(text)
    _clean(lambda: nopath.load_scenario(path), srdf, path)


# ------------------------------------------------------------------ query lines
QUERY = {"id": "q", "start": [1.8, -0.5], "goal": {"shoulder": 0.0, "elbow": 0.0}}


@pytest.fixture(scope="module")
def planar():
    sc = nopath.load_scenario("planar-2dof")
    return sc, sc.problem()


@FUZZ
@given(st.data())
def test_mutated_query_lines(tmp_path, planar, data):
    from nopath.batch.queries import scan_queries

    sc, problem = planar
    names = sc.robot.joint_names
    base = dict(QUERY, goal=dict(zip(names, [0.0, 0.0], strict=True)))
    lines = []
    for _ in range(data.draw(st.integers(1, 4))):
        if data.draw(st.booleans()):
            lines.append(json.dumps(data.draw(_mutated_data(base)), default=str))
        else:
            lines.append(data.draw(_byte_mutation(json.dumps(base))))
    path = tmp_path / "fuzzed.jsonl"
    path.write_text("\n".join(lines) + "\n")
    scanned = scan_queries(path, sc, problem)  # never raises for a readable file
    for lineno, msg in scanned.bad:
        assert msg.startswith(f"{path}:{lineno}: "), msg
    for q in scanned.queries:
        assert np.all(np.isfinite(q.start)) and np.all(np.isfinite(q.goal))


# ------------------------------------------------------------------ certificate JSON
@pytest.fixture(scope="module")
def certificate_dict():
    cert = nopath.certify("planar-2dof", config=nopath.CertifyConfig(witness_time=0))
    return json.loads(json.dumps(cert.to_dict()))


@FUZZ
@given(st.data())
def test_mutated_certificate_json(tmp_path, certificate_dict, data):
    from nopath.certificate.summary import headline, summary_html, summary_rows
    from nopath.cli.view import _read_certificate

    path = tmp_path / "fuzzed.json"
    if data.draw(st.booleans()):
        path.write_text(json.dumps(data.draw(_mutated_data(certificate_dict)), default=str))
    else:
        path.write_text(data.draw(_byte_mutation(json.dumps(certificate_dict))))
    d = _clean(lambda: _read_certificate(path), path)
    if d is not None:  # what is read is rendered without a traceback
        headline(d)
        summary_rows(d)
        summary_html(d)


# ------------------------------------------------------------------ proof files
@pytest.fixture(scope="module")
def proof_file(tmp_path_factory):
    pytest.importorskip("coal", reason="the verifier needs coal (nopath[verify])")
    from nopath.proof import write_proof

    cert = nopath.certify("planar-2dof", config=nopath.CertifyConfig(witness_time=0, prove=True))
    assert cert.proof.proven
    path = tmp_path_factory.mktemp("proof") / "p.proof.npz"
    write_proof(path, cert.proof, nopath.load_scenario("planar-2dof"))
    return path


@FUZZ
@given(st.data())
def test_mutated_proof_file(tmp_path, proof_file, data):
    from nopath.proof import verify_proof

    with zipfile.ZipFile(proof_file) as z:
        members = {n: z.read(n) for n in z.namelist()}
    header = json.loads(members["header.json"])
    op = data.draw(st.sampled_from(["header", "header", "array", "truncate"]))
    path = tmp_path / "fuzzed.proof.npz"
    if op == "header":
        members["header.json"] = json.dumps(data.draw(_mutated_data(header)), default=str).encode()
    elif op == "array":
        name = data.draw(st.sampled_from(sorted(n for n in members if n.endswith(".npy"))))
        raw = members[name]
        i = data.draw(st.integers(0, len(raw)))
        members[name] = raw[:i] + data.draw(st.binary(max_size=16)) + raw[i + 1 :]
    if op == "truncate":
        raw = proof_file.read_bytes()
        path.write_bytes(raw[: data.draw(st.integers(0, len(raw)))])
    else:
        with zipfile.ZipFile(path, "w") as z:
            for n, b in members.items():
                z.writestr(n, b)
    result = _clean(lambda: verify_proof(path), path)
    if result is not None and op != "truncate":
        # a changed file may still hold (a field the claim does not read), but it is checked
        assert isinstance(result.ok, bool)


# ------------------------------------------------------------------ nothing outside what was asked
def test_a_package_uri_cannot_leave_its_package(tmp_path):
    from nopath.model.meshes import resolve_mesh_uri

    pkg = tmp_path / "share" / "arm"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "meshes" / "link.stl").write_text("solid x\nendsolid x\n")
    secret = tmp_path / "secret.stl"
    secret.write_text("solid s\nendsolid s\n")
    (pkg / "meshes" / "out.stl").symlink_to(secret)
    urdf = pkg / "arm.urdf"
    ok = resolve_mesh_uri("package://arm/meshes/link.stl", urdf, [tmp_path / "share"])
    assert ok == pkg / "meshes" / "link.stl"
    for uri in ("package://arm/../secret.stl", "package://arm/meshes/../../../secret.stl",
                "package://arm/meshes/out.stl"):  # fmt: skip
        with pytest.raises(InputError, match="leaves its package 'arm'"):
            resolve_mesh_uri(uri, urdf, [tmp_path / "share"])


def test_yaml_tags_that_construct_objects_are_refused(tmp_path):
    marker = tmp_path / "constructed"
    path = tmp_path / "evil.yaml"
    path.write_text(
        f"name: !!python/object/apply:os.system ['touch {marker}']\nrobot: {{urdf: x.urdf}}\n"
    )
    with pytest.raises(InputError, match=r"evil\.yaml"):
        nopath.load_scenario(path)
    assert not marker.exists()


def test_a_proof_names_only_a_scenario(tmp_path, proof_file):
    from nopath.proof import verify_proof
    from nopath.proof.export import read_proof

    doc = read_proof(proof_file)
    doc["scenario"]["source"] = "/etc/passwd"
    with pytest.raises(InputError, match="neither a built-in nor a scenario file"):
        verify_proof(doc)


def test_a_proof_array_cannot_claim_more_than_the_file_holds(tmp_path, proof_file):
    from nopath.proof import verify_proof

    with zipfile.ZipFile(proof_file) as z:
        members = {n: z.read(n) for n in z.namelist()}
    header = json.loads(members["header.json"])
    raw = members["values.npy"]
    n = header["arrays"]["values"]["shape"][0]
    huge = 10**12
    # the .npy header and the proof header both claim 10^12 values (8 TB): refused unread
    members["values.npy"] = raw.replace(f"({n},)".encode(), f"({huge},)".encode(), 1)
    header["arrays"]["values"]["shape"] = [huge]
    members["header.json"] = json.dumps(header).encode()
    path = tmp_path / "huge.proof.npz"
    with zipfile.ZipFile(path, "w") as z:
        for name, b in members.items():
            z.writestr(name, b)
    with pytest.raises(InputError, match=r"claims .* bytes, more than"):
        verify_proof(path)
