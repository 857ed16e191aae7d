"""Rigid transforms as (position, quaternion xyzw) tuples, pure numpy (no physics client needed)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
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


def quat_mul(a: Quat, b: Quat) -> Quat:
    """Hamilton product a·b of xyzw quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conj(q: Quat) -> Quat:
    """Inverse of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def quat_axis_angle(axis: Vec3, angle: float) -> Quat:
    """Quaternion of a rotation by ``angle`` rad about unit ``axis``."""
    s = math.sin(angle / 2.0)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def rotate(q: Quat, v: Vec3) -> Vec3:
    """Rotate vector ``v`` by quaternion ``q``."""
    x, y, z, w = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))[:4]
    del w
    return (x, y, z)


def matrix(q: Quat) -> NDArray[np.float64]:
    """3×3 rotation matrix of ``q`` (columns are the rotated x, y, z axes)."""
    return np.array(rows(q))


def rows(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    """Rows of the rotation matrix of unit ``q`` as plain tuples (fast path for per-step code)."""
    x, y, z, w = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def z_axis(q: Quat) -> Vec3:
    """Third column of the rotation matrix of unit ``q``."""
    x, y, z, w = q
    return (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))


def from_matrix(m: NDArray[np.float64]) -> Quat:
    """Quaternion of a 3×3 rotation matrix (Shepperd's method)."""
    t = float(np.trace(m))
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k]) * 2
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (m[j, i] + m[i, j]) / s
        v[k] = (m[k, i] + m[i, k]) / s
        q = (v[0], v[1], v[2], (m[k, j] - m[j, k]) / s)
    n = math.sqrt(sum(c * c for c in q))
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def compose(a: Transform, b: Transform) -> Transform:
    """Transform ``a`` followed by ``b`` expressed in ``a``'s frame: a·b."""
    pa, qa = a
    pb, qb = b
    r = rotate(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), quat_mul(qa, qb))


def invert(a: Transform) -> Transform:
    """Inverse transform."""
    p, q = a
    qi = quat_conj(q)
    r = rotate(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def cover_quat(normal: str) -> Quat:
    """Orientation whose x, y, z axes are the cover's u, v and outward normal."""
    return from_matrix(np.column_stack(COVER_AXES[normal]))


def angle_between(a: Quat, b: Quat) -> float:
    """Rotation angle (rad) taking ``a`` to ``b``."""
    d = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, d))


def slerp(a: Quat, b: Quat, t: float) -> Quat:
    """Spherical interpolation from ``a`` (t=0) to ``b`` (t=1)."""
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
