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
