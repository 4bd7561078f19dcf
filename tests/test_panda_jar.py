"""The 7-DOF built-in ``panda-jar``: a ball held inside a jar whose lid hole is narrower than
the ball ("a ship in a bottle"), on example-robot-data's Panda.

Its truth does not rest on nopath: the scene file argues it geometrically (a ball of radius r
cannot cross a hole narrower than 2 r), and the first test checks every premise of that
argument from the file's numbers and pinocchio's forward kinematics (not nopath's). The
second certifies it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import nopath
from nopath.model import meshes
from nopath.scenarios import SCENARIO_DIR

FILE = SCENARIO_DIR / "panda-jar.yaml"


def _erd() -> Path | None:
    return meshes.find_package("example-robot-data", meshes.package_search_path())


needs_erd = pytest.mark.skipif(
    _erd() is None, reason="example-robot-data is not installed (pip install 'nopath[robots]')"
)


def _boxes(data) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Obstacle name -> (lower corner, upper corner), every obstacle an axis-aligned box."""
    out = {}
    for o in data["scene"]["obstacles"]:
        assert o["type"] == "box" and "rpy" not in o and "quaternion" not in o, o["name"]
        c, h = np.asarray(o["center"], float), 0.5 * np.asarray(o["size"], float)
        out[o["name"]] = (c - h, c + h)
    return out


def _covered(boxes, lo, hi, n=41) -> np.ndarray:
    """(n, n) bool: sample points of the axis-aligned rectangle [lo, hi] (one coordinate
    equal) that lie in some box, closed."""
    axes = [np.linspace(a, b, n) if b > a else np.array([a]) for a, b in zip(lo, hi, strict=True)]
    P = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = np.zeros(len(P), bool)
    for blo, bhi in boxes:
        inside |= np.all((P >= blo - 1e-12) & (P <= bhi + 1e-12), axis=1)
    return inside


@needs_erd
def test_the_geometric_argument_holds_for_the_files_numbers():
    """The premises of the scene's argument: (1) the jar's interior box is closed by boards
    (and the table) on every face but the hole; (2) every point of the hole is closer than the
    ball's radius to a lid board; (3) at the goal the ball lies inside the interior, at the
    start outside the jar, by pinocchio's forward kinematics of the same URDF."""
    pin = pytest.importorskip("pinocchio")
    data = yaml.safe_load(FILE.read_text())
    boxes = _boxes(data)
    (ball,) = data["attached"]
    assert ball["type"] == "sphere" and ball["link"] == "panda_hand"
    r = float(ball["radius"])
    lo, hi = np.array([0.30, -0.20, 0.0]), np.array([0.70, 0.20, 0.42])  # the interior
    walls = [boxes[k] for k in boxes]
    # (1) the five closed faces: every sample point of each lies in a board or the table
    for axis in range(3):
        for side, value in ((0, lo[axis]), (1, hi[axis])):
            if axis == 2 and side == 1:
                continue  # the ceiling: (2)
            flo, fhi = lo.copy(), hi.copy()
            flo[axis] = fhi[axis] = value
            assert _covered(walls, flo, fhi).all(), f"face {axis}/{side} has a gap"
    # (2) the ceiling: its uncovered points form the hole, each within r of a lid board
    flo, fhi = lo.copy(), hi.copy()
    flo[2] = fhi[2] = hi[2]
    n = 81
    covered = _covered(walls, flo, fhi, n)
    xs, ys = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    P = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    hole = P[~covered]
    assert len(hole) > 0
    hx, hy = (hole[:, 0].min(), hole[:, 0].max()), (hole[:, 1].min(), hole[:, 1].max())
    half = min(hx[1] - hx[0], hy[1] - hy[0]) / 2 + (xs[1] - xs[0])  # one sample of slack
    assert half < r, (half, r)
    # (3) the ball's centre at the endpoints, by pinocchio
    urdf = _erd() / "robots/panda_description/urdf/panda_collision.urdf"
    model = pin.buildModelFromUrdf(str(urdf))
    frames = model.createData()
    hand = model.getFrameId("panda_hand")

    def centre(q7):
        q = np.concatenate([q7, [0.02, 0.02]])  # the fingers, locked (joint2 mimics joint1)
        pin.framesForwardKinematics(model, frames, q)
        T = frames.oMf[hand]
        return T.rotation @ np.asarray(ball["center"], float) + T.translation

    g, s = centre(np.asarray(data["goal"], float)), centre(np.asarray(data["start"], float))
    assert np.all(g - r > lo) and np.all(g + r < hi), ("goal ball not inside", g)
    jar_lo = np.min([boxes[k][0] for k in boxes if k != "table"], axis=0)
    jar_hi = np.max([boxes[k][1] for k in boxes if k != "table"], axis=0)
    gap = np.maximum(0.0, np.maximum(jar_lo - s, s - jar_hi))
    assert np.linalg.norm(gap) > r, ("start ball not outside the jar", s)
    # the joint limits are a window inside the Panda's own
    for name, (a, b) in data["joint_limits"].items():
        jid = model.getJointId(name)
        qi = model.joints[jid].idx_q
        assert model.lowerPositionLimit[qi] <= a < b <= model.upperPositionLimit[qi], name


@pytest.mark.slow
@needs_erd
def test_certify_panda_jar_is_infeasible_and_names_the_jar():
    """7-D, resolution 0.1: the goal's pocket closes after about 1.5 M crossing edges (about
    25 s on 2 cores); the culprits are boards of the jar and its lid."""
    cert = nopath.certify("panda-jar", config=nopath.CertifyConfig(witness_time=2.0))
    assert cert.verdict == "infeasible", cert.incomplete
    jar = {f"jar_{s}" for s in ("front", "back", "left", "right")}
    lid = {f"lid_{s}" for s in ("front", "back", "left", "right")}
    assert lid <= set(cert.culprits) <= jar | lid | {"table"}
    sep = [c for c in cert.components if c.separating]
    assert sep and all(c.complete for c in sep)
    assert "separation_settled" in [n.code for n in cert.notes]
