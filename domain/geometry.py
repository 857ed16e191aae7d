"""Rigid poses, wrenches and sensor frames exchanged with a robot backend (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class Pose:
    """A position (m) and an orientation quaternion (x, y, z, w) in the world frame."""

    position: Vec3
    orientation: Quat = (0.0, 0.0, 0.0, 1.0)

    def array(self) -> NDArray[np.float64]:
        """Return the position as a numpy vector."""
        return np.asarray(self.position, dtype=np.float64)


@dataclass(frozen=True)
class Wrench:
    """Force (N) and torque (N·m) measured at the wrist, in the tool frame."""

    force: Vec3
    torque: Vec3


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a camera image in pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True, eq=False)
class CameraFrame:
    """One RGB-D frame: rgb uint8 (H, W, 3), metric depth float32 (H, W, 0 = hole)."""

    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    intrinsics: CameraIntrinsics
    camera_pose: Pose
    time: float = 0.0
    segmentation: NDArray[np.int32] | None = field(default=None, repr=False)
