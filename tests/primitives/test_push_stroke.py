"""Push's stroke: its height over the tool footprint, beside a nut for what lies in its finger ring."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.observation import FastenerKind, FastenerReading
from domain.robot_backend import FastenerPrior
from primitives.cell_config import CellConfig
from primitives.skills.push import OVER_COVER, OVER_HEAD_CLEARANCE, RIDE, SIDE_MARGIN, Push, finger_ring

CENTRE = np.array([0.0, 0.0, 0.104])  # the head top, cover plane at z = 0.1
NORMAL = np.array([0.0, 0.0, 1.0])
M6 = FastenerReading("s1", FastenerKind.SCREW, "M6")


def surface(centre_xy: tuple[float, float], bottom_z: float, radius: float) -> np.ndarray:
    """The camera-visible top surface of a cable along y: points of its upper half, 1 mm apart."""
    points = []
    for y in np.arange(-0.04, 0.04, 0.001):
        for a in np.linspace(0.0, math.pi, 13):
            x = centre_xy[0] + radius * math.cos(a)
            z = bottom_z + radius + radius * math.sin(a)
            points.append((x, centre_xy[1] + y, z))
    return np.asarray(points)


def cable(centre_xy: tuple[float, float], bottom_z: float, radius: float = 0.0045) -> np.ndarray:
    """What of that surface stands more than 3 mm over the head top."""
    blob = surface(centre_xy, bottom_z, radius)
    return blob[blob[:, 2] > CENTRE[2] + 0.003]


def test_a_cable_on_the_head_is_met_at_its_middle():
    blob = cable((0.0, 0.0), bottom_z=CENTRE[2])
    assert Push._stroke_height(M6, CENTRE, NORMAL, blob) == pytest.approx(0.0045, abs=2e-4)


def test_a_cable_on_the_cover_against_the_head_is_stroked_just_over_the_head_top():
    # 10 mm from the axis, resting on the cover: its middle is 0.5 mm above the M6 head top
    blob = cable((0.010, 0.0), bottom_z=0.1)
    assert Push._stroke_height(M6, CENTRE, NORMAL, blob) == OVER_HEAD_CLEARANCE


def test_a_taller_thing_outside_the_footprint_does_not_raise_the_stroke():
    on_head = cable((0.0, 0.0), bottom_z=CENTRE[2])
    tall = np.array([[0.045, 0.0, CENTRE[2] + 0.02], [0.046, 0.001, CENTRE[2] + 0.02]])  # a stud 45 mm away
    assert Push._stroke_height(M6, CENTRE, NORMAL, np.vstack([on_head, tall])) == pytest.approx(
        Push._stroke_height(M6, CENTRE, NORMAL, on_head)
    )


def test_a_foam_block_on_a_nut_is_met_at_half_its_top():
    nut = FastenerReading("n1", FastenerKind.NUT, "M8")
    top = CENTRE[2] + 0.022
    xs = np.arange(-0.02, 0.02, 0.002)
    blob = np.array([(x, y, top) for x in xs for y in xs])
    assert Push._stroke_height(nut, CENTRE, NORMAL, blob) == pytest.approx(0.011)


def test_a_cable_against_a_nuts_side_is_pushed_beside_the_nut_at_its_middle():
    # an M8 nut (13 mm flats, 15 mm corners, 6.8 mm tall) on the cover at z = 0.1; a 4.5 mm cable
    # on the cover against its +x flat: lower than the nut's top, in the ring the fingers come down in
    nut = FastenerReading("n1", FastenerKind.NUT, "M8")
    top = np.array([0.0, 0.0, 0.1068])
    inner, outer, floor = finger_ring(nut)
    assert inner > 0.0075 and floor == pytest.approx(-0.0034 + 0.0005)  # beyond the corners, half down
    seen = surface((0.0065 + 0.00225, 0.0), bottom_z=0.1, radius=0.00225)
    assert seen[:, 2].max() < top[2]  # nothing over the top...
    rel = seen - top
    radial = np.linalg.norm(rel[:, :2], axis=1)
    blob = seen[(radial >= inner) & (radial <= outer) & (rel[:, 2] > floor)]
    assert len(blob) >= 10  # ...but it stands in the fingers' ring
    direction = np.array([1.0, 0.0, 0.0])
    start, end, height, axis = Push.stroke_path(nut, top, NORMAL, direction, blob, 0.0068)
    assert tuple(axis) == pytest.approx((0.0, 0.0, 1.0))
    assert start[2] == pytest.approx(0.1) and end[2] == pytest.approx(0.1)  # on the cover plane
    assert height == OVER_COVER  # the 4.5 mm cable's middle less RIDE is below the lowest a stroke goes
    assert height < top[2] - 0.1  # below the nut's top
    side = abs(start[1] - top[1])
    assert side >= hex_size("M8").corner_radius + 0.005 and abs(end[1] - top[1]) == pytest.approx(side)
    assert end[0] > blob[:, 0].max() and start[0] < blob[:, 0].min()


def test_a_round_cable_beside_a_small_head_is_pushed_beside_it_below_its_middle():
    # a 9 mm cable on the cover against an M6 head (4 mm tall): its middle is 0.5 mm over the head
    # top; a socket passing over the head would meet it above its middle and ride over it
    blob = cable((0.009, 0.0), bottom_z=0.1)
    direction = np.array([1.0, 0.0, 0.0])
    radius = hex_size("M6").socket_radius
    start, end, height, axis = Push.stroke_path(
        M6, CENTRE, NORMAL, direction, blob, 0.004, tool_radius=radius
    )
    assert height == pytest.approx(0.0045 - RIDE)  # over the cover, below the cable's middle
    assert start[2] == pytest.approx(0.1) and tuple(axis) == pytest.approx((0.0, 0.0, 1.0))
    assert abs(start[1]) == pytest.approx(hex_size("M6").corner_radius + radius + SIDE_MARGIN)
    assert start[0] < blob[:, 0].min() - radius  # it comes down clear of the cable


def test_a_side_stroke_follows_the_cover_not_a_leaning_head():
    lean = math.radians(3.0)
    axis_of_head = np.array([math.sin(lean), 0.0, math.cos(lean)])
    blob = cable((0.009, 0.0), bottom_z=0.1)
    start, end, height, axis = Push.stroke_path(
        M6, CENTRE, axis_of_head, np.array([1.0, 0.0, 0.0]), blob, 0.004, cover_normal=NORMAL
    )
    assert tuple(axis) == pytest.approx((0.0, 0.0, 1.0))
    assert start[2] == pytest.approx(end[2], abs=1e-9)  # level over the cover along the whole stroke


def test_a_block_off_to_one_side_is_pushed_on_its_side():
    # a foam block beside an M6 head, mostly at y > 0, lower than an over-head stroke could meet
    xs = np.arange(0.0, 0.03, 0.002)
    ys = np.arange(-0.004, 0.02, 0.002)
    blob = np.array([(0.008 + x, y, 0.1062) for x in xs for y in ys])
    start, _, _, _ = Push.stroke_path(M6, CENTRE, NORMAL, np.array([1.0, 0.0, 0.0]), blob, 0.004)
    assert start[1] > 0.0


def test_a_neighbours_head_in_a_nuts_finger_ring_is_no_obstacle():
    priors = (
        FastenerPrior("n1", "nut", "M6", Pose((0.0, 0.0, 0.1052))),
        FastenerPrior("s2", "screw", "M10", Pose((0.025, 0.0, 0.1064))),  # its corners 15.8 mm from n1
        FastenerPrior("s3", "screw", "M10", Pose((0.0, 0.025, 0.1064))),
    )
    seen = Pose((0.0251, 0.0, 0.1064))
    located = FastenerReading("s2", FastenerKind.SCREW, "M10", pose=seen, pose_std_mm=0.3)
    taken = FastenerReading("s3", FastenerKind.SCREW, "M10", in_bin=True)
    ctx = SimpleNamespace(
        backend=SimpleNamespace(priors=lambda: priors),
        observation=SimpleNamespace(fasteners={"s2": located, "s3": taken}),
        config=CellConfig(),
    )
    (place, radius), = Push._neighbours(ctx, "n1")  # not itself, not what is in the bin
    assert tuple(place) == pytest.approx((0.0251, 0.0, 0.1064))
    assert radius == pytest.approx(hex_size("M10").corner_radius + 0.003 + 0.0003)
    inner, outer, _ = finger_ring(FastenerReading("n1", FastenerKind.NUT, "M6"))
    assert 0.025 - radius < outer  # the ring reaches the neighbour's head: without this, pushed at


def test_a_tall_block_beside_a_head_is_stroked_where_it_lies_not_on_the_heads_line():
    # a foam block 18 mm tall on the cover 9-25 mm to the side of an M6 head, spanning the push
    xs = np.arange(-0.01, 0.04, 0.002)
    ys = np.arange(0.009, 0.025, 0.002)
    blob = np.array([(x, y, 0.118) for x in xs for y in ys])
    start, end, height, axis = Push.stroke_path(
        M6, CENTRE, NORMAL, np.array([1.0, 0.0, 0.0]), blob, 0.004, tool_radius=hex_size("M6").socket_radius
    )
    assert tuple(axis) == pytest.approx((0.0, 0.0, 1.0)) and height > OVER_HEAD_CLEARANCE  # over the head
    near = blob[np.hypot(blob[:, 0], blob[:, 1]) <= 0.02]
    assert start[1] == pytest.approx(float(np.median(near[:, 1]))) and end[1] == pytest.approx(start[1])
