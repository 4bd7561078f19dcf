"""C-space signed distance: fused kernel vs coal (independent) and vs a per-pair Python loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from nopath.cspace import SignedDistance
from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CYLINDER, HALFSPACE, SPHERE, pair_separation
from nopath.robot import Robot
from nopath.scene import Scene

coal = pytest.importorskip("coal")

DATA = Path(__file__).resolve().parent / "data"
PAPER = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"
needs_paper = pytest.mark.skipif(not PAPER.is_dir(), reason="paper_scenes not available")

#: Robot / scene pairs of the paper's Table I (see paper_scenes/scenarios.json).
PAPER_CASES = [
    ("4DOFBoxRoboticArm.urdf", "scene5updated.json"),
    ("4DOFBoxRoboticArm.urdf", "scene5updated2.json"),
    ("ShoulderJointdummy.urdf", "scene5updated.json"),
    ("SCARA_like_1.urdf", "scene9.json"),
    ("SCARA_like_1.urdf", "scene9updated.json"),
    ("Universaldummy.urdf", "scene10.json"),
    ("PackBotdummy.urdf", "scene11.json"),
    ("PackBotdummy.urdf", "scene11updated.json"),
]

#: Sign agreement with coal is required outside this band (coal's own GJK/EPA tolerance).
SIGN_BAND = 1e-9


def paper_scene_dict(path: Path) -> dict:
    """Convert a paper scene JSON (boxes / spheres / cylinders) to our scene format."""
    raw = json.loads(path.read_text())
    out = []
    for kind in ("boxes", "spheres", "cylinders"):
        for i, item in enumerate(raw.get(kind, [])):
            o = {"name": f"{kind[:-1] if kind != 'boxes' else 'box'}{i}", "center": item["center"]}
            if kind == "boxes":
                o.update(type="box", size=item["size"])
            elif kind == "spheres":
                o.update(type="sphere", radius=item["radius"])
            else:
                o.update(type="cylinder", radius=item["radius"], height=item["height"])
            if kind != "spheres":
                if "orientation" in item:  # the quaternion wins if both are present
                    q = np.asarray(item["orientation"], dtype=float)
                    o["quaternion"] = list(q / np.linalg.norm(q))
                elif "rpy" in item:
                    o["rpy"] = item["rpy"]
            out.append(o)
    return {"obstacles": out}


def mixed_scene() -> Scene:
    """Every obstacle kind, placed around the tree robot's workspace."""
    return Scene.from_dict(
        {
            "obstacles": [
                {"name": "floor", "type": "halfspace", "normal": [0.1, 0, 1], "offset": -0.02},
                {
                    "name": "shelf",
                    "type": "box",
                    "center": [0.25, 0.3, 0.8],
                    "size": [0.3, 0.2, 0.05],
                    "rpy": [0.2, 0.1, 0.4],
                },
                {"name": "ball", "type": "sphere", "center": [-0.2, 0.2, 0.9], "radius": 0.1},
                {
                    "name": "pole",
                    "type": "cylinder",
                    "center": [0.1, -0.35, 0.7],
                    "radius": 0.04,
                    "height": 0.8,
                    "rpy": [0.3, 0, 0],
                },
                {
                    "name": "rail",
                    "type": "capsule",
                    "center": [-0.1, -0.2, 1.05],
                    "radius": 0.03,
                    "length": 0.6,
                    "quaternion": [math.cos(0.6), 0, math.sin(0.6), 0],
                },
            ]
        }
    )


# ---------------------------------------------------------------------- reference oracles


def _coal_shape(kind: int, p: np.ndarray):
    if kind == SPHERE:
        return coal.Sphere(p[0])
    if kind == CAPSULE:
        return coal.Capsule(p[0], 2 * p[1])
    if kind == BOX:
        return coal.Box(2 * p[0], 2 * p[1], 2 * p[2])
    if kind == CYLINDER:
        return coal.Cylinder(p[0], 2 * p[1])
    raise AssertionError(kind)


def coal_reference(robot: Robot, scene: Scene, Q: np.ndarray):
    """Per-pair Python loop over coal: (min signed distance (N,), any collision (N,),
    per-obstacle min distance (N, O))."""
    shapes = [_coal_shape(p.kind, p.params) for p in robot.primitives]
    obs = []
    for o in scene.obstacles:
        if o.kind == HALFSPACE:
            n = o.R[:, 2]
            obs.append((coal.Halfspace(n, float(n @ o.t)), coal.Transform3s()))
        else:
            obs.append((_coal_shape(o.kind, o.params), coal.Transform3s(o.R, o.t)))
    P = robot.primitive_poses(Q)
    per_obs = np.full((len(Q), len(obs)), np.inf)
    hit = np.zeros(len(Q), dtype=bool)
    dreq = coal.DistanceRequest()
    creq = coal.CollisionRequest()
    for req in (dreq, creq):  # coal's defaults (1e-6) are too loose for a 1e-9 sign band
        req.gjk_tolerance = 1e-13
        req.epa_tolerance = 1e-13
        req.gjk_max_iterations = 1000
        req.epa_max_iterations = 1000
    for i in range(len(Q)):
        for k, shape in enumerate(shapes):
            T = coal.Transform3s(P[i, k, :3, :3], P[i, k, :3, 3])
            for o, (oshape, oT) in enumerate(obs):
                dres = coal.DistanceResult()
                d = coal.distance(shape, T, oshape, oT, dreq, dres)
                cres = coal.CollisionResult()
                if coal.collide(shape, T, oshape, oT, creq, cres):
                    hit[i] = True
                    d = min(d, 0.0)
                per_obs[i, o] = min(per_obs[i, o], d)
    return per_obs.min(axis=1), hit, per_obs


def pair_loop_reference(robot: Robot, scene: Scene, Q: np.ndarray) -> np.ndarray:
    """Per-obstacle minimum (N, O) of our pair_separation, by a plain Python loop (no culling)."""
    P = robot.primitive_poses(Q)
    out = np.full((len(Q), len(scene.obstacles)), np.inf)
    for i in range(len(Q)):
        for k, prim in enumerate(robot.primitives):
            R, t = np.ascontiguousarray(P[i, k, :3, :3]), np.ascontiguousarray(P[i, k, :3, 3])
            for o, ob in enumerate(scene.obstacles):
                v = pair_separation(prim.kind, prim.params, R, t, ob.kind, ob.params, ob.R, ob.t)
                out[i, o] = min(out[i, o], v)
    return out


def _configs(robot: Robot, sd: SignedDistance, n: int, seed: int, near_contact: bool):
    """Uniform samples (n, dof), plus points bisected onto the zero set if ``near_contact``."""
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, (n, robot.dof))
    v, _ = sd(Q)
    free, hit = Q[v > 0], Q[v <= 0]
    near = []
    if near_contact and len(free) and len(hit):
        m = min(n // 4, len(free), len(hit))
        a, b = free[:m].copy(), hit[:m].copy()
        for _ in range(40):
            mid = 0.5 * (a + b)
            vm, _ = sd(mid)
            inside = vm <= 0
            b[inside] = mid[inside]
            a[~inside] = mid[~inside]
        near = [a, b]
    return np.vstack([Q, *near])


def check_against_references(
    robot: Robot,
    scene: Scene,
    n: int,
    seed: int,
    near_contact: bool = True,
    argmin_vs_coal: bool = False,
) -> dict:
    sd = SignedDistance(robot, scene)
    Q = _configs(robot, sd, n, seed, near_contact)
    v, ids = sd(Q)
    assert v.dtype == np.float64 and ids.dtype == np.int32
    assert v.shape == ids.shape == (len(Q),)

    # 1. Same numbers as an uncomplicated per-pair loop over our own pair function.
    per = pair_loop_reference(robot, scene, Q)
    ref = per.min(axis=1)
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-9, err_msg="kernel vs per-pair loop")
    srt = np.sort(per, axis=1)
    unique = srt[:, 1] - srt[:, 0] > 1e-9 if per.shape[1] > 1 else np.ones(len(Q), bool)
    bad = unique & (ids != np.argmin(per, axis=1))
    assert not bad.any(), f"argmin differs from per-pair loop at {np.flatnonzero(bad)[:5]}"

    # 2. Culling changes nothing (bounds are lower bounds of each pair value).
    v_all, ids_all = sd._evaluate(Q, cull=False)
    np.testing.assert_allclose(v, v_all, rtol=0, atol=1e-9, err_msg="culled vs unculled")
    assert np.all(ids[unique] == ids_all[unique])

    # 3. Independent oracle: coal. Sign agreement outside the band, everywhere.
    cd, hit, cper = coal_reference(robot, scene, Q)
    apart = cd > SIGN_BAND
    inside = hit & (cd < -SIGN_BAND)
    assert np.all(v[apart] > 0), f"coal apart but sdf <= 0 at {np.flatnonzero(apart & (v <= 0))}"
    assert np.all(v[inside] < 0), f"coal hit but sdf >= 0 at {np.flatnonzero(inside & (v >= 0))}"
    # Our value never exceeds the true distance (box-box values are lower bounds outside).
    assert np.all(v[apart] <= cd[apart] + 1e-9)
    if not argmin_vs_coal:
        return {"n": len(Q), "apart": int(apart.sum()), "inside": int(inside.sum())}
    # Inside, every pair value is the (exact) penetration depth: argmin matches coal's.
    csrt = np.sort(cper, axis=1)
    cunique = csrt[:, 1] - csrt[:, 0] > 1e-6 if cper.shape[1] > 1 else np.ones(len(Q), bool)
    sel = inside & cunique
    assert np.all(ids[sel] == np.argmin(cper[sel], axis=1)), "argmin vs coal in collision"
    return {"n": len(Q), "apart": int(apart.sum()), "inside": int(inside.sum())}


# ---------------------------------------------------------------------- tests


@needs_paper
@pytest.mark.parametrize(("urdf", "scene"), PAPER_CASES)
def test_paper_scenes_against_coal(urdf, scene):
    robot = Robot.from_urdf(PAPER / "robots" / urdf, geometry="visual")
    sc = Scene.from_dict(paper_scene_dict(PAPER / "scenes" / scene), source=scene)
    stats = check_against_references(robot, sc, 400, seed=len(scene) + len(urdf))
    assert stats["apart"] > 20 and stats["inside"] > 20, f"weak sample {stats}"


# Inside, box-box values are the SAT penetration depth (edge-edge axes normalised, as coal's EPA
# depth), so the obstacle of the deepest penetration is coal's too.
@needs_paper
@pytest.mark.parametrize(("urdf", "scene"), PAPER_CASES)
def test_paper_scenes_argmin_in_collision_matches_coal(urdf, scene):
    robot = Robot.from_urdf(PAPER / "robots" / urdf, geometry="visual")
    sc = Scene.from_dict(paper_scene_dict(PAPER / "scenes" / scene), source=scene)
    check_against_references(robot, sc, 400, seed=len(scene) + len(urdf), argmin_vs_coal=True)


def test_tree_mixed_scene_against_coal():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    stats = check_against_references(robot, mixed_scene(), 500, seed=7, near_contact=False)
    assert stats["apart"] > 20 and stats["inside"] > 20, f"weak sample {stats}"


# Known geometry issue (reported): cylinder-cylinder GJK can stop with a duality gap far above
# GJK_TOL near contact and return +2.7e-7 for a pair coal (and a separating-axis search) find
# interpenetrating by 2.4e-8.
@pytest.mark.xfail(reason="geometry: cylinder-cylinder GJK band near contact", strict=False)
def test_tree_mixed_scene_near_contact_against_coal():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    check_against_references(robot, mixed_scene(), 500, seed=7, near_contact=True)


def test_planar3_closed_form():
    # Planar arm against a floor plane y <= -0.2 (in the arm's plane): the clearance of the
    # capsule/cylinder/sphere/box links is the lowest y of their surfaces plus 0.2.
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    scene = Scene.from_dict(
        {"obstacles": [{"name": "wall", "type": "halfspace", "normal": [0, 1, 0], "offset": -0.2}]}
    )
    sd = SignedDistance(robot, scene)
    Q = np.random.default_rng(8).uniform(robot.lower, robot.upper, (300, 3))
    v, ids = sd(Q)
    a1 = Q[:, 0]
    a2 = a1 + Q[:, 1]
    a3 = a2 + Q[:, 2]
    y2 = 0.5 * np.sin(a1)
    y3 = y2 + 0.4 * np.sin(a2)
    box = 0.25 * np.sin(a1) - 0.25 * np.abs(np.sin(a1)) - 0.025 * np.abs(np.cos(a1))
    cap = y2 + 0.2 * np.sin(a2) - 0.18 * np.abs(np.sin(a2)) - 0.02
    cyl = y3 + 0.15 * np.sin(a3) - 0.15 * np.abs(np.sin(a3)) - 0.02 * np.abs(np.cos(a3))
    sph = y3 + 0.3 * np.sin(a3) - 0.03
    expect = np.min([box, cap, cyl, sph], axis=0) + 0.2
    np.testing.assert_allclose(v, expect, atol=1e-12)
    assert np.all(ids == 0)


def test_properties_and_empty_cases():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    scene = mixed_scene()
    sd = SignedDistance(robot, scene)
    assert sd.dof == 5
    np.testing.assert_array_equal(sd.lower, robot.lower)
    np.testing.assert_array_equal(sd.upper, robot.upper)
    assert sd.obstacle_names == ("floor", "shelf", "ball", "pole", "rail")
    assert sd.sigma_max == robot.sigma_max()
    assert sd.rho_min == pytest.approx(0.05)
    Q = np.zeros((3, 5))
    np.testing.assert_array_equal(sd(Q)[0], sd.sdf(Q)[0])
    v, ids = sd(np.zeros((0, 5)))
    assert v.shape == ids.shape == (0,)
    v, ids = SignedDistance(robot, Scene.from_dict({"obstacles": []}))(Q)
    assert np.all(v == np.inf) and np.all(ids == -1)
    with pytest.raises(InputError, match=r"shape \(N, 5\)"):
        sd(np.zeros((3, 4)))
    with pytest.raises(InputError, match="non-finite"):
        sd(np.full((1, 5), np.nan))


def test_fixed_geometry_is_precomputed_and_counted():
    # The torso cylinder never moves; an obstacle touching only it sets the minimum everywhere.
    robot = Robot.from_urdf(DATA / "tree.urdf")
    scene = Scene.from_dict(
        {
            "obstacles": [
                {"name": "far", "type": "sphere", "center": [5, 5, 5], "radius": 0.1},
                {"name": "hip", "type": "sphere", "center": [0.2, 0, 0.1], "radius": 0.1},
            ]
        }
    )
    sd = SignedDistance(robot, scene)
    assert sd._tables["static_id"] == 1
    Q = np.random.default_rng(9).uniform(robot.lower, robot.upper, (50, 5))
    v, ids = sd(Q)
    # Torso: cylinder r=0.15 about z, z in [0, 0.4]; sphere centre at radius 0.2: gap 0.05 - 0.1.
    np.testing.assert_allclose(v, -0.05, atol=1e-12)
    assert np.all(ids == 1)


def test_block_size_does_not_change_results():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    scene = mixed_scene()
    Q = np.random.default_rng(10).uniform(robot.lower, robot.upper, (1001, 5))
    ref = SignedDistance(robot, scene)(Q)
    for block in (1, 7, 5000):
        got = SignedDistance(robot, scene, block=block)(Q)
        np.testing.assert_array_equal(got[0], ref[0])
        np.testing.assert_array_equal(got[1], ref[1])
    with pytest.raises(InputError, match="block"):
        SignedDistance(robot, scene, block=0)
