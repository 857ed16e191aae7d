"""A small kinematic fake of RobotBackend for unit tests of the skill machinery (no physics)."""

from __future__ import annotations

import numpy as np

from domain.geometry import CameraFrame, CameraIntrinsics, Pose, Wrench
from domain.protective_stop import ProtectiveLimits
from domain.robot_backend import TURN_SPEED, FastenerPrior, GripperState, MotionResult, SpindleState, ToolName


class FakeBackend:
    """Moves instantly, measures what the test sets (``force``, ``torque``), deposits if ``holding``."""

    def __init__(self, priors: tuple[FastenerPrior, ...] = (), tool: ToolName = ToolName.NUT_RUNNER) -> None:
        self._priors = priors
        self.tool = tool
        self.pose = Pose((0.0, 0.0, 0.3))
        self.clock = 0.0
        self.force = (0.0, 0.0, 0.0)
        self.torque = 0.0
        self.spindle_cmd = (0.0, 0.0)
        self.holding = False
        self.moves: list[Pose] = []
        self.armed: list[ProtectiveLimits] = []

    def priors(self) -> tuple[FastenerPrior, ...]:
        return self._priors

    def time(self) -> float:
        return self.clock

    def mounted_tool(self) -> ToolName:
        return self.tool

    def change_tool(self, tool: ToolName) -> None:
        self.tool = tool
        self.clock += 6.0

    def tool_pose(self) -> Pose:
        return self.pose

    def move_tool(
        self, target: Pose, *, speed: float = 0.05, force_limit: float = 60.0, turn_speed: float = TURN_SPEED
    ) -> MotionResult:
        self.moves.append(target)
        self.pose = target
        self.clock += 0.1
        return MotionResult(
            target, float(np.linalg.norm(self.force)) > force_limit, float(np.linalg.norm(self.force))
        )

    def wait(self, seconds: float) -> None:
        self.clock += seconds

    def camera_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        intr = CameraIntrinsics(width, height, 200.0, 200.0, width / 2, height / 2)
        return CameraFrame(
            np.zeros((height, width, 3), np.uint8),
            np.zeros((height, width), np.float32),
            intr,
            self.camera_pose(self.pose),
            self.clock,
        )

    def camera_pose(self, tool: Pose) -> Pose:
        return tool  # the fake's camera sits at the tool point

    def wrench(self) -> Wrench:
        return Wrench(self.force, (0.0, 0.0, 0.0))

    def joint_torques(self) -> tuple[float, ...]:
        return (0.0,) * 6

    def sleeve_force(self) -> float:
        return 0.0

    def set_spindle(self, velocity: float, torque_limit: float) -> None:
        self.spindle_cmd = (velocity, torque_limit)

    def spindle(self) -> SpindleState:
        return SpindleState(0.0, self.spindle_cmd[0], self.torque)

    def set_gripper(self, width: float, force: float) -> None:
        pass

    def gripper(self) -> GripperState:
        return GripperState(0.0, 0.0)

    def set_protective_limits(self, limits: ProtectiveLimits) -> None:
        self.armed.append(limits)

    def part_present(self) -> bool:
        return self.holding

    def deposit(self) -> bool:
        arrived, self.holding = self.holding, False
        return arrived
