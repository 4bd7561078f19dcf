"""Primitive-pair signed separation against an independent oracle (coal) and hand-worked cases.

Oracle conventions (checked by hand in ``test_coal_conventions``): coal takes FULL sizes
(``Box(2hx, 2hy, 2hz)``, ``Capsule(r, 2h)``, ``Cylinder(r, 2h)``), ``Halfspace(n, d)`` is
``{x : n.x <= d}``, ``coal.distance`` returns the signed distance (negative = penetration, by EPA)
and ``DistanceResult.normal`` points from object 1 to object 2. The sign oracle is
``coal.collide``; where coal's own collide and distance disagree, or where coal's |distance| is
inside the band, the pose is not counted (and the count of such poses is reported).

Default run: ``N_RANDOM`` random poses plus ``N_NEAR`` constructed near-contact poses (separations
of 1e-6..1e-3 m either side) per ordered pair; ``-m slow`` runs 100,000 of each.

Every coal query runs in a fresh interpreter, one per batch (``tests/data/coal_oracle.py``):
coal is not a pure function within a process. After a single earlier query of a capsule-box pair
at a rotated pose, most later box-cylinder ``coal.distance`` values differ from a fresh
process's in the last bits (1789 and 1803 of 2000 in two measurements), EPA normals of
penetrating poses differ completely and EPA failures (-DBL_MAX) appear or vanish, for the rest
of the process. The near-contact poses are built from coal's witness normals, so the pose set of
a pair (and its oracle values) depended on which pairs had run before it: ``[box-cylinder]``
failed after the other pairs ("GJK distance differs from coal by 2.8x tolerance") and passed
alone. In a fresh interpreter a batch's answer depends on the batch only (checked by
``test_coal_oracle_is_history_free``; a failing pair's message carries the digests of its poses
and of coal's answers); our kernels are pure. Each pair also checks that the oracle decided
almost every pose (``MAX_EXCLUDED``, ``MAX_COAL_OVERRULED``), so agreement is never vacuous.

Where coal and we disagree, the closed-form certificates of ``tests/data/proofs.py`` (a point
inside both solids, a separating direction) decide. ``pair_clearance`` is checked on the same
poses: never above the separation, and every positive clearance c proven, true distance
>= c - 1e-12, by coal's distance or, where coal is lower, by a separating-direction gap.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _data import ORACLE, PROOFS
from nopath import geometry as g

coal = pytest.importorskip("coal")

DATA = Path(__file__).resolve().parent / "data"


ROBOT_KINDS = (g.SPHERE, g.CAPSULE, g.BOX, g.CYLINDER)
OBSTACLE_KINDS = (g.SPHERE, g.CAPSULE, g.BOX, g.CYLINDER, g.HALFSPACE)
PAIRS = [(a, b) for a in ROBOT_KINDS for b in OBSTACLE_KINDS]
NAMES = g.KIND_NAMES
S, C, B, Y, H = g.SPHERE, g.CAPSULE, g.BOX, g.CYLINDER, g.HALFSPACE
I3 = np.eye(3)

#: Sign agreement is required outside this band around zero (metres).
BAND = 1e-9
#: Closed-form pairs must match coal's distance to this (coal itself carries ~1e-10 bias).
DIST_TOL = 1e-9
#: GJK pairs: agreement of positive distances with coal, |ours - coal| <= ABS + REL * d (ours is a
#: lower bound that may lag by ~1e-9 near contact when GJK_MAX_ITERS cuts a slow curved case).
GJK_DIST_ABS = 1e-8
#: On near-contact box/cylinder poses GJK often makes no progress on a sliver simplex (rounding);
#: it then restarts from its closest point (GJK_MAX_RESTARTS), and a final stall leaves a duality
#: gap of at most ~1e-8 m (measured), so the lower bound is a little low. Measured worst
#: |ours - coal| / coal beyond GJK_ACCURATE_BEYOND, default sets (20,000 near-contact poses per
#: pair) / -m slow sets (100,000), before -> after the restarts: box-cylinder 7.7e-3 -> 7.3e-5 /
#: 5.9e-3 -> 5.0e-5, cylinder-box 1.2e-3 -> 3.6e-5 / 1.2e-1 -> 5.6e-5, cylinder-cylinder
#: 5.5e-4 -> 4.9e-5 / 8.4e-3 -> 5.8e-5, capsule-cylinder 1.7e-7 -> 1.1e-7 / 1.2e-6 -> 1.0e-6,
#: cylinder-capsule 3.4e-6 -> 3.9e-7 / 2.9e-7 -> 2.9e-7 (part of it is coal's own error: our
#: duality gap bounds ours to 7.4e-5 and below). Was 2e-2; 1e-3 keeps a 17x margin.
GJK_STALL_REL = 1e-3
#: ...checked beyond this distance only: closer than that coal itself is off by up to ~3e-7
#: (seen: coal 1.4065e-6 where a point of our simplex proves the distance <= 1.1048e-6).
GJK_ACCURATE_BEYOND = 1e-4
#: The largest duality gap U - L seen after a final GJK stall (1.24e-8 m over 1.2 million
#: random and near-contact GJK-pair poses), with margin.
GJK_GAP_MAX = 2e-8
#: A positive clearance c must be proven: true distance >= c - this (the allowance for the
#: rounding of the oracles' own arithmetic; nopath's CLEARANCE_ROUNDING_M is the caller's).
CLEARANCE_CHECK_TOL = 1e-12

#: coal's GJK/EPA tolerance for the oracle. (At 1e-13 coal's GJK returns wrong distances for some
#: cylinder pairs -- 0.16 for a true 0.8345 -- so we stay at 1e-11, far inside the band.)
COAL_TOL = 1e-11
COAL_MAX_ITERS = 2000

N_RANDOM = 20_000
N_NEAR = 20_000
N_SLOW = 100_000

#: Most poses of a pair that coal may leave undecided (its collide and distance disagree, it
#: fails, or |distance| is inside BAND): measured at most 3.4 % (cylinder-cylinder, 1376 of
#: 40,000; box-cylinder 0.9 %, cylinder-box 0.6 %, every closed-form pair 0).
MAX_EXCLUDED = 0.10
#: Most counted poses where coal's sign is proven wrong by the closed-form certificates:
#: measured at most 0.14 % (cylinder-box, 54 of 39,704).
MAX_COAL_OVERRULED = 0.01

#: Pairs whose positive value is the exact Euclidean distance.
EXACT_PAIRS = {
    (g.SPHERE, g.SPHERE),
    (g.SPHERE, g.CAPSULE),
    (g.SPHERE, g.BOX),
    (g.SPHERE, g.CYLINDER),
    (g.SPHERE, g.HALFSPACE),
    (g.CAPSULE, g.CAPSULE),
    (g.CAPSULE, g.BOX),
    (g.CAPSULE, g.HALFSPACE),
    (g.BOX, g.HALFSPACE),
    (g.CYLINDER, g.HALFSPACE),
}


def _key(a, b):
    return (min(a, b), max(a, b)) if b != g.HALFSPACE else (a, b)


def pair_name(a, b):
    return f"{NAMES[a]}-{NAMES[b]}"


# ----------------------------------------------------------------------------------------------
# generators and the coal oracle
# ----------------------------------------------------------------------------------------------


def random_rotations(n, rng):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((n, 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def random_params(kind, rng):
    p = np.zeros(4)
    if kind == g.SPHERE:
        p[0] = rng.uniform(0.05, 0.6)
    elif kind in (g.CAPSULE, g.CYLINDER):
        p[0] = rng.uniform(0.05, 0.5)
        p[1] = rng.uniform(0.0, 0.8) if kind == g.CAPSULE else rng.uniform(0.02, 0.8)
    elif kind == g.BOX:
        p[:3] = rng.uniform(0.02, 0.7, size=3)
    return p


def coal_eval(ka, pa, Ra, ta, kb, pb, Rb, tb, target=None):
    """coal's answer for each pose (dict of tb, d, normal, p1, p2, hit; see
    ``tests/data/coal_oracle.py``), computed in a fresh interpreter so that it is a function of
    the batch alone. Rows with a finite ``target`` are first moved onto that separation."""
    return ORACLE.coal_batch(
        ka,
        pa,
        Ra,
        ta,
        kb,
        pb,
        Rb,
        tb,
        kind_names=g.KIND_NAMES,
        tol=COAL_TOL,
        max_iter=COAL_MAX_ITERS,
        target=target,
    )


def random_poses(n, rng, spread=1.6):
    Ra = random_rotations(n, rng)
    Rb = random_rotations(n, rng)
    ta = rng.uniform(-spread, spread, size=(n, 3))
    tb = np.zeros((n, 3))
    return Ra, ta, Rb, tb


def near_contact_targets(n, rng):
    """Target separations of magnitude 1e-6..1e-3 (either sign): the oracle moves B along its
    witness normal onto them (near-contact poses)."""
    return 10.0 ** rng.uniform(-6, -3, size=n) * rng.choice([-1.0, 1.0], size=n)


def digest(*arrays) -> str:
    """Short hash of arrays' bytes (to compare pose sets and oracle values across runs)."""
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:12]


# ----------------------------------------------------------------------------------------------
# a second oracle for the poses where ours and coal disagree (tests/data/proofs.py)
# ----------------------------------------------------------------------------------------------

certified_gap = PROOFS.certified_gap
arbitrate = PROOFS.arbitrate


# ----------------------------------------------------------------------------------------------
# oracle conventions
# ----------------------------------------------------------------------------------------------


def test_coal_conventions():
    # (kind a, params a, centre a, kind b, params b, centre b, expected d, expected hit, why)
    cases = [
        (S, [1, 0, 0, 0], [0, 0, 0], S, [1, 0, 0, 0], [3, 0, 0], 1.0, False, "spheres 3 m apart"),
        (S, [1, 0, 0, 0], [0, 0, 0], S, [1, 0, 0, 0], [1.5, 0, 0], -0.5, True, "spheres overlap"),
        # full sizes: a 2x2x2 box (half extent 1) 3 m from another is 1 m away
        (B, [1, 1, 1, 0], [0, 0, 0], B, [1, 1, 1, 0], [3, 0, 0], 1.0, False, "Box full sizes"),
        # capsule full length: Capsule(0.5, 2) tip at z = 1.5
        (C, [0.5, 1, 0, 0], [0, 0, 0], S, [1, 0, 0, 0], [0, 0, 3.5], 1.0, False, "Capsule length"),
        (Y, [1, 1, 0, 0], [0, 0, 0], S, [1, 0, 0, 0], [0, 0, 3.0], 1.0, False, "Cylinder height"),
        # halfspace {z <= 0}: a unit sphere at height 3 is 2 away; at height 0.5 it penetrates 0.5
        (S, [1, 0, 0, 0], [0, 0, 3.0], H, [0, 0, 0, 0], [0, 0, 0], 2.0, False, "halfspace gap"),
        (S, [1, 0, 0, 0], [0, 0, 0.5], H, [0, 0, 0, 0], [0, 0, 0], -0.5, True, "halfspace depth"),
    ]
    ka, pa, ta, kb, pb, tb, want_d, want_hit, why = (list(c) for c in zip(*cases, strict=True))
    r = coal_eval(np.array(ka), np.array(pa, float), I3, np.array(ta, float),
                  np.array(kb), np.array(pb, float), I3, np.array(tb, float))  # fmt: skip
    for i, w in enumerate(why):
        assert abs(r["d"][i] - want_d[i]) < 1e-9, f"{w}: coal says {r['d'][i]}"
        assert r["hit"][i] == want_hit[i], f"{w}: coal collide says {r['hit'][i]}"
    # the normal points from object 1 to object 2
    np.testing.assert_allclose(r["normal"][0], [1.0, 0.0, 0.0], atol=1e-9)


def test_coal_oracle_is_history_free():
    """The same batch gives bit-identical answers whatever the caller's coal history (the reason
    the oracle runs in a subprocess: in-process coal keeps history, see the module docstring)."""
    rng = np.random.default_rng(1023)
    pa, pb = random_params(B, rng), random_params(Y, rng)
    Ra, ta, Rb, tb = random_poses(500, rng)
    target = np.where(np.arange(500) % 2 == 0, near_contact_targets(500, rng), np.nan)
    first = coal_eval(B, pa, Ra, ta, Y, pb, Rb, tb, target=target)
    # pollute this process: a capsule-box query at a rotated pose, in-process, then another
    # oracle batch of a different pair
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    coal.distance(
        coal.Capsule(0.2, 0.6),
        coal.Transform3s(random_rotations(1, rng)[0], np.array([0.3, 0.1, 0.2])),
        coal.Box(0.6, 0.4, 0.2),
        coal.Transform3s(),
        req,
        coal.DistanceResult(),
    )
    coal_eval(C, [0.2, 0.3, 0, 0], Ra[:50], ta[:50], B, [0.3, 0.2, 0.1, 0], Rb[:50], tb[:50])
    again = coal_eval(B, pa, Ra, ta, Y, pb, Rb, tb, target=target)
    for k in first:
        np.testing.assert_array_equal(first[k], again[k], err_msg=f"oracle output {k!r} changed")


# ----------------------------------------------------------------------------------------------
# hand-derived closed-form values
# ----------------------------------------------------------------------------------------------


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _sep(ka, pa, ta, kb, pb, tb, Ra=I3, Rb=I3):
    return g.pair_separation(
        ka,
        np.asarray(pa, float),
        np.asarray(Ra, float),
        np.asarray(ta, float),
        kb,
        np.asarray(pb, float),
        np.asarray(Rb, float),
        np.asarray(tb, float),
    )


SQ2 = math.sqrt(2.0)

HAND_CASES = [
    # (ka, pa, ta, Ra, kb, pb, tb, Rb, expected, why)
    (S, [1, 0, 0, 0], [0, 0, 0], I3, S, [1, 0, 0, 0], [3, 0, 0], I3, 1.0, "spheres 3 apart"),
    (S, [1, 0, 0, 0], [0, 0, 0], I3, S, [0.5, 0, 0, 0], [1, 0, 0], I3, -0.5, "spheres overlap"),
    (S, [1, 0, 0, 0], [0, 0, 0], I3, S, [1, 0, 0, 0], [0, 0, 0], I3, -2.0, "coincident"),
    (S, [0.5, 0, 0, 0], [3, 0, 5], I3, C, [0.5, 1, 0, 0], [0, 0, 0], I3, 4.0, "beyond tip"),
    (S, [0.5, 0, 0, 0], [2, 0, 0.5], I3, C, [0.5, 1, 0, 0], [0, 0, 0], I3, 1.0, "beside seg"),
    (
        S,
        [0.5, 0, 0, 0],
        [2, 2, 2],
        I3,
        B,
        [1, 1, 1, 0],
        [0, 0, 0],
        I3,
        math.sqrt(3) - 0.5,
        "sphere off box corner",
    ),
    (
        S,
        [0.1, 0, 0, 0],
        [0.5, 0, 0],
        I3,
        B,
        [1, 1, 1, 0],
        [0, 0, 0],
        I3,
        -0.6,
        "centre inside box: -(0.5 + 0.1)",
    ),
    (
        S,
        [0.5, 0, 0, 0],
        [4, 0, 4],
        I3,
        Y,
        [1, 2, 0, 0],
        [0, 0, 0],
        I3,
        math.sqrt(13) - 0.5,
        "sphere off cylinder rim",
    ),
    (
        S,
        [0.2, 0, 0, 0],
        [0, 0, 1.5],
        I3,
        Y,
        [1, 2, 0, 0],
        [0, 0, 0],
        I3,
        -0.7,
        "centre inside cylinder, nearest the cap",
    ),
    (S, [0.5, 0, 0, 0], [0, 0, 2], _rx(0.3), H, [0, 0, 0, 0], [0, 0, 0], I3, 1.5, "over plane"),
    (
        S,
        [1, 0, 0, 0],
        [0, 0, 0],
        I3,
        H,
        [0, 0, 0, 0],
        [0, 0, 1],
        _rx(math.pi / 2),
        -1.0,
        "tilted plane y >= ... : sphere centre on its boundary",
    ),
    (C, [0.5, 1, 0, 0], [0, 0, 0], I3, C, [0.5, 1, 0, 0], [3, 0, 0], I3, 2.0, "parallel caps"),
    (
        C,
        [0.5, 1, 0, 0],
        [0, 0, 0],
        I3,
        C,
        [0.5, 1, 0, 0],
        [0, 0, 3],
        I3,
        0.0,
        "collinear capsules touching tip to tip",
    ),
    (
        C,
        [0.1, 1, 0, 0],
        [0, 0, 0],
        I3,
        C,
        [0.1, 1, 0, 0],
        [0, 2, 0.5],
        _rx(math.pi / 2),
        0.8,
        "crossed capsules: segment distance 1 (end of B segment)",
    ),
    (C, [0.25, 1, 0, 0], [0, 0, 3], I3, B, [1, 1, 1, 0], [0, 0, 0], I3, 0.75, "capsule over box"),
    (
        C,
        [0.25, 1, 0, 0],
        [2, 0, 0],
        _rx(math.pi / 2),
        B,
        [1, 1, 1, 0],
        [0, 0, 0],
        I3,
        0.75,
        "capsule lying beside box face",
    ),
    (
        C,
        [0.1, 1, 0, 0],
        [0, 0, 0],
        I3,
        B,
        [1, 1, 1, 0],
        [0, 0, 0],
        I3,
        -1.1,
        "capsule through box centre",
    ),
    (B, [1, 1, 1, 0], [0, 0, 0], I3, B, [1, 1, 1, 0], [3, 0, 0], I3, 1.0, "boxes face to face"),
    (B, [1, 1, 1, 0], [0, 0, 0], I3, B, [1, 1, 1, 0], [1.5, 0, 0], I3, -0.5, "boxes overlap"),
    (
        B,
        [1, 1, 1, 0],
        [0, 0, 0],
        I3,
        B,
        [1, 1, 1, 0],
        [1 + SQ2 + 0.5, 0, 0],
        _rz(math.pi / 4),
        0.5,
        "box edge facing a box face",
    ),
    (B, [1, 1, 1, 0], [0, 0, 1.5], I3, H, [0, 0, 0, 0], [0, 0, 0], I3, 0.5, "box above plane"),
    (
        B,
        [1, 1, 1, 0],
        [0, 0, 1.0],
        _rx(math.pi / 4),
        H,
        [0, 0, 0, 0],
        [0, 0, 0],
        I3,
        1 - SQ2,
        "tilted box into plane",
    ),
    (Y, [1, 2, 0, 0], [0, 0, 3], I3, H, [0, 0, 0, 0], [0, 0, 0], I3, 1.0, "cylinder on its cap"),
    (
        Y,
        [1, 2, 0, 0],
        [0, 0, 3],
        _rx(math.pi / 2),
        H,
        [0, 0, 0, 0],
        [0, 0, 0],
        I3,
        2.0,
        "cylinder on its side",
    ),
    (
        C,
        [0.5, 1, 0, 0],
        [0, 0, 3],
        _rx(math.pi / 2),
        H,
        [0, 0, 0, 0],
        [0, 0, 0],
        I3,
        2.5,
        "capsule lying over plane",
    ),
    (Y, [1, 2, 0, 0], [0, 0, 0], I3, Y, [1, 2, 0, 0], [3, 0, 0], I3, 1.0, "parallel cylinders"),
    (Y, [1, 1, 0, 0], [0, 0, 0], I3, Y, [1, 1, 0, 0], [0, 0, 3], I3, 1.0, "stacked cylinders"),
    (Y, [1, 1, 0, 0], [0, 0, 0], I3, B, [1, 1, 1, 0], [3, 0, 0], I3, 1.0, "cylinder beside box"),
    (Y, [1, 1, 0, 0], [0, 0, 0], I3, C, [0.5, 1, 0, 0], [3, 0, 0], I3, 1.5, "cylinder, capsule"),
]


@pytest.mark.parametrize("case", HAND_CASES, ids=[c[-1] for c in HAND_CASES])
def test_hand_cases(case):
    ka, pa, ta, Ra, kb, pb, tb, Rb, expected, why = case
    v1 = _sep(ka, pa, ta, kb, pb, tb, Ra, Rb)
    v2 = _sep(kb, pb, tb, ka, pa, ta, Rb, Ra)
    tol = 1e-12 if (_key(ka, kb) in EXACT_PAIRS or expected > 0 or expected == 0) else None
    name = pair_name(ka, kb)
    if tol is None:  # penetrating, non-exact pair: sign only
        assert v1 < 0 and v2 < 0, f"{name} ({why}): expected < 0, got {v1}, {v2}"
        return
    if _key(ka, kb) in EXACT_PAIRS or ((ka, kb) == (B, B) and expected > 0):
        assert abs(v1 - expected) <= 1e-9, f"{name} ({why}): {v1} != {expected}"
    else:
        assert abs(v1 - expected) <= 1e-7, f"{name} ({why}): {v1} != {expected}"
    assert abs(v1 - v2) <= 1e-9, f"{name} ({why}): asymmetric {v1} vs {v2}"


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@pytest.mark.parametrize("yaw", [math.pi / 3, math.pi / 5, 1.4])
def test_box_box_edge_edge_penetration_depth(yaw):
    # Two unit-half-extent boxes standing on ridges: A's lowest edge runs along y at
    # z = -sqrt(2), B's highest edge along (cos yaw, sin yaw, 0) at tb_z + sqrt(2). Pushed into
    # each other by delta along z, the penetration depth is delta (the edge-edge axis is z, of
    # length |e_y x e_B| = |cos yaw| < 1 before normalisation); the face axes give more.
    p = [1.0, 1.0, 1.0, 0.0]
    Ra = _ry(math.pi / 4)
    Rb = _rz(yaw) @ _rx(math.pi / 4)
    for delta in (1e-6, 0.01, 0.1, 0.2):
        tb = [0.0, 0.0, -2 * SQ2 + delta]
        v = _sep(B, p, [0, 0, 0], B, p, tb, Ra, Rb)
        assert abs(v + delta) <= 1e-12, f"yaw {yaw}, depth {delta}: SAT value {v}"
        # apart by delta: the positive edge-edge gap is a lower bound (scaled by |u| <= 1)
        v = _sep(B, p, [0, 0, 0], B, p, [0.0, 0.0, -2 * SQ2 - delta], Ra, Rb)
        assert 0 < v <= delta + 1e-12, f"yaw {yaw}, gap {delta}: SAT value {v}"


#: Line and face contacts with a known signed distance delta (GJK's hardest near-contact cases):
#: (ka, pa, Ra, ta, kb, pb, Rb, tb(delta), why). Cylinder / capsule axes along x: rotation _ry.
ANALYTIC_CONTACTS = [
    (Y, [0.3, 0.5, 0, 0], I3, [0, 0, 0], Y, [0.2, 0.6, 0, 0], "ry",
     lambda e: [0.1, 0.5 + e, 0.05], "crossed cylinders, side to side"),
    (B, [0.4, 0.3, 0.2, 0], I3, [0, 0, 0], Y, [0.15, 0.25, 0, 0], "ry",
     lambda e: [0.05, -0.02, 0.35 + e], "cylinder lying on a box face (line contact)"),
    (B, [0.4, 0.3, 0.2, 0], I3, [0, 0, 0], Y, [0.15, 0.2, 0, 0], "ryz",
     lambda e: [0.0, 0.05, 0.35 + e], "cylinder lying on a box face, axis at 30 degrees"),
    (Y, [0.25, 0.4, 0, 0], I3, [0, 0, 0], C, [0.1, 0.3, 0, 0], "ry",
     lambda e: [0.05, 0.35 + e, 0.1], "capsule across a cylinder side"),
    (Y, [0.3, 0.2, 0, 0], I3, [0, 0, 0], Y, [0.2, 0.3, 0, 0], "I",
     lambda e: [0.05, 0.0, 0.5 + e], "cylinder cap on cylinder cap (face contact)"),
    (Y, [0.3, 0.2, 0, 0], I3, [0, 0, 0], B, [0.2, 0.1, 0.15, 0], "I",
     lambda e: [0.02, 0.04, 0.35 + e], "box face on a cylinder cap (face contact)"),
]  # fmt: skip
DELTAS = [s * 10.0**k for k in (-13, -11, -9, -7, -5, -3) for s in (1.0, -1.0)] + [0.0]


@pytest.mark.parametrize("case", ANALYTIC_CONTACTS, ids=[c[-1] for c in ANALYTIC_CONTACTS])
def test_separation_and_clearance_at_known_distances(case):
    """Under random common rigid motions (true signed distance delta, to rounding ~1e-16):
    separation <= 0 only when delta <= 0, clearance > 0 only when delta >= clearance, the
    clearance never above the separation, and inside GJK's undecided band (separation >= 0 >=
    clearance) the true value lies in [clearance, separation]. Positive clearances are at most
    GJK_GAP_MAX below delta (the measured worst duality gap after a final stall)."""
    ka, pa, Ra, ta, kb, pb, rot, tb_of, why = case
    Rb = {"I": I3, "ry": _ry(math.pi / 2), "ryz": _rz(math.pi / 6) @ _ry(math.pi / 2)}[rot]
    pa, pb = np.asarray(pa, float), np.asarray(pb, float)
    rng = np.random.default_rng(31)
    tol = CLEARANCE_CHECK_TOL
    n_band = 0
    for delta in DELTAS:
        for M, m in zip(random_rotations(20, rng), rng.uniform(-2, 2, (20, 3)), strict=True):
            A = (M @ Ra, M @ np.asarray(ta, float) + m)
            Bp = (M @ Rb, M @ np.asarray(tb_of(delta), float) + m)
            for (k1, p1, P1), (k2, p2, P2) in (
                ((ka, pa, A), (kb, pb, Bp)),
                ((kb, pb, Bp), (ka, pa, A)),
            ):
                s = g.pair_separation(k1, p1, *P1, k2, p2, *P2)
                c = g.pair_clearance(k1, p1, *P1, k2, p2, *P2)
                where = f"{why}, delta {delta:g}: separation {s!r}, clearance {c!r}"
                assert c <= s, where
                assert s > 0 or delta <= tol, f"{where}: separation <= 0 for solids apart"
                assert c <= 0 or c <= delta + tol, f"{where}: clearance above the distance"
                if c <= 0 <= s:
                    n_band += 1
                    assert c <= delta + tol and delta <= s + tol, f"{where}: outside the band"
                if delta >= 1e-7:
                    assert c >= delta - GJK_GAP_MAX, f"{where}: clearance loose"  # fmt: skip
    print(f"{why}: {n_band} evaluations in the undecided band")


def test_penetrating_gjk_pairs_are_negative():
    # deep symmetric overlaps: GJK's origin lands exactly on a lower-dimensional simplex here
    for ka, pa, kb, pb, tb in [
        (Y, [1, 1, 0, 0], Y, [1, 1, 0, 0], [1, 0, 0]),
        (Y, [1, 1, 0, 0], Y, [1, 1, 0, 0], [0, 0, 0]),
        (Y, [1, 1, 0, 0], B, [1, 1, 1, 0], [0, 0, 0]),
        (Y, [1, 1, 0, 0], B, [1, 1, 1, 0], [1.5, 0, 0]),
        (Y, [1, 1, 0, 0], C, [0.5, 1, 0, 0], [0, 0, 0]),
        (B, [1, 1, 1, 0], B, [1, 1, 1, 0], [0, 0, 0]),
    ]:
        v = _sep(ka, pa, [0, 0, 0], kb, pb, tb)
        assert v < 0, f"{pair_name(ka, kb)} overlapping at offset {tb}: value {v}"


def test_deep_overlap_with_the_origin_on_the_simplex():
    # Found by test_rigid_motion_invariance: coincident centres, rotations keeping every support
    # point in one plane through the origin. GJK's closest point shrinks to ~1e-32; restarting
    # the simplex from it (before the |v| > GJK_TOL condition) left a vertex at the origin for
    # the expanding polytope, which then proved no depth: -0.0 for a 0.69 m deep overlap.
    rng = np.random.default_rng(49742)  # the falsifying example, exactly
    pa, pb = random_params(Y, rng), random_params(Y, rng)
    Ra, Rb = _rot((0.0, 0.125, 8.769038630403534e-140, -0.09375)), _rot((0.0, 1.0, 0.0, 0.25))
    t = np.array([1.5, 1.5, 0.1875])
    v = g.pair_separation(Y, pa, Ra, t, Y, pb, Rb, t)
    c = g.pair_clearance(Y, pa, Ra, t, Y, pb, Rb, t)
    assert v < -0.5 and c == v, f"deep overlap reported as {v} (clearance {c})"


def test_bounding_radius():
    assert g.bounding_radius(S, np.array([0.3, 0, 0, 0.0])) == 0.3
    assert g.bounding_radius(C, np.array([0.3, 1, 0, 0.0])) == 1.3
    assert abs(g.bounding_radius(B, np.array([1, 2, 2, 0.0])) - 3.0) < 1e-15
    assert abs(g.bounding_radius(Y, np.array([3, 4, 0, 0.0])) - 5.0) < 1e-15
    assert g.bounding_radius(H, np.zeros(4)) == np.inf


def test_degenerate_inputs_never_nan():
    rng = np.random.default_rng(1)
    zero = np.zeros(4)
    for ka in ROBOT_KINDS:
        for kb in OBSTACLE_KINDS:
            for pa in (zero, random_params(ka, rng)):
                for pb in (zero, random_params(kb, rng)):
                    for tb in ([0, 0, 0], [0, 0, 1e-300], [1, 0, 0]):
                        v = _sep(ka, pa, [0, 0, 0], kb, pb, tb)
                        assert not math.isnan(v), f"{pair_name(ka, kb)} NaN for {pa}, {pb}, {tb}"
                        c = g.clearance(ka, pa, I3, np.zeros(3), kb, pb, I3, np.asarray(tb, float))
                        assert not math.isnan(c[0]) and c[0] <= v, f"{pair_name(ka, kb)}: {c} {v}"


@pytest.mark.parametrize(("ka", "kb"), PAIRS, ids=[pair_name(a, b) for a, b in PAIRS])
def test_above_variants(ka, kb):
    """pair_{separation,clearance}_above: bit-identical to the full value whenever that is
    <= bound, otherwise some value > bound."""
    rng = np.random.default_rng(3 + 10 * ka + kb)
    pa, pb = random_params(ka, rng), random_params(kb, rng)
    Ra, ta, Rb, tb = random_poses(300, rng)
    for full, above in (
        (g.pair_separation, g.pair_separation_above),
        (g.pair_clearance, g.pair_clearance_above),
    ):
        for i in range(300):
            args = (ka, pa, Ra[i], ta[i], kb, pb, Rb[i], tb[i])
            v = full(*args)
            for bound in (v, v - 1e-3, v + 1e-3, 0.0, np.inf):
                w = above(*args, bound)
                assert (w == v) if v <= bound else (w > bound), (full.__name__, i, v, bound, w)


# ----------------------------------------------------------------------------------------------
# coal agreement
# ----------------------------------------------------------------------------------------------


def _agreement(ka, kb, n_random, n_near, seed):
    """Random and near-contact poses of one ordered pair, coal's answer and ours."""
    rng = np.random.default_rng(seed)
    pa = random_params(ka, rng)
    pb = random_params(kb, rng)
    Ra, ta, Rb, tb = random_poses(n_random, rng)
    if kb == g.HALFSPACE:
        tb = ta + rng.uniform(-1.0, 1.0, size=ta.shape)
    n2 = n_near
    Ra2, ta2, Rb2, tb2 = Ra[:n2], ta[:n2], Rb[:n2], tb[:n2]
    if n2 > n_random:
        Ra2, ta2, Rb2, tb2 = random_poses(n2, rng)
        if kb == g.HALFSPACE:
            tb2 = ta2 + rng.uniform(-1.0, 1.0, size=ta2.shape)
    target = np.concatenate([np.full(n_random, np.nan), near_contact_targets(n2, rng)])
    Ra = np.concatenate([Ra, Ra2])
    ta = np.concatenate([ta, ta2])
    Rb = np.concatenate([Rb, Rb2])
    tb = np.concatenate([tb, tb2])
    # one batch per pair, in a fresh interpreter: near-contact poses and oracle values
    oracle = coal_eval(ka, pa, Ra, ta, kb, pb, Rb, tb, target=target)
    tb = oracle["tb"]
    d, hit = oracle["d"].copy(), oracle["hit"]
    ours = g.separation(ka, pa, Ra, ta, kb, pb, Rb, tb)
    return pa, pb, d, hit, ours, n_random, (Ra, ta, Rb, tb), oracle


def _check_pair(ka, kb, n_random, n_near, seed):
    name = pair_name(ka, kb)
    pa, pb, d, hit, ours, n_rand, poses, oracle = _agreement(ka, kb, n_random, n_near, seed)
    assert np.all(np.isfinite(ours)), f"{name}: non-finite values"
    # coal's own consistency: collide vs signed distance
    coal_consistent = ((d > 0) != hit) & (np.abs(d) < 1e300)  # coal returns -DBL_MAX on failure
    counted = coal_consistent & (np.abs(d) > BAND)
    n_ambiguous = int(np.count_nonzero(~counted))
    bad = counted & ((ours > 0) != (~hit))
    # where coal and we disagree, a second oracle looks for a proof either way; a pose counts
    # against us unless it proves our sign
    idx = np.flatnonzero(bad)
    n_coal_wrong = 0
    if idx.size:
        ours_sign = np.where(ours[idx] > 0, 1, -1)
        verdict = arbitrate(ka, pa, kb, pb, *poses, idx, oracle, ours_sign)
        proven_ours = verdict == ours_sign
        n_coal_wrong = int(proven_ours.sum())
        bad[idx[proven_ours]] = False
        counted[idx[proven_ours]] = False  # coal's value is wrong there: no distance check
    n_bad = int(np.count_nonzero(bad))
    digests = f"poses {digest(*poses)}, coal {digest(oracle['d'], oracle['hit'])}"
    worst = ""
    if n_bad:
        i = int(np.argmax(np.where(bad, np.abs(d), -1)))
        worst = f"; worst: coal d={d[i]:.3e} hit={hit[i]} ours={ours[i]:.3e} (index {i})"
    assert n_bad == 0, (
        f"{name}: {n_bad} sign disagreements of {int(counted.sum())} counted poses "
        f"({n_ambiguous} excluded as coal-ambiguous){worst}; params {pa} {pb}; {digests}"
    )
    assert n_ambiguous <= MAX_EXCLUDED * d.size, (
        f"{name}: coal left {n_ambiguous} of {d.size} poses undecided (> {MAX_EXCLUDED:.0%}): "
        f"the agreement would say little; {digests}"
    )
    assert n_coal_wrong <= MAX_COAL_OVERRULED * max(int(counted.sum()) + n_coal_wrong, 1), (
        f"{name}: coal's sign was proven wrong at {n_coal_wrong} poses (> "
        f"{MAX_COAL_OVERRULED:.0%}): check the oracle before trusting either; {digests}"
    )
    near = np.arange(d.size) >= n_rand
    n_near_counted = int(np.count_nonzero(counted & near))
    assert n_near_counted >= 0.9 * n_near, f"{name}: only {n_near_counted} near-contact poses"
    # distance agreement on the positive side
    apart = counted & ~hit
    key = _key(ka, kb)
    if key in EXACT_PAIRS:
        err = np.abs(ours[apart] - d[apart])
        assert err.size == 0 or err.max() <= DIST_TOL, (
            f"{name}: distance differs from coal by up to {err.max():.3e} (> {DIST_TOL})"
        )
        # exact signed distance also on the penetration side where coal's EPA is exact
        # (all exact pairs here have exact penetration depth except capsule-box with the
        # segment inside the box, which is a lower bound) -> sign only, checked above.
    elif key == (g.BOX, g.BOX):
        ap = np.flatnonzero(apart)
        over = ap[ours[ap] - d[ap] > DIST_TOL]  # coal can be low by ~1e-6: check as below
        if over.size:
            sep, _ = certified_gap(ka, pa, kb, pb, poses, oracle, over, ours[over] - DIST_TOL)
            d[over] = np.maximum(d[over], sep)
        over = ours[apart] - d[apart]
        assert over.size == 0 or over.max() <= DIST_TOL, (
            f"{name}: SAT value exceeds the true distance by {over.max():.3e}"
        )
    else:
        far = apart & (d > GJK_ACCURATE_BEYOND)
        rel = np.abs(ours[far] - d[far]) / (GJK_DIST_ABS + GJK_STALL_REL * d[far])
        j = int(np.argmax(rel)) if rel.size else 0
        assert rel.size == 0 or rel.max() <= 1.0, (
            f"{name}: GJK distance differs from coal by {rel.max():.3e} x tolerance "
            f"(ours {ours[far][j]!r}, coal {d[far][j]!r})"
        )
        # our positive GJK value is a lower bound; where it exceeds coal's distance, coal may be
        # low (seen: 1e-6 at 0.26 m): accept when an exact separating direction found by the
        # second oracle proves a gap at least as large
        ap = np.flatnonzero(apart)
        over = ap[ours[ap] - d[ap] > DIST_TOL]
        if over.size:
            sep, _ = certified_gap(ka, pa, kb, pb, poses, oracle, over, ours[over] - DIST_TOL)
            proven = ours[over] <= sep + DIST_TOL
            d[over[proven]] = sep[proven]
        below = ours[apart] - d[apart]
        assert below.size == 0 or below.max() <= DIST_TOL, (
            f"{name}: GJK value exceeds coal's distance by {below.max():.3e}"
        )
    _check_clearance(ka, pa, kb, pb, ours, poses, oracle, d_coal=oracle["d"], name=name)
    return int(counted.sum()), n_ambiguous


def _check_clearance(ka, pa, kb, pb, ours, poses, oracle, d_coal, name):
    """pair_clearance on the same poses: c <= separation everywhere, and c > 0 only where the
    true distance is >= c - CLEARANCE_CHECK_TOL: coal's distance, or where coal is lower (or
    failed, or says hit), a proven separating-direction gap (:func:`certified_gap`)."""
    Ra, ta, Rb, tb = poses
    c = g.clearance(ka, pa, Ra, ta, kb, pb, Rb, tb)
    assert np.all(np.isfinite(c)), f"{name}: non-finite clearance"
    above = c > ours
    assert not above.any(), (
        f"{name}: clearance above separation at {int(above.sum())} poses, e.g. "
        f"{c[above][0]!r} > {ours[above][0]!r}"
    )
    hit = oracle["hit"]
    need = (c > 0) & (hit | ~(np.abs(d_coal) < 1e300) | (d_coal < c - CLEARANCE_CHECK_TOL))
    idx = np.flatnonzero(need)
    if idx.size:
        gap, _ = certified_gap(ka, pa, kb, pb, poses, oracle, idx, c[idx] - CLEARANCE_CHECK_TOL)
        bad = gap < c[idx] - CLEARANCE_CHECK_TOL
        if bad.any():
            m = int(np.argmax(np.where(bad, c[idx] - gap, -1)))
            i = idx[m]
            raise AssertionError(
                f"{name}: {int(bad.sum())} positive clearances not proven; worst: clearance "
                f"{c[i]!r}, coal d={d_coal[i]!r} hit={hit[i]}, best separating-direction gap "
                f"{gap[m]!r} (index {i})"
            )


@pytest.mark.parametrize(("ka", "kb"), PAIRS, ids=[pair_name(a, b) for a, b in PAIRS])
def test_sign_agreement_with_coal(ka, kb):
    _check_pair(ka, kb, N_RANDOM, N_NEAR, seed=1000 + 10 * ka + kb)


@pytest.mark.slow
@pytest.mark.parametrize(("ka", "kb"), PAIRS, ids=[pair_name(a, b) for a, b in PAIRS])
def test_sign_agreement_with_coal_100k(ka, kb):
    _check_pair(ka, kb, N_SLOW, N_SLOW, seed=2000 + 10 * ka + kb)


def test_reverse_order_with_coal():
    """Obstacle first, robot second: same sign as coal."""
    rng = np.random.default_rng(7)
    rows = []
    for ka in OBSTACLE_KINDS:
        for kb in ROBOT_KINDS:
            pa, pb = random_params(ka, rng), random_params(kb, rng)
            Ra, ta, Rb, tb = random_poses(2000, rng)
            if ka == g.HALFSPACE:
                ta = tb + rng.uniform(-1.0, 1.0, size=tb.shape)
            rows.append((ka, pa, Ra, ta, kb, pb, Rb, tb))
    # all pairs in one oracle batch (a fresh interpreter, the rows always in this order)
    n = [len(r[2]) for r in rows]

    def per_row(x, m):  # kinds and params are per pair: one copy per pose
        x = np.asarray(x)
        return np.broadcast_to(x, (m, *x.shape)) if x.ndim <= 1 else x

    cols = zip(*[[per_row(x, m) for x in r] for r, m in zip(rows, n, strict=True)], strict=True)
    oracle = coal_eval(*(np.concatenate(c) for c in cols))
    lo = 0
    for (ka, pa, Ra, ta, kb, pb, Rb, tb), m in zip(rows, n, strict=True):
        d, hit = oracle["d"][lo : lo + m], oracle["hit"][lo : lo + m]
        lo += m
        ours = g.separation(ka, pa, Ra, ta, kb, pb, Rb, tb)
        ok = (np.abs(d) > BAND) & (np.abs(d) < 1e300) & ((d > 0) != hit)
        bad = ok & ((ours > 0) != ~hit)
        assert not bad.any(), f"{pair_name(ka, kb)}: {int(bad.sum())} sign disagreements"


# ----------------------------------------------------------------------------------------------
# properties
# ----------------------------------------------------------------------------------------------

unit = st.floats(-1.0, 1.0, allow_nan=False)
vec3 = st.tuples(unit, unit, unit).map(lambda v: 1.5 * np.array(v))
quat = st.tuples(unit, unit, unit, unit).filter(lambda q: sum(x * x for x in q) > 1e-3)
kind_pair = st.sampled_from(PAIRS)
seed_st = st.integers(0, 2**31 - 1)


def _rot(q):
    q = np.asarray(q, float)
    return random_rotations_from(q / np.linalg.norm(q))


def random_rotations_from(q):
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _tol(ka, kb, v):
    return 1e-10 if _key(ka, kb) in EXACT_PAIRS or _key(ka, kb) == (B, B) else 1e-8 + 1e-8 * abs(v)


@settings(max_examples=300, deadline=None)
@given(kind_pair, seed_st, quat, vec3, quat, vec3)
def test_symmetry(kp, seed, qa, ta, qb, tb):
    ka, kb = kp
    rng = np.random.default_rng(seed)
    pa, pb = random_params(ka, rng), random_params(kb, rng)
    Ra, Rb = _rot(qa), _rot(qb)
    v1 = g.pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb)
    v2 = g.pair_separation(kb, pb, Rb, tb, ka, pa, Ra, ta)
    if _key(ka, kb) in EXACT_PAIRS or _key(ka, kb) == (B, B) or v1 > 0:
        assert abs(v1 - v2) <= _tol(ka, kb, v1), f"{pair_name(ka, kb)}: {v1} vs swapped {v2}"
    # (same-kind GJK pairs evaluate in the given order; their EPA depth is path dependent)
    if abs(v1) > 1e-9:
        assert (v1 > 0) == (v2 > 0), f"{pair_name(ka, kb)}: sign flips with order {v1} {v2}"


@settings(max_examples=300, deadline=None)
@given(kind_pair, seed_st, quat, vec3, quat, vec3, quat, vec3)
def test_rigid_motion_invariance(kp, seed, qa, ta, qb, tb, qm, tm):
    ka, kb = kp
    rng = np.random.default_rng(seed)
    pa, pb = random_params(ka, rng), random_params(kb, rng)
    Ra, Rb, M = _rot(qa), _rot(qb), _rot(qm)
    v1 = g.pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb)
    v2 = g.pair_separation(ka, pa, M @ Ra, M @ ta + tm, kb, pb, M @ Rb, M @ tb + tm)
    tol = _tol(ka, kb, v1)
    if _key(ka, kb) not in EXACT_PAIRS and v1 < 0:
        # GJK penetration measure is conservative and path dependent: sign only
        assert v2 <= 0 or abs(v1) <= 1e-9, f"{pair_name(ka, kb)}: sign changed {v1} -> {v2}"
        return
    assert abs(v1 - v2) <= tol, f"{pair_name(ka, kb)}: {v1} -> {v2} under a common motion"


EXACT_LIST = sorted(EXACT_PAIRS)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(EXACT_LIST), seed_st, quat, vec3, quat, vec3, vec3, st.floats(1e-9, 1e-3))
def test_continuity_exact_pairs(kp, seed, qa, ta, qb, tb, dt, eps):
    """A pose change of size eps changes an exact signed distance by at most ~eps (1-Lipschitz in
    translation, (1 + radius)-Lipschitz in rotation)."""
    ka, kb = kp
    rng = np.random.default_rng(seed)
    pa, pb = random_params(ka, rng), random_params(kb, rng)
    Ra, Rb = _rot(qa), _rot(qb)
    dt = np.asarray(dt) / max(np.linalg.norm(dt), 1e-12) * eps
    w = rng.normal(size=3)
    w *= eps / np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    dR = I3 + K + K @ K / 2.0  # ~ exp(K), orthonormal to O(eps^3)
    v1 = g.pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb)
    v2 = g.pair_separation(ka, pa, dR @ Ra, ta + dt, kb, pb, Rb, tb)
    lip = 1.0 + g.bounding_radius(ka, pa)
    assert abs(v1 - v2) <= 1.01 * lip * eps + 1e-12, (
        f"{pair_name(ka, kb)}: |{v1} - {v2}| > {lip * eps} for a pose change {eps}"
    )
