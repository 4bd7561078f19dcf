"""Scenario files: strict validation, the built-in registry and ``nopath.certify``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import nopath
from nopath.scenarios import SCENARIO_DIR, builtin_names, load_scenario

URDF = str(SCENARIO_DIR / "planar_2dof.urdf")


def _base() -> dict:
    return {
        "name": "t",
        "robot": {"urdf": URDF},
        "scene": {
            "obstacles": [
                {"name": "ball", "type": "sphere", "center": [1.4, 0.6, 0], "radius": 0.45}
            ]
        },
        "start": [1.8, -0.5],
        "goal": [0.0, 0.0],
    }


def _write(tmp_path, data, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data))
    return p


def test_builtin_registry():
    assert "planar-2dof" in builtin_names()
    sc = load_scenario("planar-2dof")
    assert sc.dof == 2 and sc.name == "planar-2dof"
    assert sc.scene.names == ("disk_upper", "disk_lower", "crate")
    values, _ = sc.sdf(np.stack([sc.start, sc.goal]))
    assert np.all(values > 0)


def test_lambda_max_formula():
    sc = load_scenario("planar-2dof")
    c = math.sqrt(2 * 4 / (6 * 3))  # d = 2
    assert sc.lambda_max() == pytest.approx(sc.scene.rho_min / (c * sc.robot.speed_bound()))


def test_scenario_file_roundtrip(tmp_path):
    sc = load_scenario(_write(tmp_path, _base()))
    assert sc.dof == 2 and sc.scene.names == ("ball",)
    assert sc.resolution == 0.1 and sc.rays == 100


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("robot"), "robot: missing"),
        (lambda d: d.pop("goal"), "goal: missing"),
        (lambda d: d.update(colour="red"), "unknown field"),
        (lambda d: d["robot"].update(geometry="mesh"), "robot.geometry"),
        (lambda d: d["robot"].update(urdf="nowhere.urdf"), "robot.urdf: file not found"),
        (lambda d: d["robot"].update(extra=1), "robot: unknown field"),
        (lambda d: d.update(start=[0.0]), "start: must be 2 numbers"),
        (lambda d: d.update(goal=[0.0, 9.0]), "goal\\[1\\]: 9.0 is outside the joint limits"),
        (lambda d: d.update(resolution=-0.1), "resolution"),
        (lambda d: d.update(rays=1.5), "rays"),
        (lambda d: d["scene"]["obstacles"][0].update(radius=-1), "obstacles\\[0\\].radius"),
        (lambda d: d.update(scene=3), "scene: must be"),
    ],
)
def test_scenario_validation(tmp_path, mutate, message):
    data = _base()
    mutate(data)
    path = _write(tmp_path, data)
    with pytest.raises(nopath.InputError, match=message) as exc:
        load_scenario(path)
    assert "s.yaml" in str(exc.value)


def test_unknown_name_lists_builtins():
    with pytest.raises(nopath.InputError, match="planar-2dof"):
        load_scenario("not-a-scenario")


def test_certify_scenario_and_determinism():
    # The witness search is time-bounded (its outcome may depend on the machine's load), so the
    # determinism claim is about the certificate itself.
    cfg = nopath.CertifyConfig(witness_time=0)
    a = nopath.certify("planar-2dof", seed=5, config=cfg).to_dict()
    b = nopath.certify(load_scenario("planar-2dof"), seed=5, config=cfg).to_dict()
    a.pop("timings")
    b.pop("timings")
    assert a == b
    assert a["verdict"] == "infeasible"
    assert a["lambda_max"] is not None


PLANAR3 = str(Path(__file__).resolve().parent / "data" / "planar3.urdf")


def test_locked_joints(tmp_path):
    """``locked`` fixes joints at a value: the configuration has the others, start and goal
    list only those, the model reports them; equal to the robot's with_locked."""
    data = _base()
    data["robot"] = {"urdf": PLANAR3}
    data["locked"] = {"j2": 0.4}
    data["start"] = [1.8, -0.5]
    data["goal"] = {"j1": -1.0, "j3": 0.2}
    sc = load_scenario(_write(tmp_path, data))
    assert sc.robot.joint_names == ("j1", "j3") and sc.robot.locked == (("j2", 0.4),)
    assert sc.problem().model["locked"] == {"j2": 0.4}
    full = nopath.Robot.from_urdf(PLANAR3)
    Q = np.random.default_rng(0).uniform(sc.lower, sc.upper, (20, 2))
    np.testing.assert_array_equal(sc.robot.fk(Q), full.with_locked({"j2": 0.4}).fk(Q))
    data["goal"] = {"j1": -1.0, "j2": 0.4, "j3": 0.2}
    with pytest.raises(nopath.InputError, match=r"goal: unknown joint\(s\) j2"):
        load_scenario(_write(tmp_path, data))


@pytest.mark.parametrize(
    ("locked", "message"),
    [
        ([0.1], "locked: must be a map"),
        ({"j9": 0.0}, r"locked\.j9: unknown joint"),
        ({"j2": "x"}, r"locked\.j2: must be a finite number"),
        ({"j2": 9.0}, r"locked\.j2: 9\.0 is outside the joint limits"),
    ],
)
def test_locked_validation(tmp_path, locked, message):
    data = _base()
    data["robot"] = {"urdf": PLANAR3}
    data["locked"] = locked
    with pytest.raises(nopath.InputError, match=message):
        load_scenario(_write(tmp_path, data))


def test_package_paths_validation(tmp_path):
    data = _base()
    data["robot"]["package_paths"] = "meshes"
    with pytest.raises(nopath.InputError, match=r"robot\.package_paths: must be a list"):
        load_scenario(_write(tmp_path, data))
    data["robot"]["package_paths"] = ["no_such_dir"]
    with pytest.raises(nopath.InputError, match=r"robot\.package_paths: not a directory"):
        load_scenario(_write(tmp_path, data))
    (tmp_path / "pkgs").mkdir()
    data["robot"]["package_paths"] = ["pkgs"]
    assert load_scenario(_write(tmp_path, data)).dof == 2
