"""The probe's evidence describes the socket where the probe leaves it."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from domain.geometry import Pose
from domain.robot_backend import SpindleState
from primitives.cell_config import CellConfig
from primitives.contact.sleeve_contact import active_probe
from primitives.recorder import Recorder
from tests.primitives.fake_backend import FakeBackend

TOP = 0.3  # m: the tool point when the rim stands on the head top, the head top's height


class FakeCammedSocket(FakeBackend):
    """A fake socket cammed onto a head's edge: it slips off at the first lateral move, then drops over.

    Cammed, the stage holds it 53 N sideways with the sleeve pressed (10.8 N) and the socket turns
    freely on the head top. The first lateral move lets it go: the sleeve falls to 2 N. Pressed
    down again by 4 mm, it stands over the flats: 10 N, and the socket no longer turns.
    """

    def __init__(self) -> None:
        super().__init__()
        self.pose = Pose((0.0, 0.0, TOP))
        self.phase = "cammed"
        self.angle = 0.0
        self.force = (53.0, 0.0, 0.0)

    def move_tool(self, target, *, speed=0.05, force_limit=60.0, turn_speed=0.0):
        moved = np.subtract(target.position, self.pose.position)
        if self.phase == "cammed" and math.hypot(moved[0], moved[1]) > 1e-4:
            self.phase, self.force = "slipped", (0.0, 0.0, 0.0)
        result = super().move_tool(target, speed=speed, force_limit=1e9)
        if self.phase == "slipped" and target.position[2] <= TOP - 0.004:
            self.phase = "seated"
        return result

    def sleeve_force(self) -> float:
        return {"cammed": 10.8, "slipped": 2.0, "seated": 10.0}[self.phase]

    def wait(self, seconds: float) -> None:
        super().wait(seconds)
        if self.phase != "seated":
            self.angle += self.spindle_cmd[0] * seconds

    def spindle(self) -> SpindleState:
        return SpindleState(self.angle, self.spindle_cmd[0], self.torque)


class FakeGuard:
    """A fake guard that moves the fake backend where asked, with no limits to check."""

    def __init__(self, backend: FakeBackend) -> None:
        self.backend = backend

    def move(self, target, *, speed=0.05, force_limit=None):
        return self.backend.move_tool(target, speed=speed)

    def touch(self, target, force_limit, *, speed=0.005):
        return self.backend.move_tool(target, speed=speed), self.backend.wrench()

    def spindle(self, velocity, torque_limit):
        self.backend.set_spindle(velocity, torque_limit)
        return torque_limit


def probe(again: bool):
    backend = FakeCammedSocket()
    ctx = SimpleNamespace(
        backend=backend, guard=FakeGuard(backend), config=CellConfig(), recorder=Recorder(),
        sample_forces=lambda: None,
    )
    geo = SimpleNamespace(
        head_top=np.array([0.0, 0.0, TOP]), normal=np.array([0.0, 0.0, 1.0]), turn_torque=0.4,
        floating=False, socket_depth=0.005, protrusion=0.0056,
    )
    return active_probe(ctx, geo, again=again), backend


def test_a_socket_that_slipped_off_during_the_moves_is_pressed_back_and_probed_again():
    stale, _ = probe(again=False)
    assert min(abs(a) for a in stale.turn_angles) > math.radians(10)  # what it was before it slipped
    evidence, backend = probe(again=True)
    assert backend.phase == "seated" and backend.sleeve_force() == 10.0
    assert max(abs(a) for a in evidence.turn_angles) == 0.0  # the turn of the socket over the flats
    assert evidence.rim_offset < stale.rim_offset - 0.003  # where it stands now, 4 mm lower
    assert evidence.sleeve_change == pytest.approx((0.0,) * 4)
