"""The head centre from where the socket's ribs met its flanks (primitives/contact/rib_contact.py)."""

import dataclasses
import math

import numpy as np
import pytest

from domain.iso_hex import hex_size
from primitives.cell_config import NutRunnerConfig
from primitives.contact.rib_contact import RibContact, SocketProfile, fit_centre, gap, hex_distance
from primitives.contact.sleeve_contact import Geometry
from primitives.skills.search import Bump, combine


def _profile(size: str, corner_yaw: float) -> SocketProfile:
    cfg = NutRunnerConfig()
    dims = hex_size(size)
    ring = (dims.s / 2 + cfg.rib_radius + cfg.socket_clearance) / math.cos(math.radians(15))
    return SocketProfile(ring, cfg.rib_radius, dims.s / 2, corner_yaw, ring + cfg.plate_reach)


def _touching(
    head: np.ndarray, approach: float, socket_yaw: float, profile: SocketProfile, plate: bool = False
) -> RibContact:
    """Return the contact where a sleeve coming from ``approach`` (rad) first meets the head."""
    u = np.array([math.cos(approach), math.sin(approach)])
    near, far = 0.0, 0.05  # bisection on the distance from the head centre: inside → gap < 0
    for _ in range(60):
        mid = 0.5 * (near + far)
        if gap(head, RibContact(head + mid * u, socket_yaw, not plate, plate), profile) < 0:
            near = mid
        else:
            far = mid
    return RibContact(head + far * u, socket_yaw, not plate, plate)


def test_hex_distance_is_zero_on_corners_and_flats_and_grows_outside() -> None:
    apothem = 0.008
    corner = apothem * 2 / math.sqrt(3)
    points = np.array([[corner, 0.0], [0.0, apothem], [0.0, apothem + 0.002], [0.0, 0.0]])
    assert hex_distance(points, apothem, 0.0) == pytest.approx([0.0, 0.0, 0.002, -apothem], abs=1e-12)
    # turned by 30°, the corner direction faces a flat: the old corner point lies outside
    assert hex_distance(points[:1], apothem, math.radians(30))[0] == pytest.approx(corner - apothem)


@pytest.mark.parametrize("size", ["M5", "M10", "M12"])
def test_three_contacts_give_the_head_centre_to_a_micrometre(size: str) -> None:
    profile = _profile(size, corner_yaw=0.21)
    head = np.array([0.0031, -0.0022])
    contacts = [_touching(head, a, s, profile) for a, s in ((0.3, 0.2), (2.4, 0.25), (4.3, 0.17))]
    start = head + np.array([0.004, 0.003])  # eq. 12's estimate, millimetres off
    assert fit_centre(contacts, profile, start) == pytest.approx(head, abs=1e-6)


def test_combine_keeps_eq12_where_the_contacts_do_not_agree_with_a_head() -> None:
    dims = hex_size("M10")
    cfg = NutRunnerConfig()
    profile = _profile("M10", 0.0)
    geo = Geometry(np.zeros(3), np.array([0, 0, 1.0]), 0.0, dims, dims.k, dims.k - 0.001,
                   profile.ring + cfg.rib_radius, 0.5 * (dims.s / 2 + dims.corner_radius))
    head = np.array([0.002, 0.001])
    bumps = []
    for approach in (0.0, 2.1, 4.2):
        c = _touching(head, approach, 0.0, profile)
        sleeve = np.array([c.sleeve[0], c.sleeve[1], 0.0])
        bumps.append(Bump(sleeve, np.zeros(3), np.array([0.0025, 0.0012, 0.0]), 0.0, rim=-0.001))
    assert combine(bumps, geo, cfg)[:2] == pytest.approx(head, abs=1e-5)
    # three contacts no one head explains (one 3 mm off: a neighbour, a cable): eq. 12's mean stays
    far = Bump(bumps[1].sleeve + np.array([0.003, 0.0, 0.0]), np.zeros(3), bumps[1].estimate, 0.0)
    assert combine([bumps[0], far, bumps[2]], geo, cfg) == pytest.approx([0.0025, 0.0012, 0.0])


def test_a_low_mouth_meets_the_flank_with_the_end_plate_and_the_fit_knows_it() -> None:
    dims = hex_size("M12")
    cfg = NutRunnerConfig()
    profile = _profile("M12", 0.4)
    head = np.array([-0.001, 0.0025])
    plate_only = [_touching(head, a, 0.1, profile, plate=True) for a in (0.5, 2.6, 4.4)]
    for c in plate_only:  # the plate, wider than the ribs, touches while the ribs stand clear
        assert gap(head, dataclasses.replace(c, ribs=True, plate=False), profile) > 0.0005
    assert fit_centre(plate_only, profile, head + 0.003) == pytest.approx(head, abs=1e-6)
    # search knows from the rim's height which part stood at the head: mouth on the cover → plate
    geo = Geometry(np.zeros(3), np.array([0, 0, 1.0]), 0.4, dims, dims.k, dims.k - 0.001,
                   profile.ring + cfg.rib_radius, 0.5 * (dims.s / 2 + dims.corner_radius))
    bumps = [Bump(np.array([*c.sleeve, 0.0]), np.zeros(3), np.array([*head, 0.0]) + 0.002, 0.1,
                  rim=-dims.k - 0.0005) for c in plate_only]
    assert combine(bumps, geo, cfg)[:2] == pytest.approx(head, abs=1e-5)
