import pytest
from fake_backend import FakeBackend

from domain.errors import SafetyLimitError
from domain.executor import SafetyLimits
from domain.geometry import Pose
from primitives.limit_table import protective_limits
from primitives.safety_guard import SafetyGuard


def test_spindle_torque_is_clamped_to_the_tool_limit() -> None:
    backend = FakeBackend()
    used = SafetyGuard(backend, SafetyLimits(tool_torque=60.0)).spindle(12.0, 200.0)
    assert used == 60.0 and backend.spindle_cmd == (12.0, 60.0)


def test_check_raises_on_torque_and_force() -> None:
    backend = FakeBackend()
    guard = SafetyGuard(backend, SafetyLimits(tool_torque=60.0, contact_force=80.0))
    guard.check()
    backend.torque = 70.0
    with pytest.raises(SafetyLimitError, match="torque"):
        guard.check()
    backend.torque, backend.force = 0.0, (90.0, 0.0, 0.0)
    with pytest.raises(SafetyLimitError, match="contact force"):
        guard.check()


def test_grip_force_above_limit_is_refused() -> None:
    with pytest.raises(SafetyLimitError):
        SafetyGuard(FakeBackend(), SafetyLimits(grip_force=120.0)).grip(0.02, 150.0)


def test_a_touch_arms_the_skills_touch_speed_and_every_command_its_phase() -> None:
    backend = FakeBackend()
    guard = SafetyGuard(backend, SafetyLimits(), protective_limits("explore", SafetyLimits()))
    guard.arm()
    guard.move(backend.tool_pose(), force_limit=10.0)
    guard.touch(backend.tool_pose(), 4.0, speed=0.01)
    guard.spindle(1.0, 5.0)
    phases = [(a.phase, a.speed) for a in backend.armed]
    assert phases[0][0] == "" and phases[1] == ("approach", 0.02)
    assert ("touch", 0.005) in phases and phases[-1][0] == "turn"
    assert all(a.skill == "explore" and a.force == 80.0 for a in backend.armed)


def test_a_touch_backs_off_the_asked_distance_along_its_way_or_to_its_start() -> None:
    backend = FakeBackend()
    guard = SafetyGuard(backend, SafetyLimits(), protective_limits("explore", SafetyLimits()))
    backend.pose = Pose((0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))
    backend.force = (5.0, 0.0, 0.0)  # the fake stops every guarded move at once, at its target
    goal = Pose((0.02, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))
    guard.touch(goal, 4.0, retreat=0.0035)
    assert backend.moves[-1].position == pytest.approx((0.0165, 0.0, 0.1))
    backend.pose = Pose((0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))
    guard.touch(goal, 4.0, retreat=0.05)  # farther than the touch came: back at the start
    assert backend.moves[-1].position == pytest.approx((0.0, 0.0, 0.1))
    backend.pose = Pose((0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))
    guard.touch(goal, 4.0)
    assert backend.moves[-1].position == pytest.approx((0.0, 0.0, 0.1))
