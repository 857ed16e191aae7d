import math

import numpy as np
import pytest

from primitives.perception.nut_contour import hypotrochoid, pratt_circle, scaled_icp
from primitives.skills.unfasten import retract_speed, theta_total


def test_cooperated_motion_formulas_of_the_vision_paper() -> None:
    # v_r = ω/360·P: 120 rpm = 720 °/s on an M10 (P = 1.5 mm) retracts 3 mm/s
    assert retract_speed(720.0, 0.0015) == pytest.approx(0.003)
    # θ_t = L_s/P·360 + θ_s: 10 mm engaged, 1.5 mm pitch, 960° safety
    assert theta_total(0.010, 0.0015, 960.0) == pytest.approx(10 / 1.5 * 360 + 960)


def test_pratt_circle_fit() -> None:
    rng = np.random.default_rng(2)
    t = rng.uniform(0, 2 * math.pi, 40)
    pts = np.column_stack([3 + 2 * np.cos(t), -1 + 2 * np.sin(t)]) + rng.normal(0, 0.01, (40, 2))
    centre, radius = pratt_circle(pts)
    assert centre == pytest.approx([3, -1], abs=0.02)
    assert radius == pytest.approx(2, abs=0.02)


def test_hypotrochoid_is_six_lobed() -> None:
    r = np.linalg.norm(hypotrochoid(360), axis=1)
    lobes = np.sum((r > np.roll(r, 1)) & (r > np.roll(r, -1)))
    assert lobes == 6


def test_scaled_icp_recovers_rotation_modulo_sixty_degrees() -> None:
    model = hypotrochoid(72)
    angle = 0.37
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    points = (model[::3] * 0.009) @ rot.T + np.array([0.002, -0.001])
    found, scale, shift = scaled_icp(points, model)
    assert (found - angle + math.pi / 6) % (math.pi / 3) - math.pi / 6 == pytest.approx(0.0, abs=0.03)
    assert scale == pytest.approx(0.009, rel=0.05)
    assert shift == pytest.approx([0.002, -0.001], abs=0.0003)


def test_a_small_nut_is_viewed_from_nearer_and_a_screw_from_the_standoff() -> None:
    from domain.observation import FastenerKind, FastenerReading
    from primitives.cell_config import LocateConfig
    from primitives.skills.locate import viewing_distance

    cfg = LocateConfig()
    nut = FastenerReading("n1", FastenerKind.NUT, "M5")
    screw = FastenerReading("s1", FastenerKind.SCREW, "M5")
    focal = 207.8  # px, 320×240 at 60° vertical field of view
    assert viewing_distance(cfg, nut, None) == cfg.standoff  # before the first frame
    assert viewing_distance(cfg, screw, focal) == cfg.standoff
    near = viewing_distance(cfg, nut, focal)
    assert cfg.min_standoff <= near < cfg.standoff
    assert viewing_distance(cfg, FastenerReading("n2", FastenerKind.NUT, "M12"), focal) == cfg.standoff
