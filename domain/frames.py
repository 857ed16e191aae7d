"""Rigid transforms for every package: quaternions (x, y, z, w), matrices and poses.

One convention throughout: a quaternion is ``(x, y, z, w)`` (scipy's and pybullet's order), a
:data:`Transform` is the ``(position, quaternion)`` pair pybullet passes around, and a
:class:`~domain.geometry.Pose` is the same pair as a frozen value for the skills.

Matrix ↔ quaternion conversions go through :class:`scipy.spatial.transform.Rotation`. The few
products the simulator evaluates at every physics step (:func:`quat_mul`, :func:`rotate`,
:func:`rows`, :func:`z_axis`) are closed-form on tuples: building a ``Rotation`` costs about
ten microseconds, and the sim calls them thousands of times per simulated second.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from domain.geometry import Pose, Quat, Vec3

FloatArray = NDArray[np.float64]
Transform = tuple[Vec3, Quat]

IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)

#: In-plane axes (u, v) and outward normal n of a cover facing each direction; u × v = n.
COVER_AXES: dict[str, tuple[Vec3, Vec3, Vec3]] = {
    "+z": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "+x": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),
    "-x": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0)),
    "+y": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "-y": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
}


# --- quaternions -------------------------------------------------------------------------------


def rotation_matrix(q: Quat) -> FloatArray:
    """Return the 3×3 rotation matrix of ``q`` (columns are the rotated x, y, z axes)."""
    return np.asarray(Rotation.from_quat(q).as_matrix(), dtype=np.float64)


def quaternion(m: FloatArray) -> Quat:
    """Return the unit quaternion of a 3×3 rotation matrix (the nearest rotation if not orthonormal)."""
    x, y, z, w = (float(v) for v in Rotation.from_matrix(np.asarray(m, dtype=np.float64)).as_quat())
    return (x, y, z, w)


def quat_mul(a: Quat, b: Quat) -> Quat:
    """Return the Hamilton product a·b (per-step fast path)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conj(q: Quat) -> Quat:
    """Return the inverse of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def quat_axis_angle(axis: Vec3, angle: float) -> Quat:
    """Return the quaternion of a rotation by ``angle`` rad about unit ``axis``."""
    s = math.sin(angle / 2.0)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def rotate(q: Quat, v: Vec3) -> Vec3:
    """Rotate vector ``v`` by quaternion ``q`` (per-step fast path)."""
    x, y, z, _ = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))
    return (x, y, z)


def rows(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    """Return the rows of the rotation matrix of unit ``q`` as tuples (per-step fast path)."""
    x, y, z, w = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def z_axis(q: Quat) -> Vec3:
    """Return the third column of the rotation matrix of unit ``q`` (per-step fast path)."""
    x, y, z, w = q
    return (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))


def rotation_angle(a: Quat, b: Quat) -> float:
    """Return the rotation angle (rad) taking ``a`` to ``b``."""
    d = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, d))


def slerp(a: Quat, b: Quat, t: float) -> Quat:
    """Return the spherical interpolation from ``a`` (t=0) to ``b`` (t=1)."""
    d = sum(x * y for x, y in zip(a, b, strict=True))
    if d < 0:
        b, d = (-b[0], -b[1], -b[2], -b[3]), -d
    if d > 0.9995:
        q = tuple(x + t * (y - x) for x, y in zip(a, b, strict=True))
    else:
        th = math.acos(d)
        sa, sb = math.sin((1 - t) * th) / math.sin(th), math.sin(t * th) / math.sin(th)
        q = tuple(sa * x + sb * y for x, y in zip(a, b, strict=True))
    n = math.sqrt(sum(c * c for c in q))
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


#: A cover's outward normal: one of :data:`COVER_AXES`' names, or any direction (a tilted plane).
CoverNormal = str | tuple[float, float, float]


def cover_axes(normal: CoverNormal) -> tuple[Vec3, Vec3, Vec3]:
    """Return a cover's in-plane axes (u, v) and its unit outward normal n, u × v = n.

    A named normal has the axes of :data:`COVER_AXES`; a direction has u along the frame of
    :func:`frame_from_normal` (world x on the plane, world z for planes facing ±x), v = n × u.
    """
    if isinstance(normal, str):
        return COVER_AXES[normal]
    rot = frame_from_normal(np.asarray(normal, dtype=np.float64))
    u, v, n = (tuple(float(c) for c in rot[:, k]) for k in range(3))
    return (u[0], u[1], u[2]), (v[0], v[1], v[2]), (n[0], n[1], n[2])


def cover_quat(normal: CoverNormal) -> Quat:
    """Return the orientation whose x, y, z axes are a cover's u, v and outward normal."""
    return quaternion(np.column_stack(cover_axes(normal)))


# --- transforms and poses ----------------------------------------------------------------------


def compose(a: Transform, b: Transform) -> Transform:
    """Return a·b: transform ``b`` (expressed in ``a``'s frame) mapped to ``a``'s parent."""
    pa, qa = a
    pb, qb = b
    r = rotate(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), quat_mul(qa, qb))


def invert(a: Transform) -> Transform:
    """Return the inverse transform of ``a``."""
    p, q = a
    qi = quat_conj(q)
    r = rotate(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def compose_poses(a: Pose, b: Pose) -> Pose:
    """Return the pose a·b (``b`` expressed in ``a``'s frame, mapped to ``a``'s parent)."""
    position, orientation = compose((a.position, a.orientation), (b.position, b.orientation))
    return Pose(position, orientation)


def invert_pose(a: Pose) -> Pose:
    """Return the inverse of pose ``a``."""
    position, orientation = invert((a.position, a.orientation))
    return Pose(position, orientation)


def pose_at(position: FloatArray, rot: FloatArray) -> Pose:
    """Return a pose from a position vector and a 3×3 rotation matrix."""
    p = np.asarray(position, dtype=np.float64).reshape(3)
    return Pose((float(p[0]), float(p[1]), float(p[2])), quaternion(rot))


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


def vector_angle(a: FloatArray, b: FloatArray) -> float:
    """Return the angle between two vectors (rad)."""
    cos = float(a @ b) / (float(np.linalg.norm(a)) * float(np.linalg.norm(b)))
    return math.acos(max(-1.0, min(1.0, cos)))
