"""The detection of each camera view, recorded as telemetry so the viewer can draw it on the frame.

Per view: whether the detector found the head, its box (px) and score, and the fitted hexagon
projected back into the image: the six corners of a regular hexagon of the head's size about the
measured head-top centre, turned by the measured yaw (a side's direction, 60° periodic) about the
measured normal — so the drawing shows the pose the skill will act on, not only the box.
"""

from __future__ import annotations

import math

import numpy as np

from domain.frames import frame_from_normal
from domain.geometry import CameraFrame
from domain.iso_hex import HexSize
from primitives.perception.camera_model import project
from primitives.perception.head_measurement import HeadView
from primitives.recorder import Recorder


def record_detection(recorder: Recorder, view: HeadView, frame: CameraFrame, dims: HexSize) -> None:
    """Record the view's detection (``det_*``) and, when the pose was fitted, its hexagon (``hex_px``)."""
    detection = view.detection if view.found else None
    if detection is None:
        recorder.sample(det_found=0.0)
        return
    x0, y0, x1, y1 = detection.box
    recorder.sample(det_found=1.0, det_x0=x0, det_y0=y0, det_x1=x1, det_y1=y1, det_score=detection.score)
    if view.position is None or view.normal is None or view.yaw is None:
        return
    # the yaw is measured about the cover's normal where RANSAC found the cover (head_measurement)
    base = frame_from_normal(view.cover_normal if view.cover_normal is not None else view.normal)
    radius = dims.e / 2  # a regular hexagon's corners lie one side length (e/2) from its centre
    for k in range(6):
        angle = view.yaw + k * math.pi / 3
        corner = view.position + radius * (math.cos(angle) * base[:, 0] + math.sin(angle) * base[:, 1])
        u, v, _ = project(frame, np.asarray(corner, dtype=np.float64))
        recorder.sample(hex_px=u)
        recorder.sample(hex_px=v)
