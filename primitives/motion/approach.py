"""Tool and camera placements relative to a fastener: coaxial approach poses and camera views.

The tool frame's z axis points from the work back to the flange, so a tool pose
with a fastener's outward normal as z is coaxial with it and approaches along −z.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from domain.frames import compose_poses, frame_from_normal, invert_pose, pose_at, rotation_matrix
from domain.geometry import Pose
from domain.robot_backend import RobotBackend

FloatArray = NDArray[np.float64]


def coaxial(point: FloatArray, normal: FloatArray, yaw: float = 0.0, height: float = 0.0) -> Pose:
    """Return the tool pose coaxial with ``normal`` whose tool point is ``height`` above ``point``."""
    n = normal / np.linalg.norm(normal)
    return pose_at(np.asarray(point, dtype=np.float64) + height * n, frame_from_normal(n, yaw))


def camera_mount(tool: Pose, camera: Pose) -> Pose:
    """Return the camera pose in the tool frame from one simultaneous reading of both."""
    return compose_poses(invert_pose(tool), camera)


def measured_camera_mount(backend: RobotBackend) -> Pose:
    """Return the camera pose in the tool frame, read from one small frame and the tool pose."""
    frame = backend.camera_frame(32, 24)
    return camera_mount(backend.tool_pose(), frame.camera_pose)


def viewing_pose(point: FloatArray, normal: FloatArray, standoff: float, mount: Pose) -> Pose:
    """Return the tool pose that puts the camera ``standoff`` above ``point``, looking along −normal."""
    n = normal / np.linalg.norm(normal)
    rot = frame_from_normal(n)
    offset = np.asarray(mount.position, dtype=np.float64)
    camera_position = np.asarray(point, dtype=np.float64) + standoff * n
    # the mount's optical axis is parallel to the tool axis, so only its offset needs undoing
    tool_position = camera_position - rot @ offset
    return pose_at(tool_position, rot)


def axis_of(pose: Pose) -> FloatArray:
    """Return the tool's z axis (outward, from the work to the flange) in the world frame."""
    return np.asarray(rotation_matrix(pose.orientation)[:, 2], dtype=np.float64)


def lateral_offset(tool: Pose, point: FloatArray) -> FloatArray:
    """Return the offset of ``point`` from the tool axis, perpendicular to the axis (world frame)."""
    axis = axis_of(tool)
    delta = np.asarray(point, dtype=np.float64) - np.asarray(tool.position, dtype=np.float64)
    return np.asarray(delta - (delta @ axis) * axis, dtype=np.float64)
