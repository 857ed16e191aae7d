"""Pinhole camera geometry of an eye-in-hand frame: pixels to rays and points in the world.

The camera frame of :class:`CameraFrame.camera_pose` follows the OpenCV
convention: x to the right of the image, y down, z along the optical axis.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from domain.frames import rotation_matrix
from domain.geometry import CameraFrame, CameraIntrinsics

FloatArray = NDArray[np.float64]


def calibrated(frame: CameraFrame, offset: tuple[float, float]) -> CameraFrame:
    """Return ``frame`` with its principal point shifted by the calibrated ``offset`` (px)."""
    intr = frame.intrinsics
    fixed = dataclasses.replace(intr, cx=intr.cx + offset[0], cy=intr.cy + offset[1])
    return dataclasses.replace(frame, intrinsics=fixed)


def focal(intr: CameraIntrinsics) -> float:
    """Return the mean focal length in pixels."""
    return 0.5 * (intr.fx + intr.fy)


def pixel_ray(intr: CameraIntrinsics, u: float, v: float) -> FloatArray:
    """Return the camera-frame ray through pixel (u, v), scaled to unit depth (z = 1)."""
    return np.array([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, 1.0])


def to_world(frame: CameraFrame, points_cam: FloatArray) -> FloatArray:
    """Map camera-frame points (..., 3) to the world frame."""
    rot = rotation_matrix(frame.camera_pose.orientation)
    origin = np.asarray(frame.camera_pose.position, dtype=np.float64)
    return np.asarray(points_cam @ rot.T + origin, dtype=np.float64)


def to_camera(frame: CameraFrame, points_world: FloatArray) -> FloatArray:
    """Map world points (..., 3) into the camera frame."""
    rot = rotation_matrix(frame.camera_pose.orientation)
    origin = np.asarray(frame.camera_pose.position, dtype=np.float64)
    return np.asarray((points_world - origin) @ rot, dtype=np.float64)


def direction_to_world(frame: CameraFrame, direction_cam: FloatArray) -> FloatArray:
    """Rotate a camera-frame direction into the world frame."""
    return np.asarray(rotation_matrix(frame.camera_pose.orientation) @ direction_cam, dtype=np.float64)


def project(frame: CameraFrame, point_world: FloatArray) -> tuple[float, float, float]:
    """Return (u, v, depth) of a world point in the image."""
    p = to_camera(frame, point_world)
    intr = frame.intrinsics
    return (intr.fx * p[0] / p[2] + intr.cx, intr.fy * p[1] / p[2] + intr.cy, float(p[2]))
