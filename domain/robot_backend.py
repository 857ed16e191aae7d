"""The robot a primitive drives: a structural protocol with no simulator in it.

``sim/`` provides the PyBullet implementation; a real cell would provide its
own driver. Primitives depend on this protocol only (convention 8).
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

from domain.geometry import CameraFrame, Pose, Wrench


class ToolName(StrEnum):
    """End effectors the tool changer can mount; values are the PDDL constants."""

    NUT_RUNNER = "nut-runner"
    GRIPPER = "gripper"


@dataclass(frozen=True)
class SpindleState:
    """Nut-runner spindle angle (rad, cumulative), velocity (rad/s) and torque (N·m)."""

    angle: float
    velocity: float
    torque: float


@dataclass(frozen=True)
class GripperState:
    """Finger opening (m) and grip force (N) of the parallel gripper."""

    width: float
    force: float


@dataclass(frozen=True)
class MotionResult:
    """Where a guarded move ended and whether a force guard stopped it."""

    pose: Pose
    stopped_by_force: bool
    max_force: float


@dataclass(frozen=True)
class FastenerPrior:
    """What the pack's drawing says of a fastener: id, kind, size and nominal pose."""

    fastener_id: str
    kind: str  # "screw" or "nut"
    size: str  # ISO size, e.g. "M10"
    nominal_pose: Pose


@runtime_checkable
class RobotBackend(Protocol):
    """The commands and sensors a primitive may use; every call advances sim time if simulated."""

    def priors(self) -> tuple[FastenerPrior, ...]:
        """Return the fasteners the pack drawing lists (nominal poses, not ground truth)."""
        ...

    def time(self) -> float:
        """Return the backend's clock in seconds (sim time in simulation)."""
        ...

    def mounted_tool(self) -> ToolName:
        """Return the end effector on the flange."""
        ...

    def change_tool(self, tool: ToolName) -> None:
        """Mount another end effector (the loose fastener, if any, must be deposited first)."""
        ...

    def tool_pose(self) -> Pose:
        """Return the tool point pose in the world frame."""
        ...

    def move_tool(self, target: Pose, *, speed: float = 0.05, force_limit: float = 60.0) -> MotionResult:
        """Move the tool point to ``target`` in a straight line; stop when contact force exceeds the limit."""
        ...

    def step(self, seconds: float) -> None:
        """Let time pass with the current commands held."""
        ...

    def camera_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        """Capture an RGB-D frame from the eye-in-hand camera, with sensor noise."""
        ...

    def wrench(self) -> Wrench:
        """Return the filtered wrist force/torque reading, with sensor noise."""
        ...

    def sleeve_force(self) -> float:
        """Return the nut-runner's axial sleeve force k·x in newtons (0 when not mounted)."""
        ...

    def set_spindle(self, velocity: float, torque_limit: float) -> None:
        """Drive the nut-runner spindle at ``velocity`` rad/s (positive loosens a right-hand thread)."""
        ...

    def spindle(self) -> SpindleState:
        """Return the spindle's measured angle, velocity and torque."""
        ...

    def set_gripper(self, width: float, force: float) -> None:
        """Command the gripper fingers to an opening ``width`` with at most ``force``."""
        ...

    def gripper(self) -> GripperState:
        """Return the gripper's measured opening and force."""
        ...

    def deposit(self) -> bool:
        """Drop what the tool holds into the parts bin; return whether the bin saw a part arrive."""
        ...

    def snapshot(self) -> AbstractContextManager[None]:
        """Context manager that restores the world on exit (look-ahead without side effects)."""
        ...
