"""Collision models of real robot descriptions: self-collision, allowed contacts, continuous joints.

Every expected answer comes from the problem's construction and is checked with oracles written
here, independent of nopath's geometry kernels and tracer: exact planar geometry (distance from a
point to a segment) and a grid flood fill with a Lipschitz margin, which *proves* that start and
goal are disconnected (a barrier of cells in certain collision) or shows them connected.
"""

from __future__ import annotations

import functools
import importlib.util
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import nopath
from _flood import flood
from nopath.certificate import CertifyConfig, certify_function
from nopath.errors import InputError
from nopath.notes import codes
from nopath.scenarios import load_scenario

DATA = Path(__file__).resolve().parent / "data"
HAS_OMPL = importlib.util.find_spec("ompl") is not None
requires_ompl = pytest.mark.skipif(not HAS_OMPL, reason="needs OMPL (nopath[plan])")


# ---------------------------------------------------------------------- independent planar oracle


def _obstacles(culprits) -> list[str]:
    """The culprits that are not joint-limit faces (``limit:...``)."""
    return [c for c in culprits if not c.startswith("limit:")]


def _seg_point_distance(a, b, p):
    """Distance from points p (N, 2) to segments a->b (N, 2) each."""
    ab = b - a
    t = np.clip(np.einsum("ni,ni->n", p - a, ab) / np.einsum("ni,ni->n", ab, ab), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def _planar_links(Q, l1, l2):
    """Shoulder, elbow and tip positions (N, 2) of a planar 2-link arm at configurations Q."""
    s, e = Q[:, 0], Q[:, 0] + Q[:, 1]
    elbow = l1 * np.stack([np.cos(s), np.sin(s)], axis=1)
    tip = elbow + l2 * np.stack([np.cos(e), np.sin(e)], axis=1)
    return np.zeros_like(elbow), elbow, tip


_flood = functools.partial(flood, n=(161, 161), periodic=(False, False))


# ---------------------------------------------------------------------- self-collision


def _post_clearance(Q):
    """Exact clearance of the post arm's forearm from the post on its base (tests/data)."""
    _, elbow, tip = _planar_links(Q, 1.0, 1.2)
    post = np.array([[2.0, 0.0]])
    return _seg_point_distance(elbow, tip, np.repeat(post, len(Q), 0)) - 0.15 - 0.05


def test_self_collision_pairs_exclude_adjacent_links():
    sc = load_scenario(DATA / "self_post.yaml")
    assert sc.sdf.obstacle_names == ("self:base/forearm",)
    off = nopath.SignedDistance(sc.robot, sc.scene, self_collision=False)
    assert off.obstacle_names == ()
    # the kernel's self-collision value is the exact planar clearance of forearm and post
    Q = np.random.default_rng(0).uniform(sc.lower, sc.upper, (2000, 2))
    v, ids = sc.sdf(Q)
    np.testing.assert_allclose(v, _post_clearance(Q), atol=1e-12)
    assert np.all(ids == 0)


def test_separated_only_by_self_collision_is_infeasible_with_a_self_culprit():
    sc = load_scenario(DATA / "self_post.yaml")
    oracle = _flood(_post_clearance, sc.lower, sc.upper, sc.start, sc.goal, lip=2.6)
    assert oracle == "disconnected"
    cert = nopath.certify(sc, config=CertifyConfig(witness_time=2.0 if HAS_OMPL else 0.0))
    assert cert.verdict == "infeasible", cert.to_dict()
    assert _obstacles(cert.culprits) == ["self:base/forearm"]
    assert cert.model["self_collision"] is True and cert.model["self_pairs"] == 1


@requires_ompl
def test_without_self_collision_the_same_arm_is_feasible_and_the_report_says_so(tmp_path):
    text = (DATA / "self_post.yaml").read_text() + "self_collision: false\n"
    (tmp_path / "post_arm.urdf").write_text((DATA / "post_arm.urdf").read_text())
    path = tmp_path / "self_off.yaml"
    path.write_text(text)
    cert = nopath.certify(path)
    assert cert.verdict == "feasible"
    assert "self_collision_off" in codes(cert.notes)
    from nopath.cli.report import format_certificate

    assert "self-collision was not checked" in format_certificate(cert)


@requires_ompl
def test_plan_never_drives_a_link_through_another():
    sc = load_scenario(DATA / "self_post.yaml")
    res = nopath.plan(sc, time=2.0, seed=1)
    assert not res.found


# ---------------------------------------------------------------------- allowed contacts


def test_a_base_on_its_table_needs_an_allowed_contact(tmp_path):
    (tmp_path / "mounted_arm.urdf").write_text((DATA / "mounted_arm.urdf").read_text())
    text = (DATA / "on_table.yaml").read_text().replace("allowed_collisions: [[base, table]]\n", "")
    path = tmp_path / "no_allowed.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as exc:
        nopath.certify(path)
    msg = str(exc.value)
    assert "start is in collision" in msg and "base and table" in msg
    assert "allowed_collisions: [[base, table]]" in msg


def test_a_robot_on_a_table_with_an_allowed_base_contact_certifies():
    sc = load_scenario(DATA / "on_table.yaml")
    assert ("base", "table") in sc.sdf.allowed
    # free space of the arm in its plane: the two disks (the table and the base lie below it)
    disks = np.array([[1.4, 0.6], [1.4, -0.6]])

    def clear(Q):
        o, e, t = _planar_links(Q, 1.0, 0.8)
        d = []
        for c in disks:
            cc = np.repeat(c[None], len(Q), 0)
            d.append(_seg_point_distance(o, e, cc))
            d.append(_seg_point_distance(e, t, cc))
        return np.min(d, axis=0) - 0.45 - 0.05

    oracle = _flood(clear, sc.lower, sc.upper, sc.start, sc.goal, lip=2.7, n=(901, 901))
    assert oracle == "disconnected"
    cert = nopath.certify(sc, config=CertifyConfig(witness_time=0))
    assert cert.verdict == "infeasible"
    assert set(cert.culprits) == {"disk_upper", "disk_lower"}
    assert cert.model["allowed"] == [["base", "table"]]


def test_allowed_collisions_and_joint_maps_are_validated(tmp_path):
    (tmp_path / "mounted_arm.urdf").write_text((DATA / "mounted_arm.urdf").read_text())
    base = (DATA / "on_table.yaml").read_text()
    cases = [
        (base.replace("[[base, table]]", "[[base, chair]]"), "'chair' is neither a link"),
        (base.replace("[[base, table]]", "[[table, disk_upper]]"), "must be a robot link"),
        (base.replace("[[base, table]]", "[base, table]"), r"must be \[link, name\]"),
        (base.replace("start: [1.8, -0.5]", "start: {shoulder: 1.8}"), "missing joint"),
        (base.replace("start: [1.8, -0.5]", "start: {shoulder: 1.8, knee: 0}"), "unknown joint"),
        (base + "self_collision: maybe\n", "true or false"),
        (base + "joint_limits: {wrist: [0, 1]}\n", "unknown joint"),
        (base + "joint_limits: {elbow: [1, 0]}\n", "lower < upper"),
    ]
    for i, (text, msg) in enumerate(cases):
        path = tmp_path / f"bad{i}.yaml"
        path.write_text(text)
        with pytest.raises(InputError, match=msg):
            load_scenario(path)


def test_name_keyed_start_and_goal_equal_the_lists():
    keyed = load_scenario(DATA / "self_post.yaml")
    np.testing.assert_array_equal(keyed.start, [0.0, -2.0])
    np.testing.assert_array_equal(keyed.goal, [0.0, 2.0])


def test_srdf_disable_collisions(tmp_path):
    (tmp_path / "post_arm.urdf").write_text((DATA / "post_arm.urdf").read_text())
    (tmp_path / "post_arm.srdf").write_text(
        '<robot name="post_arm"><disable_collisions link1="forearm" link2="base" '
        'reason="Never"/></robot>'
    )
    text = (DATA / "self_post.yaml").read_text()
    text = text.replace(
        "robot: {urdf: post_arm.urdf}", "robot: {urdf: post_arm.urdf, srdf: post_arm.srdf}"
    )
    path = tmp_path / "srdf.yaml"
    path.write_text(text)
    sc = load_scenario(path)
    assert sc.sdf.obstacle_names == ()
    (tmp_path / "post_arm.srdf").write_text(
        '<robot name="post_arm"><disable_collisions link1="hand" link2="base"/></robot>'
    )
    with pytest.raises(InputError, match="unknown link 'hand'"):
        load_scenario(path)


# ---------------------------------------------------------------------- continuous joints


def _wrap_clearance(Q):
    """Exact clearance of the continuous arm from the ball of wrap_around.yaml."""
    o, e, t = _planar_links(Q, 1.0, 0.8)
    c = np.repeat(np.array([[0.7, 0.0]]), len(Q), 0)
    return np.minimum(_seg_point_distance(o, e, c), _seg_point_distance(e, t, c)) - 0.2 - 0.05


def test_wrap_around_arm_is_never_infeasible():
    sc = load_scenario(DATA / "wrap_around.yaml")
    assert sc.periodic.tolist() == [True, False]
    # the oracle: in the cut box start and goal are disconnected, on the circle they are not
    cut = _flood(_wrap_clearance, sc.lower, sc.upper, sc.start, sc.goal, lip=2.7)
    torus = _flood(
        _wrap_clearance, sc.lower, sc.upper, sc.start, sc.goal, lip=2.7, periodic=(True, False)
    )
    assert cut == "disconnected" and torus == "connected"
    for seed in range(3):
        cert = nopath.certify(sc, seed=seed, config=CertifyConfig(witness_time=0))
        assert cert.verdict != "infeasible", cert.to_dict()
        assert cert.verdict == "unknown" and cert.incomplete == "continuous_joint_wrap"
        assert cert.continuous == [0]


@requires_ompl
def test_the_witness_finds_the_wrap_around_path():
    sc = load_scenario(DATA / "wrap_around.yaml")
    cert = nopath.certify(sc, config=CertifyConfig(witness_time=5.0))
    assert cert.verdict == "feasible", cert.to_dict()
    path = np.asarray(cert.path)
    # independent check of the path, the short way round between waypoints, densely sampled:
    # a step of 1e-3 rad moves no point of the arm by more than 2 mm, below the clearance margin
    pts = [path[0]]
    for a, b in itertools.pairwise(path):
        delta = b - a
        delta[0] = (delta[0] + math.pi) % (2 * math.pi) - math.pi
        k = max(2, int(np.ceil(np.abs(delta).max() / 1e-3)))
        pts.append(a + np.linspace(0, 1, k)[1:, None] * delta)
    Q = np.vstack(pts)
    assert np.all(_wrap_clearance(Q) > 2 * 1.8e-3)
    # it goes round through +-pi: the shoulder never passes 0
    wrapped = (Q[:, 0] + math.pi) % (2 * math.pi) - math.pi
    assert np.min(np.abs(wrapped)) > 0.3


def _torus_fn(X):
    """Analytic obstacles on the (angle, height) cylinder [-pi, pi) x [-1, 1]: a band at
    |angle| <= 0.4 across every height (ends on the height limits) and a closed ring around
    (2.2, 0) that stays off the cut."""
    a = (X[:, 0] + math.pi) % (2 * math.pi) - math.pi
    band = np.abs(a) - 0.4
    ring = np.abs(np.hypot(a - 2.2, X[:, 1]) - 0.45) - 0.1
    vals = np.stack([band, ring])
    return vals.min(axis=0), vals.argmin(axis=0)


def test_band_on_a_circle_is_not_a_separation():
    # Each sheet of the band separates the cut box, but the path goes round the other way.
    kw = dict(resolution=0.05, rays=8, obstacle_names=["band", "ring"], periodic=[True, False])
    cert = certify_function(_torus_fn, [-math.pi, -1], [math.pi, 1], [-1.5, 0], [1.2, 0.5], **kw)
    assert cert.verdict == "unknown" and cert.incomplete == "continuous_joint_wrap"
    assert "continuous_joint_wrap" in codes(cert.notes)
    sheets = [c for c in cert.components if c.crossings % 2]
    assert len(sheets) == 2 and all(c.loop_crossings == [1] for c in sheets)
    # the same function without the identification: each sheet separates (infeasible)
    flat = certify_function(
        _torus_fn, [-math.pi, -1], [math.pi, 1], [-1.5, 0], [1.2, 0.5], **{**kw, "periodic": None}
    )
    assert flat.verdict == "infeasible"


def test_closed_pocket_on_a_circle_is_infeasible():
    # The goal sits inside the ring, which stays off the cut faces: separated on the cylinder too.
    kw = dict(resolution=0.05, rays=8, obstacle_names=["band", "ring"], periodic=[True, False])
    cert = certify_function(_torus_fn, [-math.pi, -1], [math.pi, 1], [-2.0, 0], [2.2, 0.0], **kw)
    assert cert.verdict == "infeasible", cert.to_dict()
    assert cert.culprits == ["ring"]
    # start and goal given outside [-pi, pi) are taken modulo 2 pi
    again = certify_function(
        _torus_fn,
        [-math.pi, -1],
        [math.pi, 1],
        [-2.0 + 2 * math.pi, 0],
        [2.2 - 4 * math.pi, 0.0],
        **kw,
    )
    assert again.verdict == "infeasible"
    np.testing.assert_allclose(again.start, cert.start, atol=1e-12)


def test_joint_limits_bound_a_continuous_joint(tmp_path):
    (tmp_path / "continuous_arm.urdf").write_text((DATA / "continuous_arm.urdf").read_text())
    text = (DATA / "wrap_around.yaml").read_text() + "joint_limits: {shoulder: [-3.0, 3.0]}\n"
    path = tmp_path / "bounded.yaml"
    path.write_text(text)
    sc = load_scenario(path)
    assert sc.periodic.tolist() == [False, False]
    assert _flood(_wrap_clearance, sc.lower, sc.upper, sc.start, sc.goal, lip=2.7) == "disconnected"
    assert "continuous_joint_bounded" in codes(sc.notes)
    cert = nopath.certify(sc, config=CertifyConfig(witness_time=0))
    # bounded, the ball does separate start from goal (the band ends on the elbow limits)
    assert cert.verdict == "infeasible" and _obstacles(cert.culprits) == ["ball"]
    assert "continuous_joint_bounded" in codes(cert.notes)


def test_baselines_refuse_continuous_joints():
    sc = load_scenario(DATA / "wrap_around.yaml")
    with pytest.raises(InputError, match="continuous joints"):
        nopath.grid_connectivity(sc, resolution=0.1)
    with pytest.raises(InputError, match="continuous joints"):
        nopath.svm_proof(sc, resolution=0.1, time=1.0)


def test_two_bands_separate_the_circle_both_ways():
    # Bands at |angle| <= 0.4 and |angle| >= 2.9 cut the cylinder into two arcs: start and goal
    # lie in different arcs, so no path exists either way round. No single sheet certifies (each
    # is crossed once by the loop), but the start arc's boundary (one sheet of each band) does.
    def fn(X):
        a = (X[:, 0] + math.pi) % (2 * math.pi) - math.pi
        vals = np.stack([np.abs(a) - 0.4, 2.9 - np.abs(a)])
        return vals.min(axis=0), vals.argmin(axis=0)

    kw = dict(resolution=0.05, rays=8, obstacle_names=["band0", "band_pi"], periodic=[True, False])
    cert = certify_function(fn, [-math.pi, -1], [math.pi, 1], [-1.5, 0.2], [1.5, -0.3], **kw)
    assert cert.verdict == "infeasible", cert.to_dict()
    assert set(_obstacles(cert.culprits)) == {"band0", "band_pi"}
    sep = [c for c in cert.components if c.separating]
    assert sum(c.crossings for c in sep) % 2 == 1 and sum(c.loop_crossings[0] for c in sep) % 2 == 0
