"""``nopath verify``: the independent checker of exported proofs.

Every test but the first changes one thing a proof rests on (a value, a simplex, a cell, the
depth, the scene, the path) and expects the verifier to refuse it; the first checks that a
proof of an infeasible built-in (planar-2dof: the goal is enclosed by two disks, see its
scenario file) holds. The verifier's distances come from coal, not from nopath's kernels.
"""

from __future__ import annotations

import copy
import json
import shutil

import numpy as np
import pytest

import nopath
from nopath.cli.main import main
from nopath.errors import InputError
from nopath.proof import ProofConfig, prove
from nopath.proof.export import read_proof, write_proof
from nopath.scenarios.files import SCENARIO_DIR

pytest.importorskip("coal")

from nopath.proof.verify import verify_proof

NAME = "planar-2dof"


@pytest.fixture(scope="module")
def proof_file(tmp_path_factory):
    sc = nopath.load_scenario(NAME)
    p = prove(sc.problem(), 0.05, seed=0, config=ProofConfig(time_budget=60))
    assert p.proven, p.failed
    path = tmp_path_factory.mktemp("proof") / "planar.proof.npz"
    write_proof(path, p, sc)
    return path


@pytest.fixture
def doc(proof_file):
    return read_proof(proof_file)


def failed(report) -> set[str]:
    return {c.name for c in report.checks if not c.ok}


def test_a_proof_of_an_enclosed_goal_holds(proof_file):
    r = verify_proof(proof_file)
    assert r.ok, r.failed
    names = [c.name for c in r.checks]
    for want in ("format", "digest", "pairs", "values", "mixed", "closure", "parity", "cover"):
        assert want in names
    assert r.cells > 0 and r.worst_bound < 0
    # the verifier bounds the cells the prover accepted (the prover's surface test is a little
    # looser, so it may have checked a few more); both reports count them the same way
    accepted = read_proof(proof_file)["refinement"]["leaves"]
    assert 0.99 * accepted <= r.cells <= accepted
    d = r.to_dict()
    json.dumps(d)
    assert d["ok"] is True and d["scenario"] == NAME


def mask_bits(a: dict) -> np.ndarray:
    """The mask's bits without the padding of its last byte."""
    bits = np.unpackbits(a["split_mask"]).astype(bool)
    d = len(a["simplex_base"][0])
    used = len(a["simplex_base"]) + sum(rows * 2**d for _, rows in level_rows(a, d))
    return bits[:used]


def set_mask(a: dict, bits: np.ndarray) -> None:
    a["split_mask"] = np.packbits(bits.astype(np.uint8))


def level_rows(a: dict, d: int) -> list[tuple[int, int]]:
    """(start bit, rows) of each level-L >= 1 block of the mask: one row of 2^d bits per cell
    halved at level L - 1."""
    bits = np.unpackbits(a["split_mask"]).astype(bool)
    n = len(a["simplex_base"])
    out, at, halved = [], n, int(bits[:n].sum())
    while halved and at + halved * 2**d <= len(bits):
        out.append((at, halved))
        block = bits[at : at + halved * 2**d]
        at += halved * 2**d
        halved = int(block.sum())
    return out


def test_a_wrong_vertex_value_is_caught(doc):
    bad = copy.deepcopy(doc)
    v = bad["arrays"]["values"]
    i = int(np.argmin(v))  # the deepest vertex: claim it is free
    v[i] = -v[i] + 0.1
    r = verify_proof(bad)
    assert not r.ok and "values" in failed(r)


def test_a_dropped_simplex_opens_the_surface(doc):
    # drop a simplex that the cover did not halve and whose vertices all belong to others (the
    # vertex table, derived from the simplices, stays the same)
    from nopath.proof.verify import permutations, simplex_vertices

    bad = copy.deepcopy(doc)
    a = bad["arrays"]
    d = len(a["simplex_base"][0])
    V = simplex_vertices(a["simplex_base"].astype(np.int64), permutations(d)[a["simplex_perm"]])
    _, inv, count = np.unique(V.reshape(-1, d), axis=0, return_inverse=True, return_counts=True)
    shared = np.all(count[inv.reshape(len(V), d + 1)] > 1, axis=1)
    bits = mask_bits(a)
    n = len(V)
    start, rows = level_rows(a, d)[0]
    block = bits[start : start + rows * 2**d].reshape(rows, 2**d)
    row_of = np.full(n, -1)
    row_of[np.flatnonzero(bits[:n])] = np.arange(rows)
    # not halved, or halved with no half halved again: its bits are easy to take out
    easy = ~bits[:n] | ((row_of >= 0) & ~block[np.maximum(row_of, 0)].any(axis=1))
    i = int(np.flatnonzero(shared & easy)[0])
    keep = np.ones(n, bool)
    keep[i] = False
    a["simplex_base"], a["simplex_perm"] = a["simplex_base"][keep], a["simplex_perm"][keep]
    drop = [i]
    if row_of[i] >= 0:
        drop += list(range(start + row_of[i] * 2**d, start + (row_of[i] + 1) * 2**d))
    set_mask(a, np.delete(bits, drop))
    r = verify_proof(bad)
    assert failed(r) == {"closure"}, r.to_dict()


def test_a_cell_not_halved_leaves_the_surface_uncovered(doc):
    # a simplex the cover halved, whose halves it did not halve again: mark it a leaf
    bad = copy.deepcopy(doc)
    a = bad["arrays"]
    d = len(a["simplex_base"][0])
    bits = mask_bits(a)
    n = len(a["simplex_base"])
    start, rows = level_rows(a, d)[0]
    block = bits[start : start + rows * 2**d].reshape(rows, 2**d)
    j = int(np.flatnonzero(~block.any(axis=1))[0])  # its children: none halved
    i = int(np.flatnonzero(bits[:n])[j])
    bits[i] = False
    bits = np.delete(bits, np.arange(start + j * 2**d, start + (j + 1) * 2**d))
    set_mask(a, bits)
    r = verify_proof(bad)
    assert failed(r) == {"cover"}, r.to_dict()


def test_a_mask_with_bits_past_its_end_is_malformed(doc):
    bad = copy.deepcopy(doc)
    a = bad["arrays"]
    a["split_mask"] = np.concatenate([a["split_mask"], np.array([255], np.uint8)])
    r = verify_proof(bad)
    assert "format" in failed(r)


def test_a_missing_vertex_value_is_malformed(doc):
    bad = copy.deepcopy(doc)
    bad["arrays"]["values"] = bad["arrays"]["values"][:-1]
    r = verify_proof(bad)
    assert "format" in failed(r)


def test_a_lower_margin_in_the_file_is_not_accepted(doc):
    # the verifier demands its own margin (1e-4 m) even when the file asks for less
    from nopath.proof.verify import MARGIN

    bad = copy.deepcopy(doc)
    bad["margin"] = 0.0
    r = verify_proof(bad)
    assert r.ok
    fmt = next(c for c in r.checks if c.name == "format")
    assert f"margin {MARGIN:g} m" in fmt.detail
    bad["margin"] = 10.0  # a larger one is demanded: the cover cannot meet it
    r = verify_proof(bad)
    assert failed(r) == {"cover"}


@pytest.mark.parametrize("epsilon", [0.0, -0.05, 5.0])
def test_a_changed_depth_is_caught(doc, epsilon):
    bad = copy.deepcopy(doc)
    bad["epsilon"] = epsilon
    r = verify_proof(bad)
    assert not r.ok, r.to_dict()


def test_a_moved_path_end_is_caught(doc):
    bad = copy.deepcopy(doc)
    bad["path"] = [bad["path"][0], [0.3, 0.3]]
    r = verify_proof(bad)
    assert not r.ok


def _scenario_with(tmp_path, old: str, new: str):
    text = (SCENARIO_DIR / f"{NAME}.yaml").read_text()
    assert old in text
    shutil.copy(SCENARIO_DIR / "planar_2dof.urdf", tmp_path / "planar_2dof.urdf")
    path = tmp_path / "changed.yaml"
    path.write_text(text.replace(old, new))
    return path


def test_a_changed_scene_fails_the_digest(proof_file, tmp_path):
    sc = _scenario_with(tmp_path, "radius: 0.45}", "radius: 0.449}")
    r = verify_proof(proof_file, sc)
    assert not r.ok and "digest" in failed(r)


def test_thinner_obstacles_fail_the_cover_not_only_the_digest(proof_file, tmp_path):
    # the disks at a third of their radius: the recorded surface is no longer in collision
    sc = _scenario_with(tmp_path, "radius: 0.45}", "radius: 0.15}")
    r = verify_proof(proof_file, sc, check_digest=False)
    assert not r.ok
    assert failed(r) & {"values", "cover"}


def _rewrite(src, dst, **changes):
    """Copy a proof file, changing fields of its header."""
    import zipfile

    with zipfile.ZipFile(src) as z, zipfile.ZipFile(dst, "w") as out:
        for name in z.namelist():
            data = z.read(name)
            if name == "header.json":
                header = json.loads(data)
                header.update(changes)
                data = json.dumps(header).encode()
            out.writestr(name, data)
    return dst


def test_cli_exit_status(proof_file, tmp_path, capsys):
    assert main(["verify", str(proof_file), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("PROOF HOLDS")
    bad = _rewrite(proof_file, tmp_path / "bad.proof.npz", epsilon=-0.05)
    assert main(["verify", str(bad), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["ok"] is False


def test_the_file_is_compact_and_written_whole(proof_file, tmp_path):
    import zipfile

    with zipfile.ZipFile(proof_file) as z:
        names = set(z.namelist())
        header = json.loads(z.read("header.json"))
    assert {"header.json", "split_mask.npy", "values.npy"} <= names
    assert header["version"] == 2 and header["refinement"]["halved"][0] > 0
    assert not list(proof_file.parent.glob(".*.tmp"))  # the temporary file was renamed


def test_a_version_1_file_is_refused_by_its_version(tmp_path, capsys):
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"format": "nopath-proof", "version": 1, "arrays": {}}))
    with pytest.raises(InputError, match="version 1"):
        read_proof(path)
    assert main(["verify", str(path)]) == 2
    assert "version 1" in capsys.readouterr().err


def test_a_header_that_misstates_an_array_is_refused(proof_file, tmp_path):
    header = read_proof(proof_file)
    arrays = {
        k: {"dtype": v.dtype.str, "shape": list(v.shape)} for k, v in header["arrays"].items()
    }
    arrays["values"]["shape"] = [3]
    bad = _rewrite(proof_file, tmp_path / "lie.proof.npz", arrays=arrays)
    with pytest.raises(InputError, match="array values"):
        read_proof(bad)


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "no such proof file"), ("{}", "not a nopath proof file"), ("[1", "not a proof")],
)
def test_cli_bad_input_is_one_line(tmp_path, capsys, content, message):
    path = tmp_path / "p.json"
    if content is not None:
        path.write_text(content)
    assert main(["verify", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_unreadable_document_raises_input_error():
    with pytest.raises(InputError):
        verify_proof(42)


def test_the_verifier_imports_none_of_the_code_it_checks():
    # independence: no tracer, prover, bounds, geometry kernels or sdf evaluation in verify.py
    import ast
    import inspect

    import nopath.proof.verify as v

    src = inspect.getsource(v)
    imported = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module)
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    ours = {m for m in imported if m.startswith("nopath")}
    # _optional only imports coal (or says which extra to install): it computes nothing
    allowed = {"nopath.errors", "nopath._optional", "nopath.proof.export", "nopath.scenarios"}
    assert ours <= allowed, ours
    for call in (".sdf_with_pairs(", ".clearance_bound(", ".check_fn(", "sd.fn(", ".evaluate_sdf("):
        assert call not in src, call


def test_capsules_against_boxes_verify(tmp_path):
    # nopath's capsule-box value inside a box is the depth of the segment's deepest point plus
    # the radius (at most coal's penetration depth): the verifier must accept such a proof
    sc_path = _scenario_with(
        tmp_path,
        "- {name: disk_upper, type: sphere, center: [1.4, 0.6, 0.0], radius: 0.45}",
        "- {name: block_upper, type: box, center: [1.4, 0.65, 0.0], size: [0.8, 0.8, 0.5]}",
    )
    text = sc_path.read_text().replace(
        "- {name: disk_lower, type: sphere, center: [1.4, -0.6, 0.0], radius: 0.45}",
        "- {name: block_lower, type: box, center: [1.4, -0.65, 0.0], size: [0.8, 0.8, 0.5]}",
    )
    sc_path.write_text(text)
    sc = nopath.load_scenario(sc_path)
    assert {o.type for o in sc.scene.obstacles} == {"box"}
    p = prove(sc.problem(), 0.05, seed=0)
    assert p.proven, p.failed
    out = tmp_path / "blocks.proof.npz"
    write_proof(out, p, sc)
    r = verify_proof(out)
    assert r.ok, r.failed


def test_the_cover_in_processes_matches_the_cover_in_one(proof_file, monkeypatch):
    # the threshold lowered so that this small proof is split over two spawned processes
    import nopath.proof.verify as v

    one = verify_proof(proof_file, workers=1)
    monkeypatch.setattr(v, "_CELLS_FOR_PROCESSES", 1)
    two = verify_proof(proof_file, workers=2)
    assert one.ok and two.ok
    cover = next(c for c in two.checks if c.name == "cover")
    assert "in 2 processes" in cover.detail
    assert two.cells == one.cells
    assert two.worst_bound == pytest.approx(one.worst_bound, abs=1e-3)
    with pytest.raises(InputError, match="workers"):
        verify_proof(proof_file, workers=0)
