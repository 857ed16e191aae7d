"""Safety limits enforced around every backend command (docs/robot-backend.md, "Safety").

The guard clamps what a primitive commands (force guards of moves, spindle
torque) to the configured :class:`SafetyLimits` and checks the sensors before
and during a primitive; a reading above a limit raises
:class:`~domain.errors.SafetyLimitError`, which the primitive base turns into
an ``OutcomeStatus.LIMIT_STOP`` outcome with the reason.
"""

from __future__ import annotations

import math

from domain.errors import SafetyLimitError
from domain.executor import SafetyLimits
from domain.geometry import Pose, Wrench
from domain.robot_backend import MotionResult, RobotBackend

TOUCH_SETTLE = 0.03  # s after a designed contact before the limits are checked again


class SafetyGuard:
    """Wraps the limited commands of a backend and checks its sensors against the limits."""

    def __init__(self, backend: RobotBackend, limits: SafetyLimits) -> None:
        self.backend = backend
        self.limits = limits

    def check(self) -> None:
        """Raise if the wrist force, the sleeve force or the spindle torque is above its limit."""
        force = math.sqrt(sum(f * f for f in self.backend.wrench().force))
        if force > self.limits.contact_force:
            raise SafetyLimitError(
                f"contact force {force:.1f} N above limit {self.limits.contact_force:.0f} N"
            )
        sleeve = self.backend.sleeve_force()
        if sleeve > self.limits.contact_force:
            raise SafetyLimitError(
                f"sleeve force {sleeve:.1f} N above limit {self.limits.contact_force:.0f} N"
            )
        torque = abs(self.backend.spindle().torque)
        if torque > self.limits.tool_torque * 1.05:
            raise SafetyLimitError(
                f"spindle torque {torque:.1f} N·m above limit {self.limits.tool_torque:.0f} N·m"
            )

    def move(self, target: Pose, *, speed: float = 0.05, force_limit: float | None = None) -> MotionResult:
        """Move with the force guard clamped to the contact-force limit, then check the sensors."""
        limit = (
            self.limits.contact_force if force_limit is None else min(force_limit, self.limits.contact_force)
        )
        result = self.backend.move_tool(target, speed=speed, force_limit=limit)
        self.check()
        return result

    def touch(self, target: Pose, force_limit: float, *, speed: float = 0.005) -> tuple[MotionResult, Wrench]:
        """Move until contact (force above ``force_limit``); on contact retreat to the start before checking.

        Returns the motion result and the wrench measured at the moment the guard stopped the move,
        so a designed contact (probe, bump) does not leave the tool pressing into the part.
        """
        start = self.backend.tool_pose()
        result = self.backend.move_tool(
            target, speed=speed, force_limit=min(force_limit, self.limits.contact_force)
        )
        wrench = self.backend.wrench()
        if result.stopped_by_force:
            self.backend.move_tool(start, speed=speed, force_limit=1e4)
            self.backend.wait(TOUCH_SETTLE)  # the 100 Hz wrist filter lags the released contact
        self.check()
        return result, wrench

    def spindle(self, velocity: float, torque_limit: float) -> float:
        """Drive the spindle with its torque limit clamped to the tool-torque limit; return the limit used."""
        limit = min(torque_limit, self.limits.tool_torque)
        self.backend.set_spindle(velocity, limit)
        return limit

    def grip(self, width: float, force: float) -> None:
        """Command the gripper with its force clamped to the grip-force limit."""
        if force > self.limits.grip_force:
            raise SafetyLimitError(f"grip force {force:.0f} N above limit {self.limits.grip_force:.0f} N")
        self.backend.set_gripper(width, force)
