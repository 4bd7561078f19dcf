"""The pair kernels: one dispatch for every (kind, kind) pair, for tracing (separation) and for
certifying paths (clearance), and their batched NumPy front ends."""

from __future__ import annotations

import numpy as np
from numba import njit

from nopath.geometry.closed_form import _capsule_box, _capsule_capsule, _halfspace_gap, _sphere_vs
from nopath.geometry.gjk import _gjk_bounds, _gjk_separation
from nopath.geometry.kinds import BOX, CAPSULE, CYLINDER, HALFSPACE, KIND_NAMES, SPHERE
from nopath.geometry.sat import _box_box, _box_box_above


@njit(cache=True, fastmath=False)
def pair_separation(ka, pa, Ra, ta, kb, pb, Rb, tb):
    """Signed separation of two primitives: > 0 iff apart, 0 at contact, < 0 iff interpenetrating.

    ka, kb: kind codes; pa, pb: float64 (4,) params; Ra, Rb: (3, 3) rotations (columns = local
    axes in world); ta, tb: (3,) translations. Symmetric in the argument order (the pair is put in
    kind order first). Never NaN for finite inputs. See the module docstring for the method and
    guarantee of each pair.
    """
    if ka > kb:
        # re-dispatch rather than swap locals: the two poses may have different array layouts
        return _pair_ordered(kb, pb, Rb, tb, ka, pa, Ra, ta, False)
    return _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, False)


@njit(cache=True, fastmath=False, inline="always")
def pair_separation_above(ka, pa, Ra, ta, kb, pb, Rb, tb, bound):
    """:func:`pair_separation`, or some value ``> bound`` when the pair's value is above it.

    For a caller that only needs the pair's value when it is at most ``bound`` (a running
    minimum): whenever the exact value is ``<= bound`` it is returned, bit-identical to
    :func:`pair_separation`; otherwise the result may be any number ``> bound``. Box-box stops at
    the first separating-axis gap above ``bound``; the other pairs are evaluated in full.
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
    box-cylinder, cylinder-cylinder) differ inside GJK's undecided band: there the separation is
    an upper bound (it errs toward "apart", right for tracing C_obs) while the clearance is the
    proven lower bound max(L, EPA's separating-plane bound) - radii, then ``<= 0`` (see
    :func:`_gjk_separation`). Use it to certify a path's clearance.

    The guarantee is up to floating-point rounding of the poses and support points; a caller
    certifying a clearance subtracts :data:`nopath.tolerances.CLEARANCE_ROUNDING_M`.
    """
    if ka > kb:
        return _pair_ordered(kb, pb, Rb, tb, ka, pa, Ra, ta, True)
    return _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, True)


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
    if ka > kb:
        return _pair_ordered(kb, pb, Rb, tb, ka, pa, Ra, ta, clearance)
    return _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance)


@njit(cache=True, fastmath=False)
def _pair_ordered(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance):
    """pair_separation (``clearance`` False) or pair_clearance (True) for ka <= kb."""
    if ka == SPHERE:
        return _sphere_vs(pa, ta, kb, pb, Rb, tb)
    if kb == HALFSPACE:
        return _halfspace_gap(ka, pa, Ra, ta, Rb, tb)
    if ka == CAPSULE:
        if kb == CAPSULE:
            return _capsule_capsule(pa, Ra, ta, pb, Rb, tb)
        if kb == BOX:
            return _capsule_box(pa, Ra, ta, pb, Rb, tb)
        return _gjk_separation(CAPSULE, pa, Ra, ta, kb, pb, Rb, tb, pa[0], clearance)
    if ka == BOX and kb == BOX:
        return _box_box(pa, Ra, ta, pb, Rb, tb)
    # box-cylinder, cylinder-cylinder
    return _gjk_separation(ka, pa, Ra, ta, kb, pb, Rb, tb, 0.0, clearance)


@njit(cache=True, fastmath=False)
def _pair_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out, clearance):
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
        if clearance:
            out[i] = pair_clearance(ka, pa, a, u, kb, pb, b, w)
        else:
            out[i] = pair_separation(ka, pa, a, u, kb, pb, b, w)


def _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, clearance: bool) -> np.ndarray:
    pa = np.ascontiguousarray(pa, dtype=np.float64).reshape(4)
    pb = np.ascontiguousarray(pb, dtype=np.float64).reshape(4)
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    sizes = {a.shape[0] for a in (Ra, Rb, ta, tb)} - {1}
    if len(sizes) > 1:
        raise ValueError(f"inconsistent batch sizes {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    out = np.empty(n, dtype=np.float64)
    _pair_batch(int(ka), pa, Ra, ta, int(kb), pb, Rb, tb, out, bool(clearance))
    return out


def separation(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """Batched :func:`pair_separation` for NumPy callers (tests, benchmarks).

    Ra, Rb: (N, 3, 3) or (3, 3); ta, tb: (N, 3) or (3,); params (4,). Returns (N,) float64.
    """
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, False)


def clearance(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """Batched :func:`pair_clearance` (arguments as :func:`separation`). Returns (N,) float64."""
    return _batched(ka, pa, Ra, ta, kb, pb, Rb, tb, True)


@njit(cache=True, fastmath=False)
def _gjk_direction_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out):
    W = np.empty((4, 3))
    rs = pa[0] if ka == CAPSULE else 0.0
    for i in range(out.shape[0]):
        _, u, _, _, _, _, _ = _gjk_bounds(ka, pa, Ra[i], ta[i], kb, pb, Rb[i], tb[i], rs, W)
        out[i, 0] = u[0]
        out[i, 1] = u[1]
        out[i, 2] = u[2]


def _gjk_lower_bound_directions(ka, pa, Ra, ta, kb, pb, Rb, tb) -> np.ndarray:
    """For tests and diagnostics: per pose, the unit direction u, from solid A to solid B (the
    argument order), along which GJK proved its lower bound for a GJK pair (capsule-cylinder,
    box-cylinder, cylinder-cylinder; ValueError otherwise). The bound is
    ``min_{y in B} u.y - max_{x in A} u.x``, so anyone with support functions can check a
    positive :func:`pair_clearance` (when it came from GJK rather than EPA) independently.

    Ra, Rb: (N, 3, 3); ta, tb: (N, 3); params (4,). Returns (N, 3) float64.
    """
    ka = int(ka)
    kb = int(kb)
    flip = ka > kb
    if flip:
        ka, pa, Ra, ta, kb, pb, Rb, tb = kb, pb, Rb, tb, ka, pa, Ra, ta
    if not ((ka == CAPSULE and kb == CYLINDER) or (ka in (BOX, CYLINDER) and kb == CYLINDER)):
        raise ValueError(f"not a GJK pair: {KIND_NAMES[ka]}-{KIND_NAMES[kb]}")
    pa = np.ascontiguousarray(pa, dtype=np.float64).reshape(4)
    pb = np.ascontiguousarray(pb, dtype=np.float64).reshape(4)
    Ra = np.ascontiguousarray(Ra, dtype=np.float64).reshape(-1, 3, 3)
    Rb = np.ascontiguousarray(Rb, dtype=np.float64).reshape(-1, 3, 3)
    ta = np.ascontiguousarray(ta, dtype=np.float64).reshape(-1, 3)
    tb = np.ascontiguousarray(tb, dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(Ra), 3))
    _gjk_direction_batch(ka, pa, Ra, ta, kb, pb, Rb, tb, out)
    # D = A - B in kind order lies in {x : v.x >= lower |v|}: B is beyond A along -v
    nrm = np.linalg.norm(out, axis=1, keepdims=True)
    u = -out / np.where(nrm > 0, nrm, 1.0)
    return -u if flip else u
