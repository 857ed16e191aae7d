import math

import numpy as np
import pytest
from synthetic import hexagon_vertices, render_polygon

from domain.geometry import CameraFrame, CameraIntrinsics, Pose
from primitives.perception.detector import ClassicalDetector

INTR = CameraIntrinsics(width=160, height=120, fx=200.0, fy=200.0, cx=80.0, cy=60.0)


def frame_with(shapes: list[tuple[np.ndarray, float]], rng: np.random.Generator) -> CameraFrame:
    depth = np.full((INTR.height, INTR.width), 0.15)
    for vertices, height in shapes:
        cover = render_polygon((INTR.height, INTR.width), vertices, 255, 0) / 255.0
        depth -= height * (cover > 0.5)
    depth += rng.normal(0, 0.0002, depth.shape)
    rgb = np.zeros((INTR.height, INTR.width, 3), np.uint8)
    return CameraFrame(rgb=rgb, depth=depth.astype(np.float32), intrinsics=INTR, camera_pose=Pose((0, 0, 0)))


def test_detects_hex_head_near_its_centre() -> None:
    rng = np.random.default_rng(7)
    side = 12.0
    frame = frame_with([(hexagon_vertices(70.3, 55.8, side, 0.3), 0.006)], rng)
    found = ClassicalDetector().detect(frame, expected_flats_px=side * math.sqrt(3))
    assert len(found) == 1
    assert found[0].centre_px == pytest.approx((70.3, 55.8), abs=0.6)
    assert found[0].score > 0.8


def test_rejects_blobs_of_the_wrong_size() -> None:
    rng = np.random.default_rng(8)
    big = hexagon_vertices(80, 60, 35.0, 0.0)
    small = hexagon_vertices(20, 20, 3.0, 0.0)
    frame = frame_with([(big, 0.01), (small, 0.004)], rng)
    assert ClassicalDetector().detect(frame, expected_flats_px=12 * math.sqrt(3)) == ()


def test_flat_cover_has_no_detection() -> None:
    frame = frame_with([], np.random.default_rng(9))
    assert ClassicalDetector().detect(frame, expected_flats_px=20.0) == ()
