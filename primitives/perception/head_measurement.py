"""One camera measurement of a fastener head: centre, normal, yaw, protrusion and obstruction.

Combines the detector (bounding box), the hex-side fits of the vision paper
(sub-pixel centre, yaw, Z = f·S_real/S_image), the head-top depth and the
RANSAC cover plane of the neurosymbolic paper (normal). Without RANSAC (the
ablation's "detector only"), the normal comes from three points of the head.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from domain.detection import Detection, ScrewDetector
from domain.evidence import ClearanceEvidence
from domain.frames import yaw_in_frame
from domain.geometry import CameraFrame
from domain.iso_hex import HexSize
from primitives.perception.camera_model import direction_to_world, focal, pixel_ray, project, to_world
from primitives.perception.clearance_crop import clearance_evidence
from primitives.perception.hex_pose import estimate_hex, wrap_periodic
from primitives.perception.plane_fit import (
    deproject,
    expand_box,
    least_squares_plane,
    ransac_plane,
    segment_cover,
    three_point_normal,
)

FloatArray = NDArray[np.float64]
OBSTACLE_MARGIN = 0.003  # m above the head top that counts as something lying over it
# a nut's stud (its thread's diameter, proud of the nut) is no obstacle; its rim spreads over up to
# three depth pixels beyond its radius (1.7 mm at the 0.12 m stand-off, measured on M8–M20 studs),
# so it is left out with a pixel to spare (0.36·s left M20 studs' rims in the footprint: 9 % of it)
STUD_SPREAD_PX = 4.0
NUT_RING_BAND = 0.0015  # m about the ring's median depth that belongs to a nut's top face
# px of ring width below which a nut's top face cannot be told from the stud's drawn edge and the
# flats' (a far view of a small nut): its depth is the stud's or the cover's, and no protrusion
# nor depth is read from that view
NUT_RING_MIN_WIDTH_PX = 0.5
UNREADABLE_DEPTH_STD = 0.005  # m: such a view's depth is the stud's or the cover's, not the nut's top
STUD_EDGE_PX = 1.5  # px a stud's drawn edge spreads beyond its radius (edge pixels, blur)
COVER_HALF_WIDTH = 0.022  # m of cover about the head at least, for its RANSAC plane
# rad: a nut's top-face ring is a millimetre or two wide (M5: 1.5 mm between stud and flats), and a
# plane through it on 1 mm depth steps tilts by degrees (3° on an M5, 23° on a far view's stud);
# a nut's bearing face sits on its cover, so a nut's axis is measured as the cover's RANSAC normal
NUT_AXIS_STD = 0.01
# A screw head seated in its cover leans on it by a few degrees at most (the hole's clearance;
# the library's m10_tilted leans 4.5°). A head-top fit further off the cover's RANSAC normal was
# fitted to something else (a cable lying over half the face, its edge): the view's axis is then
# the cover's, with the std of a screw's tilt prior (primitives/cell_config.py ``tilt_std``).
MAX_LEAN = math.radians(12.0)
LEANING_STD = 0.05


@dataclass(frozen=True)
class HeadView:
    """What one frame says about a head; ``found`` is False when no head was detected."""

    found: bool
    obstruction: float  # fraction of the tool footprint covered by something above the head
    position: FloatArray | None = None  # world head-top centre
    normal: FloatArray | None = None  # world outward normal of the head top (per-view measurement)
    cover_normal: FloatArray | None = None  # world normal of the cover around it (RANSAC)
    yaw: float | None = None  # about the normal, 60° periodic
    planar_std: float = 0.0
    depth_std: float = 0.0
    normal_std: float = 0.0
    protrusion: float | None = None  # head top above the cover plane (m)
    detection: Detection | None = None
    clearance: ClearanceEvidence | None = None  # the crop the obstruction was measured in


@dataclass(frozen=True)
class HeadMeasurer:
    """Measures heads of one size in frames; holds the detector and the options of the ablation."""

    detector: ScrewDetector
    dims: HexSize
    kind: str = "screw"
    use_ransac: bool = True
    pixel_std: float = 0.35
    footprint_radius: float = 0.015  # m, where an obstacle would hit the tool

    def measure(self, frame: CameraFrame, expected: FloatArray, rng: np.random.Generator) -> HeadView:
        """Measure the head expected near world point ``expected`` in ``frame``."""
        u0, v0, d0 = project(frame, expected)
        f = focal(frame.intrinsics)
        detection = self._pick(frame, u0, v0, f * self.dims.s / d0)
        if detection is None:
            blocked = self._obstruction(frame, u0, v0, d0)
            return HeadView(
                found=False,
                obstruction=blocked,
                clearance=self._clearance(frame, (u0, v0, d0), blocked, None),
            )
        u, v, yaw_img, z_hex = self._refine(frame, detection, f)
        z = self._fuse_depth(frame, u, v, z_hex, f * self.dims.s / d0) or d0
        point_cam = pixel_ray(frame.intrinsics, u, v) * z
        position = to_world(frame, point_cam)
        obstruction = self._obstruction(frame, u, v, float(point_cam[2]))
        # the protrusion compares depth with depth: the camera's scale error only scales it
        depth_only = self._depth_only(frame, u, v, f * self.dims.s / d0)
        depth_point = pixel_ray(frame.intrinsics, u, v) * (depth_only if depth_only > 0 else z)
        cover_cam, protrusion = self._cover(frame, detection, depth_point, rng)
        inner, outer = self._ring(f * self.dims.s / d0)
        readable = self.kind != "nut" or outer - inner >= NUT_RING_MIN_WIDTH_PX
        if not readable:
            protrusion = None  # the ring is the stud's edge at this size (locate views nearer)
        head_cam, normal_std = self._head_normal(frame, u, v, f * self.dims.s / z, point_cam)
        if self.kind == "nut" and cover_cam is not None:
            head_cam, normal_std = cover_cam, NUT_AXIS_STD
        elif cover_cam is not None:
            head_cam, normal_std = seated_axis(head_cam, normal_std, cover_cam)
        normal = direction_to_world(frame, head_cam)
        cover = None if cover_cam is None else direction_to_world(frame, cover_cam)
        reference = cover if cover is not None else normal
        yaw = None
        if yaw_img is not None:
            direction = direction_to_world(frame, np.array([math.cos(yaw_img), math.sin(yaw_img), 0.0]))
            yaw = wrap_periodic(yaw_in_frame(direction - (direction @ reference) * reference, reference))
        return HeadView(
            found=True,
            obstruction=obstruction,
            position=position,
            normal=normal,
            cover_normal=cover,
            yaw=yaw,
            planar_std=self.pixel_std * z / f,
            depth_std=max(0.0003, 0.004 * z) if readable else UNREADABLE_DEPTH_STD,
            normal_std=normal_std,
            protrusion=protrusion,
            detection=detection,
            clearance=self._clearance(
                frame, (u, v, float(point_cam[2])), obstruction, d0 - float(point_cam[2])
            ),
        )

    def _pick(self, frame: CameraFrame, u0: float, v0: float, flats_px: float) -> Detection | None:
        """Return the detection nearest the expected pixel, within 1.5 head widths."""
        found = self.detector.detect(frame, flats_px)
        near = [d for d in found if math.dist(d.centre_px, (u0, v0)) < 1.5 * flats_px + 10.0]
        if not near:
            return None
        return min(near, key=lambda d: math.dist(d.centre_px, (u0, v0)) / (d.score + 1e-3))

    def _refine(
        self, frame: CameraFrame, det: Detection, f: float
    ) -> tuple[float, float, float | None, float | None]:
        """Refine the centre with the hex-side fits; return (u, v, image yaw, Z from side length)."""
        h, w = frame.depth.shape
        x0, y0, x1, y1 = expand_box(det.box, 1.6, w, h)
        gray = cv2.cvtColor(np.ascontiguousarray(frame.rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2GRAY)
        est = estimate_hex(np.asarray(gray, dtype=np.uint8))
        if est is None or math.dist((est.centre_px[0] + x0, est.centre_px[1] + y0), det.centre_px) > 0.3 * (
            x1 - x0
        ):
            return det.centre_px[0], det.centre_px[1], None, None
        return est.centre_px[0] + x0, est.centre_px[1] + y0, est.yaw, est.distance(self.dims.side, f)

    def _depth_only(self, frame: CameraFrame, u: float, v: float, flats_px: float) -> float:
        """Return the median depth of the head's top face (0 when it has no valid pixel)."""
        depth = frame.depth[self._top_face(frame, u, v, flats_px) & (frame.depth > 0)]
        return float(np.median(depth)) if depth.size else 0.0

    def _fuse_depth(
        self, frame: CameraFrame, u: float, v: float, z_hex: float | None, flats_px: float
    ) -> float:
        """Fuse the head-top depth (median, ~1 % bias) with Z = f·S_real/S_image by inverse variance."""
        depth = frame.depth[self._top_face(frame, u, v, flats_px) & (frame.depth > 0)]
        if depth.size == 0:
            return float(z_hex) if z_hex is not None else 0.0
        z_depth = float(np.median(depth))
        if z_hex is None:
            return z_depth
        var_depth = (0.01 * z_depth) ** 2
        var_hex = (z_hex * 0.08 / max(flats_px / math.sqrt(3.0), 1.0)) ** 2
        return (z_depth / var_depth + z_hex / var_hex) / (1.0 / var_depth + 1.0 / var_hex)

    def _top_face(
        self, frame: CameraFrame, u: float, v: float, flats_px: float, outer: float = 0.3
    ) -> NDArray[np.bool_]:
        """Return the pixels of the head's top face: a disk, or for a nut the ring around its stud.

        On a small nut the ring is a pixel or two wide and the stud's edge, proud of the nut by a
        few millimetres, fills part or all of it: the nut's top face is then the ring's far level
        (its 90th depth percentile, within :data:`NUT_RING_BAND`), never the stud's near one.
        """
        h, w = frame.depth.shape
        vs, us = np.mgrid[0:h, 0:w]
        r2 = (us - u) ** 2 + (vs - v) ** 2
        if self.kind == "nut":
            inner, outer = self._ring(flats_px)
            if outer <= inner:  # no ring between the stud's edge and the flats: the nominal one
                inner, outer = 0.40 * flats_px, 0.47 * flats_px
            ring = (r2 >= inner**2) & (r2 <= outer**2) & (frame.depth > 0)
            if not ring.any():
                return np.asarray(ring)
            far = float(np.percentile(frame.depth[ring], 90))
            return np.asarray(ring & (frame.depth >= far - NUT_RING_BAND))
        return np.asarray(r2 <= max(1.5, outer * flats_px) ** 2)

    def _ring(self, flats_px: float) -> tuple[float, float]:
        """Return a nut's top-face ring (px): out of the stud's drawn edge, in of the flats by a pixel."""
        stud = flats_px * self.dims.shank_radius / self.dims.s + STUD_EDGE_PX
        return max(0.40 * flats_px, stud), min(0.47 * flats_px, 0.5 * flats_px - 1.0)

    def _cover(
        self, frame: CameraFrame, det: Detection, head_cam: FloatArray, rng: np.random.Generator
    ) -> tuple[FloatArray | None, float | None]:
        """Return the cover's normal by RANSAC (camera frame) and the head's protrusion above it."""
        if not self.use_ransac:
            return None, None
        h, w = frame.depth.shape
        # three head widths, and at least ±COVER_HALF_WIDTH of cover: over a small head's patch the
        # 1 mm depth steps tilt the plane by degrees (an M5's ±12 mm: up to 3°)
        x0, y0, x1, y1 = det.box
        least = 2.0 * focal(frame.intrinsics) * COVER_HALF_WIDTH / max(float(head_cam[2]), 1e-3)
        box = expand_box(det.box, max(3.0, least / max(x1 - x0, y1 - y0, 1)), w, h)
        points, valid = deproject(frame.depth, frame.intrinsics, box)
        cover = segment_cover(points[..., 2], valid, self.dims.height(self.kind))
        cloud = points[cover]
        if len(cloud) > 600:
            cloud = cloud[rng.choice(len(cloud), 600, replace=False)]
        fit = ransac_plane(cloud, rng, toward=-head_cam)
        if fit is None:
            return None, None
        return fit.normal, float(fit.distance(head_cam[None, :])[0])

    def _head_normal(
        self, frame: CameraFrame, u: float, v: float, flats_px: float, head_cam: FloatArray
    ) -> tuple[FloatArray, float]:
        """Return the head top's normal (camera frame) and its std: a plane fit, or 3 points (ablation)."""
        inside_face = self._top_face(frame, u, v, flats_px, outer=0.4)
        h, w = frame.depth.shape
        radius = max(2.0, 0.5 * flats_px)
        box = (
            max(0, int(u - radius)),
            max(0, int(v - radius)),
            min(w, int(u + radius) + 1),
            min(h, int(v + radius) + 1),
        )
        points, valid = deproject(frame.depth, frame.intrinsics, box)
        inside = valid & inside_face[box[1] : box[3], box[0] : box[2]]
        if self.kind == "nut" and inside.any():
            # a ring a pixel off its centre takes in the stud (proud of it) or the cover (below it)
            depth = points[..., 2]
            inside &= np.abs(depth - float(np.median(depth[inside]))) < NUT_RING_BAND
        fallback = np.array([0.0, 0.0, -1.0])
        if self.use_ransac and inside.sum() >= 12:
            return least_squares_plane(points[inside], toward=-head_cam).normal, 0.035
        normal = three_point_normal(points[inside], toward=-head_cam)
        return (normal if normal is not None else fallback), 0.15

    def _clearance(
        self, frame: CameraFrame, centre: tuple[float, float, float], obstruction: float, offset: float | None
    ) -> ClearanceEvidence:
        """Return the crop around pixel ``centre`` (u, v, head-top depth); ``offset`` None: no head found."""
        f = focal(frame.intrinsics)
        stud = self._stud_px(f, centre[2]) * centre[2] / f if self.kind == "nut" else 0.0
        return clearance_evidence(
            frame,
            centre,
            obstruction,
            self.footprint_radius,
            found=offset is not None,
            stud_radius=stud,
            depth_offset=offset or 0.0,
        )

    def _stud_px(self, f: float, d0: float) -> float:
        """Return the radius (pixels) a nut's stud and its rim take up around the head's centre."""
        return f * self.dims.shank_radius / d0 + STUD_SPREAD_PX

    def _obstruction(self, frame: CameraFrame, u0: float, v0: float, d0: float) -> float:
        """Return the fraction of the tool footprint with something closer than the head top."""
        f = focal(frame.intrinsics)
        radius = f * self.footprint_radius / d0
        h, w = frame.depth.shape
        vs, us = np.mgrid[0:h, 0:w]
        r2 = (us - u0) ** 2 + (vs - v0) ** 2
        disk = r2 <= radius**2
        if self.kind == "nut":  # the stud a nut sits on is not an obstacle
            disk &= r2 > self._stud_px(f, d0) ** 2
        depth = frame.depth[disk]
        if depth.size == 0:
            return 0.0
        closer = (depth > 0) & (depth < d0 - OBSTACLE_MARGIN)
        return float(closer.mean())


def seated_axis(head: FloatArray, std: float, cover: FloatArray) -> tuple[FloatArray, float]:
    """Return a screw's axis and its std from its head-top fit and the cover's RANSAC normal.

    The fit, unless it leans on the cover by more than ``MAX_LEAN``: then the cover's normal,
    with ``LEANING_STD``. Both unit vectors, oriented alike (towards the camera).
    """
    if float(head @ cover) < math.cos(MAX_LEAN):
        return cover, LEANING_STD
    return head, std
