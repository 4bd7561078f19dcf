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
    path = tmp_path_factory.mktemp("proof") / "planar.json"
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
    d = r.to_dict()
    json.dumps(d)
    assert d["ok"] is True and d["scenario"] == NAME


LEAF_ARRAYS = ("leaf_simplex", "leaf_level", "leaf_code", "leaf_bound")


def keep_leaves(arrays: dict, keep: np.ndarray) -> None:
    """Keep only the cells where ``keep`` (in place)."""
    for k in LEAF_ARRAYS:
        arrays[k] = arrays[k][keep]


def test_a_wrong_vertex_value_is_caught(doc):
    bad = copy.deepcopy(doc)
    v = bad["arrays"]["values"]
    i = int(np.argmin(v))  # the deepest vertex: claim it is free
    v[i] = -v[i] + 0.1
    r = verify_proof(bad)
    assert not r.ok and "values" in failed(r)


def test_a_dropped_simplex_opens_the_surface(doc):
    bad = copy.deepcopy(doc)
    a = bad["arrays"]
    keep = np.ones(len(a["simplex_base"]), bool)
    keep[len(keep) // 2] = False
    old = np.flatnonzero(keep)
    remap = np.full(len(keep), -1)
    remap[old] = np.arange(len(old))
    a["simplex_base"], a["simplex_perm"] = a["simplex_base"][keep], a["simplex_perm"][keep]
    keep_leaves(a, remap[a["leaf_simplex"]] >= 0)
    a["leaf_simplex"] = remap[a["leaf_simplex"]].astype(np.int32)
    r = verify_proof(bad)
    assert not r.ok and "closure" in failed(r)


def test_a_dropped_cell_leaves_the_surface_uncovered(doc):
    bad = copy.deepcopy(doc)
    a = bad["arrays"]
    keep = np.ones(len(a["leaf_simplex"]), bool)
    keep[0] = False
    keep_leaves(a, keep)
    r = verify_proof(bad)
    assert not r.ok and "cover" in failed(r)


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


def test_cli_exit_status(proof_file, tmp_path, capsys):
    assert main(["verify", str(proof_file), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("PROOF HOLDS")
    doc = json.loads(proof_file.read_text())
    doc["epsilon"] = -0.05
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["verify", str(bad), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["ok"] is False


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
    out = tmp_path / "blocks.json"
    write_proof(out, p, sc)
    r = verify_proof(out)
    assert r.ok, r.failed
