"""The prover on the models of real arms: mimic joints, locked joints and convex hulls are
bounded soundly, the independent verifier checks their proofs, proof digests bind hull
vertices, mimic couplings and the base pose, and the sampled λ_max works for all of them.

Oracles: the construction of the test robots (a mimic joint moves its link at ``multiplier``
times its master's rate, so a bound that counts each coordinate once is wrong), finite
differences of the model's kinematics; the hull's
vertices placed by forward kinematics and their distances to each joint axis, computed here
from the link poses (not from the prover's bounding-box construction); the prover's cell
inequality checked at sampled pairs of configurations with the model's own signed distance.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nopath.proof import prove
from nopath.proof.bounds import LocalReach, pair_reach
from nopath.scenarios import load_scenario

ROOT = Path(__file__).resolve().parents[1]
MESH_ARM = ROOT / "examples" / "mesh_arm" / "mesh-arm.yaml"

_URDF = """<?xml version="1.0"?>
<robot name="wrist">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.25 0 0"/>
    <geometry><box size="0.4 0.06 0.06"/></geometry></collision></link>
  <link name="hand"><collision><origin xyz="0.1 0 0"/>
    <geometry><box size="0.15 0.06 0.06"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0.1 0 0"/>
    <geometry><box size="0.15 0.04 0.04"/></geometry></collision></link>
  <link name="finger"><collision><origin xyz="0.03 0 0"/>
    <geometry><box size="0.04 0.02 0.02"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2"/></joint>
  <joint name="j3" type="revolute"><parent link="hand"/><child link="tip"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3"/>
    {mimic}</joint>
  <joint name="j4" type="revolute"><parent link="tip"/><child link="finger"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>
</robot>
"""

_SCENARIO = """name: wrist-{tag}
robot: {{urdf: wrist.urdf}}
scene:
  obstacles:
    - {{name: wall, type: box, center: [0.0, 0.35, 0.1], size: [0.1, 0.1, 0.4]}}
allowed_collisions: [[base, wall]]
{locked}
start: {start}
goal: {goal}
resolution: 0.1
"""


def _scenario(tmp_path, tag, locked=""):
    """The wrist arm (j3 mimics j2) with a wall that the arm meets near j1 = pi/2."""
    (tmp_path / "wrist.urdf").write_text(
        _URDF.format(mimic='<mimic joint="j2" multiplier="1.5" offset="0.1"/>')
    )
    start, goal = ("[-0.5, 0]", "[1.9, 0]") if locked else ("[-0.5, 0, 0]", "[1.9, 0, 0]")
    path = tmp_path / f"{tag}.yaml"
    path.write_text(_SCENARIO.format(tag=tag, locked=locked, start=start, goal=goal))
    return load_scenario(path)


def test_mimic_joints_count_at_their_rate(tmp_path):
    """A mimic joint has no coordinate of its own: it turns at ``multiplier`` times its
    master's rate, so its lever arm counts ``|multiplier|`` times in the master's column.
    Oracle: the tip's points moved by finite differences of the model's own kinematics."""
    sc = _scenario(tmp_path, "mimic")
    assert sc.dof == 3 and [j.name for j in sc.robot.mimic_joints] == ["j3"]
    robot = sc.robot
    tip = robot.link_names.index("tip")
    hand = robot.link_names.index("hand")
    lr = LocalReach(sc.sdf)
    k = next(i for i, p in enumerate(robot.primitives) if p.link == tip)
    rng = np.random.default_rng(3)
    C = rng.uniform(sc.lower, sc.upper, (50, 3))
    R = lr.prim_reach(C)[:, lr.index[k]]  # (n, dof)
    corners = np.array([[x, y, z, 1.0] for x in (0.025, 0.175) for y in (-0.02, 0.02)
                        for z in (-0.02, 0.02)])  # fmt: skip
    dq = 1e-7
    for n, c in enumerate(C):
        T0 = robot.fk(c)[tip]
        for q in range(3):
            e = np.zeros(3)
            e[q] = dq
            speed = np.max(np.linalg.norm((robot.fk(c + e)[tip] - T0) @ corners.T, axis=0)) / dq
            assert speed <= R[n, q] * (1 + 1e-6) + 1e-9, (n, q, speed, R[n, q])
    # counting j2 once would not do: the tip turns 2.5 times as fast as j2 about the hand
    c = np.array([0.3, 0.2, 0.0])
    e = np.array([0.0, dq, 0.0])
    T0, T1 = robot.fk(c), robot.fk(c + e)
    far = np.array([0.175, 0.0, 0.0, 1.0])
    speed = np.linalg.norm(T1[tip] @ far - T0[tip] @ far) / dq
    assert speed > np.linalg.norm((T0[tip] @ far)[:3] - T0[hand][:3, 3])
    # the global reach bounds the local one
    G = pair_reach(sc.sdf)
    local = lr.pair_reach(C, np.zeros(len(C), dtype=np.int64))
    assert np.all(local <= G[0] + 1e-12)


def test_the_mimic_cell_inequality_holds(tmp_path):
    """sd(x) <= sd_p(c) + sum_j rho_j(c) |x_j - c_j| on the mimic model, at sampled c, x."""
    sc = _scenario(tmp_path, "mimic")
    sd = sc.sdf
    lr = LocalReach(sd)
    rng = np.random.default_rng(4)
    C = rng.uniform(sc.lower, sc.upper, (4000, 3))
    X = np.clip(C + rng.uniform(-0.4, 0.4, C.shape), sc.lower, sc.upper)
    v, _, pair = sd.sdf_with_pairs(C)
    ok = pair >= 0
    bound = v[ok] + np.einsum("nj,nj->n", lr.pair_reach(C[ok], pair[ok]), np.abs(X[ok] - C[ok]))
    assert ok.sum() > 1000
    assert np.all(sd.sdf(X[ok])[0] <= bound + 1e-7)


def test_a_mimic_model_is_proven_and_verified(tmp_path):
    """The wall blocks the arm near j1 = pi/2 whatever j2 (and j3, which follows it) do: the
    prover proves it and the verifier, with its own mimic kinematics and coal, agrees."""
    pytest.importorskip("coal")
    from nopath.proof.export import write_proof
    from nopath.proof.verify import verify_proof

    sc = _scenario(tmp_path, "mimic")
    Q = np.linspace(sc.start, sc.goal, 400)
    assert sc.sdf(Q)[0].min() < 0
    p = prove(sc.problem(), 0.05)
    assert p.proven, p.failed
    path = write_proof(tmp_path / "mimic.proof.npz", p, sc)
    r = verify_proof(path, sc)
    assert r.ok, r.failed
    pairs = next(c for c in r.checks if c.name == "pairs")
    assert "mimic joints j3" in pairs.detail


def test_locked_master_is_proved_like_a_fixed_joint(tmp_path):
    """Locking the master fixes its mimic joint too: no mimic joint is left and the prover
    accepts the model (its answer is then its usual one, not a refusal)."""
    sc = _scenario(tmp_path, "locked", locked="locked: {j2: 0.4}")
    assert sc.dof == 2 and sc.robot.mimic_joints == ()
    assert dict(sc.robot.locked) == {"j2": 0.4}
    # the arm sweeps through the wall near j1 = pi/2: an obstacle interval between the ends
    Q = np.linspace(sc.start, sc.goal, 400)
    assert sc.sdf(Q)[0].min() < 0
    p = prove(sc.problem(), 0.05)
    assert not p.failed.startswith("unsupported_model"), p.failed
    assert p.proven, p.failed  # the wall's band of j1 separates start from goal


@pytest.fixture(scope="module")
def mesh_arm():
    pytest.importorskip("trimesh")
    return load_scenario(MESH_ARM)


def _axis_distances(robot, T, link, W):
    """Largest distance of world points W (m, 3) to each moving ancestor joint's axis of
    ``link``, per coordinate: {q_index: distance}, from the link poses T (L, 4, 4)."""
    out = {}
    parent = {j.child: j for j in robot.joints}
    while link in parent:
        j = parent[link]
        if j.moving:
            o = T[j.child][:3, 3]
            a = T[j.child][:3, :3] @ np.asarray(j.axis)
            w = W - o
            across = w - np.outer(w @ a, a)
            out[j.q_index] = float(np.max(np.linalg.norm(across, axis=1)))
        link = j.parent
    return out


def test_hull_lever_arms_hold_every_vertex(mesh_arm):
    """Per hull, configuration and joint: the prover's lever arm is at least the largest
    distance of a hull vertex to the joint's axis (the hull is the hull of its vertices, and a
    distance to a line is convex, so the vertices bound the whole hull)."""
    sd = mesh_arm.sdf
    robot = sd.robot
    lr = LocalReach(sd)
    rng = np.random.default_rng(0)
    C = rng.uniform(mesh_arm.lower, mesh_arm.upper, (40, robot.dof))
    R = lr.prim_reach(C)
    T = robot.fk(C)
    hulls = [p for p in lr.prims if robot.primitives[p].kind_name == "convex"]
    assert len(hulls) >= 3
    for n in range(len(C)):
        for p in hulls:
            prim = robot.primitives[p]
            P = T[n, prim.link] @ prim.pose
            W = prim.vertices @ P[:3, :3].T + P[:3, 3]
            for q, dist in _axis_distances(robot, T[n], prim.link, W).items():
                assert R[n, lr.index[p], q] >= dist - 1e-12
    # and the global reach (over the box) bounds the local one
    G = pair_reach(sd)
    local = lr.pair_reach(C, np.zeros(len(C), dtype=np.int64))
    assert np.all(local <= G[0] + 1e-12)


def test_hull_cell_inequality_holds(mesh_arm):
    """The prover's cell bound on a hull model: sd(x) <= sd_p(c) + sum_j rho_j(c) |x_j - c_j|
    for the argmin pair p at c, at sampled c and x (steps up to 0.3 rad)."""
    sd = mesh_arm.sdf
    lr = LocalReach(sd)
    rng = np.random.default_rng(1)
    C = rng.uniform(mesh_arm.lower, mesh_arm.upper, (3000, sd.robot.dof))
    X = np.clip(C + rng.uniform(-0.3, 0.3, C.shape), mesh_arm.lower, mesh_arm.upper)
    v, _, pair = sd.sdf_with_pairs(C)
    ok = pair >= 0
    rates = lr.pair_reach(C[ok], pair[ok])
    bound = v[ok] + np.einsum("nj,nj->n", rates, np.abs(X[ok] - C[ok]))
    vx, _ = sd.sdf(X[ok])
    assert ok.sum() > 1000
    assert np.all(vx <= bound + 1e-7)


@pytest.mark.parametrize("which", ["mimic", "locked", "mesh", "ur5-cabinet-locked"])
def test_lambda_max_sampled_for_the_new_models(tmp_path, which):
    """The sampled λ_max (paper) is finite for mimic, locked and hull models, and not below the
    guaranteed one: the centres' sampled speeds are at most the guaranteed speed bound, which
    counts a mimic joint's motion and the whole hull."""
    if which == "mimic":
        sc = _scenario(tmp_path, "mimic")
    elif which == "locked":
        sc = _scenario(tmp_path, "locked", locked="locked: {j2: 0.4}")
    elif which == "mesh":
        pytest.importorskip("trimesh")
        sc = load_scenario(MESH_ARM)
    else:
        sc = load_scenario(which)
    sampled, guaranteed = sc.lambda_max_sampled(samples=200), sc.lambda_max()
    assert math.isfinite(sampled) and sampled > 0
    assert sampled >= guaranteed * (1 - 1e-9)
    assert sc.problem().lambda_max_sampled == pytest.approx(sc.lambda_max_sampled())


def test_a_locked_model_proof_verifies(tmp_path):
    """The independent verifier (coal distances, its own kinematics) accepts the proof of the
    locked model: a locked joint is a fixed joint of the robot it reads."""
    pytest.importorskip("coal")
    from nopath.proof.export import write_proof
    from nopath.proof.verify import verify_proof

    sc = _scenario(tmp_path, "locked", locked="locked: {j2: 0.4}")
    p = prove(sc.problem(), 0.05)
    assert p.proven, p.failed
    path = write_proof(tmp_path / "locked.proof.npz", p, sc)
    r = verify_proof(path, sc)
    assert r.ok, r.failed


@pytest.mark.slow
def test_the_mesh_arm_is_proven_and_verified_for_its_hulls(mesh_arm, tmp_path):
    """The example mesh arm's goal (its gripper, wider than the lid's slot, inside the bin) is
    proven unreachable for the hull model, and the verifier re-checks it with coal's hulls of
    the vertices the digest binds; moving one hull vertex out fails it (about 40 s)."""
    pytest.importorskip("coal")
    import dataclasses

    from nopath.proof import ProofConfig
    from nopath.proof.export import write_proof
    from nopath.proof.verify import verify_proof

    p = prove(mesh_arm.problem(), 0.05, config=ProofConfig(time_budget=240))
    assert p.proven, p.failed
    path = write_proof(tmp_path / "mesh.proof.npz", p, mesh_arm)
    r = verify_proof(path, mesh_arm)
    assert r.ok, r.failed
    pairs = next(c for c in r.checks if c.name == "pairs")
    assert "convex hulls" in pairs.detail
    # the gripper's hull shrunk to a tenth: the digest fails, and without the digest the
    # recorded values disagree with coal's
    robot = mesh_arm.robot
    k = max(
        (i for i, q in enumerate(robot.primitives) if q.kind_name == "convex"),
        key=lambda i: robot.primitives[i].link,
    )
    prims = list(robot.primitives)
    prims[k] = dataclasses.replace(prims[k], vertices=prims[k].vertices * 0.1)
    robot = dataclasses.replace(robot, primitives=tuple(prims))
    small = dataclasses.replace(mesh_arm, robot=robot)
    assert small.sdf.robot is robot  # a replaced scenario builds its own model
    bad = verify_proof(path, small)
    assert not bad.ok and not next(c for c in bad.checks if c.name == "digest").ok
    bad = verify_proof(path, small, check_digest=False)
    assert not bad.ok and {c.name for c in bad.checks if not c.ok} & {"values", "cover"}


def test_the_digest_binds_hull_vertices_and_mimic_couplings(tmp_path, mesh_arm):
    """A proof file's digest changes with a hull's inner vertex (same count, same bounding
    radius) and with a mimic multiplier: neither is in the primitives' params or joint
    origins, so the digest must list them."""
    import dataclasses
    from types import SimpleNamespace

    from nopath.proof.export import model_digest

    def digest(sd, robot=None):
        fake = SimpleNamespace(robot=robot or sd.robot, scene=sd.scene,
                               dynamic_pairs=sd.dynamic_pairs, model=sd.model)  # fmt: skip
        return model_digest(fake, sd.robot.lower, sd.robot.upper, mesh_arm.start, mesh_arm.goal)

    sd = mesh_arm.sdf
    robot = sd.robot
    k = next(i for i, p in enumerate(robot.primitives) if p.kind_name == "convex")
    V = robot.primitives[k].vertices.copy()
    inner = int(np.argmin(np.linalg.norm(V, axis=1)))
    V[inner] *= 0.999
    prims = list(robot.primitives)
    prims[k] = dataclasses.replace(prims[k], vertices=V, params=np.zeros(4))
    assert prims[k].params[2] == robot.primitives[k].params[2]
    assert digest(sd) != digest(sd, dataclasses.replace(robot, primitives=tuple(prims)))

    a = _scenario(tmp_path, "mimic").sdf
    (tmp_path / "wrist.urdf").write_text(
        _URDF.format(mimic='<mimic joint="j2" multiplier="1.25" offset="0.1"/>')
    )
    b = load_scenario(tmp_path / "mimic.yaml").sdf
    assert [j.mimic.multiplier for j in b.robot.mimic_joints] == [1.25]
    pairs = zip(a.robot.joints, b.robot.joints, strict=True)
    assert all(np.array_equal(x.origin, y.origin) for x, y in pairs)
    assert digest(a) != digest(a, b.robot)


def _planar_with(tmp_path, old: str, new: str):
    from nopath.scenarios.files import SCENARIO_DIR

    text = (SCENARIO_DIR / "planar-2dof.yaml").read_text()
    assert old in text
    (tmp_path / "planar_2dof.urdf").write_text((SCENARIO_DIR / "planar_2dof.urdf").read_text())
    path = tmp_path / "moved.yaml"
    path.write_text(text.replace(old, new))
    return load_scenario(path)


def test_the_digest_binds_the_base_pose(tmp_path):
    """A base 1 mm higher is another model: the digest differs and the verifier says so in its
    digest check (not only in the values)."""
    pytest.importorskip("coal")
    from nopath.proof.export import model_digest, write_proof
    from nopath.proof.verify import verify_proof

    sc = load_scenario("planar-2dof")
    moved = _planar_with(
        tmp_path,
        "  geometry: collision\n",
        "  geometry: collision\n  base_xyz: [0.0, 0.0, 0.001]\n",
    )
    assert moved.robot.base_pose[2, 3] == pytest.approx(0.001)

    def digest(s):
        return model_digest(s.sdf, s.lower, s.upper, s.start, s.goal)

    assert digest(sc) != digest(moved)
    turned = _planar_with(
        tmp_path,
        "  geometry: collision\n",
        "  geometry: collision\n  base_rpy: [0.0, 0.0, 0.001]\n",
    )
    assert len({digest(sc), digest(moved), digest(turned)}) == 3
    p = prove(sc.problem(), 0.05)
    assert p.proven, p.failed
    path = write_proof(tmp_path / "planar.proof.npz", p, sc)
    r = verify_proof(path, moved)
    check = next(c for c in r.checks if c.name == "digest")
    assert not r.ok and not check.ok and "base pose" in check.detail


def test_a_bounded_continuous_joint_is_recorded_and_reported(tmp_path):
    """The wrap-around arm with its continuous shoulder bounded to [-3, 3] by the scenario:
    the proof holds inside those limits, and the file and the verifier's report say so."""
    pytest.importorskip("coal")
    from nopath.proof.export import read_proof, write_proof
    from nopath.proof.verify import verify_proof

    data = ROOT / "tests" / "data"
    (tmp_path / "continuous_arm.urdf").write_text((data / "continuous_arm.urdf").read_text())
    text = (data / "wrap_around.yaml").read_text() + "joint_limits: {shoulder: [-3.0, 3.0]}\n"
    (tmp_path / "bounded.yaml").write_text(text)
    sc = load_scenario(tmp_path / "bounded.yaml")
    assert sc.robot.bounded_continuous == ("shoulder",)
    p = prove(sc.problem(), 0.05)
    assert p.proven, p.failed
    path = write_proof(tmp_path / "bounded.proof.npz", p, sc)
    assert read_proof(path)["bounded_continuous"] == ["shoulder"]
    r = verify_proof(path, sc)
    assert r.ok, r.failed
    check = next(c for c in r.checks if c.name == "digest")
    assert "shoulder" in check.detail and "inside those limits" in check.detail
