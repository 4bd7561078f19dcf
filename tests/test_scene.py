"""Scene format: reading YAML/JSON, round trip, and every validation error."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import yaml

from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CYLINDER, HALFSPACE, SPHERE
from nopath.model.scene import Obstacle, Scene
from nopath.model.transforms import quaternion_to_matrix, rpy_to_matrix

EXAMPLE = {
    "obstacles": [
        {
            "name": "table_top",
            "type": "box",
            "center": [0.5, 0.0, 0.4],
            "size": [1.0, 0.6, 0.05],
            "rpy": [0.1, 0.2, 0.3],
        },
        {"name": "ball", "type": "sphere", "center": [0.3, 0.2, 0.5], "radius": 0.1},
        {
            "name": "post",
            "type": "cylinder",
            "center": [0, 1, 0.5],
            "radius": 0.05,
            "height": 1.0,
            "quaternion": [math.cos(0.2), math.sin(0.2), 0.0, 0.0],
        },
        {"name": "rail", "type": "capsule", "center": [1, 1, 1], "radius": 0.02, "length": 0.8},
        {"name": "floor", "type": "halfspace", "normal": [0, 0, 2], "offset": -0.2},
    ]
}


def test_example_yaml_and_json_read_identically(tmp_path):
    y = tmp_path / "scene.yaml"
    y.write_text(yaml.safe_dump(EXAMPLE))
    j = tmp_path / "scene.json"
    j.write_text(json.dumps(EXAMPLE))
    a, b = Scene.from_file(y), Scene.from_file(j)
    assert a.names == b.names == ("table_top", "ball", "post", "rail", "floor")
    for oa, ob in zip(a.obstacles, b.obstacles, strict=True):
        np.testing.assert_array_equal(oa.params, ob.params)
        np.testing.assert_array_equal(oa.R, ob.R)
        np.testing.assert_array_equal(oa.t, ob.t)
    assert a.source == str(y)


def test_example_values():
    s = Scene.from_dict(EXAMPLE)
    box, ball, post, rail, floor = s.obstacles
    assert [o.kind for o in s.obstacles] == [BOX, SPHERE, CYLINDER, CAPSULE, HALFSPACE]
    np.testing.assert_allclose(box.params[:3], [0.5, 0.3, 0.025])
    np.testing.assert_allclose(box.R, rpy_to_matrix([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(box.t, [0.5, 0.0, 0.4])
    assert ball.params[0] == 0.1
    np.testing.assert_allclose(post.params[:2], [0.05, 0.5])
    # Quaternion [cos a, sin a, 0, 0] is a rotation by 2a about x.
    np.testing.assert_allclose(post.R, rpy_to_matrix([0.4, 0, 0]), atol=1e-15)
    np.testing.assert_allclose(rail.params[:2], [0.02, 0.4])
    # floor: n = z, offset normalised by |n| = 2: the plane z = -0.1, solid below.
    np.testing.assert_allclose(floor.R[:, 2], [0, 0, 1])
    assert floor.R[:, 2] @ floor.t == pytest.approx(-0.1)
    np.testing.assert_allclose(floor.R.T @ floor.R, np.eye(3), atol=1e-15)
    assert np.linalg.det(floor.R) == pytest.approx(1.0)
    assert s.rho_min == pytest.approx(0.04), "rail diameter"
    assert [o.thickness for o in s.obstacles] == pytest.approx([0.05, 0.2, 0.1, 0.04, math.inf])


def test_round_trip():
    s = Scene.from_dict(EXAMPLE)
    back = Scene.from_dict(s.to_dict())
    assert back.names == s.names
    for a, b in zip(s.obstacles, back.obstacles, strict=True):
        assert a.kind == b.kind
        np.testing.assert_allclose(a.params, b.params, atol=1e-15)
        np.testing.assert_allclose(a.R, b.R, atol=1e-12)
        np.testing.assert_allclose(a.t, b.t, atol=1e-15)
    json.dumps(s.to_dict())  # plain JSON-serialisable values


def test_round_trip_gimbal_lock():
    d = {"obstacles": [{"name": "b", "type": "box", "center": [0, 0, 0], "size": [1, 2, 3]}]}
    d["obstacles"][0]["rpy"] = [0.3, math.pi / 2, -0.4]
    s = Scene.from_dict(d)
    np.testing.assert_allclose(
        Scene.from_dict(s.to_dict()).obstacles[0].R, s.obstacles[0].R, atol=1e-12
    )


def test_quaternion_normalised_within_tolerance():
    q = np.array([1.0, 0.2, -0.1, 0.3])
    q /= np.linalg.norm(q)
    d = {"obstacles": [{"name": "b", "type": "box", "center": [0, 0, 0], "size": [1, 1, 1]}]}
    d["obstacles"][0]["quaternion"] = list(q * (1 + 5e-4))
    R = Scene.from_dict(d).obstacles[0].R
    np.testing.assert_allclose(R, quaternion_to_matrix(q), atol=1e-12)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)


def test_empty_scene():
    assert Scene.from_dict({"obstacles": []}).names == ()
    assert Scene.from_dict({"obstacles": None}).rho_min == math.inf


def test_values_are_frozen():
    s = Scene.from_dict(EXAMPLE)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.obstacles = ()  # type: ignore[misc]
    with pytest.raises(ValueError):
        s.obstacles[0].t[0] = 1.0
    with pytest.raises(InputError, match="non-empty"):
        Obstacle("", SPHERE, np.ones(4), np.eye(3), np.zeros(3))


def _one(**fields):
    return {"obstacles": [fields]}


_BOX = {"name": "b", "type": "box", "center": [0, 0, 0], "size": [1, 1, 1]}

SCENE_ERRORS = {
    "unknown_type": (
        _one(name="x", type="cone", center=[0, 0, 0]),
        r"obstacles\[0\]\.type: "
        r"unknown type \"cone\" \(valid: box, sphere, cylinder, capsule, halfspace\)",
    ),
    "missing_field": (
        _one(name="x", type="sphere", center=[0, 0, 0]),
        r"obstacles\[0\]\.radius: missing \(required for type sphere\)",
    ),
    "missing_name": (
        _one(type="sphere", center=[0, 0, 0], radius=1),
        r"obstacles\[0\]\.name: "
        "missing",
    ),
    "missing_type": (_one(name="x"), r"obstacles\[0\]\.type: missing"),
    "extra_field": (
        {"obstacles": [{**_BOX, "colour": "red"}]},
        r"obstacles\[0\]\.colour: unknown field for type box",
    ),
    "sphere_rpy": (
        _one(name="x", type="sphere", center=[0, 0, 0], radius=1, rpy=[0, 0, 0]),
        r"obstacles\[0\]\.rpy: unknown field for type sphere",
    ),
    "negative_size": (
        {"obstacles": [_BOX, {**_BOX, "name": "c", "size": [1, -2, 3]}]},
        r"obstacles\[1\]\.size: must be 3 positive numbers, got \[1, -2, 3\]",
    ),
    "zero_radius": (
        _one(name="x", type="sphere", center=[0, 0, 0], radius=0),
        r"obstacles\[0\]\.radius: must be a positive number, got 0",
    ),
    "zero_height": (
        _one(name="x", type="cylinder", center=[0, 0, 0], radius=1, height=0.0),
        r"obstacles\[0\]\.height: must be a positive number, got 0.0",
    ),
    "negative_length": (
        _one(name="x", type="capsule", center=[0, 0, 0], radius=1, length=-1),
        r"obstacles\[0\]\.length: must be a positive number",
    ),
    "duplicate_name": (
        {"obstacles": [_BOX, dict(_BOX)]},
        r"obstacles\[1\]\.name: duplicate name \"?'?b'?\"? \(also obstacles\[0\]\)",
    ),
    "empty_name": (
        {"obstacles": [{**_BOX, "name": ""}]},
        r"obstacles\[0\]\.name: must be a non-empty string",
    ),
    "numeric_name": (
        {"obstacles": [{**_BOX, "name": 3}]},
        r"obstacles\[0\]\.name: must be a non-empty string, got 3",
    ),
    "nan": (
        {"obstacles": [{**_BOX, "center": [0, float("nan"), 0]}]},
        r"obstacles\[0\]\.center: must be 3 finite numbers",
    ),
    "inf_radius": (
        _one(name="x", type="sphere", center=[0, 0, 0], radius=float("inf")),
        r"obstacles\[0\]\.radius: must be a positive number",
    ),
    "inf_offset": (
        _one(name="x", type="halfspace", normal=[0, 0, 1], offset=float("inf")),
        r"obstacles\[0\]\.offset: must be a finite number",
    ),
    "wrong_length": (
        {"obstacles": [{**_BOX, "center": [0, 0]}]},
        r"obstacles\[0\]\.center: must be 3 finite numbers, got \[0, 0\]",
    ),
    "string_number": (
        {"obstacles": [{**_BOX, "size": [1, "2", 3]}]},
        r"obstacles\[0\]\.size: must be 3 positive numbers",
    ),
    "bool_number": (
        _one(name="x", type="sphere", center=[0, 0, 0], radius=True),
        r"obstacles\[0\]\.radius: must be a positive number, got true",
    ),
    "rpy_and_quaternion": (
        {"obstacles": [{**_BOX, "rpy": [0, 0, 0], "quaternion": [1, 0, 0, 0]}]},
        r"obstacles\[0\]: give rpy or quaternion, not both",
    ),
    "rpy_length": (
        {"obstacles": [{**_BOX, "rpy": [0, 0]}]},
        r"obstacles\[0\]\.rpy: must be 3 finite numbers",
    ),
    "zero_normal": (
        _one(name="x", type="halfspace", normal=[0, 0, 0], offset=0),
        r"obstacles\[0\]\.normal: must be nonzero",
    ),
    "non_unit_quaternion": (
        {"obstacles": [{**_BOX, "quaternion": [1, 1, 0, 0]}]},
        r"obstacles\[0\]\.quaternion: must be a unit quaternion",
    ),
    "zero_quaternion": (
        {"obstacles": [{**_BOX, "quaternion": [0, 0, 0, 0]}]},
        r"obstacles\[0\]\.quaternion: must be a unit quaternion",
    ),
    "not_a_mapping": ({"obstacles": [[1, 2]]}, r"obstacles\[0\]: must be a mapping"),
    "obstacles_not_list": ({"obstacles": {"a": 1}}, r"obstacles: must be a list"),
    "no_obstacles": ({}, r"obstacles: missing"),
    "top_extra": ({"obstacles": [], "boxes": []}, r"unknown top-level field\(s\): boxes"),
    "top_not_mapping": ([1, 2], r"top level must be a mapping"),
}


@pytest.mark.parametrize("case", sorted(SCENE_ERRORS))
def test_scene_errors_name_source_and_field(case):
    data, pattern = SCENE_ERRORS[case]
    with pytest.raises(InputError, match=r"^scene\.yaml: " + pattern):
        Scene.from_dict(data, source="scene.yaml")


@pytest.mark.parametrize("case", ["negative_size", "rpy_and_quaternion", "zero_normal"])
def test_scene_errors_from_file_name_the_file(tmp_path, case):
    data, pattern = SCENE_ERRORS[case]
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"^" + str(path) + ": " + pattern):
        Scene.from_file(path)


def test_file_level_errors(tmp_path):
    with pytest.raises(InputError, match=r"nope\.yaml: cannot read scene file"):
        Scene.from_file(tmp_path / "nope.yaml")
    bad_ext = tmp_path / "s.txt"
    bad_ext.write_text("obstacles: []")
    with pytest.raises(InputError, match=r"s\.txt: scene file must end in"):
        Scene.from_file(bad_ext)
    bad_yaml = tmp_path / "s.yaml"
    bad_yaml.write_text("obstacles: [\n  - {name: a")
    with pytest.raises(InputError, match=r"s\.yaml: YAML syntax error"):
        Scene.from_file(bad_yaml)
    bad_json = tmp_path / "s.json"
    bad_json.write_text('{"obstacles": [}')
    with pytest.raises(InputError, match=r"s\.json: JSON syntax error"):
        Scene.from_file(bad_json)
    # JSON's non-standard NaN literal is caught as a non-finite number.
    nan_json = tmp_path / "n.json"
    nan_json.write_text(
        '{"obstacles": [{"name": "a", "type": "sphere", "center": [0, NaN, 0], "radius": 1}]}'
    )
    with pytest.raises(InputError, match=r"n\.json: obstacles\[0\]\.center: must be 3 finite"):
        Scene.from_file(nan_json)
    inf_yaml = tmp_path / "i.yaml"
    inf_yaml.write_text("obstacles:\n  - {name: a, type: sphere, center: [0, 0, 0], radius: .inf}")
    with pytest.raises(InputError, match=r"i\.yaml: obstacles\[0\]\.radius: must be a positive"):
        Scene.from_file(inf_yaml)
