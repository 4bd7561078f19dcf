"""The culled sdf kernel against an independent slow path, bit for bit.

The kernel (``nopath.cspace._kernels``) skips pairs by lower bounds (balls, separating axes,
segment distances, per-frame and per-link-pair forms of them) and stops GJK / EPA / SAT early
once a pair is proven above the running minimum. Neither may change a value, an id or the
argmin pair: the reference here evaluates every pair of the model in full (``pair_value`` with
``bound = inf``, no culling, no early exit) on the kernel's own forward kinematics, takes the
minimum with the kernel's tie-break (lowest pair index; a fixed pair wins ties), and must agree
exactly on thousands of uniform and near-boundary configurations of the paper's scenes, the
built-in UR5-class scenes and (when installed) example-robot-data's UR5 and Panda.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CONVEX, CYLINDER, pair_value
from nopath.model.robot import _fk_into
from nopath.scenarios import load_scenario

ERD = Path(__file__).resolve().parent / "data" / "erd"
PAPER = ["4dof-link2", "shoulder-joint", "scara-big", "universal", "packbot-far"]
UR5 = ["ur5-cabinet", "ur5-post"]


@njit(cache=False)
def _full_min(Q, order, parent, jtype, qidx, origin_R, origin_t, axis, r_link, r_kind,
              r_params, r_R, r_t, r_verts, o_kind, o_params, o_R, o_t, o_verts, op_a, op_b,
              op_id, sp_a, sp_b, sp_id, static_val, static_id, clearance, out_val, out_id,
              out_pair):  # fmt: skip
    """Every q-dependent pair in full, the kernel's FK and world poses (same operations)."""
    L = order.shape[0]
    R_ = r_link.shape[0]
    lR = np.empty((L, 3, 3))
    lt = np.empty((L, 3))
    wR = np.empty((R_, 3, 3))
    wt = np.empty((R_, 3))
    Jo = op_a.shape[0]
    for i in range(Q.shape[0]):
        _fk_into(Q, i, order, parent, jtype, qidx, origin_R, origin_t, axis, lR, lt)
        for p in range(R_):
            k = r_link[p]
            for a in range(3):
                s = lt[k, a]
                for c in range(3):
                    s += lR[k, a, c] * r_t[p, c]
                wt[p, a] = s
                for b in range(3):
                    s = 0.0
                    for c in range(3):
                        s += lR[k, a, c] * r_R[p, c, b]
                    wR[p, a, b] = s
        best = static_val
        best_id = static_id
        best_j = -1
        for j in range(Jo + sp_a.shape[0]):
            if j < Jo:
                a = op_a[j]
                b = op_b[j]
                v = pair_value(
                    r_kind[a], r_params[a], wR[a], wt[a], r_verts, o_kind[b], o_params[b],
                    o_R[b], o_t[b], o_verts, math.inf, clearance,
                )  # fmt: skip
                name = op_id[j]
            else:
                a = sp_a[j - Jo]
                b = sp_b[j - Jo]
                v = pair_value(
                    r_kind[a], r_params[a], wR[a], wt[a], r_verts, r_kind[b], r_params[b],
                    wR[b], wt[b], r_verts, math.inf, clearance,
                )  # fmt: skip
                name = sp_id[j - Jo]
            if v < best:  # strict: the lowest index wins a tie, a fixed pair wins ties
                best = v
                best_id = name
                best_j = j
        out_val[i] = best
        out_id[i] = best_id
        out_pair[i] = best_j


def _reference(sd, Q, clearance=False):
    t = sd._tables
    k = sd.robot._tables
    X = np.ascontiguousarray(sd.robot._expand(np.asarray(Q, dtype=np.float64)))
    N = len(X)
    val, ids, pair = np.empty(N), np.empty(N, dtype=np.int32), np.empty(N, dtype=np.int64)
    static = t["static_clear"] if clearance else t["static"]
    _full_min(
        X, k.order, k.parent, k.jtype, k.qidx, k.origin_R, k.origin_t, k.axis, t["r_link"],
        t["r_kind"], t["r_params"], t["r_R"], t["r_t"], k.verts, t["o_kind"], t["o_params"],
        t["o_R"], t["o_t"], t["o_verts"], t["op_a"], t["op_b"], t["op_id"], t["sp_a"],
        t["sp_b"], t["sp_id"], static[0], static[1], clearance, val, ids, pair,
    )  # fmt: skip
    return val, ids, pair


def _configs(sd, n, seed=0):
    """``n`` uniform configurations and up to ``n`` near-boundary ones (both ends of sign
    brackets bisected 30 times along random segments)."""
    rng = np.random.default_rng(seed)
    lo, hi = sd.lower, sd.upper
    U = rng.uniform(lo, hi, (n, sd.dof))
    A = rng.uniform(lo, hi, (3 * n, sd.dof))
    B = rng.uniform(lo, hi, (3 * n, sd.dof))
    sa = sd(A)[0] > 0
    m = sa != (sd(B)[0] > 0)
    a, b, sa = A[m][: n // 2], B[m][: n // 2], sa[m][: n // 2]
    for _ in range(30):
        mid = 0.5 * (a + b)
        same = (sd(mid)[0] > 0) == sa
        a = np.where(same[:, None], mid, a)
        b = np.where(same[:, None], b, mid)
    return U, np.concatenate([a, b])


def _check(sd, n, label):
    U, near = _configs(sd, n)
    # (a model in collision everywhere, e.g. the paper's zero-size placeholders with
    # self-collision on, has no near set)
    for tag, Q in (("uniform", U), ("near", near)):
        if len(Q) == 0:
            continue
        for threads_batch in (Q, Q[:500]):  # the parallel build, and the serial-sized path
            v, i, p = sd.sdf_with_pairs(threads_batch)
            rv, ri, rp = _reference(sd, threads_batch)
            bad = np.flatnonzero((v != rv) | (i != ri) | (p != rp))
            assert bad.size == 0, (
                f"{label} {tag}: {bad.size}/{len(v)} configurations differ from the full "
                f"evaluation, e.g. q={threads_batch[bad[0]].tolist()}: kernel "
                f"({v[bad[0]]!r}, {i[bad[0]]}, {p[bad[0]]}) vs full "
                f"({rv[bad[0]]!r}, {ri[bad[0]]}, {rp[bad[0]]})"
            )
        cv, ci = sd.clearance_bound(Q)
        rcv, rci, _ = _reference(sd, Q, clearance=True)
        bad = np.flatnonzero((cv != rcv) | (ci != rci))
        assert bad.size == 0, (
            f"{label} {tag}: clearance differs at {bad.size} configurations, e.g. "
            f"{cv[bad[0]]!r} vs {rcv[bad[0]]!r}"
        )
        if tag == "near":
            # the near set straddles the boundary: both signs present
            assert np.any(v > 0) and np.any(v <= 0), f"{label}: near set not near"


@pytest.mark.parametrize("name", PAPER + UR5)
def test_culled_kernel_equals_full_evaluation_builtin(name):
    sc = load_scenario(name)
    assert np.any(sc.sdf(_configs(sc.sdf, 200)[1])[0] > 0), f"{name}: no near set"
    _check(sc.sdf, 3000, name)
    if not sc.sdf.self_collision:
        _check(sc.with_model(self_collision=True).sdf, 1500, f"{name} + self-collision")


def _erd(name):
    try:
        return load_scenario(str(ERD / f"{name}.yaml"))
    except InputError as exc:  # example-robot-data or trimesh absent
        pytest.skip(f"{name}: {exc}")


@pytest.mark.parametrize("name", ["erd-ur5-post", "erd-panda-post"])
def test_culled_kernel_equals_full_evaluation_example_robot_data(name):
    sc = _erd(name)
    _check(sc.sdf, 1500, name)


def test_removed_and_allowed_models_equal_full_evaluation():
    sd = load_scenario("ur5-cabinet").sdf
    for model in (sd.without(["table", "front_left"]), sd.without(sd.scene.names)):
        _check(model, 800, f"ur5-cabinet without {sorted(model.removed)}")


@njit(cache=False)
def _above_vs_full(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, bounds, clearance, out):
    for i in range(Ra.shape[0]):
        out[i, 0] = pair_value(
            ka, pa, Ra[i], ta[i], Va, kb, pb, Rb[i], tb[i], Vb, math.inf, clearance
        )
        out[i, 1] = pair_value(
            ka, pa, Ra[i], ta[i], Va, kb, pb, Rb[i], tb[i], Vb, bounds[i], clearance
        )


def _rotations(rng, n):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


@pytest.mark.parametrize("clearance", [False, True])
@pytest.mark.parametrize(
    "kinds",
    [(CYLINDER, BOX), (CYLINDER, CYLINDER), (CAPSULE, CYLINDER), (CONVEX, BOX), (BOX, BOX)],
)
def test_early_exit_is_exact_below_the_bound_and_above_it_otherwise(kinds, clearance):
    """``pair_value(..., bound)``: the full value whenever that is <= bound (bit-identical),
    else some value > bound, and then the full value is > bound too (GJK / EPA / SAT stops)."""
    rng = np.random.default_rng(7)
    n = 4000
    params = {
        CYLINDER: np.array([0.05, 0.08, 0.0, 0.0]),
        CAPSULE: np.array([0.04, 0.1, 0.0, 0.0]),
        BOX: np.array([0.1, 0.03, 0.07, 0.0]),
    }
    hull = rng.normal(size=(40, 3)) * [0.08, 0.05, 0.12]
    ka, kb = kinds
    Va = hull if ka == CONVEX else np.empty((0, 3))
    pa = np.array([0.0, len(hull), np.linalg.norm(hull, axis=1).max(), 0.0])
    pa = pa if ka == CONVEX else params[ka]
    pb = params[kb]
    Ra, Rb = _rotations(rng, n), _rotations(rng, n)
    ta = rng.uniform(-0.2, 0.2, (n, 3))
    tb = np.zeros((n, 3))
    out = np.empty((n, 2))
    full = np.empty((n, 2))
    _above_vs_full(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, np.empty((0, 3)), np.full(n, np.inf),
                   clearance, full)  # fmt: skip
    v = full[:, 0]
    assert np.any(v < 0) and np.any(v > 0)
    # bounds near the values (both sides), and far below / above them
    bounds = v + rng.choice([-1e-3, -1e-7, 0.0, 1e-7, 1e-3, -0.1, 0.1], size=n)
    _above_vs_full(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, np.empty((0, 3)), bounds, clearance,
                   out)  # fmt: skip
    assert np.array_equal(out[:, 0], v)
    below = v <= bounds
    assert np.array_equal(out[below, 1], v[below]), "a value at or below the bound changed"
    assert np.all(out[~below, 1] > bounds[~below]), "an early exit at or below the bound"
    assert np.any(out[~below, 1] != v[~below]) or ka == CONVEX  # early exits do happen
