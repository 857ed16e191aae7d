import numpy as np
import pytest

from domain.geometry import CameraIntrinsics
from primitives.perception.plane_fit import (
    deproject,
    expand_box,
    least_squares_plane,
    ransac_plane,
    segment_cover,
    three_point_normal,
)

INTR = CameraIntrinsics(width=160, height=120, fx=200.0, fy=200.0, cx=80.0, cy=60.0)


def tilted_depth(tilt_x: float, head_radius_px: int = 12, head_height: float = 0.006) -> np.ndarray:
    """Depth of a cover plane z = 0.15 + tilt_x·X seen along +z, with a raised square head."""
    vs, us = np.mgrid[0 : INTR.height, 0 : INTR.width].astype(np.float64)
    # ray (u, v) meets plane z = z0 + a·x with x = (u - cx)·z / f  =>  z = z0 / (1 - a (u - cx)/f)
    z = 0.15 / (1.0 - tilt_x * (us - INTR.cx) / INTR.fx)
    head = (np.abs(us - INTR.cx) < head_radius_px) & (np.abs(vs - INTR.cy) < head_radius_px)
    z[head] -= head_height
    return z.astype(np.float32)


def test_expand_box_clips_to_image() -> None:
    assert expand_box((10, 10, 30, 30), 3.0, 50, 40) == (0, 0, 50, 40)
    assert expand_box((20, 20, 30, 30), 2.0, 100, 100) == (15, 15, 35, 35)


def test_ransac_recovers_tilted_cover_normal_despite_head() -> None:
    rng = np.random.default_rng(3)
    tilt = np.tan(0.2)
    depth = tilted_depth(tilt) + rng.normal(0, 0.0002, (INTR.height, INTR.width)).astype(np.float32)
    box = (40, 20, 120, 100)
    points, valid = deproject(depth, INTR, box)
    cover = segment_cover(points[..., 2], valid, head_height=0.006)
    assert not cover[30:50, 30:50].any()  # the head (and its rim) is excluded
    fit = ransac_plane(points[cover], rng)
    assert fit is not None
    truth = np.array([tilt, 0.0, -1.0]) / np.linalg.norm([tilt, 0.0, -1.0])
    assert np.degrees(np.arccos(fit.normal @ truth)) < 0.3
    assert fit.rms < 0.0005


def test_ransac_rejects_outliers() -> None:
    rng = np.random.default_rng(4)
    xy = rng.uniform(-0.02, 0.02, (300, 2))
    plane = np.column_stack([xy, 0.1 + 0.0 * xy[:, 0]])
    outliers = np.column_stack([rng.uniform(-0.02, 0.02, (60, 2)), rng.uniform(0.08, 0.095, 60)])
    fit = ransac_plane(np.vstack([plane, outliers]), rng)
    assert fit is not None
    assert fit.inliers == 300
    assert abs(fit.normal[2]) == pytest.approx(1.0, abs=1e-9)
    assert fit.normal[2] < 0  # faces the camera at the origin


def test_least_squares_plane_distance_sign() -> None:
    pts = np.array([[0, 0, 1.0], [1, 0, 1.0], [0, 1, 1.0], [1, 1, 1.0]])
    fit = least_squares_plane(pts)
    assert fit.distance(np.array([[0.0, 0.0, 0.9]]))[0] == pytest.approx(0.1)


def test_three_point_normal_of_flat_patch() -> None:
    pts = np.array([[0, 0, 1.0], [0.01, 0, 1.0], [0, 0.01, 1.0], [0.005, 0.005, 1.0]])
    n = three_point_normal(pts)
    assert n is not None
    assert n == pytest.approx([0, 0, -1.0])


def test_a_head_fit_leaning_far_off_its_cover_gives_way_to_the_cover():
    import math

    from primitives.perception.head_measurement import LEANING_STD, MAX_LEAN, seated_axis

    cover = np.array([0.0, 0.0, -1.0])  # camera frame: towards the camera
    tilted = np.array([math.sin(math.radians(4.5)), 0.0, -math.cos(math.radians(4.5))])  # m10_tilted's lean
    axis, std = seated_axis(tilted, 0.035, cover)
    assert axis is tilted and std == 0.035
    # a plane fitted half over a cable lying across the face (a generated pack's M5: 59° off)
    wrong = np.array([-0.746, 0.426, -0.511]) / np.linalg.norm([-0.746, 0.426, -0.511])
    axis, std = seated_axis(wrong, 0.035, cover)
    assert axis is cover and std == LEANING_STD
    assert math.acos(float(-wrong[2])) > MAX_LEAN
