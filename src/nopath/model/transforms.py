"""Rigid-transform helpers shared by the URDF and scene readers.

Conventions (fixed, used everywhere in nopath):

* Roll-pitch-yaw is the URDF convention: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (extrinsic
  rotations about the fixed x, then y, then z axes).
* Quaternions are ``[w, x, y, z]`` (scalar first), as in the paper's scene files.
* A pose is a 4x4 homogeneous matrix ``T = [[R, t], [0, 0, 0, 1]]`` mapping local to parent
  coordinates.
"""

from __future__ import annotations

import numpy as np


def rpy_to_matrix(rpy) -> np.ndarray:
    """Rotation matrix (3, 3) of roll-pitch-yaw angles ``rpy`` (3,): ``Rz(y) Ry(p) Rx(r)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr = np.cos(r), np.sin(r)
    cp, sp = np.cos(p), np.sin(p)
    cy, sy = np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R) -> np.ndarray:
    """Roll-pitch-yaw (3,) of a rotation matrix ``R`` (3, 3); inverse of :func:`rpy_to_matrix`.

    At gimbal lock (pitch = ±pi/2) roll is set to 0 and the whole rotation goes into yaw.
    """
    R = np.asarray(R, dtype=np.float64)
    sp = -R[2, 0]
    if abs(sp) < 1.0 - 1e-12:
        pitch = np.arcsin(np.clip(sp, -1.0, 1.0))
        roll = np.arctan2(R[2, 1], R[2, 2])
        yaw = np.arctan2(R[1, 0], R[0, 0])
    else:
        pitch = np.copysign(np.pi / 2, sp)
        roll = 0.0
        # With roll = 0: R[0,1] = -sin(yaw), R[1,1] = cos(yaw) (either sign of pitch).
        yaw = np.arctan2(-R[0, 1], R[1, 1])
    return np.array([roll, pitch, yaw])


def quaternion_to_matrix(wxyz) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion ``[w, x, y, z]`` (normalised here)."""
    q = np.asarray(wxyz, dtype=np.float64)
    q = q / np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def axis_angle_to_matrix(axis, angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) by ``angle`` (rad) about the unit vector ``axis`` (3,) (Rodrigues)."""
    a = np.asarray(axis, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return c * np.eye(3) + s * K + (1.0 - c) * np.outer(a, a)


def make_pose(R=None, t=None) -> np.ndarray:
    """Homogeneous pose (4, 4) from rotation ``R`` (3, 3) and translation ``t`` (3,)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def pose_from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """Homogeneous pose (4, 4) from translation ``xyz`` (3,) and roll-pitch-yaw ``rpy`` (3,)."""
    return make_pose(rpy_to_matrix(rpy), np.asarray(xyz, dtype=np.float64))


def frame_with_z_axis(n) -> np.ndarray:
    """A rotation matrix (3, 3) whose third column is the unit vector ``n`` (3,).

    Deterministic: the first column is the normalised component of whichever world axis is least
    aligned with ``n``, so equal normals always give equal frames.
    """
    z = np.asarray(n, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(z)))] = 1.0
    x = helper - np.dot(helper, z) * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])
