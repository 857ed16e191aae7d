"""Explore and grasp keep the fingers out of neighbouring fasteners; the nut grip force per size."""

import math

import numpy as np
import pytest

from domain.iso_hex import ISO_SIZES, hex_size
from primitives.cell_config import CellConfig
from primitives.skills.explore import (
    FINGER_RADIUS,
    MIN_CONTACTS,
    PROBES,
    Keepout,
    off_nut,
    probe_directions,
)
from primitives.skills.grasp import OPEN_MARGIN, closing_yaw

M8 = hex_size("M8")


def _neighbour(at: tuple[float, float], margin: float = 0.001) -> Keepout:
    return Keepout(np.array(at), M8.corner_radius + FINGER_RADIUS + margin)


def test_a_lone_nut_is_probed_from_nine_directions_forty_degrees_apart() -> None:
    angles = probe_directions(M8.corner_radius, 0.03, [])
    assert len(angles) == PROBES
    assert np.diff(angles) == pytest.approx(2 * math.pi / PROBES)


def test_no_probe_sweeps_into_a_neighbour_thirty_millimetres_away() -> None:
    neighbour = _neighbour((0.03, 0.0))
    angles = probe_directions(M8.corner_radius, 0.03, [neighbour])
    assert len(angles) >= MIN_CONTACTS
    for angle in angles:
        out = np.array([math.cos(angle), math.sin(angle)])
        for r in np.linspace(M8.corner_radius, 0.03, 50):
            assert np.linalg.norm(r * out - neighbour.centre) >= neighbour.radius


def test_a_nut_in_a_row_still_gets_enough_directions() -> None:
    row = [_neighbour((0.03, 0.0), 0.006), _neighbour((-0.03, 0.0), 0.006)]
    assert len(probe_directions(M8.corner_radius, 0.03, row)) >= MIN_CONTACTS


def test_the_fingers_close_on_the_pair_of_flats_that_keeps_them_off_a_neighbour() -> None:
    opening = M8.s + OPEN_MARGIN
    side = 0.0  # flats' normals at 90°, 150°, 210° (mod 180°): one pair closes along y
    lone = closing_yaw(side, opening, [])
    assert lone == pytest.approx(side + math.pi / 2)  # a lone nut keeps the first pair
    beside = _neighbour((0.0, 0.022))  # a neighbour above the nut, in the first pair's way
    yaw = closing_yaw(side, opening, [beside])
    along = abs(math.sin(yaw))  # how much the closing axis points at the neighbour
    assert along < abs(math.sin(lone))
    reach = opening / 2 + FINGER_RADIUS
    for sign in (1, -1):
        finger = sign * reach * np.array([math.cos(yaw), math.sin(yaw)])
        assert np.linalg.norm(finger - beside.centre) >= beside.radius


def test_nut_grip_force_turns_a_hand_tight_nut_and_stays_within_the_gripper() -> None:
    cell = CellConfig()
    forces = {size: cell.nut_grip_force(size) for size in ISO_SIZES}
    for size, force in forces.items():
        assert cell.min_nut_grip <= force <= cell.grip_force
        torque = cell.finger_friction * force * hex_size(size).s
        assert torque >= cell.nut_torque or force == cell.grip_force
    ordered = sorted(ISO_SIZES, key=lambda size: hex_size(size).s)
    assert [forces[size] for size in ordered] == sorted(forces.values(), reverse=True)


def _finger_stops(
    size: str, yaw: float, angles: np.ndarray, centre: tuple[float, float] = (0.0, 0.0)
) -> np.ndarray:
    """Return where a round finger moving in to the located centre along each angle meets the hexagon."""
    turns = [yaw + k * math.pi / 3 for k in range(7)]
    corners = [hex_size(size).corner_radius * np.array([math.cos(t), math.sin(t)]) for t in turns]
    edge = np.concatenate([np.linspace(a, b, 200) for a, b in zip(corners, corners[1:], strict=False)])
    edge += np.asarray(centre)
    stops = []
    for angle in angles:
        out = np.array([math.cos(angle), math.sin(angle)])
        far, near = 0.05, 0.0  # the finger centre's distance from the located centre
        for _ in range(40):  # bisection on where the finger first touches the flank
            mid = (far + near) / 2
            if np.min(np.linalg.norm(edge - mid * out, axis=1)) > FINGER_RADIUS:
                far = mid
            else:
                near = mid
        stops.append(far * out)
    return np.array(stops)


@pytest.mark.parametrize("size", ["M5", "M8", "M12", "M16"])
@pytest.mark.parametrize("yaw", [0.0, 0.2, math.pi / 6])
def test_every_stop_on_a_nut_is_on_it_whatever_its_turn_and_centre_error(size: str, yaw: float) -> None:
    angles = np.arange(PROBES) * 2 * math.pi / PROBES + 0.1
    slack = 0.0003
    stops = _finger_stops(size, yaw, angles, centre=(slack * 0.7, -slack * 0.7))
    assert not off_nut(stops, slack).any()


@pytest.mark.parametrize("size", ["M5", "M8", "M12"])
def test_a_stop_on_a_cable_against_the_flank_is_not_taken_for_the_nut(size: str) -> None:
    # a 4 mm cable lying against one flat: the finger square on that flat meets the cable first
    dims = hex_size(size)
    angles = np.arange(PROBES) * 2 * math.pi / PROBES
    stops = _finger_stops(size, math.pi / 6, angles)  # flats face 0°, 60°, …: probe 0 is square on one
    stops[0] = (dims.s / 2 + 0.004 + FINGER_RADIUS) * np.array([1.0, 0.0])
    assert off_nut(stops, 0.0003).tolist() == [True] + [False] * (PROBES - 1)
