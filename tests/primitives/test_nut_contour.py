"""The nut contour fit of explore: a round finger's centres stopped on a hexagon's flanks."""

import math

import numpy as np
import pytest

from domain.iso_hex import hex_size
from primitives.perception.nut_contour import CORNER_ROUNDING, fit_hex_contour, hex_distance
from primitives.skills.explore import CANDIDATES, PROBES

FINGER = 0.005


def _contacts(
    apothem: float, yaw: float, centre: np.ndarray, angles: np.ndarray, noise: float = 0.0, seed: int = 0,
    rounding: float = CORNER_ROUNDING,
) -> np.ndarray:
    """Return where a finger of radius FINGER moving to the origin along each angle touches the hexagon.

    The hexagon's corners are rounded with radius ``rounding``, as a real (and the simulated) nut's.
    """
    rng = np.random.default_rng(seed)
    points = []
    for angle in angles:
        out = np.array([math.cos(angle), math.sin(angle)])
        lo, hi = 0.0, 0.05  # bisect the distance at which the finger's centre is FINGER from the hexagon
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if hex_distance((mid * out - centre)[None], apothem - rounding, yaw)[0] < FINGER + rounding:
                lo = mid
            else:
                hi = mid
        points.append(hi * out + rng.normal(0.0, noise, 2))
    return np.asarray(points)


def _sector_error(a: float, b: float) -> float:
    return abs((a - b + math.pi / 6) % (math.pi / 3) - math.pi / 6)


def test_hex_distance_is_zero_on_flats_and_corners_and_exact_outside() -> None:
    a, yaw = 0.008, 0.3
    corner = a / math.cos(math.pi / 6)
    flat = np.array([[a * math.cos(yaw), a * math.sin(yaw)]])
    tip = np.array([[corner * math.cos(yaw + math.pi / 6), corner * math.sin(yaw + math.pi / 6)]])
    assert hex_distance(flat, a, yaw)[0] == pytest.approx(0.0, abs=1e-12)
    assert hex_distance(tip, a, yaw)[0] == pytest.approx(0.0, abs=1e-12)
    assert hex_distance(tip * 1.5, a, yaw)[0] == pytest.approx(0.5 * corner, rel=1e-9)
    assert hex_distance(np.zeros((1, 2)), a, yaw)[0] == pytest.approx(-a)


@pytest.mark.parametrize("size", ["M5", "M6", "M8", "M12", "M20"])
def test_fit_recovers_centre_flat_direction_and_width_from_the_probes(size: str) -> None:
    a = hex_size(size).apothem
    yaw, centre = 0.21, np.array([0.0004, -0.0003])
    angles = np.arange(PROBES) * 2 * math.pi / PROBES + 0.1
    fit = fit_hex_contour(_contacts(a, yaw, centre, angles, noise=1e-5), FINGER, a * 1.06)
    assert _sector_error(fit.yaw, yaw) < math.radians(0.5)
    assert fit.centre == pytest.approx(centre, abs=5e-5)
    assert fit.apothem == pytest.approx(a, abs=5e-5)
    assert fit.inliers == fit.contacts == PROBES
    assert fit.centre_std < 2e-4


def test_probe_directions_do_not_alias_the_hexagons_sixty_degree_phase() -> None:
    # sampled at PROBES equal steps, the outline's sixfold harmonic shows as harmonic 6 mod PROBES:
    # 0 is the size's, ±1 the centre's; either makes the flat direction unobservable
    assert 6 % PROBES not in (0, 1, PROBES - 1)
    assert CANDIDATES % PROBES == 0


@pytest.mark.parametrize("start", [0.1, 0.4, 0.7])
def test_a_small_nut_with_rounded_corners_gives_its_flats_not_a_turned_fit(start: float) -> None:
    # seven touches (6 mod 7 = −1) let an M6's fit turn 6–13° and move its centre instead
    a, yaw = hex_size("M6").apothem, 0.05
    angles = np.arange(PROBES) * 2 * math.pi / PROBES + start
    fit = fit_hex_contour(_contacts(a, yaw, np.array([0.0002, 0.0001]), angles, noise=2e-5, seed=3), FINGER)
    assert _sector_error(fit.yaw, yaw) < math.radians(2.0)
    assert 2 * fit.apothem == pytest.approx(hex_size("M6").s, abs=2e-4)
    sharp = fit_hex_contour(_contacts(a, yaw, np.zeros(2), angles), FINGER, rounding=0.0)
    assert 2 * sharp.apothem < hex_size("M6").s  # left out, the rounding reads as a smaller nut


def test_a_contact_on_something_else_is_dropped() -> None:
    a = hex_size("M10").apothem
    angles = np.arange(PROBES) * 2 * math.pi / PROBES
    points = _contacts(a, -0.1, np.zeros(2), angles)
    points[4] *= 1.15  # the finger stopped on a neighbour's corner before reaching this flank
    fit = fit_hex_contour(points, FINGER, a)
    assert fit.inliers == PROBES - 1
    assert _sector_error(fit.yaw, -0.1) < math.radians(0.5)
    assert fit.rms < 1e-5


def test_the_width_is_measured_not_taken_from_the_drawing() -> None:
    true = hex_size("M12").apothem
    angles = np.arange(PROBES) * 2 * math.pi / PROBES
    fit = fit_hex_contour(_contacts(true, 0.0, np.zeros(2), angles), FINGER, hex_size("M10").apothem)
    assert 2 * fit.apothem == pytest.approx(hex_size("M12").s, abs=1e-4)
