"""``nopath mbm``: MotionBenchMaker problems as nopath scenarios, small (2 per family).

Oracles: the family's own YAML files read here with PyYAML and scipy's rotations (the grasp
target recomputed from the written object pose, the query and the problem's ee_offset; the
rigid World variation keeps the nominal distances between objects), and nopath's forward
kinematics against pinocchio's IK solution.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from nopath.bench.mbm import FAMILIES, ROBOTS, generate
from nopath.cli.main import main
from nopath.errors import InputError
from nopath.model import meshes
from nopath.scenarios import load_scenario

MBM = Path(__file__).resolve().parent / "data" / "motion_bench_maker"

pytestmark = [
    pytest.mark.skipif(
        meshes.find_package("example-robot-data", meshes.package_search_path()) is None,
        reason="example-robot-data is not installed (pip install 'nopath[robots]')",
    ),
]


def _pose(d) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(d["orientation"]).as_matrix()
    T[:3, 3] = d["position"]
    return T


def _obstacle_pose(o: dict) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", o.get("rpy", [0, 0, 0])).as_matrix()
    T[:3, 3] = o["center"]
    return T


CASES = [(f, "ur5") for f in sorted(FAMILIES)] + [("box", "panda"), ("table_pick", "panda")]


@pytest.mark.parametrize("family, robot", CASES, ids=[f"{f}-{r}" for f, r in CASES])
def test_generated_problems(family, robot, tmp_path):
    pytest.importorskip("pinocchio")
    res = generate(family, robot, 2, tmp_path, seed=3, data=MBM)
    nominal = [p for p in res.problems if p["variant"] == "nominal"]
    assert len(nominal) == 2, res.skipped
    prob = yaml.safe_load((MBM / "problems" / f"{family}_{robot}.yaml").read_text())
    folder = FAMILIES[family][0]
    qfile = MBM / "scenes" / folder / Path(prob["queries"]).name
    queries = yaml.safe_load(qfile.read_text())["goal_queries"]
    scene0 = yaml.safe_load((MBM / "scenes" / folder / Path(prob["scene"]).name).read_text())
    nominal_pos = {
        o["id"].strip(): np.array(o["primitive_poses"][0]["position"])
        for o in scene0["world"]["collision_objects"]
    }
    moved = {
        n
        for spec in yaml.safe_load(
            (MBM / "scenes" / folder / Path(prob["variation"]).name).read_text()
        )
        for n in spec["names"]
        if n != "World"
    }
    lines = [json.loads(s) for s in (tmp_path / "queries.jsonl").read_text().splitlines()]
    assert [p["id"] for p in lines] == [p["id"] for p in res.problems]
    for p in nominal:
        d = yaml.safe_load((tmp_path / p["scenario"]).read_text())
        sc = load_scenario(tmp_path / p["scenario"])
        assert sc.sdf.sdf(sc.goal[None])[0][0] > 0, "the goal is collision-free"
        assert sc.sdf.sdf(sc.start[None])[0][0] > 0, "the start is collision-free"
        # the World variation is rigid: distances between objects it alone moved are kept
        obs = {o["name"]: o for o in d["scene"]["obstacles"]}
        fixed = [n for n in obs if n in nominal_pos and n not in moved]
        for a, b in itertools.pairwise(fixed):
            d0 = np.linalg.norm(nominal_pos[a] - nominal_pos[b])
            d1 = np.linalg.norm(np.subtract(obs[a]["center"], obs[b]["center"]))
            assert abs(d0 - d1) < 1e-6, (a, b)
        # the tool reaches the query's grasp pose (nopath's kinematics, not pinocchio's)
        k = int(p["id"].split("_")[-1])
        q = queries[k % len(queries)]
        grasp = _obstacle_pose(obs[q["objects"][0]]) @ _pose(q["offset"])
        target = grasp @ np.linalg.inv(_pose(prob["ee_offset"]))
        tip = sc.robot.link_index(ROBOTS[robot]["tip"])
        T = sc.robot.fk(sc.goal)[tip]
        assert np.linalg.norm(T[:3, 3] - target[:3, 3]) < 0.0101
        angle = Rotation.from_matrix(T[:3, :3].T @ target[:3, :3]).magnitude()
        assert angle < 0.0501
    # every nominal problem of a family with an opening has its narrowed variant or a reason
    if FAMILIES[family][1] is not None:
        for p in nominal:
            made = any(x["id"] == p["id"] + "_narrowed" for x in res.problems)
            assert made or any(s.startswith(p["id"] + ":") for s in res.skipped), p["id"]


def test_mbm_cli(tmp_path, capsys):
    pytest.importorskip("pinocchio")
    rc = main(["mbm", "cage", "--robot", "ur5", "-n", "1", "-o", str(tmp_path), "--quiet"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "wrote" in out and "queries.jsonl" in out
    assert main(["mbm", "cage", "--robot", "ur5", "-n", "0", "-o", str(tmp_path)]) == 2
    with pytest.raises(InputError, match="no MotionBenchMaker data in"):
        generate("cage", "ur5", 1, tmp_path, data=tmp_path / "nothing")
