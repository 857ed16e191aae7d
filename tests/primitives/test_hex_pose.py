import math

import numpy as np
import pytest
from synthetic import hexagon_vertices, render_polygon

from primitives.perception.hex_pose import (
    estimate_hex,
    periodic_mean,
    side_from_flats,
    tukey_line,
    wrap_periodic,
)


def test_periodic_mean_wraps_at_sixty_degrees() -> None:
    sixty = math.pi / 3
    angles = np.array([0.01, sixty - 0.01, -sixty + 0.02, 2 * sixty])
    assert periodic_mean(angles) == pytest.approx(0.005, abs=1e-3)


def test_wrap_periodic_range() -> None:
    for angle in np.linspace(-7, 7, 57):
        w = wrap_periodic(float(angle))
        assert -math.pi / 6 <= w < math.pi / 6
        assert math.sin(6 * (w - angle)) == pytest.approx(0.0, abs=1e-9)


def test_side_from_flats_matches_iso_m10() -> None:
    # M10: s = 16 mm, so the corner-to-corner width is 2·side = 18.48 mm >= e_min 17.77
    assert 2 * side_from_flats(16.0) == pytest.approx(18.475, abs=1e-3)


def test_tukey_line_ignores_outliers() -> None:
    rng = np.random.default_rng(1)
    t = np.linspace(0, 20, 40)
    points = np.column_stack([t, 0.5 * t + 3 + rng.normal(0, 0.05, t.size)])
    points[::7, 1] += 6.0  # gross outliers
    centre, direction = tukey_line(points)
    assert direction[1] / direction[0] == pytest.approx(0.5, abs=0.01)
    assert centre[1] - 0.5 * centre[0] == pytest.approx(3.0, abs=0.05)


@pytest.mark.parametrize("seed", range(6))
def test_estimate_hex_subpixel_centre_yaw_and_side(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cx, cy = 60 + rng.uniform(-5, 5), 60 + rng.uniform(-5, 5)
    yaw, side = rng.uniform(-math.pi, math.pi), rng.uniform(12, 30)
    image = render_polygon((120, 120), hexagon_vertices(cx, cy, side, yaw), 200, 90, noise=3, rng=rng)
    est = estimate_hex(image)
    assert est is not None
    assert est.centre_px == pytest.approx((cx, cy), abs=0.15)
    assert abs(wrap_periodic(est.yaw - yaw)) < 0.02
    assert est.side_px == pytest.approx(side, abs=0.15)
    assert est.distance(side_real=0.01, focal_px=300.0) == pytest.approx(300 * 0.01 / side, rel=0.01)


def test_estimate_hex_rejects_a_circle() -> None:
    import cv2

    image = np.full((120, 120), 90, np.uint8)
    cv2.circle(image, (60, 60), 25, 200, -1)
    assert estimate_hex(image) is None


def test_estimate_hex_none_on_blank_image() -> None:
    assert estimate_hex(np.full((50, 50), 128, np.uint8)) is None
