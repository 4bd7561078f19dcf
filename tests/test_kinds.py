"""The registry of primitive kinds (``nopath.model.kinds``) is complete and consistent."""

from __future__ import annotations

import math

import numpy as np
import pytest

import nopath.geometry as g
from nopath.model.kinds import BY_CODE, ROBOT_KINDS, SCENE_TYPES, SPECS, URDF_TAGS, KindSpec
from nopath.model.scene import Scene
from nopath.model.transforms import rpy_to_matrix

#: One scene entry per obstacle kind, oriented ones turned.
ENTRIES = {
    "box": {"center": [0.1, -0.2, 0.3], "size": [0.4, 0.5, 0.6], "rpy": [0.1, -0.2, 0.3]},
    "sphere": {"center": [0.5, 0.0, 0.2], "radius": 0.15},
    "cylinder": {"center": [0.0, 0.4, 0.1], "radius": 0.05, "height": 0.7, "rpy": [0.3, 0, 1]},
    "capsule": {"center": [0.2, 0.2, 0.2], "radius": 0.07, "length": 0.9, "rpy": [0, 0.5, 0]},
    "halfspace": {"normal": [0.0, 0.6, 0.8], "offset": -0.25},
}


def test_every_code_has_exactly_one_spec_and_names_agree():
    codes = [s.code for s in SPECS]
    assert sorted(codes) == list(range(len(g.KIND_NAMES)))
    assert len(set(codes)) == len(codes) == len(BY_CODE)
    names = [s.name for s in SPECS]
    assert len(set(names)) == len(names)
    for s in SPECS:
        assert isinstance(s, KindSpec)
        assert g.KIND_NAMES[s.code] == s.name
        assert BY_CODE[s.code] is s
    codes_named = {n: getattr(g, n) for n in ("SPHERE", "CAPSULE", "BOX", "CYLINDER")}
    codes_named |= {"HALFSPACE": g.HALFSPACE, "CONVEX": g.CONVEX}
    for const, code in codes_named.items():
        assert BY_CODE[code].name == const.lower()


def test_specs_are_frozen():
    with pytest.raises(AttributeError):
        SPECS[0].name = "other"  # type: ignore[misc]


def test_each_spec_is_whole_for_what_it_claims():
    for s in SPECS:
        # a scene kind reads and writes, names its fields, and has an example here
        assert (s.read_scene is None) == (s.write_scene is None), s.name
        if s.read_scene is not None:
            assert s.fields and s.name in ENTRIES, s.name
        assert s.read_urdf is None or s.on_robot, s.name
        # a bounded solid on a robot must be drawable and have lever-arm points
        if s.on_robot and not s.hull:
            assert s.faces is not None and s.extreme_points is not None, s.name
        assert not (s.plane and s.on_robot), s.name
    assert set(SCENE_TYPES) == set(ENTRIES)
    assert set(URDF_TAGS) <= {s.name for s in ROBOT_KINDS.values()}


@pytest.mark.parametrize("typ", sorted(ENTRIES))
def test_scene_entries_round_trip_through_to_dict(typ):
    entry = {"name": f"the_{typ}", "type": typ, **ENTRIES[typ]}
    ob = Scene.from_dict({"obstacles": [entry]}).obstacles[0]
    spec = BY_CODE[ob.kind]
    assert spec.name == typ == ob.type
    d = ob.to_dict()
    assert list(d)[:2] == ["name", "type"]
    assert set(d) - {"rpy"} <= {"name", "type", *spec.fields}
    again = Scene.from_dict({"obstacles": [d]}).obstacles[0]
    assert again.kind == ob.kind
    np.testing.assert_allclose(again.params, ob.params, rtol=0, atol=1e-15)
    np.testing.assert_allclose(again.R, ob.R, rtol=0, atol=1e-12)
    np.testing.assert_allclose(again.t, ob.t, rtol=0, atol=1e-15)
    d2 = again.to_dict()
    assert list(d2) == list(d)
    for key in d:
        if isinstance(d[key], str):
            assert d2[key] == d[key]
        else:
            np.testing.assert_allclose(d2[key], d[key], rtol=0, atol=1e-12)
    if "rpy" in entry:
        np.testing.assert_allclose(ob.R, rpy_to_matrix(entry["rpy"]), atol=1e-15)


def test_thickness_and_enclosing_box_hold_the_solid():
    # the solid's surface polygons lie inside its enclosing box and its bounding ball, and the
    # thickness is at most the smallest full extent of that box
    for typ in ENTRIES:
        entry = {"name": "x", "type": typ, **ENTRIES[typ]}
        ob = Scene.from_dict({"obstacles": [entry]}).obstacles[0]
        spec = BY_CODE[ob.kind]
        p = np.asarray(ob.params)
        if spec.plane:
            assert math.isinf(spec.thickness(p)) and spec.faces is None
            continue
        V = np.concatenate(spec.faces(p, 12))
        e = spec.half_extents(p)
        assert np.all(np.abs(V) <= e + 1e-12)
        assert np.max(np.linalg.norm(V, axis=1)) <= g.bounding_radius(ob.kind, p) + 1e-12
        assert spec.thickness(p) <= 2.0 * float(np.min(e)) + 1e-12
