"""The pair kernels: one dispatch for every (kind, kind) pair, for tracing (separation) and for
certifying paths (clearance), and their batched NumPy front ends."""

from __future__ import annotations

import numpy as np
from numba import njit

from nopath.geometry.closed_form import _capsule_box, _capsule_capsule, _halfspace_convex
from nopath.geometry.gjk import _gjk_bounds, _gjk_separation
from nopath.geometry.kinds import (
    BOX,
    CAPSULE,
    CONVEX,
    HALFSPACE,
    KIND_NAMES,
    NO_VERTICES,
    SPHERE,
    has_point_distance,
)
from nopath.geometry.kinds import halfspace_gap as _halfspace_gap
from nopath.geometry.kinds import sphere_vs as _sphere_vs
from nopath.geometry.sat import _box_box, _box_box_above


@njit(cache=True, fastmath=False)
def pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb):
    """Signed separation of two primitives: > 0 iff apart, 0 at contact, < 0 iff interpenetrating.

    ka, kb: kind codes; pa, pb: float64 (4,) params; Ra, Rb: (3, 3) rotations (columns = local
    axes in world); ta, tb: (3,) translations. Symmetric in the argument order (the pair is put in
    kind order first). Never NaN for finite inputs of the primitive kinds; a CONVEX solid needs
    its vertex table (:func:`pair_value`), and gives NaN here. See the module docstring for the
    method and guarantee of each pair.
    """
    if ka == CONVEX or kb == CONVEX:
        return np.nan
    V = np.empty((0, 3))
    return pair_value(ka, pa, Ra, ta, V, kb, pb, Rb, tb, V, np.inf, False)


@njit(cache=True, fastmath=False, inline="always")
def pair_separation_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound):
    """:func:`pair_separation`, or some value ``> bound`` when the pair's value is above it.

    For a caller that only needs the pair's value when it is at most ``bound`` (a running
    minimum): whenever the exact value is ``<= bound`` it is returned, bit-identical to
    :func:`pair_separation`; otherwise the result may be any number ``> bound``. Box-box stops at
    the first separating-axis gap above ``bound``, the GJK pairs as soon as GJK's lower bound is
    above it (:func:`nopath.geometry.gjk._gjk_separation`); the closed-form pairs are evaluated in
    full.
    """
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    return pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb)


@njit(cache=True, fastmath=False)
def pair_clearance(ka, pa, Ra, ta, kb, pb, Rb, tb):
    """Proven clearance of two primitives: a value ``c > 0`` implies that the solids are apart
    with Euclidean distance ``>= c``; ``c <= 0`` proves nothing (the solids may touch or overlap).

    Same arguments as :func:`pair_separation`, and ``c <= pair_separation(...)`` always. For the
    closed-form pairs and box-box it *is* :func:`pair_separation` (the exact distance, or the
    separating-axis gap, a lower bound when positive). The GJK pairs (capsule-cylinder,
    box-cylinder, cylinder-cylinder, every pair with a convex hull) differ inside GJK's
    undecided band: there the separation is an upper bound (it errs toward "apart", right for
    tracing C_obs) while the clearance is the proven lower bound max(L, EPA's separating-plane
    bound) - radii, then ``<= 0`` (see :func:`_gjk_separation`). Use it to certify a path's
    clearance.

    The guarantee is up to floating-point rounding of the poses and support points; a caller
    certifying a clearance subtracts :data:`nopath.tolerances.CLEARANCE_ROUNDING_M`.
    """
    if ka == CONVEX or kb == CONVEX:
        return np.nan
    V = np.empty((0, 3))
    return pair_value(ka, pa, Ra, ta, V, kb, pb, Rb, tb, V, np.inf, True)


@njit(cache=True, fastmath=False, inline="always")
def pair_clearance_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound):
    """:func:`pair_clearance`, or some value ``> bound`` when the pair's clearance is above it
    (bit-identical to :func:`pair_clearance` whenever that is ``<= bound``; see
    :func:`pair_separation_above`)."""
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    return pair_clearance(ka, pa, Ra, ta, kb, pb, Rb, tb)


@njit(cache=True, fastmath=False, inline="always")
def pair_value_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound, clearance):
    """:func:`pair_separation_above` (``clearance`` False) or :func:`pair_clearance_above`
    (True): one call site for kernels that need either (their code is compiled once)."""
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    if ka == CONVEX or kb == CONVEX:
        return np.nan
    V = np.empty((0, 3))
    return pair_value(ka, pa, Ra, ta, V, kb, pb, Rb, tb, V, bound, clearance)


@njit(cache=True, fastmath=False)
def pair_value(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, bound, clearance):
    """The general pair entry point, convex hulls included: :func:`pair_separation_above`
    (``clearance`` False) or :func:`pair_clearance_above` (True) of solid A (kind, params, pose,
    vertex table ``Va``) and solid B (``Vb``).

    ``Va``, ``Vb``: (M, 3) float64 vertex tables in the solids' local frames; a CONVEX solid's
    params ``[first, count, radius, 0]`` select its rows (the other kinds ignore the tables, so
    an empty (0, 3) array will do). The value and its guarantee are those of
    :func:`pair_separation` / :func:`pair_clearance`; a pair with a CONVEX solid is decided by
    GJK/EPA on the hull's support function (against a halfspace: its lowest vertex), with the
    guarantee of :func:`nopath.geometry.gjk._gjk_separation`. Pass ``bound = inf`` for the
    exact value.
    """
    return pair_value_gjk(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, bound, clearance, True)


@njit(cache=True, fastmath=False)
def pair_value_gjk(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, bound, clearance, gjk):
    """:func:`pair_value`, with GJK/EPA compiled in only where it can be called.

    ``gjk`` True: every pair, as :func:`pair_value`. ``gjk`` None: a kernel built for a model in
    which no pair is :func:`decided_by_gjk` (the caller checks that; see
    :func:`needs_gjk`). Numba prunes the GJK branches at compile time for a None argument,
    so such a kernel never compiles GJK/EPA (most of the first run's compile time), and a GJK
    pair reaching it gets NaN, which no caller takes for a value.
    """
    if ka == BOX and kb == BOX:
        return _box_box_above(pa, Ra, ta, pb, Rb, tb, bound)
    if ka > kb:
        # re-dispatch rather than swap locals: the two poses may have different array layouts
        return _pair_ordered(kb, pb, Rb, tb, Vb, ka, pa, Ra, ta, Va, clearance, bound, gjk)
    return _pair_ordered(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, clearance, bound, gjk)


@njit(cache=True, fastmath=False)
def _pair_ordered(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, clearance, bound, gjk):
    """pair_separation (``clearance`` False) or pair_clearance (True) for ka <= kb; a GJK pair
    may stop early with some value ``> bound`` (:func:`pair_value`); ``gjk`` None: NaN for a
    GJK pair (:func:`pair_value_gjk`)."""
    if kb == CONVEX:
        if ka == HALFSPACE:
            return _halfspace_convex(pb, Rb, tb, Vb, Ra, ta)
        if gjk is None:
            return np.nan
        # sphere and capsule: GJK on their cores (a point, a segment) plus the radius
        rs = pa[0] if (ka == SPHERE or ka == CAPSULE) else 0.0
        return _gjk_separation(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, rs, clearance, bound)
    if ka == SPHERE and has_point_distance(kb):
        return _sphere_vs(pa, ta, kb, pb, Rb, tb)
    if kb == HALFSPACE:
        return _halfspace_gap(ka, pa, Ra, ta, Rb, tb)
    if ka == HALFSPACE:  # a kind whose code is above HALFSPACE's (CONVEX is handled above)
        return _halfspace_gap(kb, pb, Rb, tb, Ra, ta)
    if ka == CAPSULE:
        if kb == CAPSULE:
            return _capsule_capsule(pa, Ra, ta, pb, Rb, tb)
        if kb == BOX:
            return _capsule_box(pa, Ra, ta, pb, Rb, tb)
        if gjk is None:
            return np.nan
        return _gjk_separation(CAPSULE, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, pa[0], clearance, bound)
    if ka == BOX and kb == BOX:
        return _box_box(pa, Ra, ta, pb, Rb, tb)
    if gjk is None:
        return np.nan
    # box-cylinder, cylinder-cylinder, and every pair of a kind without a closed form
    return _gjk_separation(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, 0.0, clearance, bound)


@njit(cache=True, fastmath=False, inline="always")
def decided_by_gjk(ka, kb):
    """True for the pairs :func:`pair_value` decides by GJK/EPA (:func:`_pair_ordered`'s
    routing): a convex hull with anything but a halfspace, a cylinder with anything but a
    sphere or a halfspace, and every pair of a kind without a closed form with anything but a
    halfspace."""
    lo = min(ka, kb)
    hi = max(ka, kb)
    if lo == HALFSPACE or hi == HALFSPACE:
        return False
    if hi == CONVEX:
        return True
    if lo == SPHERE and has_point_distance(hi):
        return False
    if lo == CAPSULE and (hi == CAPSULE or hi == BOX):
        return False
    return not (lo == BOX and hi == BOX)


def needs_gjk(kinds_a, kinds_b) -> bool:
    """True when some pair ``(kinds_a[j], kinds_b[j])`` (int arrays of kind codes) is
    :func:`decided_by_gjk`: a kernel for these pairs must compile GJK/EPA (``gjk=True`` in
    :func:`pair_value_gjk`); False when none is, and ``gjk=None`` is exact."""
    return any(bool(decided_by_gjk(int(a), int(b))) for a, b in zip(kinds_a, kinds_b, strict=True))


@njit(cache=True, fastmath=False)
def _pair_batch(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, out, clearance):
    n = out.shape[0]
    ia = Ra.shape[0] > 1
    ib = Rb.shape[0] > 1
    ja = ta.shape[0] > 1
    jb = tb.shape[0] > 1
    for i in range(n):
        a = Ra[i if ia else 0]
        b = Rb[i if ib else 0]
        u = ta[i if ja else 0]
        w = tb[i if jb else 0]
        out[i] = pair_value(ka, pa, a, u, Va, kb, pb, b, w, Vb, np.inf, clearance)


def _vertex_table(kind, params, vertices, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(params, table) of one side of a batched call: a CONVEX solid's vertices (n, 3) become
    its table with params ``[0, n, radius, 0]`` (``params`` is then ignored)."""
    if int(kind) != CONVEX:
        if vertices is not None:
            raise ValueError(f"vertices_{side} given for a {KIND_NAMES[int(kind)]}")
        return np.ascontiguousarray(params, dtype=np.float64).reshape(4), NO_VERTICES.copy()
    if vertices is None:
        raise ValueError(f"a convex solid needs vertices_{side} (n, 3)")
    V = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    if len(V) == 0 or not np.all(np.isfinite(V)):
        raise ValueError(f"vertices_{side} must be a non-empty finite (n, 3) array")
    radius = float(np.sqrt(np.max(np.einsum("ij,ij->i", V, V))))
    return np.array([0.0, len(V), radius, 0.0]), V


def _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance: bool, va, vb) -> np.ndarray:
    pa, Va = _vertex_table(ka, pa, va, "a")
    pb, Vb = _vertex_table(kb, pb, vb, "b")
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    sizes = {a.shape[0] for a in (Ra, Rb, ta, tb)} - {1}
    if len(sizes) > 1:
        raise ValueError(f"inconsistent batch sizes {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    out = np.empty(n, dtype=np.float64)
    _pair_batch(int(ka), pa, Ra, ta, Va, int(kb), pb, Rb, tb, Vb, out, bool(clearance))
    return out


def separation(ka, pa, Ra, ta, kb, pb, Rb, tb, *, vertices_a=None, vertices_b=None) -> np.ndarray:
    """Batched :func:`pair_separation` for NumPy callers (tests, benchmarks).

    Ra, Rb: (N, 3, 3) or (3, 3); ta, tb: (N, 3) or (3,); params (4,). A CONVEX side takes its
    hull's points ``vertices_a`` / ``vertices_b`` (n, 3), local frame (its params are then
    ignored). Returns (N,) float64.
    """
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, False, vertices_a, vertices_b)


def clearance(ka, pa, Ra, ta, kb, pb, Rb, tb, *, vertices_a=None, vertices_b=None) -> np.ndarray:
    """Batched :func:`pair_clearance` (arguments as :func:`separation`). Returns (N,) float64."""
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, True, vertices_a, vertices_b)


@njit(cache=True, fastmath=False)
def _gjk_direction_batch(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, out):
    W = np.empty((4, 3))
    rs = pa[0] if (ka == CAPSULE or ka == SPHERE) else 0.0
    for i in range(out.shape[0]):
        _, u, _, _, _, _, _ = _gjk_bounds(
            ka, pa, Ra[i], ta[i], Va, kb, pb, Rb[i], tb[i], Vb, rs, W, np.inf
        )
        out[i, 0] = u[0]
        out[i, 1] = u[1]
        out[i, 2] = u[2]


def _gjk_lower_bound_directions(
    ka, pa, Ra, ta, kb, pb, Rb, tb, *, vertices_a=None, vertices_b=None
) -> np.ndarray:
    """For tests and diagnostics: per pose, the unit direction u, from solid A to solid B (the
    argument order), along which GJK proved its lower bound for a GJK pair (capsule-cylinder,
    box-cylinder, cylinder-cylinder, and a convex hull against anything but a halfspace;
    ValueError otherwise). The bound is ``min_{y in B} u.y - max_{x in A} u.x``, so anyone with
    support functions can check a positive :func:`pair_clearance` (when it came from GJK rather
    than EPA) independently.

    Ra, Rb: (N, 3, 3); ta, tb: (N, 3); params (4,) (vertices as :func:`separation`). Returns
    (N, 3) float64.
    """
    ka = int(ka)
    kb = int(kb)
    pa, Va = _vertex_table(ka, pa, vertices_a, "a")
    pb, Vb = _vertex_table(kb, pb, vertices_b, "b")
    flip = ka > kb
    if flip:
        ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb = kb, pb, Rb, tb, Vb, ka, pa, Ra, ta, Va
    if not decided_by_gjk(ka, kb):
        raise ValueError(f"not a GJK pair: {KIND_NAMES[ka]}-{KIND_NAMES[kb]}")
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(Ra), 3))
    _gjk_direction_batch(ka, pa, Ra, ta, Va, kb, pb, Rb, tb, Vb, out)
    # D = A - B in kind order lies in {x : v.x >= lower |v|}: B is beyond A along -v
    nrm = np.linalg.norm(out, axis=1, keepdims=True)
    u = -out / np.where(nrm > 0, nrm, 1.0)
    return -u if flip else u
