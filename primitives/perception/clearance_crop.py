"""The RGB-D crop around a head that target-clear is grounded from (``ClearanceEvidence``).

The crop has a fixed metric width (±24 mm around the head-top centre, wider than the tool's
footprint) resampled to a fixed grid, so that a grounding sees obstacles at one scale whatever the
stand-off: heights above the head-top plane (nearest pixel, holes kept as holes) and grey levels
(bilinear).
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from domain.evidence import CLEARANCE_CROP, CLEARANCE_HALF_WIDTH, HEIGHT_STEP, HOLE, ClearanceEvidence
from domain.geometry import CameraFrame
from primitives.perception.camera_model import focal


def _grid(u: float, v: float, half_px: float) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Return the pixel coordinates (x, y) of the crop's cell centres."""
    steps = ((np.arange(CLEARANCE_CROP, dtype=np.float32) + 0.5) / CLEARANCE_CROP * 2.0 - 1.0) * half_px
    xs, ys = np.meshgrid(u + steps, v + steps)
    return xs.astype(np.float32), ys.astype(np.float32)


def height_codes(frame: CameraFrame, u: float, v: float, d0: float) -> bytes:
    """Return the crop's int8 height codes above the head-top depth ``d0`` (HOLE without depth)."""
    xs, ys = _grid(u, v, focal(frame.intrinsics) * CLEARANCE_HALF_WIDTH / d0)
    h, w = frame.depth.shape
    ix, iy = np.rint(xs).astype(np.int64), np.rint(ys).astype(np.int64)
    inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
    depth = np.zeros(xs.shape, dtype=np.float64)
    depth[inside] = frame.depth[iy[inside], ix[inside]]
    codes = np.clip(np.rint((d0 - depth) / HEIGHT_STEP), -127, 127)
    codes[depth <= 0] = HOLE
    return codes.astype(np.int8).tobytes()


def grey_levels(frame: CameraFrame, u: float, v: float, d0: float) -> bytes:
    """Return the crop's uint8 grey levels (bilinear; black outside the frame)."""
    xs, ys = _grid(u, v, focal(frame.intrinsics) * CLEARANCE_HALF_WIDTH / d0)
    grey = cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2GRAY)
    crop = cv2.remap(grey, xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return np.asarray(crop, dtype=np.uint8).tobytes()


def clearance_evidence(
    frame: CameraFrame,
    centre: tuple[float, float, float],
    obstruction: float,
    footprint_radius: float,
    *,
    found: bool,
    stud_radius: float = 0.0,
    depth_offset: float = 0.0,
) -> ClearanceEvidence:
    """Return the evidence of one view: the crop around pixel ``centre`` = (u, v, head-top depth)."""
    u, v, d0 = centre
    return ClearanceEvidence(
        obstruction=obstruction,
        footprint_radius=footprint_radius,
        head_found=found,
        height=height_codes(frame, u, v, d0),
        grey=grey_levels(frame, u, v, d0),
        stud_radius=stud_radius,
        depth_offset=depth_offset,
    )
