"""The built-in UR5-class arm and its scenes; the real descriptions of example-robot-data.

Oracles: the UR5's published Denavit-Hartenberg chain multiplied out here (not the URDF's
joint origins); the verified witness path (nopath re-checks every path it returns with proven
clearances); the scenes' construction (a disc wider than the window's diagonal cannot pass).
The example-robot-data tests are slow and skip, saying why, when that package is absent.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath.certificate import CertifyConfig
from nopath.cli import main
from nopath.model import meshes
from nopath.scenarios import SCENARIO_DIR, load_scenario

#: The UR5's published DH parameters: (d, a, alpha) per joint.
UR5_DH = [
    (0.089159, 0.0, math.pi / 2),
    (0.0, -0.425, 0.0),
    (0.0, -0.39225, 0.0),
    (0.10915, 0.0, math.pi / 2),
    (0.09465, 0.0, -math.pi / 2),
    (0.0823, 0.0, 0.0),
]


def _dh(q) -> list[np.ndarray]:
    """Frames 1..6 of the DH chain at q: T_k = prod_{i <= k} Rz(q_i) Tz(d_i) Tx(a_i) Rx(al_i)."""
    T = np.eye(4)
    out = []
    for qi, (d, a, al) in zip(q, UR5_DH, strict=True):
        c, s = math.cos(qi), math.sin(qi)
        ca, sa = math.cos(al), math.sin(al)
        A = np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s],
                      [0, sa, ca, d], [0, 0, 0, 1.0]])  # fmt: skip
        T = T @ A
        out.append(T)
    return out


def test_ur5_arm_is_the_published_dh_chain():
    robot = nopath.Robot.from_urdf(SCENARIO_DIR / "ur5_arm.urdf")
    assert robot.dof == 6
    tool0 = robot.link_names.index("tool0")
    wrist3 = robot.link_names.index("wrist_3_link")
    rng = np.random.default_rng(0)
    for q in rng.uniform(-math.pi, math.pi, (50, 6)):
        T = robot.fk(q)
        frames = _dh(q)
        np.testing.assert_allclose(T[tool0], frames[5], atol=1e-12)
        # link 6's frame is DH frame 5 turned by q6: the same origin
        np.testing.assert_allclose(T[wrist3, :3, 3], frames[4][:3, 3], atol=1e-12)
    # realistic size: about 0.85 m reach from the shoulder, links 0.09-0.12 m across
    assert 0.8 < 0.425 + 0.39225 + 0.09465 < 0.95
    radii = [p.params[0] for p in robot.primitives]
    assert 0.02 <= min(radii) and max(r for r in radii if r < 0.1) <= 0.065


def test_builtin_ur5_scenarios_load():
    full = load_scenario("ur5-cabinet")
    cab = load_scenario("ur5-cabinet-locked")
    post = load_scenario("ur5-post")
    assert full.dof == 6 and full.robot.locked == ()
    assert cab.dof == 5 and cab.robot.locked == (("wrist_3_joint", 0.0),)
    assert post.dof == 6
    for sc in (full, cab, post):
        assert sc.self_collision and ("base_link", "table") in sc.allowed
        p = sc.problem()  # start and goal collision-free (checked by Problem)
        assert p.model["self_pairs"] > 5
        # the straight segment collides: neither query is trivial
        Q = np.linspace(sc.start, sc.goal, 200)
        assert sc.sdf(Q)[0].min() < 0
    # no solid depends on wrist_3 (bodies of revolution about its axis): locking it is exact
    rng = np.random.default_rng(1)
    Q = rng.uniform(full.lower, full.upper, (300, 6))
    Q0 = Q.copy()
    Q0[:, 5] = 0.0
    # the same signs; distances to GJK's accuracy, depths to EPA's (EPA_REL_TOL: turning the
    # disc about its axis changes the polytope EPA builds, not the solid)
    for a, b in ((full.sdf(Q)[0], full.sdf(Q0)[0]), (full.sdf(Q0)[0], cab.sdf(Q[:, :5])[0])):
        assert np.array_equal(a > 0, b > 0)
        np.testing.assert_allclose(a[a > 0], b[a > 0], rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(a[a <= 0], b[a <= 0], rtol=1e-4, atol=1e-8)


def test_certify_ur5_post_is_feasible_with_a_path(capsys):
    """``nopath certify ur5-post``: feasible, with a verified path from start to goal."""
    assert main(["certify", "ur5-post", "--quiet"]) == 3  # the exit status of feasible
    out = capsys.readouterr().out
    assert "feasible" in out.lower()
    cert = nopath.certify("ur5-post")
    assert cert.verdict == "feasible"
    path = np.asarray(cert.path)
    sc = load_scenario("ur5-post")
    np.testing.assert_allclose(path[0], sc.start, atol=1e-12)
    np.testing.assert_allclose(path[-1], sc.goal, atol=1e-12)


@pytest.mark.slow
def test_certify_ur5_cabinet_is_infeasible_and_names_the_cabinet():
    """The infeasible scene with wrist_3 locked (exact), at resolution 0.1: about 25 s on 2
    cores (the 6-D built-in takes minutes: benchmarks/dimension_scaling.py has the numbers)."""
    cert = nopath.certify("ur5-cabinet-locked", resolution=0.1)
    assert cert.verdict == "infeasible", cert.incomplete
    assert {"front_left", "front_right", "front_top", "front_bottom"} <= set(cert.culprits)
    assert {"cabinet_back", "cabinet_top"} & set(cert.culprits)


# ---------------------------------------------------------------------- example-robot-data

ERD = Path(__file__).resolve().parent / "data" / "erd"


def _erd_installed() -> bool:
    return meshes.find_package("example-robot-data", meshes.package_search_path()) is not None


needs_erd = pytest.mark.skipif(
    not _erd_installed(),
    reason="example-robot-data is not installed (pip install 'nopath[robots]')",
)


@pytest.mark.slow
@needs_erd
@pytest.mark.parametrize("name", ["erd-ur5-post", "erd-panda-post"])
def test_example_robot_data_descriptions_certify(name):
    """example-robot-data's UR5 (STL collision meshes as hulls) and Panda (primitives, fingers
    locked, a mimic finger) load through package:// resolution with their SRDF's disabled pairs
    and certify: feasible, with a verified path."""
    pytest.importorskip("trimesh")
    sc = load_scenario(ERD / f"{name}.yaml")
    if name == "erd-ur5-post":
        assert sc.dof == 6 and len(sc.robot.mimic_joints) == 0
        assert sum(p.kind_name == "convex" for p in sc.robot.primitives) == 7
        assert all("example-robot-data" in p.source for p in sc.robot.primitives if p.source)
    else:
        assert sc.dof == 7 and sc.robot.locked == (("panda_finger_joint1", 0.02),)
        assert ("panda_link0", "panda_link1") in sc.allowed  # from the SRDF
    cert = nopath.certify(sc, config=CertifyConfig(witness_time=20.0, witness_first=4.0,
                                                   max_seconds=120.0))  # fmt: skip
    assert cert.verdict == "feasible", (cert.verdict, cert.incomplete)
    assert cert.path is not None
    if name == "erd-panda-post":
        assert "dimension_cost" in [n.code for n in cert.notes]
