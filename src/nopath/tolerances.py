"""Numerical tolerances, kept in one place.

Every tolerance the package uses lives here, with the reason for its value, so that a change
of tolerance is a visible, reviewable change.
"""

#: Rotation matrices read from files must be orthonormal to this (max abs of R^T R - I).
ROTATION_ORTHONORMAL_TOL = 1e-6

#: Unit quaternions read from files are normalised; a norm further than this from 1 is an error.
QUATERNION_NORM_TOL = 1e-3

#: GJK stops when the duality gap (upper minus lower distance bound) falls below this (metres).
#: Sign decisions are exact outside this band: a pair closer than it is reported as touching
#: (value in [0, GJK_TOL]) only when GJK has proven separation.
GJK_TOL = 1e-12

#: Maximum GJK / support-function iterations before the conservative fallback is used.
GJK_MAX_ITERS = 128
#: GJK restarts its simplex from the current closest point when a step makes no progress
#: (rounding on a sliver simplex next to the origin: about a quarter of the near-contact
#: box-cylinder and cylinder-cylinder poses); at most this many times per call. Each restart
#: costs at least one support query (within GJK_MAX_ITERS), and a restart that again makes no
#: progress ends the loop, so this only bounds a case that keeps stalling after progress.
#: Measured over 600,000 near-contact GJK-pair poses: 9 restarts or fewer but for 2 poses, which
#: reached 10 with their duality gap already ~1e-12 m.
GJK_MAX_RESTARTS = 10

#: GJK also stops when the duality gap is below this fraction of the current separation: far
#: from contact only the value (not the sign) is at stake, and 1e-9 relative is plenty for the
#: tracer's interpolation. Near contact the absolute GJK_TOL governs.
GJK_REL_TOL = 1e-9
#: A 2x2 / 3x3 barycentric system whose determinant is below this fraction of the product of the
#: edge lengths squared is treated as degenerate (the simplex is reduced via its faces instead).
SIMPLEX_DEGENERATE_REL = 1e-14
#: Cross-product SAT axes with squared length below this are skipped (edges parallel to machine
#: precision; the face axes are then complete).
SAT_AXIS_MIN_SQ = 1e-200
#: EPA stops when the support point along the nearest face's normal is within this (absolute,
#: metres) plus EPA_REL_TOL x depth of the face: the depth is then known to that accuracy. Only
#: the magnitude of a negative value depends on it, never the sign.
EPA_TOL = 1e-9
EPA_REL_TOL = 1e-6

# ---------------------------------------------------------------------- C-space kernel culling
#: The sdf kernel's cull bounds use bounding radii inflated by this factor (and by
#: CULL_RADIUS_ABS_M): a bound computed in floating point must not exceed the exact pair value
#: through rounding in its few products, or a pair slightly below the minimum could be skipped
#: (a sign error when both are next to zero). Inflating a radius only weakens the bound (more
#: pairs evaluated), never the result.
CULL_RADIUS_REL = 1e-9
#: Absolute part of the cull-radius inflation (metres); covers rounding at poses up to ~1 km
#: from the origin.
CULL_RADIUS_ABS_M = 1e-12
#: A cull bound is a lower bound of the solids' signed distance, but a pair decided by GJK
#: (:func:`nopath.geometry.gjk._gjk_separation`) returns, when apart, GJK's own lower bound L:
#: within its stopping gap (GJK_TOL + GJK_REL_TOL x value) below the distance when it converges,
#: and within the measured stall band (<= 1.3e-8 m, tests/test_geometry.py) when it stalls.
#: The sdf kernel therefore lowers the bound of every pair with a cylinder or a convex hull by
#: this (metres) plus CULL_GJK_MARGIN_REL x |bound| before skipping it: ~10^5 x the stopping gap,
#: ~8x the stall band. A larger margin only evaluates a few more pairs, never changes a result.
CULL_GJK_MARGIN_ABS_M = 1e-7
CULL_GJK_MARGIN_REL = 1e-7
#: GJK called with a running minimum ``bound`` (``pair_value``) stops as soon as its lower
#: bound L of the core distance proves the pair's value above ``bound + this`` (metres): every
#: value GJK/EPA could return later is >= L - radii up to rounding (see ``_gjk_separation``),
#: which this absorbs many times over.
GJK_ABOVE_MARGIN_M = 1e-9

# ---------------------------------------------------------------------- certificate and witness
#: The traced domain grows each bounded coordinate by one simplex diameter times this factor, so
#: that every simplex meeting the joint-limit box lies wholly in the grown box despite rounding
#: of the lattice coordinates (1e-4 relative is many orders above the rounding, and growing
#: more only traces a little more of the constant, clamped margin).
DOMAIN_MARGIN_FACTOR = 1.0001
#: Without a Lipschitz bound, a free-anchor segment is checked at this many samples; such an
#: anchor is reported as sampled and never decides a verdict.
FREE_ANCHOR_SAMPLES = 256
#: The certified step of the path re-check is STEP_FACTOR x (clearance - CLEARANCE_ROUNDING_M)
#: / Lipschitz bound, strictly inside the ball that one end certifies (1 would be the exact
#: radius; 0.9 leaves room for rounding of the interpolated configurations).
STEP_FACTOR = 0.9
#: Rounding allowance of a proven clearance (metres). ``geometry.pair_clearance`` proves
#: "apart by >= c" for the poses and support points *as computed*; those carry floating-point
#: rounding: at poses within ~1 km of the origin a coordinate's unit of rounding is <= 1.2e-13 m,
#: and forward kinematics plus a support query take some tens of rounded operations, so the
#: computed geometry is within a few 1e-13 m of the true one. A caller certifying a clearance
#: uses c - CLEARANCE_ROUNDING_M (this module only defines it; the kernels do not subtract it).
CLEARANCE_ROUNDING_M = 1e-12
