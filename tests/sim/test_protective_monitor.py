"""The controller's protective monitor on the PyBullet cell: limits hold at every physics step."""

from collections.abc import Iterator

import pytest

from domain.errors import ProtectiveStopError, SafetyLimitError
from domain.geometry import Pose
from domain.protective_stop import ProtectiveLimits
from domain.robot_backend import ToolName
from sim.backend import PyBulletBackend
from sim.scenario import load_scenario
from sim.world import build_backend

DOWN = (0.0, 0.0, 0.0, 1.0)


def _press_fingers_on_cover(backend: PyBulletBackend, limits: ProtectiveLimits) -> float:
    """Drive the closed fingers 2 cm into the cover at a commanded 0.25 m/s; return the peak force."""
    backend.change_tool(ToolName.GRIPPER)
    backend.set_gripper(0.0, 20.0)
    backend.wait(0.2)
    top = backend.world.scenario.cover("top").center[2]
    backend.move_tool(Pose((0.12, 0.08, top + 0.03), DOWN), speed=0.25, force_limit=1e4)
    backend.set_protective_limits(limits)
    backend.take_peak_force()
    backend.move_tool(Pose((0.12, 0.08, top - 0.02), DOWN), speed=0.25, force_limit=1e4)
    backend.wait(0.1)
    return backend.take_peak_force()


@pytest.fixture
def unguarded() -> Iterator[PyBulletBackend]:
    backend = build_backend(load_scenario("m10_single"), guarded=False)
    yield backend
    backend.close()


def test_force_limited_drives_keep_a_rigid_press_inside_the_limit(m10: PyBulletBackend) -> None:
    limits = ProtectiveLimits(force=60.0)
    peak = _press_fingers_on_cover(m10, limits)
    assert 0.3 * limits.force < peak <= 1.1 * limits.force


def test_without_the_monitor_the_same_press_goes_far_past_the_limit(unguarded: PyBulletBackend) -> None:
    assert _press_fingers_on_cover(unguarded, ProtectiveLimits(force=60.0)) > 10 * 60.0


def test_a_breach_stops_and_backs_off_within_the_control_period(m10: PyBulletBackend) -> None:
    """The socket pressed on the cover at the drives' 40 N passes a 10 N sleeve limit: stopped at once."""
    top = m10.world.scenario.cover("top").center[2]
    m10.move_tool(Pose((0.12, 0.08, top + 0.03), DOWN), speed=0.25, force_limit=1e4)
    m10.set_protective_limits(ProtectiveLimits(force=80.0, sleeve=10.0, skill="test", phase="pressing"))
    with pytest.raises(ProtectiveStopError) as caught:  # at the sleeve skills' 30 mm/s
        m10.move_tool(Pose((0.12, 0.08, top - 0.02), DOWN), speed=0.03, force_limit=1e4)
    stop = caught.value.stop
    assert isinstance(caught.value, SafetyLimitError)
    assert stop.quantity == "sleeve force" and stop.limit == 10.0 and 10.0 < stop.peak <= 11.0
    assert (stop.skill, stop.phase) == ("test", "pressing")
    assert stop.seconds_to_stop <= 0.002 + 1e-9
    assert stop.backed_off_mm > 0.5
    assert max(stop.curve_value) == pytest.approx(stop.peak)
    assert stop.curve_t[0] < stop.breach_time <= stop.curve_t[-1]
    assert "above the 10 N limit" in stop.describe()
    m10.wait(0.05)  # stopped and clear: the sleeve is back under its limit
    assert m10.sleeve_force() < 10.0


def test_the_arms_drives_are_force_limited_too() -> None:
    """The arm's joints push the tool with about half the limit; a rigid contact stays inside it."""
    backend = build_backend(load_scenario("m10_arm"))
    try:
        x, y, z = next(iter(backend.world.fasteners.values())).frame[0]
        backend.move_tool(Pose((x - 0.04, y, z + 0.03), DOWN), speed=0.25, force_limit=1e4)
        backend.move_tool(Pose((x - 0.04, y, z - 0.002), DOWN), speed=0.05, force_limit=1e4)
        backend.set_protective_limits(ProtectiveLimits(force=80.0))
        backend.take_peak_force()
        backend.move_tool(Pose((x + 0.01, y, z - 0.002), DOWN), speed=0.1, force_limit=1e4)
        assert 20.0 < backend.take_peak_force() <= 1.1 * 80.0
    finally:
        backend.close()


def test_the_spindle_never_gets_more_torque_than_the_armed_limit(m10: PyBulletBackend) -> None:
    m10.set_protective_limits(ProtectiveLimits(torque=20.0))
    m10.set_spindle(1.0, 60.0)
    assert m10.world.runners["M10"].torque_limit == pytest.approx(20.0)


def test_moves_near_the_work_are_clamped_to_the_impact_safe_speed(m10: PyBulletBackend) -> None:
    x, y, z = next(iter(m10.world.fasteners.values())).frame[0]
    m10.move_tool(Pose((x + 0.03, y, z + 0.002), DOWN), speed=0.25, force_limit=1e4)
    m10.set_protective_limits(ProtectiveLimits(force=40.0, speed=0.25))  # impact-safe: 40 / 5000 = 8 mm/s
    start = m10.time()
    m10.move_tool(Pose((x + 0.02, y, z + 0.002), DOWN), speed=0.25, force_limit=1e4)  # 1 cm beside the head
    assert m10.time() - start >= 0.01 / 0.008 - 0.01


def test_a_snapshot_restores_the_armed_limits(m10: PyBulletBackend) -> None:
    m10.set_protective_limits(ProtectiveLimits(force=50.0, phase="before"))
    with m10.snapshot():
        m10.set_protective_limits(ProtectiveLimits(force=20.0, phase="inside"))
    m10.set_spindle(1.0, 60.0)
    assert m10._monitor.limits.phase == "before"
