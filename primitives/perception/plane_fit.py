"""Cover plane and normal around a screw: segmentation and RANSAC (neurosymbolic paper §III.B).

The point cloud of an expanded bounding box around the detection is split into
the screw head (closer to the camera than the cover by more than a threshold,
cleaned by morphological opening and dilated so that its rim is excluded) and
the adjacent cover; RANSAC fits a plane to the cover points and a least-squares
refit on the inliers gives the normal, oriented towards the camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from domain.geometry import CameraIntrinsics

FloatArray = NDArray[np.float64]
Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (pixels, exclusive end)


@dataclass(frozen=True)
class PlaneFit:
    """A plane n·p = d with unit normal towards the camera, its inliers and RMS residual (m)."""

    normal: FloatArray
    offset: float
    inliers: int
    rms: float

    def distance(self, points: FloatArray) -> FloatArray:
        """Return the signed distances of ``points`` from the plane (positive towards the camera)."""
        return np.asarray(points @ self.normal - self.offset, dtype=np.float64)


def expand_box(box: Box, factor: float, width: int, height: int) -> Box:
    """Grow ``box`` about its centre by ``factor``, clipped to the image."""
    x0, y0, x1, y1 = box
    cx, cy = (x0 + x1) / 2.0, (y0 + y1) / 2.0
    hw, hh = (x1 - x0) * factor / 2.0, (y1 - y0) * factor / 2.0
    return (
        max(0, int(cx - hw)),
        max(0, int(cy - hh)),
        min(width, int(np.ceil(cx + hw))),
        min(height, int(np.ceil(cy + hh))),
    )


def deproject(
    depth: NDArray[np.float32], intr: CameraIntrinsics, box: Box
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Return camera-frame points (H, W, 3) of ``box`` (x right, y down, z forward) and the valid mask."""
    x0, y0, x1, y1 = box
    z = depth[y0:y1, x0:x1].astype(np.float64)
    us, vs = np.meshgrid(np.arange(x0, x1, dtype=np.float64), np.arange(y0, y1, dtype=np.float64))
    points = np.stack([(us - intr.cx) * z / intr.fx, (vs - intr.cy) * z / intr.fy, z], axis=-1)
    return points, z > 0.0


def segment_cover(depth_crop: FloatArray, valid: NDArray[np.bool_], head_height: float) -> NDArray[np.bool_]:
    """Return the cover mask: valid pixels not on the head (threshold + morphological filtering)."""
    background = float(np.median(depth_crop[valid])) if valid.any() else 0.0
    far = float(np.percentile(depth_crop[valid], 75)) if valid.any() else background
    head = valid & (depth_crop < far - 0.5 * head_height)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    head_u8 = cv2.morphologyEx(head.astype(np.uint8), cv2.MORPH_OPEN, kernel)
    head_u8 = cv2.dilate(head_u8, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (7, 7)))
    cover = valid & (head_u8 == 0)
    cover_u8 = cv2.morphologyEx(cover.astype(np.uint8), cv2.MORPH_OPEN, kernel)
    return np.asarray(cover_u8 > 0)


def ransac_plane(
    points: FloatArray,
    rng: np.random.Generator,
    *,
    threshold: float = 0.0008,
    iterations: int = 120,
    toward: FloatArray | None = None,
) -> PlaneFit | None:
    """Fit a plane to (N, 3) ``points`` by RANSAC + inlier refit; normal faces ``toward`` (default -z)."""
    if len(points) < 3:
        return None
    best: NDArray[np.bool_] | None = None
    best_count = 0
    for _ in range(iterations):
        sample = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(sample[1] - sample[0], sample[2] - sample[0])
        norm = float(np.linalg.norm(normal))
        if norm < 1e-12:
            continue
        normal /= norm
        inliers = np.abs((points - sample[0]) @ normal) < threshold
        count = int(inliers.sum())
        if count > best_count:
            best, best_count = inliers, count
    if best is None or best_count < 3:
        return None
    return least_squares_plane(points[best], toward)


def least_squares_plane(points: FloatArray, toward: FloatArray | None = None) -> PlaneFit:
    """Fit a plane to ``points`` by total least squares; the normal faces ``toward``."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    normal = vt[2]
    view = np.array([0.0, 0.0, -1.0]) if toward is None else toward
    if normal @ view < 0:
        normal = -normal
    offset = float(normal @ centre)
    rms = float(np.sqrt(np.mean((points @ normal - offset) ** 2)))
    return PlaneFit(normal=normal, offset=offset, inliers=len(points), rms=rms)


def three_point_normal(points: FloatArray, toward: FloatArray | None = None) -> FloatArray | None:
    """Return the normal through three spread points of the head (the ablation's 'detector only')."""
    if len(points) < 3:
        return None
    centre = points.mean(axis=0)
    far = points[np.argmax(np.linalg.norm(points - centre, axis=1))]
    spread = np.linalg.norm(points - far, axis=1)
    second = points[np.argmax(spread)]
    lever = np.abs(np.cross(points - far, second - far)).sum(axis=1)
    third = points[np.argmax(lever)]
    normal = np.cross(second - far, third - far)
    norm = float(np.linalg.norm(normal))
    if norm < 1e-12:
        return None
    normal /= norm
    view = np.array([0.0, 0.0, -1.0]) if toward is None else toward
    return np.asarray(normal if normal @ view >= 0 else -normal, dtype=np.float64)
