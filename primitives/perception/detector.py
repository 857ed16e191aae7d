"""Classical screw-head detection in an RGB-D frame (the ablation twin of the learned detector).

The paper uses YOLOv5 for the bounding box; here a classical OpenCV detector
stands in: heads protrude from the cover, so depth steps (Sobel) and depth
holes enclose them; enclosed regions of the right size and compactness that lie
closer to the camera than the ring around them are candidates, scored by size
match and solidity, and ordered by score.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from domain.detection import Detection
from domain.geometry import CameraFrame


@dataclass(frozen=True)
class ClassicalDetector:
    """Depth-step detector: regions enclosed by a depth step and closer than their rim are heads.

    ``min_height`` is the protrusion that marks a head (m); region sizes must be within
    ``size_tolerance`` of the expected width across flats.
    """

    min_height: float = 0.0015
    size_tolerance: float = 0.45

    def detect(self, frame: CameraFrame, expected_flats_px: float) -> tuple[Detection, ...]:
        """Return head candidates whose size is within tolerance of ``expected_flats_px``."""
        depth = frame.depth.astype(np.float64)
        valid = depth > 0.0
        regions = self.regions(depth, valid)
        count, labels, stats, centroids = cv2.connectedComponentsWithStats(regions, connectivity=4)
        expected_area = 0.866 * max(expected_flats_px - 2.0, 2.0) ** 2  # hexagon area (√3/2)·s², rim lost
        low, high = (1.0 - self.size_tolerance) ** 2, (1.0 + self.size_tolerance) ** 2
        found = []
        for label in range(1, count):
            x, y, w, h, area = (int(v) for v in stats[label])
            ratio = area / expected_area
            if not low < ratio < high:
                continue
            region = labels[y : y + h, x : x + w] == label
            if not self._raised(depth, valid, labels == label, region, (x, y, w, h)):
                continue
            solidity = self._solidity(region)
            if solidity < 0.8:
                continue
            score = float(np.exp(-(np.log(ratio) ** 2) / 0.1)) * solidity
            cx, cy = (float(c) for c in centroids[label])
            found.append(Detection(box=(x, y, x + w, y + h), centre_px=(cx, cy), score=score))
        return tuple(sorted(found, key=lambda d: -d.score))

    def regions(self, depth: NDArray[np.float64], valid: NDArray[np.bool_]) -> NDArray[np.uint8]:
        """Return the mask of pixels not on a depth step (steps and holes separate the regions)."""
        gx = cv2.Sobel(depth, cv2.CV_64F, 1, 0, ksize=3) / 8.0
        gy = cv2.Sobel(depth, cv2.CV_64F, 0, 1, ksize=3) / 8.0
        step = (np.hypot(gx, gy) > 0.35 * self.min_height) | ~valid
        return np.asarray(~step, dtype=np.uint8)

    def _raised(
        self,
        depth: NDArray[np.float64],
        valid: NDArray[np.bool_],
        mask: NDArray[np.bool_],
        region: NDArray[np.bool_],
        box: tuple[int, int, int, int],
    ) -> bool:
        """Return whether the region is closer to the camera than the ring around it."""
        x, y, w, h = box
        pad = 6
        y0, y1, x0, x1 = max(0, y - pad), y + h + pad, max(0, x - pad), x + w + pad
        local = mask[y0:y1, x0:x1].astype(np.uint8)
        ring = (cv2.dilate(local, np.ones((2 * pad + 1, 2 * pad + 1), np.uint8)) > 0) & (local == 0)
        ring &= valid[y0:y1, x0:x1]
        inside = depth[y : y + h, x : x + w][region]
        around = depth[y0:y1, x0:x1][ring]
        if inside.size == 0 or around.size == 0:
            return False
        return float(np.median(around)) - float(np.median(inside)) > self.min_height

    @staticmethod
    def _solidity(region: NDArray[np.bool_]) -> float:
        """Return area / convex hull area of a component (1 for convex blobs)."""
        points = cv2.findNonZero(region.astype(np.uint8))
        hull = cv2.convexHull(points)
        hull_area = float(cv2.contourArea(hull)) + 1e-9
        return min(1.0, float(region.sum()) / max(hull_area, 1.0))
