"""Safety limits around every backend command (docs/safety.md, docs/robot-backend.md "Safety").

Two layers. The controller's protective monitor holds the armed
:class:`~domain.protective_stop.ProtectiveLimits` at every control step of every motion, dwell and
turn (``RobotBackend.set_protective_limits``) and raises
:class:`~domain.errors.ProtectiveStopError` after it has stopped and backed off. Around it, the
guard arms the limits of the running skill (from ``primitives/limit_table.py``) labelled with the
phase each command belongs to, clamps what a primitive commands (move force guards, spindle torque,
grip force), and checks the filtered sensors after each move; a reading above a limit raises
:class:`~domain.errors.SafetyLimitError`. The primitive base turns either into an
``OutcomeStatus.LIMIT_STOP`` outcome with the reason.
"""

from __future__ import annotations

import math

from domain.errors import SafetyLimitError
from domain.executor import SafetyLimits
from domain.geometry import Pose, Wrench
from domain.protective_stop import ProtectiveLimits
from domain.robot_backend import TURN_SPEED, MotionResult, RobotBackend

TOUCH_SETTLE = 0.03  # s after a designed contact before the limits are checked again


class SafetyGuard:
    """Wraps the limited commands of a backend, arms the controller's limits, checks its sensors."""

    def __init__(
        self, backend: RobotBackend, limits: SafetyLimits, active: ProtectiveLimits | None = None
    ) -> None:
        self.backend = backend
        self.limits = limits
        self.active = active or ProtectiveLimits(
            force=limits.contact_force, sleeve=limits.contact_force, torque=limits.tool_torque
        )
        self._phase = ""

    def arm(self) -> None:
        """Arm the active limits on the controller (before the skill's first command)."""
        self.backend.set_protective_limits(self.active.in_phase(self._phase))

    def phase(self, name: str) -> None:
        """Label what follows (approach, touch, turn, …): a protective stop records it."""
        if name != self._phase:
            self._phase = name
            self.backend.set_protective_limits(self.active.in_phase(name))

    def check(self) -> None:
        """Raise if the wrist force, the sleeve force or the spindle torque is above its limit."""
        limit = self.active.force
        force = math.sqrt(sum(f * f for f in self.backend.wrench().force))
        if force > limit:
            raise SafetyLimitError(f"contact force {force:.1f} N above limit {limit:.0f} N")
        sleeve = self.backend.sleeve_force()
        if sleeve > self.active.sleeve:
            raise SafetyLimitError(f"sleeve force {sleeve:.1f} N above limit {self.active.sleeve:.0f} N")
        torque = abs(self.backend.spindle().torque)
        if torque > self.active.torque * 1.05:
            raise SafetyLimitError(
                f"spindle torque {torque:.1f} N·m above limit {self.active.torque:.0f} N·m"
            )

    def move(
        self,
        target: Pose,
        *,
        speed: float = 0.05,
        force_limit: float | None = None,
        turn_speed: float = TURN_SPEED,
    ) -> MotionResult:
        """Move with the force guard clamped to the contact-force limit, then check the sensors."""
        limit = self.active.force if force_limit is None else min(force_limit, self.active.force)
        self.phase("approach" if limit < self.active.force else "move")
        result = self.backend.move_tool(target, speed=speed, force_limit=limit, turn_speed=turn_speed)
        self.check()
        return result

    def touch(
        self, target: Pose, force_limit: float, *, speed: float = 0.005, retreat_speed: float | None = None,
        retreat: float | None = None,
    ) -> tuple[MotionResult, Wrench]:
        """Move until contact (force above ``force_limit``); on contact back off towards the start; check.

        Returns the motion result and the wrench measured at the moment the guard stopped the move,
        so a designed contact (probe, bump) does not leave the tool pressing into the part. The
        retreat goes at ``retreat_speed`` (default: the touch's own speed); it moves away from the
        contact, so it may be faster than the touch. It goes back ``retreat`` m along the way the
        touch came (default, or if the touch came less far: all the way to the start).
        """
        start = self.backend.tool_pose()
        self.phase("touch")
        result = self.backend.move_tool(
            target, speed=speed, force_limit=min(force_limit, self.active.force)
        )
        wrench = self.backend.wrench()
        if result.stopped_by_force:
            self.phase("retreat")
            back = start if retreat is None else _towards(result.pose, start, retreat)
            self.backend.move_tool(back, speed=retreat_speed or speed, force_limit=1e4)
            self.backend.wait(TOUCH_SETTLE)  # the 100 Hz wrist filter lags the released contact
        self.check()
        return result, wrench

    def spindle(self, velocity: float, torque_limit: float) -> float:
        """Drive the spindle, its torque limit clamped to the mounted tool's; return the limit used."""
        limit = min(torque_limit, self.active.torque, self.limits.torque_of(self.backend.mounted_tool()))
        if velocity != 0.0:
            self.phase("turn")
        self.backend.set_spindle(velocity, limit)
        return limit

    def grip(self, width: float, force: float) -> None:
        """Command the gripper with its force clamped to the grip-force limit."""
        if force > self.limits.grip_force:
            raise SafetyLimitError(f"grip force {force:.0f} N above limit {self.limits.grip_force:.0f} N")
        self.phase("grip")
        self.backend.set_gripper(width, force)


def _towards(here: Pose, start: Pose, distance: float) -> Pose:
    """Return the pose ``distance`` m from ``here`` on the straight line back to ``start`` (at most it)."""
    gap = math.dist(here.position, start.position)
    if gap <= distance:
        return start
    share = distance / gap
    position = tuple(h + share * (s - h) for h, s in zip(here.position, start.position, strict=True))
    return Pose((position[0], position[1], position[2]), start.orientation)
