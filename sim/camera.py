"""Eye-in-hand RGB-D camera: tiny-renderer image, metric depth from the z-buffer, depth noise.

Noise model of a stereo depth camera: σ(z) = z²·subpixel/(f·B), a systematic error of about 1% of distance
(sign drawn from the seed), 1 mm quantisation, holes below the minimum range and at depth edges.
The frame's ``camera_pose`` is the OpenCV optical frame (x right, y down, z forward): a pixel
(u, v) with depth d lies at camera_pose · ((u − cx)·d/fx, (v − cy)·d/fy, d).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pybullet as p

from domain import frames
from domain.frames import Transform
from domain.geometry import CameraFrame, CameraIntrinsics, Pose
from sim.scenario import NoiseSpec

#: Camera mount in the tool frame: beside the spindle (out of its own view), behind the tool point,
#: looking along −z.
MOUNT = (0.0, 0.075, 0.10)
FOV_DEG = 60.0
NEAR, FAR = 0.02, 1.5
EDGE_JUMP = 0.01  # m between neighbouring pixels counts as an edge
#: The optical frame in the tool frame: x = tool x, y = −tool y, z = −tool z.
OPTICAL = frames.quaternion(np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]]))


class EyeInHandCamera:
    """Renders what the camera on the mounted tool sees."""

    def __init__(self, client: Any, rng: np.random.Generator, noise: NoiseSpec) -> None:
        self._p = client
        self._rng = rng
        self._noise = noise
        self.bias = noise.depth_bias * (1.0 if rng.random() < 0.5 else -1.0)

    def pose(self, tool: Transform) -> Transform:
        """Optical-frame pose for a tool pose."""
        return frames.compose(tool, (MOUNT, OPTICAL))

    def intrinsics(self, width: int, height: int) -> CameraIntrinsics:
        """Pinhole intrinsics for a resolution (square pixels, vertical FOV fixed)."""
        f = height / 2 / math.tan(math.radians(FOV_DEG) / 2)
        return CameraIntrinsics(width, height, f, f, width / 2, height / 2)

    def capture(self, tool: Transform, width: int, height: int, time: float,
                segmentation: bool) -> CameraFrame:
        """Render one noisy frame from the tool pose."""
        eye, orn = self.pose(tool)
        r = frames.rotation_matrix(orn)
        forward, down = r[:, 2], r[:, 1]
        view = self._p.computeViewMatrix(eye, (np.asarray(eye) + forward).tolist(), (-down).tolist())
        proj = self._p.computeProjectionMatrixFOV(FOV_DEG, width / height, NEAR, FAR)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, zbuf, seg = self._p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                                       flags=flags, shadow=0)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
        zb = np.asarray(zbuf, dtype=np.float64).reshape(height, width)
        depth = self._noisy_depth(FAR * NEAR / (FAR - (FAR - NEAR) * zb), self.intrinsics(width, height).fx)
        mask = np.asarray(seg, dtype=np.int32).reshape(height, width) if segmentation else None
        return CameraFrame(rgb=rgb, depth=depth, intrinsics=self.intrinsics(width, height),
                           camera_pose=Pose(eye, orn), time=time, segmentation=mask)

    def _noisy_depth(self, z: np.ndarray, f: float) -> np.ndarray:
        n = self._noise
        sigma = z * z * n.depth_subpixel / (f * n.depth_baseline)
        noisy = z * (1.0 + self.bias) + self._rng.standard_normal(z.shape) * sigma
        noisy = np.round(noisy / 0.001) * 0.001
        edges = np.zeros(z.shape, dtype=bool)
        edges[:, 1:] |= np.abs(np.diff(z, axis=1)) > EDGE_JUMP
        edges[1:, :] |= np.abs(np.diff(z, axis=0)) > EDGE_JUMP
        holes = (z < n.depth_min_range) | (z > FAR * 0.999) | edges
        noisy[holes] = 0.0
        return noisy.astype(np.float32)
