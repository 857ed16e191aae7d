"""Waits that end on what is measured (fingers at rest), and the turn test's torque and float."""

from types import SimpleNamespace

import pytest

from domain.robot_backend import GripperState
from primitives.contact.sleeve_contact import (
    FLOAT_STEP,
    GENTLE_TORQUE,
    TurnLimits,
    hold,
    turn_limits,
    turn_torque,
)
from primitives.motion.finger_settling import settle_fingers
from tests.primitives.fake_backend import FakeBackend


class FakeClosingGripper:
    """A fake gripper closing at 0.1 m/s from ``start`` until it stands on ``stop`` (a nut's flats)."""

    def __init__(self, start: float, stop: float) -> None:
        self.start, self.stop, self.clock = start, stop, 0.0

    def wait(self, seconds: float) -> None:
        self.clock += seconds

    def gripper(self) -> GripperState:
        return GripperState(max(self.stop, self.start - 0.1 * self.clock), 15.0)


def test_the_wait_ends_two_still_readings_after_the_fingers_stop():
    backend = FakeClosingGripper(0.021, 0.013)  # 8 mm to close: 80 ms at 0.1 m/s
    state = settle_fingers(SimpleNamespace(backend=backend), 0.25)  # type: ignore[arg-type]
    assert state.width == pytest.approx(0.013)
    assert 0.08 <= backend.clock <= 0.11


def test_fingers_still_moving_are_waited_for_no_longer_than_the_fixed_wait():
    backend = FakeClosingGripper(0.08, 0.0)  # 80 mm: 0.8 s
    state = settle_fingers(SimpleNamespace(backend=backend), 0.25)  # type: ignore[arg-type]
    assert backend.clock == pytest.approx(0.25) and state.width > 0.05


@pytest.mark.parametrize(
    ("expected", "torque"), [(None, 0.4), (30.0, 0.4), (4.0, 0.4), (0.15, 0.015)]
)
def test_the_turn_test_stays_below_what_a_hand_tight_fastener_breaks_away_at(expected, torque):
    assert turn_torque(0.4, expected) == pytest.approx(torque)


def test_after_a_protective_stop_the_seat_and_the_turn_test_turn_gently_and_float():
    assert turn_limits(0.4, 200.0, 0) == TurnLimits(0.4, 0.4, floating=False)
    assert turn_limits(0.4, 200.0, 1) == TurnLimits(GENTLE_TORQUE, GENTLE_TORQUE, floating=True)
    assert turn_limits(0.4, 0.15, 2).turn_torque == pytest.approx(0.015)  # never more than before


class FakeGuardMoves:
    """A fake guard that moves the fake backend's tool where asked (no limits)."""

    def __init__(self, backend: FakeBackend) -> None:
        self.backend = backend

    def move(self, target, *, speed=0.05, force_limit=None):
        return self.backend.move_tool(target, speed=speed)


def test_a_floating_turn_yields_to_the_lateral_force_and_a_held_one_does_not():
    backend = FakeBackend()
    backend.force = (20.0, 0.0, 5.0)  # N on the sleeve, tool frame (= world here): 20 N along +x
    ctx = SimpleNamespace(backend=backend, guard=FakeGuardMoves(backend))
    hold(ctx, 0.02, floating=False)
    assert backend.moves == []
    hold(ctx, 0.02, floating=True)  # five ticks of at most 0.1 mm along the force, none along the axis
    assert backend.pose.position == pytest.approx((5 * FLOAT_STEP, 0.0, 0.3))
    backend.force = (0.0, 2.0, 5.0)  # inside the dead band: the head holds still
    moved = len(backend.moves)
    hold(ctx, 0.02, floating=True)
    assert len(backend.moves) == moved
