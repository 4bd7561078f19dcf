"""Signed separation of two convex primitives (robot link geometry against obstacles).

The configuration-space function ``sdf(q)`` is a minimum of the pair values computed here, and a
certificate of infeasibility is only as true as their **sign** (``docs/architecture.md`` §3).
Every pair function therefore returns a continuous value that is ``> 0`` iff the solids are apart,
``0`` at contact and ``< 0`` iff they interpenetrate; where it can only bound the truth it errs
toward "apart".

Rooms: :mod:`~nopath.geometry.kinds` (codes, bounding radii), :mod:`~nopath.geometry.closed_form`,
:mod:`~nopath.geometry.sat` (box-box), :mod:`~nopath.geometry.gjk` (GJK/EPA) and
:mod:`~nopath.geometry.pairs` (the dispatch and its batched NumPy front ends).

Primitives (``kind`` code, ``params`` float64 (4,), in the primitive's local frame):

* ``SPHERE``    ``[r, 0, 0, 0]``
* ``CAPSULE``   ``[r, half_length, 0, 0]``  -- segment along local z, -half_length..+half_length
* ``BOX``       ``[hx, hy, hz, 0]``         -- HALF extents
* ``CYLINDER``  ``[r, half_height, 0, 0]``  -- axis local z
* ``HALFSPACE`` ``[0, 0, 0, 0]``            -- solid ``{local z <= 0}``, outward normal local +z
* ``CONVEX``    ``[first, count, radius, 0]`` -- the convex hull of rows ``first .. first +
  count - 1`` of a vertex table (M, 3) passed beside the params (local frame); ``radius`` >= the
  largest vertex norm (a mesh link's hull, see :mod:`nopath.model.meshes`)

A pose is a rotation ``R`` (3, 3) whose columns are the local axes in world coordinates, and a
translation ``t`` (3,).

Method per pair (argument order does not matter; the pair is put in kind order first):

* exact Euclidean distance (exact signed distance where noted) in closed form:
  sphere-{sphere, capsule, box, cylinder, halfspace} (point-to-solid signed distance minus r),
  capsule-capsule (segment-segment distance), capsule-box (minimum over the segment of the
  point-box signed distance, a convex 1-D function minimised by exact enumeration of its
  pieces), and every pair with a halfspace (support function of the solid along the normal,
  which is also the exact penetration depth);
* box-box: separating-axis test on the 15 axes (value = the largest gap, a lower bound of the
  distance when apart; minus the penetration along the best axis when overlapping). Sign exact.
* capsule-cylinder, box-cylinder, cylinder-cylinder: GJK on exact support functions (see
  :func:`_gjk_separation` for the guarantee);
* a convex hull against anything: GJK/EPA on the hull's support function (its vertex of largest
  projection, by enumeration: exact) with the same guarantee; against a halfspace, the height of
  its lowest vertex (exact).

The entry points of the primitive kinds take (kind, params, pose) per side; :func:`pair_value`,
the one kernels call, also takes each side's vertex table (a CONVEX solid needs it; the other
kinds ignore it) and a bound (see :func:`pair_separation_above`). Two entry points share these
methods. :func:`pair_separation` is the value for tracing C_obs:
where GJK leaves the sign undecided (a band of width <= GJK_TOL + GJK_REL_TOL*|value| when it
converges) it errs toward "apart", so a traced obstacle is truly an obstacle.
:func:`pair_clearance` is the value for certifying a path: ``c > 0`` implies the solids are apart
by at least ``c`` (the exact distance for the closed-form pairs, the SAT gap for box-box, the
proven GJK/EPA lower bound for the GJK pairs), and ``c <= pair_separation`` everywhere; the
rounding allowance :data:`nopath.tolerances.CLEARANCE_ROUNDING_M` is the caller's to subtract.

All functions are ``@njit(cache=True)`` and allocate at most a few tiny fixed-size arrays; they are
meant to be called from a ``prange`` loop of another kernel.
"""

from nopath.geometry.closed_form import sphere_box_sd
from nopath.geometry.kinds import (
    BOX,
    CAPSULE,
    CONVEX,
    CYLINDER,
    HALFSPACE,
    KIND_NAMES,
    NO_VERTICES,
    SPHERE,
    bounding_radius,
)
from nopath.geometry.pairs import (
    _gjk_lower_bound_directions,  # noqa: F401  (tests: an independent check of GJK bounds)
    clearance,
    pair_clearance,
    pair_clearance_above,
    pair_separation,
    pair_separation_above,
    pair_value,
    pair_value_above,
    separation,
)
from nopath.geometry.sat import box_box_sat

__all__ = [
    "BOX",
    "CAPSULE",
    "CONVEX",
    "CYLINDER",
    "HALFSPACE",
    "KIND_NAMES",
    "NO_VERTICES",
    "SPHERE",
    "bounding_radius",
    "box_box_sat",
    "clearance",
    "pair_clearance",
    "pair_clearance_above",
    "pair_separation",
    "pair_separation_above",
    "pair_value",
    "pair_value_above",
    "separation",
    "sphere_box_sd",
]
