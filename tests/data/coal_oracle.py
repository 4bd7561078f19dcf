"""The coal oracle of the geometry tests, run in a fresh interpreter per batch of queries.

Why a subprocess: coal is not a pure function within a process. Measured with coal 3.0.3: after
one earlier ``coal.distance`` query of a capsule-box pair at a rotated pose, most later
box-cylinder distances (1789 and 1803 of 2000 in two measurements) differ from a fresh process's
in the last bits, EPA normals on penetrating poses differ completely and EPA failures
(``-DBL_MAX``) appear or vanish -- for the rest of the process (repeating a query in that state
gives the same answer, and so does shuffling the queries of one pair; the floating-point
environment is unchanged). The tests build near-contact poses from coal's witness normals, so both
the pose set and the oracle values of a pair depended on which pairs had run before it in the
pytest process. Our own kernels are pure (same poses, bit-identical values in any process).

Here every batch is evaluated by ``python coal_oracle.py IN.npz OUT.npz`` in a new interpreter
that imports only NumPy and coal (not nopath, not pytest) and runs the rows in their order: a
batch's answer is a function of the batch alone, whatever ran before in the caller.

Batch (``coal_batch``): per row i, shapes ``(kind_a[i], params_a[i])`` and ``(kind_b[i],
params_b[i])`` (nopath's kind codes and half-size params, mapped to coal's full sizes here) at
poses ``(Ra[i], ta[i])``, ``(Rb[i], tb[i])``. Rows with a finite ``target[i]`` are first moved:
B is translated along coal's witness normal by ``target - d`` so that the separation becomes
the target (near-contact construction), then evaluated again. A ``convex`` side is the convex
hull of the batch's ``points_a`` / ``points_b`` ((n, 3), local frame, one hull per side and
batch), built by ``coal.Convex.convexHull`` (coal's own qhull call, not nopath's hull).
Returned per row: the final
``tb``, signed distance ``d`` (coal returns ``-DBL_MAX`` when its GJK/EPA fails), ``normal``
(object 1 -> 2), nearest points ``p1``, ``p2`` and the ``coal.collide`` flag ``hit``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

#: nopath kind names (geometry.KIND_NAMES) in code order; the caller passes its own list and the
#: worker maps by name, so the codes are never duplicated here.
_FIELDS = ("kind_a", "params_a", "Ra", "ta", "kind_b", "params_b", "Rb", "tb", "target")


def coal_batch(
    kind_a,
    params_a,
    Ra,
    ta,
    kind_b,
    params_b,
    Rb,
    tb,
    *,
    kind_names,
    tol,
    max_iter,
    target=None,
    points_a=None,
    points_b=None,
) -> dict[str, np.ndarray]:
    """Evaluate a batch with coal in a fresh interpreter (see the module docstring).

    Kinds may be scalars or (N,), params (4,) or (N, 4), rotations (3, 3) or (N, 3, 3),
    translations (3,) or (N, 3), target None or (N,) (NaN = not moved).
    """
    Ra = np.asarray(Ra, float).reshape(-1, 3, 3)
    Rb = np.asarray(Rb, float).reshape(-1, 3, 3)
    ta = np.asarray(ta, float).reshape(-1, 3)
    tb = np.asarray(tb, float).reshape(-1, 3)
    n = max(len(Ra), len(Rb), len(ta), len(tb))
    arrays = {
        "kind_a": np.broadcast_to(np.asarray(kind_a, np.int64), (n,)),
        "params_a": np.broadcast_to(np.asarray(params_a, float), (n, 4)),
        "Ra": np.broadcast_to(Ra, (n, 3, 3)),
        "ta": np.broadcast_to(ta, (n, 3)),
        "kind_b": np.broadcast_to(np.asarray(kind_b, np.int64), (n,)),
        "params_b": np.broadcast_to(np.asarray(params_b, float), (n, 4)),
        "Rb": np.broadcast_to(Rb, (n, 3, 3)),
        "tb": np.broadcast_to(tb, (n, 3)),
        "target": np.full(n, np.nan) if target is None else np.asarray(target, float),
    }
    with tempfile.TemporaryDirectory() as tmp:
        inp = Path(tmp) / "in.npz"
        out = Path(tmp) / "out.npz"
        np.savez(
            inp,
            **{k: np.ascontiguousarray(v) for k, v in arrays.items()},
            kind_names=np.array(kind_names),
            points_a=np.empty((0, 3)) if points_a is None else np.asarray(points_a, float),
            points_b=np.empty((0, 3)) if points_b is None else np.asarray(points_b, float),
            tol=float(tol),
            max_iter=int(max_iter),
        )
        # a clean interpreter: no PYTHONPATH (the worker needs only numpy and coal), fixed hash
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        env["PYTHONHASHSEED"] = "0"
        proc = subprocess.run(
            [sys.executable, str(Path(__file__).resolve()), str(inp), str(out)],
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
        if proc.returncode != 0:
            raise RuntimeError(f"coal oracle failed ({proc.returncode}):\n{proc.stderr}")
        with np.load(out) as f:
            return {k: f[k] for k in f.files}


# ---------------------------------------------------------------------- worker side


def _shape(coal, name, p, points=None):
    if name == "convex":
        v = coal.StdVec_Vec3s()
        for x in points:
            v.append(np.asarray(x, dtype=float))
        return coal.Convex.convexHull(v, False, None)
    if name == "sphere":
        return coal.Sphere(p[0])
    if name == "capsule":
        return coal.Capsule(p[0], 2 * p[1])
    if name == "box":
        return coal.Box(2 * p[0], 2 * p[1], 2 * p[2])
    if name == "cylinder":
        return coal.Cylinder(p[0], 2 * p[1])
    if name == "halfspace":  # {local z <= 0}
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    raise ValueError(name)


def _main(inp: str, out: str) -> None:
    import coal

    with np.load(inp) as f:
        a = {k: f[k] for k in f.files}
    names = [str(x) for x in a["kind_names"]]
    tol = float(a["tol"])
    max_iter = int(a["max_iter"])
    dreq = coal.DistanceRequest()
    dreq.enable_signed_distance = True
    creq = coal.CollisionRequest()
    for req in (dreq, creq):
        req.gjk_tolerance = tol
        req.epa_tolerance = tol
        req.gjk_max_iterations = max_iter
        req.epa_max_iterations = max_iter
    cache: dict = {}

    def shape(kind, p, side):
        key = (side, int(kind), *map(float, p))
        if key not in cache:
            cache[key] = _shape(coal, names[int(kind)], p, a[f"points_{side}"])
        return cache[key]

    n = len(a["kind_a"])
    tb = a["tb"].copy()
    d = np.empty(n)
    normal = np.empty((n, 3))
    p1 = np.empty((n, 3))
    p2 = np.empty((n, 3))
    hit = np.zeros(n, dtype=bool)
    moved = np.isfinite(a["target"])

    def evaluate(i, collide):
        ga = shape(a["kind_a"][i], a["params_a"][i], "a")
        gb = shape(a["kind_b"][i], a["params_b"][i], "b")
        T1 = coal.Transform3s(a["Ra"][i], a["ta"][i])
        T2 = coal.Transform3s(a["Rb"][i], tb[i])
        dres = coal.DistanceResult()
        d[i] = coal.distance(ga, T1, gb, T2, dreq, dres)
        normal[i] = dres.normal
        p1[i] = dres.getNearestPoint1()
        p2[i] = dres.getNearestPoint2()
        if collide:
            cres = coal.CollisionResult()
            coal.collide(ga, T1, gb, T2, creq, cres)
            hit[i] = cres.isCollision()

    # pass 1: every row in order (rows to be moved need only their distance and normal)
    for i in range(n):
        evaluate(i, collide=not moved[i])
    # pass 2: move B along the witness normal onto the target separation, evaluate again
    for i in np.flatnonzero(moved):
        ok = abs(d[i]) < 1e300 and np.all(np.isfinite(normal[i]))  # -DBL_MAX: coal failed
        if ok:
            tb[i] = tb[i] + (a["target"][i] - d[i]) * normal[i]
        evaluate(i, collide=True)
    np.savez(out, tb=tb, d=d, normal=normal, p1=p1, p2=p2, hit=hit)


if __name__ == "__main__":
    _main(sys.argv[1], sys.argv[2])
