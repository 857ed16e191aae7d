import pytest
from fake_backend import FakeBackend

from domain.errors import SafetyLimitError
from domain.executor import SafetyLimits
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
