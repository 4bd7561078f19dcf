"""C-space signed distance: fused kernel vs coal (independent) and vs a per-pair Python loop.

Oracles. coal runs in a fresh interpreter per batch (``tests/data/coal_oracle.py``: coal keeps
state within a process, see ``tests/test_geometry.py``), every (configuration, robot primitive,
obstacle) pair a row. Where coal's sign contradicts ours, the closed-form certificates of
``tests/data/proofs.py`` (a point inside both solids, a separating direction) decide; a pose
counts against us unless they prove our sign.

What is checked per pair is the documented guarantee of :mod:`nopath.geometry`: a separation
<= 0 proves contact (so coal "apart" must meet a positive value), the clearance never exceeds
the separation, a positive clearance is a lower bound of the distance, and where coal finds the
solids interpenetrating a non-negative separation is allowed only inside GJK's undecided band,
i.e. with the clearance at or below coal's value (for the closed-form pairs and box-box the
clearance equals the separation, so there the sign must simply agree).

The paper's Table I robots and scenes are read from the package's own rebuilt scenarios
(``src/nopath/scenarios``, written by ``tools/make_paper_scenarios.py``), so these tests run on
any clone; ``test_paper_cases_match_reference`` checks them against the paper's files when
``shared/reference/paper_scenes`` is next to the repository (skipped otherwise).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from _data import ORACLE, PROOFS
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.geometry import (
    KIND_NAMES,
    pair_clearance,
    pair_separation,
)
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.scenarios import load_scenario

coal = pytest.importorskip("coal")

DATA = Path(__file__).resolve().parent / "data"
PAPER = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"
needs_paper = pytest.mark.skipif(
    not PAPER.is_dir(),
    reason="reference-only: paper_scenes is absent; on a clone the same numbers are checked from "
    "tests/data/paper_facts.json by test_builtin_scenarios::test_builtin_carries_the_paper_numbers",
)


#: The paper's Table I robot / scene pairs (paper_scenes/scenarios.json), as the package's
#: built-in scenarios: (built-in name, reference URDF, reference scene, sample seed). The seeds
#: are those of the earlier version of these tests, which read the reference files.
PAPER_CASES = [
    ("4dof-link2", "4DOFBoxRoboticArm.urdf", "scene5updated.json", 40),
    ("4dof-link3", "4DOFBoxRoboticArm.urdf", "scene5updated2.json", 41),
    ("shoulder-joint", "ShoulderJointdummy.urdf", "scene5updated.json", 41),
    ("scara-small", "SCARA_like_1.urdf", "scene9.json", 28),
    ("scara-big", "SCARA_like_1.urdf", "scene9updated.json", 35),
    ("universal", "Universaldummy.urdf", "scene10.json", 31),
    ("packbot-near", "PackBotdummy.urdf", "scene11.json", 29),
    ("packbot-far", "PackBotdummy.urdf", "scene11updated.json", 36),
]
PAPER_IDS = [c[0] for c in PAPER_CASES]

#: Sign agreement with coal is required outside this band (coal's own GJK/EPA tolerance).
SIGN_BAND = 1e-9
#: coal's accuracy on a distance at these tolerances: a positive clearance above coal's value by
#: more than this must be proven by a separating direction.
COAL_DIST_TOL = 1e-9
#: coal's tolerances (its defaults, 1e-6, are too loose for a 1e-9 sign band).
COAL_TOL = 1e-13
COAL_MAX_ITERS = 1000


def paper_case(name: str) -> tuple[Robot, Scene]:
    sc = load_scenario(name)
    return sc.robot, sc.scene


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


def pair_rows(robot: Robot, scene: Scene, Q: np.ndarray) -> dict:
    """Every (configuration i, robot primitive k, obstacle o) pair, flattened in (i, k, o)
    order: kinds, params and poses of both solids."""
    P = robot.primitive_poses(Q)  # (N, K, 4, 4)
    n, k, o = len(Q), len(robot.primitives), len(scene.obstacles)
    shape = (n, k, o)

    def per_prim(x):
        return np.broadcast_to(np.asarray(x)[None, :, None], (*shape, *np.shape(x)[1:]))

    def per_obs(x):
        return np.broadcast_to(np.asarray(x)[None, None, :], (*shape, *np.shape(x)[1:]))

    rows = {
        "kind_a": per_prim([p.kind for p in robot.primitives]),
        "params_a": per_prim(np.array([p.params for p in robot.primitives]).reshape(k, 4)),
        "Ra": np.broadcast_to(P[:, :, None, :3, :3], (*shape, 3, 3)),
        "ta": np.broadcast_to(P[:, :, None, :3, 3], (*shape, 3)),
        "kind_b": per_obs([ob.kind for ob in scene.obstacles]),
        "params_b": per_obs(np.array([ob.params for ob in scene.obstacles]).reshape(o, 4)),
        "Rb": per_obs(np.array([ob.R for ob in scene.obstacles]).reshape(o, 3, 3)),
        "tb": per_obs(np.array([ob.t for ob in scene.obstacles]).reshape(o, 3)),
    }
    return {key: np.ascontiguousarray(v.reshape(-1, *v.shape[3:])) for key, v in rows.items()}


def coal_reference(rows: dict, shape: tuple[int, int, int]) -> dict:
    """coal per pair (a fresh interpreter for the whole batch): d, hit (shape (N, K, O)) and
    the flat oracle rows (normal, p1, p2) for the certificates."""
    r = ORACLE.coal_batch(**rows, kind_names=KIND_NAMES, tol=COAL_TOL, max_iter=COAL_MAX_ITERS)
    return {"d": r["d"].reshape(shape), "hit": r["hit"].reshape(shape), "flat": r}


def pair_loop_reference(rows: dict, shape: tuple[int, int, int]):
    """Our pair_separation and pair_clearance per pair (N, K, O), by a plain Python loop."""
    sep = np.empty(len(rows["kind_a"]))
    clr = np.empty(len(rows["kind_a"]))
    for i in range(len(sep)):
        args = tuple(rows[key][i] for key in ("kind_a", "params_a", "Ra", "ta"))
        args += tuple(rows[key][i] for key in ("kind_b", "params_b", "Rb", "tb"))
        sep[i] = pair_separation(*args)
        clr[i] = pair_clearance(*args)
    return sep.reshape(shape), clr.reshape(shape)


def _coal_wrong(rows: dict, oracle: dict, flat_idx: np.ndarray, claim: int) -> np.ndarray:
    """Which of the flagged pairs the closed-form certificates prove ``claim`` (+1 apart, -1
    interpenetrating) for, i.e. where coal's contrary sign is wrong."""
    poses = (rows["Ra"], rows["ta"], rows["Rb"], rows["tb"])
    out = np.zeros(len(flat_idx), dtype=bool)
    for m, i in enumerate(flat_idx):
        v = PROOFS.arbitrate(
            int(rows["kind_a"][i]), rows["params_a"][i], int(rows["kind_b"][i]),
            rows["params_b"][i], *poses, [i], oracle, [claim],
        )  # fmt: skip
        out[m] = v[0] == claim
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
    sd = SignedDistance(robot, scene, self_collision=False)
    Q = _configs(robot, sd, n, seed, near_contact)
    v, ids = sd(Q)
    assert v.dtype == np.float64 and ids.dtype == np.int32
    assert v.shape == ids.shape == (len(Q),)
    shape = (len(Q), len(robot.primitives), len(scene.obstacles))
    rows = pair_rows(robot, scene, Q)

    # 1. Same numbers as an uncomplicated per-pair loop over our own pair function.
    sep, clr = pair_loop_reference(rows, shape)
    per = sep.min(axis=1)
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

    # 3. Independent oracle, per pair: coal, and the certificates where coal contradicts us.
    co = coal_reference(rows, shape)
    cd, hit = co["d"], co["hit"]
    consistent = (np.abs(cd) < 1e300) & ((cd > 0) != hit)  # -DBL_MAX: coal's GJK/EPA failed
    apart = consistent & (cd > SIGN_BAND)
    inside = consistent & (cd < -SIGN_BAND)
    above = clr > sep
    assert not above.any(), f"clearance above separation at {np.argwhere(above)[:5]}"
    # (a) a separation <= 0 is a proof of contact
    a = np.flatnonzero((apart & (sep <= 0)).ravel())
    a_wrong = _coal_wrong(rows, co["flat"], a, claim=-1)
    # (b) interpenetrating: negative, or undecided with coal's value inside [clearance, sep]
    b = np.flatnonzero((inside & (sep >= 0) & (clr > cd + SIGN_BAND)).ravel())
    b_wrong = _coal_wrong(rows, co["flat"], b, claim=1)
    # (c) a positive clearance is a lower bound of the distance
    c = np.flatnonzero((apart & (clr > cd + COAL_DIST_TOL)).ravel())
    c_proven = np.zeros(len(c), dtype=bool)
    for m, i in enumerate(c):
        poses = (rows["Ra"], rows["ta"], rows["Rb"], rows["tb"])
        gap, _ = PROOFS.certified_gap(
            int(rows["kind_a"][i]), rows["params_a"][i], int(rows["kind_b"][i]),
            rows["params_b"][i], poses, co["flat"], np.array([i]), clr.ravel()[[i]] - 1e-12,
        )  # fmt: skip
        c_proven[m] = gap[0] >= clr.ravel()[i] - 1e-12
    for what, idx, ok in (
        ("coal apart by > band but separation <= 0", a, a_wrong),
        ("coal interpenetrating outside our undecided band but separation >= 0", b, b_wrong),
        ("positive clearance above coal's distance, not proven", c, c_proven),
    ):
        if not ok.all():
            i = idx[~ok][0]
            ijk = np.unravel_index(i, shape)
            raise AssertionError(
                f"{what}: {int((~ok).sum())} pairs, e.g. (config, primitive, obstacle) {ijk}: "
                f"coal d={cd.ravel()[i]!r} hit={hit.ravel()[i]}, separation {sep.ravel()[i]!r}, "
                f"clearance {clr.ravel()[i]!r}"
            )
    stats = {
        "n": len(Q),
        "apart": int(apart.all(axis=(1, 2)).sum()),
        "inside": int(inside.any(axis=(1, 2)).sum()),
        "coal_wrong": int(a_wrong.sum() + b_wrong.sum()),
        "band": int((inside & (sep >= 0)).sum()),
        "clearance_proven": len(c),
    }
    if not argmin_vs_coal:
        return stats
    # Inside, every pair value is the (exact) penetration depth: argmin matches coal's.
    cper = np.where(hit, np.minimum(cd, 0.0), cd).min(axis=1)
    cmin = cper.min(axis=1)
    hit_any = hit.any(axis=(1, 2)) & (cmin < -SIGN_BAND)
    csrt = np.sort(cper, axis=1)
    cunique = csrt[:, 1] - csrt[:, 0] > 1e-6 if cper.shape[1] > 1 else np.ones(len(Q), bool)
    sel = hit_any & cunique
    assert np.all(ids[sel] == np.argmin(cper[sel], axis=1)), "argmin vs coal in collision"
    return stats


# ---------------------------------------------------------------------- tests


@pytest.mark.parametrize(("name", "urdf", "scene", "seed"), PAPER_CASES, ids=PAPER_IDS)
def test_paper_scenes_against_coal(name, urdf, scene, seed):
    robot, sc = paper_case(name)
    stats = check_against_references(robot, sc, 400, seed=seed)
    assert stats["apart"] > 20 and stats["inside"] > 20, f"weak sample {stats}"


# Inside, box-box values are the SAT penetration depth (edge-edge axes normalised, as coal's EPA
# depth), so the obstacle of the deepest penetration is coal's too.
@pytest.mark.parametrize(("name", "urdf", "scene", "seed"), PAPER_CASES, ids=PAPER_IDS)
def test_paper_scenes_argmin_in_collision_matches_coal(name, urdf, scene, seed):
    robot, sc = paper_case(name)
    check_against_references(robot, sc, 400, seed=seed, argmin_vs_coal=True)


@needs_paper
@pytest.mark.parametrize(("name", "urdf", "scene", "seed"), PAPER_CASES, ids=PAPER_IDS)
def test_paper_cases_match_reference(name, urdf, scene, seed):
    """The built-in scenario carries the paper's numbers: the robot of the reference URDF (its
    first <visual> per link, the paper's convention) and the obstacles of the scene JSON."""
    robot, sc = paper_case(name)
    ref_robot = Robot.from_urdf(PAPER / "robots" / urdf, geometry="visual")
    ref_scene = Scene.from_dict(paper_scene_dict(PAPER / "scenes" / scene), source=scene)
    assert len(robot.joints) == len(ref_robot.joints)
    for j, rj in zip(robot.joints, ref_robot.joints, strict=True):
        assert (j.type, j.parent, j.child, j.q_index) == (rj.type, rj.parent, rj.child, rj.q_index)
        np.testing.assert_array_equal(j.origin, rj.origin, err_msg=f"{name}: joint {j.name}")
        if j.moving:  # (a fixed joint's axis means nothing; the rebuild leaves it out)
            np.testing.assert_array_equal(j.axis, rj.axis, err_msg=f"{name}: joint {j.name}")
        assert (j.lower, j.upper) == (rj.lower, rj.upper), f"{name}: joint {j.name} limits"
    assert len(robot.primitives) == len(ref_robot.primitives)
    for p, rp in zip(robot.primitives, ref_robot.primitives, strict=True):
        assert (p.link, p.kind) == (rp.link, rp.kind), f"{name}: primitive on link {p.link}"
        np.testing.assert_array_equal(p.params, rp.params, err_msg=f"{name}: link {p.link}")
        np.testing.assert_array_equal(p.pose, rp.pose, err_msg=f"{name}: link {p.link}")
    assert len(sc.obstacles) == len(ref_scene.obstacles)
    for o, ro in zip(sc.obstacles, ref_scene.obstacles, strict=True):
        assert o.kind == ro.kind, f"{name}: obstacle {o.name}"
        np.testing.assert_array_equal(o.params, ro.params, err_msg=f"{name}: {o.name}")
        np.testing.assert_array_equal(o.t, ro.t, err_msg=f"{name}: {o.name}")
        np.testing.assert_allclose(o.R, ro.R, rtol=0, atol=1e-15, err_msg=f"{name}: {o.name}")
    # same C-space: the two give the same signed distance
    Q = np.random.default_rng(seed).uniform(robot.lower, robot.upper, (200, robot.dof))
    np.testing.assert_allclose(
        SignedDistance(robot, sc)(Q)[0], SignedDistance(ref_robot, ref_scene)(Q)[0], atol=1e-12
    )


def test_tree_mixed_scene_against_coal():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    stats = check_against_references(robot, mixed_scene(), 500, seed=7, near_contact=False)
    assert stats["apart"] > 20 and stats["inside"] > 20, f"weak sample {stats}"


def test_tree_mixed_scene_near_contact_against_coal():
    # Configurations bisected onto the zero set (40 halvings): most pairs within ~1e-12 of
    # contact, where coal's own answer is off by up to ~1e-8 and GJK's band matters.
    robot = Robot.from_urdf(DATA / "tree.urdf")
    stats = check_against_references(robot, mixed_scene(), 500, seed=7, near_contact=True)
    print(stats)


def test_planar3_closed_form():
    # Planar arm against a floor plane y <= -0.2 (in the arm's plane): the clearance of the
    # capsule/cylinder/sphere/box links is the lowest y of their surfaces plus 0.2.
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    scene = Scene.from_dict(
        {"obstacles": [{"name": "wall", "type": "halfspace", "normal": [0, 1, 0], "offset": -0.2}]}
    )
    sd = SignedDistance(robot, scene, self_collision=False)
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
    sd = SignedDistance(robot, scene, self_collision=False)
    assert sd.dof == 5
    np.testing.assert_array_equal(sd.lower, robot.lower)
    np.testing.assert_array_equal(sd.upper, robot.upper)
    assert sd.obstacle_names == ("floor", "shelf", "ball", "pole", "rail")
    assert sd.speed_bound == robot.speed_bound()
    assert sd.rho_min == pytest.approx(0.05)
    Q = np.zeros((3, 5))
    np.testing.assert_array_equal(sd(Q)[0], sd.sdf(Q)[0])
    v, ids = sd(np.zeros((0, 5)))
    assert v.shape == ids.shape == (0,)
    v, ids = SignedDistance(robot, Scene.from_dict({"obstacles": []}), self_collision=False)(Q)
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
    sd = SignedDistance(robot, scene, self_collision=False)
    assert sd._tables["static"][1] == 1
    Q = np.random.default_rng(9).uniform(robot.lower, robot.upper, (50, 5))
    v, ids = sd(Q)
    # Torso: cylinder r=0.15 about z, z in [0, 0.4]; sphere centre at radius 0.2: gap 0.05 - 0.1.
    np.testing.assert_allclose(v, -0.05, atol=1e-12)
    assert np.all(ids == 1)


def test_block_size_does_not_change_results():
    robot = Robot.from_urdf(DATA / "tree.urdf")
    scene = mixed_scene()
    Q = np.random.default_rng(10).uniform(robot.lower, robot.upper, (1001, 5))
    for self_collision in (False, True):
        ref = SignedDistance(robot, scene, self_collision=self_collision)(Q)
        for block in (1, 7, 5000):
            got = SignedDistance(robot, scene, block=block, self_collision=self_collision)(Q)
            np.testing.assert_array_equal(got[0], ref[0])
            np.testing.assert_array_equal(got[1], ref[1])
    with pytest.raises(InputError, match="block"):
        SignedDistance(robot, scene, block=0)


def test_small_batches_run_on_one_thread_with_the_same_values():
    # Below SERIAL_MAX the serial build of the kernel runs: the values and ids of every row
    # equal those of one big (parallel) batch, and the caller's thread count is untouched.
    import numba

    from nopath.cspace import signed_distance as sd_mod

    robot = Robot.from_urdf(DATA / "tree.urdf")
    sd = SignedDistance(robot, mixed_scene(), self_collision=True)
    n = 2 * sd_mod.SERIAL_MAX + 17
    Q = np.random.default_rng(11).uniform(robot.lower, robot.upper, (n, 5))
    ref_v, ref_i = sd(Q)
    threads = numba.get_num_threads()
    for size in (1, 5, sd_mod.SERIAL_MAX - 1):
        for a in range(0, 3 * size, size):
            v, i = sd(Q[a : a + size])
            np.testing.assert_array_equal(v, ref_v[a : a + size])
            np.testing.assert_array_equal(i, ref_i[a : a + size])
            assert numba.get_num_threads() == threads
    with pytest.raises(InputError):
        sd(np.full((3, 5), np.nan))
    assert numba.get_num_threads() == threads


def test_clearance_bound_uses_the_proven_clearance_for_gjk_pairs():
    # A cylinder link sliding onto a tilted cylinder post (a GJK pair). Right at contact GJK
    # leaves the sign undecided within its band: there the separation errs toward "apart" and
    # the clearance keeps the proven lower bound (<= 0). clearance_bound must be the pair's
    # clearance (it was the separation for GJK pairs: the kernel ignored the clearance flag).
    from nopath import geometry as g

    robot = Robot.from_urdf(DATA / "slider.urdf")
    scene = Scene.from_dict(
        {"obstacles": [{"name": "post", "type": "cylinder", "center": [0.5, 0, 0],
                        "radius": 0.2, "height": 0.3, "rpy": [0.3, 0.2, 0.1]}]}
    )  # fmt: skip
    sd = SignedDistance(robot, scene)
    a, b = 0.0, 0.4  # bisect onto the contact
    for _ in range(200):
        m = 0.5 * (a + b)
        a, b = (m, b) if sd.sdf(np.array([[m]]))[0][0] > 0 else (a, m)
    Q = (a + np.arange(-2000, 2000) * 1e-14)[:, None]
    v, _ = sd.sdf(Q)
    c, _ = sd.clearance_bound(Q)
    T = robot.primitive_poses(Q)[:, 0]
    o = scene.obstacles[0]
    prim = robot.primitives[0]
    args = (prim.kind, prim.params, T[:, :3, :3], T[:, :3, 3], o.kind, o.params, o.R, o.t)
    np.testing.assert_array_equal(c, g.clearance(*args))
    np.testing.assert_array_equal(v, g.separation(*args))
    assert np.all(c <= v)
    assert np.any((c <= 0) & (v >= 0)), "no pose inside GJK's band: the test lost its point"
