"""Fastener-head detections in a camera frame, and the detector protocol locate and mate call.

The first stage of the neurosymbolic paper's detector → RANSAC → Kalman pipeline (§III.B).
The classical depth-step detector lives in ``primitives/perception``; a learned one in
``predicates/``; the composition root chooses which one a cell's skills use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from domain.geometry import CameraFrame

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Detection:
    """A detected head: bounding box (x0, y0, x1, y1), its centre in pixels, and a score in [0, 1]."""

    box: Box
    centre_px: tuple[float, float]
    score: float
    label: str = "fastener"


class ScrewDetector(Protocol):
    """Finds fastener heads (screw heads and nuts) of an expected size in a frame."""

    def detect(self, frame: CameraFrame, expected_flats_px: float) -> tuple[Detection, ...]:
        """Return detections, best first, for heads about ``expected_flats_px`` wide across flats."""
        ...
