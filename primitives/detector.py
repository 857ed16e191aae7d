"""Screw-head detection in an RGB-D frame, behind an interface a neural detector can implement.

The paper uses YOLOv5 for the bounding box; here a classical OpenCV detector
stands in: heads protrude from the cover, so the depth image minus its
morphological closing (the local background) marks them; connected components
of the right size and compactness are candidates, scored by size match and
solidity, and ordered by score.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from primitives.geometry import CameraFrame

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Detection:
    """A detected head: bounding box (x0, y0, x1, y1), its centre in pixels, and a score in [0, 1]."""

    box: Box
    centre_px: tuple[float, float]
    score: float
    label: str = "fastener"


class ScrewDetector(Protocol):
    """Finds fastener heads of an expected size in a frame (classical now, neural later)."""

    def detect(self, frame: CameraFrame, expected_flats_px: float) -> tuple[Detection, ...]:
        """Return detections, best first, for heads about ``expected_flats_px`` wide across flats."""
        ...


@dataclass(frozen=True)
class ClassicalDetector:
    """Depth-protrusion + shape detector; ``min_height`` is the protrusion that marks a head (m)."""

    min_height: float = 0.0015
    size_tolerance: float = 0.45

    def detect(self, frame: CameraFrame, expected_flats_px: float) -> tuple[Detection, ...]:
        """Return head candidates whose size is within tolerance of ``expected_flats_px``."""
        mask = self.protrusion_mask(frame.depth, expected_flats_px)
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(
            mask.astype(np.uint8), connectivity=8
        )
        expected_area = 0.866 * expected_flats_px**2  # hexagon area = (√3/2)·s²
        found = []
        for label in range(1, count):
            x, y, w, h, area = (int(v) for v in stats[label])
            ratio = area / expected_area
            if not (1.0 - self.size_tolerance) ** 2 < ratio < (1.0 + self.size_tolerance) ** 2:
                continue
            solidity = self._solidity(labels == label)
            size_score = float(np.exp(-(np.log(ratio) ** 2) / 0.1))
            score = size_score * solidity
            if solidity < 0.75:
                continue
            cx, cy = (float(c) for c in centroids[label])
            found.append(Detection(box=(x, y, x + w, y + h), centre_px=(cx, cy), score=score))
        return tuple(sorted(found, key=lambda d: -d.score))

    def protrusion_mask(self, depth: NDArray[np.float32], expected_flats_px: float) -> NDArray[np.bool_]:
        """Return pixels closer to the camera than their local background by ``min_height``."""
        filled = depth.copy()
        holes = filled <= 0.0
        if holes.all():
            return np.zeros(depth.shape, dtype=bool)
        filled[holes] = float(np.max(filled))
        size = int(2 * round(1.4 * expected_flats_px) + 1)
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
        background = cv2.morphologyEx(filled, cv2.MORPH_CLOSE, kernel)
        mask = (background - filled) > self.min_height
        small = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
        cleaned = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, small)
        return np.asarray(cleaned > 0)

    @staticmethod
    def _solidity(region: NDArray[np.bool_]) -> float:
        """Return area / convex hull area of a component (1 for convex blobs)."""
        points = cv2.findNonZero(region.astype(np.uint8))
        hull = cv2.convexHull(points)
        hull_area = float(cv2.contourArea(hull)) + 1e-9
        return min(1.0, float(region.sum()) / max(hull_area, 1.0))
