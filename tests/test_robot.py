"""Robot kinematics from URDF: closed-form and pinocchio oracles, the speed bound, error cases."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CONVEX, CYLINDER, SPHERE
from nopath.model.robot import Robot
from nopath.model.transforms import pose_from_xyz_rpy
from nopath.scenarios import SCENARIO_DIR

DATA = Path(__file__).resolve().parent / "data"
PAPER = Path(__file__).resolve().parents[2] / "shared" / "reference" / "paper_scenes"
PAPER_ROBOTS = PAPER / "robots"
needs_paper = pytest.mark.skipif(
    not PAPER_ROBOTS.is_dir(),
    reason=f"reference-only check: the paper's robot folder {PAPER_ROBOTS} is absent",
)

#: Realistic robots: our rebuilds of the paper's robot files (the built-ins' URDFs, and the
#: Universal row's alternative robot, rebuilt for the tests), with the reference file's stem.
PAPER_ROBOT_FILES = {
    "box_arm_4dof.urdf": SCENARIO_DIR / "box_arm_4dof.urdf",  # 4DOFBoxRoboticArm
    "shoulder_joint_arm.urdf": SCENARIO_DIR / "shoulder_joint_arm.urdf",  # ShoulderJointdummy
    "scara_arm.urdf": SCENARIO_DIR / "scara_arm.urdf",  # SCARA_like_1
    "universal_arm.urdf": SCENARIO_DIR / "universal_arm.urdf",  # Universaldummy
    "packbot_arm.urdf": SCENARIO_DIR / "packbot_arm.urdf",  # PackBotdummy
    "packbot_arm_tight_limits.urdf": SCENARIO_DIR / "packbot_arm_tight_limits.urdf",  # PackBot
    "universal_arm_alt.urdf": DATA / "universal_arm_alt.urdf",  # Universal
}

_PACKBOT_TIGHT = [(-1.57, 1.57), (-1.27, 1.27), (-2.57, 2.57), (-2.57, 2.57), (-0.1, 0.1)]
#: DOF and joint limits of the newest paper robot files, copied from the table in
#: paper_scenes/NOTES.md, keyed by our rebuild of each (see PAPER_ROBOT_FILES).
PAPER_TABLE = {
    "box_arm_4dof.urdf": [(-1.57, 1.57), (0, 1.57), (-1.57, 1.57), (-1.57, 1.57)],
    "shoulder_joint_arm.urdf": [(0, 1.57), (0, 1.57), (-0.785, 0.785), (0, 1.57)],
    "scara_arm.urdf": [(-1.8326, 1.8326), (-2.7489, 2.7489), (-3, 3), (-0.06, 0.1)],
    "universal_arm.urdf": [(-1.57, 1.57), (-1.57, 1.57), (0, 1.57), (-3, 3), (-3, 3)],
    "packbot_arm.urdf": [(-3, 3)] * 4 + [(-1, 1)],
    "packbot_arm_tight_limits.urdf": _PACKBOT_TIGHT,
}


def _write(tmp_path: Path, body: str, name: str = "r.urdf") -> Path:
    p = tmp_path / name
    p.write_text(f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n')
    return p


# ---------------------------------------------------------------------- closed-form FK


def test_planar3_fk_matches_closed_form():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    assert robot.dof == 3
    assert robot.joint_names == ("j1", "j2", "j3")
    assert robot.link_names == ("base", "l1", "l2", "l3")
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, size=(200, 3))
    T = robot.fk(Q)
    assert T.shape == (200, 4, 4, 4)
    a1 = Q[:, 0]
    a2 = a1 + Q[:, 1]
    a3 = a2 + Q[:, 2]
    origins = [
        np.zeros((200, 2)),
        np.zeros((200, 2)),
        np.column_stack([0.5 * np.cos(a1), 0.5 * np.sin(a1)]),
        np.column_stack([0.5 * np.cos(a1) + 0.4 * np.cos(a2), 0.5 * np.sin(a1) + 0.4 * np.sin(a2)]),
    ]
    angles = [np.zeros(200), a1, a2, a3]
    for k in range(4):
        np.testing.assert_allclose(T[:, k, :2, 3], origins[k], atol=1e-12, err_msg=f"link {k}")
        np.testing.assert_allclose(T[:, k, 2, 3], 0.0, atol=1e-12)
        np.testing.assert_allclose(T[:, k, 0, 0], np.cos(angles[k]), atol=1e-12)
        np.testing.assert_allclose(T[:, k, 1, 0], np.sin(angles[k]), atol=1e-12)
        np.testing.assert_allclose(T[:, k, 3], np.tile([0, 0, 0, 1.0], (200, 1)))
    # Tip sphere (second collision of l3) sits 0.3 along l3's x axis.
    P = robot.primitive_poses(Q)
    tip = P[:, 3, :3, 3]
    expect = origins[3] + 0.3 * np.column_stack([np.cos(a3), np.sin(a3)])
    np.testing.assert_allclose(tip[:, :2], expect, atol=1e-12)


def test_planar3_primitives_and_single_config():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    kinds = [p.kind for p in robot.primitives]
    assert kinds == [BOX, CAPSULE, CYLINDER, SPHERE]
    np.testing.assert_allclose(robot.primitives[0].params[:3], [0.25, 0.025, 0.025])
    np.testing.assert_allclose(robot.primitives[1].params[:2], [0.02, 0.18])
    np.testing.assert_allclose(robot.primitives[2].params[:2], [0.02, 0.15])
    assert [p.link for p in robot.primitives] == [1, 2, 3, 3]
    single = robot.fk(np.array([0.1, 0.2, 0.3]))
    batch = robot.fk(np.array([[0.1, 0.2, 0.3]]))
    assert single.shape == (4, 4, 4)
    np.testing.assert_array_equal(single, batch[0])


def test_base_pose_forms_agree():
    xyz, rpy = [0.3, -0.2, 0.1], [0.1, -0.4, 0.9]
    T0 = pose_from_xyz_rpy(xyz, rpy)
    a = Robot.from_urdf(DATA / "planar3.urdf", base_pose=(xyz, rpy))
    b = Robot.from_urdf(DATA / "planar3.urdf", base_pose=T0)
    c = Robot.from_urdf(DATA / "planar3.urdf")
    Q = np.random.default_rng(1).uniform(c.lower, c.upper, (20, 3))
    np.testing.assert_allclose(a.fk(Q), b.fk(Q), atol=1e-14)
    np.testing.assert_allclose(a.fk(Q), np.einsum("ij,nkjl->nkil", T0, c.fk(Q)), atol=1e-12)


def test_rpy_convention_is_urdf(tmp_path):
    # URDF rpy = Rz(yaw) Ry(pitch) Rx(roll): rpy (pi/2, 0, pi/2) maps x->y, y->z, z->x.
    body = """
    <link name="a"/><link name="b"/>
    <joint name="f" type="fixed"><parent link="a"/><child link="b"/>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/></joint>"""
    robot = Robot.from_urdf(_write(tmp_path, body))
    R = robot.fk(np.zeros((1, 0)))[0, 1, :3, :3]
    np.testing.assert_allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-12)


def test_continuous_default_limits_and_axis_normalised(tmp_path):
    body = """
    <link name="a"/><link name="b"/><link name="c"/>
    <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 2"/></joint>
    <joint name="k" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 3 0"/>
      <limit lower="-1" upper="2" effort="1" velocity="1"/></joint>"""
    robot = Robot.from_urdf(_write(tmp_path, body))
    # URDF specification: a continuous joint has no limits; a <limit>'s lower/upper are ignored.
    np.testing.assert_allclose(robot.lower, [-math.pi, -math.pi])
    np.testing.assert_allclose(robot.upper, [math.pi, math.pi])
    assert robot.periodic.tolist() == [True, True]
    np.testing.assert_allclose(robot.joints[0].axis, [0, 0, 1])
    np.testing.assert_allclose(robot.joints[1].axis, [0, 1, 0])
    # A scenario's joint_limits turn a continuous joint into a bounded revolute one.
    bounded = robot.with_joint_limits({"k": (-1.0, 2.0)})
    np.testing.assert_allclose(bounded.lower, [-math.pi, -1])
    np.testing.assert_allclose(bounded.upper, [math.pi, 2])
    assert bounded.periodic.tolist() == [True, False]
    assert bounded.joints[1].type == "revolute"
    Q = np.random.default_rng(0).uniform(-1, 2, (20, 2))
    np.testing.assert_allclose(bounded.fk(Q), robot.fk(Q), atol=0)
    with pytest.raises(InputError, match="unknown joint"):
        robot.with_joint_limits({"nope": (0.0, 1.0)})
    with pytest.raises(InputError, match="lower < upper"):
        robot.with_joint_limits({"k": (1.0, 1.0)})


def test_geometry_visual_takes_first_visual_only(tmp_path):
    body = """
    <link name="a">
      <visual><geometry><box size="1 2 3"/></geometry></visual>
      <visual><geometry><sphere radius="0.5"/></geometry></visual>
      <collision><geometry><sphere radius="0.1"/></geometry></collision>
      <collision><origin xyz="1 0 0"/><geometry><cylinder radius="0.1" length="2"/></geometry>
      </collision>
    </link>"""
    path = _write(tmp_path, body)
    vis = Robot.from_urdf(path, geometry="visual")
    col = Robot.from_urdf(path)
    assert [p.kind for p in vis.primitives] == [BOX]
    np.testing.assert_allclose(vis.primitives[0].params[:3], [0.5, 1.0, 1.5])
    assert [p.kind for p in col.primitives] == [SPHERE, CYLINDER]
    np.testing.assert_allclose(col.primitives[1].pose[:3, 3], [1, 0, 0])
    with pytest.raises(InputError, match="geometry must be"):
        Robot.from_urdf(path, geometry="both")


def test_robot_is_frozen():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.name = "x"  # type: ignore[misc]
    with pytest.raises(ValueError):
        robot.base_pose[0, 0] = 2.0


def test_fk_validates_shape():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    for bad in (np.zeros((3, 2)), np.zeros((2, 2, 3)), np.zeros(4)):
        with pytest.raises(InputError, match=r"shape \(N, 3\)"):
            robot.fk(bad)
    with pytest.raises(InputError, match="non-finite"):
        robot.fk(np.array([[0.0, np.nan, 0.0]]))


# ---------------------------------------------------------------------- pinocchio oracle


def _pin_fk(path: Path, robot: Robot, Q: np.ndarray) -> np.ndarray:
    """Link poses (N, L, 4, 4) from pinocchio, for our configuration ordering."""
    try:
        import pinocchio as pin
    except ImportError as exc:
        pytest.fail(f"the FK oracle needs pinocchio (pip package 'pin', in the test extra): {exc}")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    frame_ids = [model.getFrameId(name, pin.BODY) for name in robot.link_names]
    out = np.empty((Q.shape[0], len(robot.link_names), 4, 4))
    for n, q in enumerate(Q):
        qp = pin.neutral(model)
        for j, name in enumerate(robot.joint_names):
            jm = model.joints[model.getJointId(name)]
            if jm.nq == 2:  # unbounded revolute: (cos, sin)
                qp[jm.idx_q : jm.idx_q + 2] = math.cos(q[j]), math.sin(q[j])
            else:
                qp[jm.idx_q] = q[j]
        pin.framesForwardKinematics(model, data, qp)
        for k, fid in enumerate(frame_ids):
            out[n, k] = data.oMf[fid].homogeneous
    return out


def test_tree_fk_matches_pinocchio():
    path = DATA / "tree.urdf"
    base = pose_from_xyz_rpy([0.1, 0.2, -0.3], [0.2, -0.1, 0.5])
    robot = Robot.from_urdf(path, base_pose=base)
    assert robot.joint_names == (
        "left_elbow",
        "lift_joint",
        "left_shoulder",
        "right_shoulder",
        "right_slide",
    ), "configuration = moving joints in file order"
    np.testing.assert_allclose(robot.lower, [-math.pi, -0.1, -1.5, -1.0, 0.0])
    rng = np.random.default_rng(2)
    Q = rng.uniform(robot.lower, robot.upper, (50, robot.dof))
    ours = robot.fk(Q)
    ref = np.einsum("ij,nkjl->nkil", base, _pin_fk(path, robot, Q))
    np.testing.assert_allclose(ours, ref, atol=1e-12, err_msg="tree FK vs pinocchio")


@pytest.mark.parametrize("name", sorted(PAPER_ROBOT_FILES))
def test_paper_robot_fk_matches_pinocchio(name):
    path = PAPER_ROBOT_FILES[name]
    robot = Robot.from_urdf(path)
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.lower, robot.upper, (30, robot.dof))
    np.testing.assert_allclose(robot.fk(Q), _pin_fk(path, robot, Q), atol=1e-12, err_msg=name)


@pytest.mark.parametrize("name", sorted(PAPER_TABLE))
def test_paper_robot_dof_and_limits_match_notes(name):
    robot = Robot.from_urdf(PAPER_ROBOT_FILES[name])
    expect = np.array(PAPER_TABLE[name], dtype=float)
    assert robot.dof == len(expect), name
    np.testing.assert_allclose(robot.lower, expect[:, 0], err_msg=name)
    np.testing.assert_allclose(robot.upper, expect[:, 1], err_msg=name)
    assert len(robot.primitives) == len(robot.link_names), "one collision per link"


def test_every_paper_rebuild_loads():
    # Our side of the reference-only test below: every built-in URDF but the planar arm and the
    # UR5-class arm (tests/test_ur5.py) is a rebuild of a paper robot, is in PAPER_ROBOT_FILES
    # (so the oracles above cover it), and loads with one solid per link (the paper's first
    # visual) and unique joint names.
    builtin = {p.name for p in SCENARIO_DIR.glob("*.urdf")} - {"planar_2dof.urdf", "ur5_arm.urdf"}
    listed = {n for n, p in PAPER_ROBOT_FILES.items() if p.parent == SCENARIO_DIR}
    assert builtin == listed, f"built-in URDFs {sorted(builtin)}, listed {sorted(listed)}"
    for name, path in PAPER_ROBOT_FILES.items():
        robot = Robot.from_urdf(path)
        assert robot.dof >= 4, name
        assert len(robot.primitives) == len(robot.link_names), f"{name}: one solid per link"
        assert len(set(robot.joint_names)) == robot.dof, f"{name}: joint names"


@needs_paper
def test_every_current_paper_urdf_loads_with_visual_geometry():
    # Files with a __<commit> suffix are older versions; some are malformed (empty limit).
    # Universal.urdf repeats the joint name "joint3", which URDF forbids (the same rejection
    # is checked on our own text by URDF_ERRORS["duplicate_joint"]).
    for path in sorted(PAPER_ROBOTS.glob("*.urdf")):
        if "__" in path.name or path.name == "Universal.urdf":
            continue
        robot = Robot.from_urdf(path, geometry="visual")
        assert robot.dof >= 3, path.name
    with pytest.raises(InputError, match="joint3: duplicate joint name"):
        Robot.from_urdf(PAPER_ROBOTS / "Universal.urdf", geometry="visual")


# -------------------------------------------------------------------- speed_bound


def _sample_points(prim, rng, n: int) -> np.ndarray:
    """Points (n, 3) in the primitive's local frame, including its extreme points."""
    p = prim.params
    if prim.kind == CONVEX:
        return np.asarray(prim.vertices)  # the hull's extreme points
    if prim.kind == BOX:
        pts = rng.uniform(-1, 1, (n, 3)) * p[:3]
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T * p[:3]
        return np.vstack([pts, corners])
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    if prim.kind == SPHERE:
        return u * p[0]
    if prim.kind == CAPSULE:
        return u * p[0] + np.outer(rng.choice([-1, 1], n), [0, 0, p[1]])
    ang = rng.uniform(0, 2 * np.pi, n)
    return np.column_stack([p[0] * np.cos(ang), p[0] * np.sin(ang), rng.choice([-1, 1], n) * p[1]])


def _max_fd_jacobian_norm(robot: Robot, n_cfg: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    h = 1e-6
    worst = 0.0
    for _ in range(n_cfg):
        q = rng.uniform(robot.lower, robot.upper)
        # Central differences of all link poses at once.
        Qp = q + h * np.eye(robot.dof)
        Qm = q - h * np.eye(robot.dof)
        Tp, Tm = robot.fk(Qp), robot.fk(Qm)
        for prim in robot.primitives:
            pts = _sample_points(prim, rng, 8)
            local = (prim.pose[:3, :3] @ pts.T).T + prim.pose[:3, 3]
            k = prim.link
            xp = np.einsum("jab,pb->jpa", Tp[:, k, :3, :3], local) + Tp[:, k, None, :3, 3]
            xm = np.einsum("jab,pb->jpa", Tm[:, k, :3, :3], local) + Tm[:, k, None, :3, 3]
            J = (xp - xm) / (2 * h)  # (dof, points, 3)
            for i in range(J.shape[1]):
                worst = max(worst, np.linalg.norm(J[:, i, :].T, 2))
    return worst


def test_speed_bound_bounds_jacobian_planar3():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    sigma = robot.speed_bound()
    fd = _max_fd_jacobian_norm(robot, 40, 4)
    assert sigma >= fd * (1 + 1e-6), f"speed_bound {sigma} below measured {fd}"
    # Straight arm, tip sphere's far point at 1.23 m: the bound is not absurdly loose.
    assert sigma < 3.0 * 1.23


def test_speed_bound_bounds_jacobian_tree():
    robot = Robot.from_urdf(DATA / "tree.urdf", base_pose=([1, 2, 3], [0.3, 0.2, 0.1]))
    sigma = robot.speed_bound()
    fd = _max_fd_jacobian_norm(robot, 40, 5)
    assert sigma >= fd * (1 + 1e-6), f"speed_bound {sigma} below measured {fd}"
    sub = robot.speed_bound(lower=np.zeros(5), upper=np.full(5, 0.01))
    assert sub <= sigma, "a smaller box has a smaller prismatic travel"


@pytest.mark.parametrize("name", sorted(PAPER_ROBOT_FILES))
def test_speed_bound_bounds_jacobian_paper(name):
    robot = Robot.from_urdf(PAPER_ROBOT_FILES[name])
    sigma = robot.speed_bound()
    fd = _max_fd_jacobian_norm(robot, 15, 6)
    assert sigma >= fd * (1 + 1e-6), f"{name}: speed_bound {sigma} below measured {fd}"


def test_speed_bound_validates_shape():
    robot = Robot.from_urdf(DATA / "planar3.urdf")
    with pytest.raises(InputError, match="shape"):
        robot.speed_bound(lower=np.zeros(2))


# ---------------------------------------------------------------------- URDF errors

_LINKS = '<link name="a"/><link name="b"/>'
_REV = """<joint name="j" type="revolute"><parent link="a"/><child link="b"/>
  <axis xyz="0 0 1"/>{limit}</joint>"""
_LIM = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'

URDF_ERRORS = {
    "unknown_type": (
        _LINKS + '<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>',
        r"joint j: unknown joint type 'hinge'",
    ),
    "floating": (
        _LINKS + '<joint name="j" type="floating"><parent link="a"/><child link="b"/></joint>',
        r"joint j: joint type 'floating' is not supported",
    ),
    "missing_limits": (_LINKS + _REV.format(limit=""), r"joint j: missing <limit>"),
    "missing_upper": (
        _LINKS + _REV.format(limit='<limit lower="-1" effort="1" velocity="1"/>'),
        r"joint j limit upper: missing",
    ),
    "prismatic_missing_limits": (
        _LINKS + '<joint name="j" type="prismatic"><parent link="a"/><child link="b"/></joint>',
        r"joint j: missing <limit>",
    ),
    "lower_gt_upper": (
        _LINKS + _REV.format(limit='<limit lower="1" upper="-1" effort="1" velocity="1"/>'),
        r"joint j: limit lower 1.0 > upper -1.0",
    ),
    "nan_limit": (
        _LINKS + _REV.format(limit='<limit lower="nan" upper="1" effort="1" velocity="1"/>'),
        r"joint j limit lower: must be finite",
    ),
    "inf_origin": (
        _LINKS
        + '<joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
        + '<origin xyz="0 inf 0"/></joint>',
        r"joint j origin xyz: must be finite",
    ),
    "bad_number": (
        _LINKS
        + '<joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
        + '<origin xyz="0 x 0"/></joint>',
        r"joint j origin xyz: must be 3 numbers, got '0 x 0'",
    ),
    "unknown_parent": (
        _LINKS + '<joint name="j" type="fixed"><parent link="zz"/><child link="b"/></joint>',
        r"joint j: unknown parent link 'zz'",
    ),
    "unknown_child": (
        _LINKS + '<joint name="j" type="fixed"><parent link="a"/><child link="zz"/></joint>',
        r"joint j: unknown child link 'zz'",
    ),
    "cycle": (
        '<link name="r"/>'
        + _LINKS
        + '<joint name="j0" type="fixed"><parent link="r"/><child link="c"/></joint>'
        + '<link name="c"/>'
        + '<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>'
        + '<joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>',
        r"cycle through links a, b",
    ),
    "cycle_no_root": (
        _LINKS
        + '<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>'
        + '<joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>',
        r"cycle \(no root link\)",
    ),
    "self_loop": (
        _LINKS + '<joint name="j" type="fixed"><parent link="a"/><child link="a"/></joint>',
        r"joint j: parent and child are the same link 'a'",
    ),
    "several_roots": (
        _LINKS + '<link name="c"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>',
        r"several root links \(never a child\): a, c",
    ),
    "two_parents": (
        _LINKS + '<link name="c"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint>',
        r"joint k: link 'b' is already the child of joint j",
    ),
    "mesh": (
        '<link name="a"><collision><geometry><mesh filename="x.stl"/></geometry></collision>'
        "</link>",
        r"link a: mesh file not found: .*x\.stl \(from 'x\.stl'\)",
    ),
    "mesh_package": (
        '<link name="a"><collision><geometry><mesh filename="package://no_such_pkg/m.stl"/>'
        "</geometry></collision></link>",
        r"link a: package 'no_such_pkg' of 'package://no_such_pkg/m\.stl' not found",
    ),
    "mesh_scheme": (
        '<link name="a"><collision><geometry><mesh filename="http://x/m.stl"/>'
        "</geometry></collision></link>",
        r"link a: unsupported mesh URI scheme",
    ),
    "unknown_shape": (
        '<link name="a"><collision><geometry><cone radius="1"/></geometry></collision></link>',
        r"link a <collision>: unknown geometry <cone>",
    ),
    "negative_radius": (
        '<link name="a"><collision><geometry><sphere radius="-1"/></geometry></collision></link>',
        r"link a <collision> sphere radius: must be >= 0",
    ),
    "box_size_count": (
        '<link name="a"><collision><geometry><box size="1 2"/></geometry></collision></link>',
        r"link a <collision> box size: must be 3 numbers",
    ),
    "no_geometry": (
        '<link name="a"><collision><origin xyz="0 0 0"/></collision></link>',
        r"link a <collision>: missing <geometry> shape",
    ),
    "duplicate_link": ('<link name="a"/><link name="a"/>', r"link a: duplicate link name"),
    "duplicate_joint": (
        # The paper's Universal.urdf names both a fixed joint and the next revolute one joint3.
        _LINKS
        + '<link name="c"/>'
        + '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        + '<joint name="j" type="revolute"><parent link="b"/><child link="c"/>'
        + '<axis xyz="0 1 0"/>'
        + _LIM
        + "</joint>",
        r"joint j: duplicate joint name",
    ),
    "zero_axis": (
        _LINKS
        + '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        + '<axis xyz="0 0 0"/>'
        + _LIM
        + "</joint>",
        r"joint j axis xyz: must be nonzero",
    ),
    "mimic": (
        _LINKS
        + '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        + _LIM
        + '<mimic joint="x"/></joint>',
        r"joint j <mimic>: unknown joint 'x'",
    ),
    "mimic_fixed_master": (
        _LINKS
        + '<link name="c"/>'
        + '<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>'
        + '<joint name="j" type="revolute"><parent link="b"/><child link="c"/>'
        + _LIM
        + '<mimic joint="f"/></joint>',
        r"joint j <mimic>: joint 'f' is fixed",
    ),
    "mimic_cycle": (
        _LINKS
        + '<link name="c"/>'
        + '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        + _LIM
        + '<mimic joint="k"/></joint>'
        + '<joint name="k" type="revolute"><parent link="b"/><child link="c"/>'
        + _LIM
        + '<mimic joint="j"/></joint>',
        r"mimic joints form a cycle",
    ),
    "mimic_bad_multiplier": (
        _LINKS
        + '<link name="c"/>'
        + '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        + _LIM
        + "</joint>"
        + '<joint name="k" type="revolute"><parent link="b"/><child link="c"/>'
        + _LIM
        + '<mimic joint="j" multiplier="two"/></joint>',
        r"joint k mimic multiplier: must be a number",
    ),
    "no_links": ("", r"no <link> elements"),
}


@pytest.mark.parametrize("case", sorted(URDF_ERRORS))
def test_urdf_errors_name_file_and_element(tmp_path, case):
    body, pattern = URDF_ERRORS[case]
    path = _write(tmp_path, body, name=f"{case}.urdf")
    with pytest.raises(InputError, match=pattern) as info:
        Robot.from_urdf(path)
    assert str(path) in str(info.value), f"{case}: message must name the file"


def test_missing_file_and_xml_syntax(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(InputError, match=r"nope.urdf: cannot read URDF file"):
        Robot.from_urdf(missing)
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link name='a'></robot>")
    with pytest.raises(InputError, match=r"bad.urdf: XML syntax error: mismatched tag"):
        Robot.from_urdf(bad)
    wrong_root = tmp_path / "root.urdf"
    wrong_root.write_text("<sdf/>")
    with pytest.raises(InputError, match=r"root element: must be <robot>, got <sdf>"):
        Robot.from_urdf(wrong_root)


def test_bad_base_pose():
    with pytest.raises(InputError, match="base_pose"):
        Robot.from_urdf(DATA / "planar3.urdf", base_pose=np.eye(3))
    with pytest.raises(InputError, match="not a proper rotation"):
        Robot.from_urdf(DATA / "planar3.urdf", base_pose=np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(InputError, match="base_pose"):
        Robot.from_urdf(DATA / "planar3.urdf", base_pose=([0, 0], [0, 0, 0]))


# ---------------------------------------------------------------------- mimic and locked joints

_ARM_LINKS = (
    '<link name="base"><collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision>'
    "</link>"
    '<link name="upper"><collision><origin xyz="0 0 0.25"/><geometry>'
    '<capsule radius="0.05" length="0.4"/></geometry></collision></link>'
    '<link name="fore"><collision><origin xyz="0.2 0 0"/><geometry>'
    '<box size="0.4 0.08 0.08"/></geometry></collision></link>'
    '<link name="hand"><collision><geometry><cylinder radius="0.04" length="0.1"/></geometry>'
    "</collision></link>"
    '<link name="finger_l"><collision><origin xyz="0 0 0.05"/><geometry>'
    '<box size="0.02 0.02 0.1"/></geometry></collision></link>'
    '<link name="finger_r"><collision><origin xyz="0 0 0.05"/><geometry>'
    '<box size="0.02 0.02 0.1"/></geometry></collision></link>'
)


def _arm(j2="revolute", j3="revolute", mimic3="", finger_r="", j2_origin="0 0 0.1", j2_rpy=""):
    """A 5-joint arm with a wrist and two fingers; pieces of its joints are swapped by the tests
    (mimic elements, fixed joints in place of locked ones)."""
    lim = '<limit lower="-2" upper="2"/>'
    rpy = f' rpy="{j2_rpy}"' if j2_rpy else ""
    return (
        _ARM_LINKS
        + '<joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>'
        + f'<origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>{lim}</joint>'
        + f'<joint name="j2" type="{j2}"><parent link="upper"/><child link="fore"/>'
        + f'<origin xyz="{j2_origin}"{rpy}/><axis xyz="0 1 0"/>{lim}</joint>'
        + f'<joint name="j3" type="{j3}"><parent link="fore"/><child link="hand"/>'
        + f'<origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>{lim}{mimic3}</joint>'
        + '<joint name="f1" type="prismatic"><parent link="hand"/><child link="finger_l"/>'
        + '<origin xyz="0 0.02 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04"/></joint>'
        + '<joint name="f2" type="prismatic"><parent link="hand"/><child link="finger_r"/>'
        + '<origin xyz="0 -0.02 0.05"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04"/>'
        + f"{finger_r}</joint>"
    )


def test_mimic_joints_follow_their_master(tmp_path):
    """A mimic joint is the master's value times the multiplier plus the offset: FK equals the
    same arm with that joint independent and set to that value (bit for bit), and it is not a
    configuration coordinate. Chains (f2 mimics j3, which mimics j2) compose."""
    mimic = Robot.from_urdf(
        _write(tmp_path, _arm(mimic3='<mimic joint="j2" multiplier="-0.5" offset="0.3"/>',
                              finger_r='<mimic joint="j3" multiplier="0.02"/>'), "m.urdf")
    )  # fmt: skip
    free = Robot.from_urdf(_write(tmp_path, _arm(), "f.urdf"))
    assert mimic.dof == 3 and mimic.joint_names == ("j1", "j2", "f1")
    assert [j.name for j in mimic.mimic_joints] == ["j3", "f2"]
    Q = np.random.default_rng(0).uniform(mimic.lower, mimic.upper, (50, 3))
    j3 = -0.5 * Q[:, 1] + 0.3
    f2 = 0.02 * j3
    Qf = np.column_stack([Q[:, 0], Q[:, 1], j3, Q[:, 2], f2])
    np.testing.assert_allclose(mimic.fk(Q), free.fk(Qf), rtol=0, atol=1e-15)
    # the distance bounds count the mimic joints' motion on their master's coordinate
    fd = _max_fd_jacobian_norm(mimic, 25, 1)
    assert mimic.speed_bound() >= fd * (1 + 1e-6)
    reach = mimic.primitive_reach()
    hand = next(i for i, p in enumerate(mimic.primitives) if mimic.link_names[p.link] == "hand")
    # the hand turns with j2 directly and with j3 at half the rate: more than j2 alone
    j2_only = Robot.from_urdf(_write(tmp_path, _arm(j3="fixed"), "j3fixed.urdf"))
    assert reach[hand, 1] > j2_only.primitive_reach()[hand, 1]
    assert np.all(np.isfinite(reach)) and reach.shape == (5 + 1, 3)


def test_a_continuous_master_wraps_only_when_its_followers_repeat(tmp_path):
    """Wrapping a continuous joint identifies q and q + 2 pi. A mimic follower at an integer
    multiplier repeats (FK equal, checked), so the joint still wraps; at multiplier -0.5, or a
    prismatic follower, the poses differ, and the robot refuses to call the joint periodic
    until the scenario bounds it."""
    twice = '<mimic joint="j2" multiplier="2"/>'
    ok = Robot.from_urdf(_write(tmp_path, _arm(j2="continuous", mimic3=twice), "a.urdf"))
    assert ok.periodic.tolist() == [False, True, False, False]
    Q = np.random.default_rng(0).uniform(-1, 1, (20, ok.dof))
    np.testing.assert_allclose(ok.fk(Q), ok.fk(Q + np.eye(ok.dof)[1] * 2 * np.pi), atol=1e-12)
    for mimic3, finger, what in (
        ('<mimic joint="j2" multiplier="-0.5"/>', "", "multiplier -0.5"),
        ("", '<mimic joint="j2" multiplier="0.01"/>', "a prismatic joint"),
    ):
        bad = Robot.from_urdf(
            _write(tmp_path, _arm(j2="continuous", mimic3=mimic3, finger_r=finger), "b.urdf")
        )
        Q = np.zeros((1, bad.dof))
        assert not np.allclose(bad.fk(Q), bad.fk(Q + np.eye(bad.dof)[1] * 2 * np.pi))
        with pytest.raises(InputError, match=f"continuous joint j2 \\({what}\\).*joint_limits"):
            _ = bad.periodic
        assert not bad.with_joint_limits({"j2": (-3.0, 3.0)}).periodic.any()


def test_mimic_lipschitz_bounds_the_sdf(tmp_path):
    from nopath.cspace.signed_distance import SignedDistance
    from nopath.model.scene import Scene

    robot = Robot.from_urdf(
        _write(tmp_path, _arm(mimic3='<mimic joint="j2" multiplier="2.0" offset="0.1"/>',
                              finger_r='<mimic joint="f1"/>'), "m.urdf")
    )  # fmt: skip
    scene = Scene.from_dict(
        {"obstacles": [{"name": "post", "type": "box", "center": [0.4, 0.3, 0.3],
                        "size": [0.1, 0.1, 0.6]}]}
    )  # fmt: skip
    sd = SignedDistance(robot, scene, allowed=[("base", "post")])
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.lower, robot.upper, (400, robot.dof))
    dQ = rng.normal(size=Q.shape) * 1e-3
    a, _ = sd.clearance_bound(Q)
    b, _ = sd.clearance_bound(Q + dQ)
    assert np.all(np.abs(a - b) <= sd.lipschitz * np.linalg.norm(dQ, axis=1) + 1e-12)
    # per pair and per coordinate (pair_reach): the displacement bound of each pair
    v, _, pair = sd.sdf_with_pairs(Q)
    v2, _ = sd.sdf(Q + dQ)
    ok = pair >= 0
    bound = np.einsum("nj,nj->n", sd.pair_reach[pair[ok]], np.abs(dQ[ok]))
    assert np.all(v2[ok] - v[ok] >= -bound - 1e-12)


def test_locked_joints_equal_fixed_joints(tmp_path):
    """Locking j2 at 0 is the URDF with j2 written as fixed: FK and the obstacle sdf bit for bit;
    locking at 0.7 equals a fixed joint whose origin holds the rotation (to rounding). With
    self-collision, the locked arm checks the unlocked arm's pairs (a fixed joint of the URDF
    would weld upper and fore into one body): its sdf is the unlocked arm's at the slice."""
    from nopath.cspace.signed_distance import SignedDistance
    from nopath.model.scene import Scene

    scene = Scene.from_dict(
        {"obstacles": [{"name": "post", "type": "box", "center": [0.35, 0.25, 0.3],
                        "size": [0.1, 0.1, 0.6]},
                       {"name": "ball", "type": "sphere", "center": [0.3, -0.3, 0.4],
                        "radius": 0.1}]}
    )  # fmt: skip
    base = Robot.from_urdf(_write(tmp_path, _arm(), "a.urdf"))
    rng = np.random.default_rng(5)
    allowed = [("base", "post")]
    for value, rpy in ((0.0, ""), (0.7, "0 0.7 0")):
        locked = base.with_locked({"j2": value, "f1": 0.01})
        fixed = Robot.from_urdf(_write(tmp_path, _arm(j2="fixed", j2_rpy=rpy), "x.urdf"))
        fixed = fixed.with_locked({"f1": 0.01})
        assert locked.joint_names == fixed.joint_names == ("j1", "j3", "f2")
        assert locked.locked == (("f1", 0.01), ("j2", value))
        Q = rng.uniform(locked.lower, locked.upper, (300, 3))
        sa = SignedDistance(locked, scene, allowed=allowed, self_collision=False)
        sb = SignedDistance(fixed, scene, allowed=allowed, self_collision=False)
        va, ia = sa(Q)
        vb, ib = sb(Q)
        if value == 0.0:
            np.testing.assert_array_equal(locked.fk(Q), fixed.fk(Q))
            np.testing.assert_array_equal(va, vb)
        else:
            np.testing.assert_allclose(locked.fk(Q), fixed.fk(Q), rtol=0, atol=1e-15)
            np.testing.assert_allclose(va, vb, rtol=0, atol=1e-14)
        np.testing.assert_array_equal(ia, ib)
        # the locked arm at q is the full arm at q with the locked values inserted, and with
        # self-collision it checks the full arm's pairs
        full = np.column_stack([Q[:, 0], np.full(len(Q), value), Q[:, 1], np.full(len(Q), 0.01),
                                Q[:, 2]])  # fmt: skip
        np.testing.assert_allclose(locked.fk(Q), base.fk(full), rtol=0, atol=1e-15)
        s_lock = SignedDistance(locked, scene, allowed=allowed)
        s_full = SignedDistance(base, scene, allowed=allowed)
        s_fix = SignedDistance(fixed, scene, allowed=allowed)
        assert s_lock.obstacle_names == s_full.obstacle_names
        assert set(s_fix.obstacle_names) < set(s_lock.obstacle_names)  # the weld drops pairs
        v_lock, i_lock = s_lock(Q)
        v_full, i_full = s_full(full)
        np.testing.assert_allclose(v_lock, v_full, rtol=0, atol=1e-14)
        np.testing.assert_array_equal(i_lock, i_full)


def test_locking_a_master_fixes_its_mimic_joints(tmp_path):
    robot = Robot.from_urdf(
        _write(tmp_path, _arm(finger_r='<mimic joint="f1" multiplier="1" offset="0.005"/>'))
    )
    locked = robot.with_locked({"f1": 0.03})
    assert locked.joint_names == ("j1", "j2", "j3") and locked.mimic_joints == ()
    Q = np.random.default_rng(6).uniform(locked.lower, locked.upper, (20, 3))
    full = np.column_stack([Q, np.full(20, 0.03)])
    np.testing.assert_allclose(locked.fk(Q), robot.fk(full), rtol=0, atol=1e-15)
    fr = locked.link_names.index("finger_r")
    hand = locked.link_names.index("hand")
    rel = np.linalg.inv(locked.fk(Q[0])[hand]) @ locked.fk(Q[0])[fr]
    np.testing.assert_allclose(rel[:3, 3], [0, -0.02 - 0.035, 0.05], atol=1e-15)


def test_locked_and_mimic_errors(tmp_path):
    robot = Robot.from_urdf(_write(tmp_path, _arm(finger_r='<mimic joint="f1"/>')))
    with pytest.raises(InputError, match="cannot lock unknown joint 'nope'"):
        robot.with_locked({"nope": 0.0})
    with pytest.raises(InputError, match="joint 'f2' mimics 'f1'; lock the master"):
        robot.with_locked({"f2": 0.0})
    with pytest.raises(InputError, match=r"locked joint 'j1': 3.0 is outside its limits"):
        robot.with_locked({"j1": 3.0})
    with pytest.raises(InputError, match="joint 'f2' mimics 'f1'; limit the master"):
        robot.with_joint_limits({"f2": (0.0, 0.01)})
    fixed = robot.with_locked({"j1": 0.0})
    with pytest.raises(InputError, match="cannot lock fixed joint 'j1'"):
        fixed.with_locked({"j1": 0.0})


# ---------------------------------------------------------------------- inert coordinates
_ARM = """
  <link name="base"/>
  <link name="upper"><collision><geometry><capsule radius="0.05" length="0.4"/></geometry>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/></collision></link>
  <link name="tool">{tool}</link>
  {extra}
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
  <joint name="spin" type="revolute"><parent link="upper"/><child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0.3 0.2 0.1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.5" upper="0.5"/></joint>
"""
# The spin axis is (0, 0.6, 0.8) in the tool frame: a cylinder or capsule along it is the tilt
# rpy (-asin(0.6), 0, 0) = (-0.6435, 0, 0) from the tool frame's z (Rx(a) z = (0, -sin a, cos a)).
_ALONG = 'rpy="-0.6435011087932844 0 0"'


@pytest.mark.parametrize(
    "tool, extra, inert",
    [
        # solids symmetric about the spin axis: spinning changes no set
        (
            f'<collision><origin xyz="0 0.3 0.4" {_ALONG}/><geometry><cylinder radius="0.1" '
            'length="0.05"/></geometry></collision>',
            "",
            True,
        ),
        (
            f'<collision><origin xyz="0 -0.06 -0.08" {_ALONG}/><geometry><capsule radius="0.02" '
            'length="0.3"/></geometry></collision><collision><origin xyz="0 0.6 0.8"/><geometry>'
            '<sphere radius="0.05"/></geometry></collision>',
            "",
            True,
        ),
        ("", "", True),  # no solid at all
        # off the axis, across it, or not round: the set turns
        (
            '<collision><origin xyz="0.01 0.6 0.8"/><geometry><sphere radius="0.05"/></geometry>'
            "</collision>",
            "",
            False,
        ),
        (
            '<collision><origin xyz="0 0.3 0.4"/><geometry><cylinder radius="0.1" length="0.05"/>'
            "</geometry></collision>",
            "",
            False,
        ),
        (
            f'<collision><origin xyz="0 0.3 0.4" {_ALONG}/><geometry><box size="0.1 0.1 0.1"/>'
            "</geometry></collision>",
            "",
            False,
        ),
        # a moving joint below it, even one carrying nothing, makes the spin matter
        (
            "",
            '<link name="finger"><collision><geometry><sphere radius="0.02"/></geometry>'
            '</collision></link><joint name="f" type="prismatic"><parent link="tool"/>'
            '<child link="finger"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>'
            '<limit lower="0" upper="0.05"/></joint>',
            False,
        ),
    ],
)
def test_inert_coordinates_are_spins_of_symmetric_solids(tmp_path, tool, extra, inert):
    robot = Robot.from_urdf(_write(tmp_path, _ARM.format(tool=tool, extra=extra)))
    spin = robot.joint_names.index("spin")
    assert (spin in robot.inert_coordinates) is inert
    assert robot.joint_names.index("shoulder") not in robot.inert_coordinates
    # the oracle: the solids' own surfaces, sampled in the world, at many spins. Points on each
    # solid's surface at spin 0 must stay on the union's surface (inert) or leave it.
    rng = np.random.default_rng(1)
    q = np.array([0.4] + [0.0] * (robot.dof - 1))
    moved = []
    for s in rng.uniform(-0.5, 0.5, 5):
        q2 = q.copy()
        q2[spin] = s
        P0, P1 = robot.primitive_poses(np.stack([q, q2]))
        for k, prim in enumerate(robot.primitives):
            if prim.link != robot.link_index("tool"):
                continue
            # a probe point of the solid in its frame, off its symmetry axis
            probe = np.array([prim.params[0], 0.0, 0.0, 1.0])
            a, b = P0[k] @ probe, P1[k] @ probe
            # distance of b to the solid at pose P0 (sphere/cylinder/capsule/box, in closed form)
            local = np.linalg.solve(P0[k], b)[:3]
            r = prim.params[0]
            if prim.kind == 0:  # sphere: the probe is on the surface iff |local| = r
                moved.append(abs(np.linalg.norm(local) - r))
            elif prim.kind in (1, 3):  # capsule / cylinder: radial distance r, height kept
                moved.append(abs(np.hypot(local[0], local[1]) - r) + abs(local[2]))
            else:
                moved.append(float(np.linalg.norm(a - b)))
    if moved:
        assert bool(max(moved) < 1e-9) is inert, max(moved)
