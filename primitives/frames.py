"""Rigid-transform arithmetic on :class:`Pose` (quaternions x, y, z, w) and tool approach frames."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from primitives.geometry import Pose, Quat

FloatArray = NDArray[np.float64]


def rotation(q: Quat) -> FloatArray:
    """Return the 3×3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion(m: FloatArray) -> Quat:
    """Return the unit quaternion (x, y, z, w) of a rotation matrix."""
    trace = float(m[0, 0] + m[1, 1] + m[2, 2])
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    norm = math.sqrt(sum(v * v for v in q))
    x, y, z, w = (float(v) / norm for v in q)
    return (x, y, z, w)


def matrix(pose: Pose) -> FloatArray:
    """Return the 4×4 homogeneous matrix of ``pose``."""
    out = np.eye(4)
    out[:3, :3] = rotation(pose.orientation)
    out[:3, 3] = pose.position
    return out


def from_matrix(m: FloatArray) -> Pose:
    """Return the pose of a 4×4 homogeneous matrix."""
    p = m[:3, 3]
    return Pose((float(p[0]), float(p[1]), float(p[2])), quaternion(m[:3, :3]))


def compose(a: Pose, b: Pose) -> Pose:
    """Return a ∘ b (b expressed in a's frame, mapped to a's parent)."""
    return from_matrix(matrix(a) @ matrix(b))


def inverse(a: Pose) -> Pose:
    """Return the inverse transform of ``a``."""
    return from_matrix(np.asarray(np.linalg.inv(matrix(a)), dtype=np.float64))


def pose_at(position: FloatArray, rot: FloatArray) -> Pose:
    """Return a pose from a position vector and a rotation matrix."""
    return from_matrix(np.block([[rot, position.reshape(3, 1)], [np.zeros((1, 3)), np.ones((1, 1))]]))


def frame_from_normal(normal: FloatArray, yaw: float = 0.0) -> FloatArray:
    """Return a rotation whose z axis is ``normal`` and whose x axis is turned by ``yaw`` about it.

    The reference x axis is the world x projected on the plane (world z for vertical planes
    whose normal is along x), so the yaw of a fastener means the same on every cover.
    """
    n = normal / np.linalg.norm(normal)
    reference = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = reference - (reference @ n) * n
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    c, s = math.cos(yaw), math.sin(yaw)
    xr, yr = c * x + s * y, -s * x + c * y
    return np.column_stack([xr, yr, n])


def yaw_in_frame(direction: FloatArray, normal: FloatArray) -> float:
    """Return the angle of ``direction`` about ``normal`` measured from the frame's reference x axis."""
    base = frame_from_normal(normal)
    return math.atan2(float(direction @ base[:, 1]), float(direction @ base[:, 0]))


def angle_between(a: FloatArray, b: FloatArray) -> float:
    """Return the angle between two vectors (rad)."""
    cos = float(a @ b) / (float(np.linalg.norm(a)) * float(np.linalg.norm(b)))
    return math.acos(max(-1.0, min(1.0, cos)))
