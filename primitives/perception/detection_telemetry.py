"""The detection of each camera view, recorded as telemetry so the viewer can box it on the frame."""

from __future__ import annotations

from primitives.perception.head_measurement import HeadView
from primitives.recorder import Recorder


def record_detection(recorder: Recorder, view: HeadView) -> None:
    """Record whether the detector found the head in this view and where (box corners, px)."""
    detection = view.detection if view.found else None
    if detection is None:
        recorder.sample(det_found=0.0)
        return
    x0, y0, x1, y1 = detection.box
    recorder.sample(det_found=1.0, det_x0=x0, det_y0=y0, det_x1=x1, det_y1=y1, det_score=detection.score)
