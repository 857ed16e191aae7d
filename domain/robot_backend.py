"""The robot a primitive drives: what a real cell offers, as a structural protocol.

Primitives depend on :class:`RobotBackend` only, never on a simulator; ``sim/``
implements it with PyBullet and a real cell implements it with its own driver
(docs/robot-backend.md says how, call by call, for a ROS 2 cell). What only a
simulator can do (snapshot and restore, physics steps, ground truth) is not
here: it is ``sim.sim_control.SimControl``, which no primitive may use.

The contract every implementation guarantees:

* Units and frames: SI units (m, s, rad, N, N·m); poses in the world frame (z up),
  quaternions (x, y, z, w). Angles of the spindle are cumulative (not wrapped).
* Tool frame: origin at the tool point (the socket mouth of the nut-runner, the
  fingertip centre of the gripper), z axis from the work back to the flange. A
  tool pose with a fastener's orientation is coaxial with it; the approach is −z.
* Fastener frames (the drawing's nominal poses, and what vision estimates):
  origin at the hex top centre, z out of the hole, x normal to a flat (flats
  every 60°).
* Blocking: every command returns when it is done (a move has stopped, the tool
  is changed, the part is in the bin); ``time()`` has advanced by what it took.
  Commands not replaced stay in force: the arm holds its last pose, the spindle
  keeps its velocity and torque limit, the gripper its width and force.
* Sensors return the latest filtered reading at the moment of the call, with
  the cell's noise; they move nothing and hold no command back.
* The loose fastener: a fastener that comes off its thread while the tool holds
  it (magnetic socket, closed fingers) stays with the tool until ``deposit()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

from domain.geometry import CameraFrame, Pose, Wrench
from domain.protective_stop import ProtectiveLimits

TURN_SPEED = 2.0  # rad/s a move turns the tool at unless the skill commands otherwise
# rad/s, the wrist's rated speed: a small arm's wrist joints are rated 360°/s (UR3e), the stage's
# z–y–z wrist the same; a skill that turns a grasped nut commands it (primitives/skills/nut_turning.py)
WRIST_SPEED = 2.0 * math.pi


class ToolName(StrEnum):
    """End effectors the tool changer can mount; values are the PDDL constants (domain/tool_rack.py)."""

    NUT_RUNNER = "nut-runner"
    HIGH_TORQUE_RUNNER = "high-torque-runner"
    DEEP_SOCKET_RUNNER = "deep-socket-runner"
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
    """Where a guarded move ended, whether its force guard stopped it, and the peak force (N) on the way."""

    pose: Pose
    stopped_by_force: bool
    max_force: float


@dataclass(frozen=True)
class FastenerPrior:
    """What the pack's drawing says of a fastener: id, kind, size, nominal pose and expected torque.

    ``expected_torque`` is the breakaway (N·m) the drawing's tightening spec leads one to expect
    (None: the drawing gives none); the planner chooses the tool by it (domain/tool_rack.py).
    """

    fastener_id: str
    kind: str  # "screw" or "nut"
    size: str  # ISO size, e.g. "M10"
    nominal_pose: Pose
    expected_torque: float | None = None
    pitch_mm: float | None = None  # the thread's pitch if the drawing gives a fine one (None: coarse)


@runtime_checkable
class RobotBackend(Protocol):
    """The commands and sensors of a disassembly cell that primitives may use (see the module docstring)."""

    # -- the pack drawing and the clock ------------------------------------------------------------
    def priors(self) -> tuple[FastenerPrior, ...]:
        """Return the fasteners the pack drawing lists: nominal poses (fastener frames), not measurements.

        The drawing may list fasteners that are missing from the pack; the list does not change.
        """
        ...

    def time(self) -> float:
        """Return the cell's monotonic clock in seconds (sim time in simulation)."""
        ...

    # -- tool changer -------------------------------------------------------------------------------
    def mounted_tool(self) -> ToolName:
        """Return the end effector on the flange, as the tool changer reports it."""
        ...

    def change_tool(self, tool: ToolName) -> None:
        """Mount ``tool`` at the rack and come back to the home pose; blocks until it is mounted.

        Mounting the tool already mounted does nothing. Raises
        :class:`~domain.errors.BackendError` while the tool holds a loose fastener (deposit it first).
        """
        ...

    # -- motion -------------------------------------------------------------------------------------
    def tool_pose(self) -> Pose:
        """Return the measured tool point pose (tool frame in the world frame)."""
        ...

    def move_tool(
        self, target: Pose, *, speed: float = 0.05, force_limit: float = 60.0, turn_speed: float = TURN_SPEED
    ) -> MotionResult:
        """Move the tool point to ``target`` on a guarded straight line; block until it stops.

        The position follows the straight line at ``speed`` m/s, the orientation is interpolated
        (slerp) at ``turn_speed`` rad/s, at most the wrist's rated :data:`WRIST_SPEED`. The move
        stops, holding the pose reached, as soon as the filtered wrist force magnitude exceeds
        ``force_limit`` N. With the nut-runner mounted, the socket for the size of the drawing
        fastener nearest ``target`` is fitted first (with a spindle tool mounted: any nut-runner of
        the rack).
        """
        ...

    def set_protective_limits(self, limits: ProtectiveLimits) -> None:
        """Arm the limits the controller holds from now on, at every control step (docs/safety.md).

        While any command runs (a move, a dwell, a turn of the spindle, the fingers closing) the
        controller compares the wrist force magnitude, the sleeve force and the spindle torque with
        ``limits``, and clamps the speed of moves near the work to ``limits.speed``. On a breach it
        stops the motion and the spindle and backs the tool off along the measured force within one
        control period; the blocking command then raises
        :class:`~domain.errors.ProtectiveStopError` with the peak, the limit, the phase and the
        force curve. The drives are force-limited to a share of ``limits.force`` (power and force
        limiting), so a contact cannot build up faster than the controller can stop it.
        """
        ...

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` pass with every command held (the arm, the spindle and the gripper keep theirs).

        Primitives dwell with it: to let the spindle turn, the fingers close, a filter settle.
        """
        ...

    # -- sensors ------------------------------------------------------------------------------------
    def camera_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        """Capture an RGB-D frame (metric depth, 0 = no return) from the eye-in-hand camera.

        The frame's ``camera_pose`` is the OpenCV optical frame (x right, y down, z along the view)
        at the moment of capture. The camera is rigid on the tool and looks along tool −z.
        """
        ...

    def camera_pose(self, tool: Pose) -> Pose:
        """Return the optical-frame pose the camera has when the tool point is at ``tool``.

        A cell knows it from its hand-eye calibration (flange to camera) and the tool point offset;
        nothing moves.
        """
        ...

    def wrench(self) -> Wrench:
        """Return the low-pass filtered wrist force/torque (tool frame; torque about the tool point).

        Pressing the tool down on a part reads +z force.
        """
        ...

    def joint_torques(self) -> tuple[float, ...]:
        """Return the measured joint efforts of the arm, base to wrist (N·m revolute, N prismatic)."""
        ...

    # -- nut-runner ---------------------------------------------------------------------------------
    def sleeve_force(self) -> float:
        """Return the axial force k·x (N) of the mounted nut-runner's sleeve (0 for the gripper)."""
        ...

    def set_spindle(self, velocity: float, torque_limit: float) -> None:
        """Drive the spindle at ``velocity`` rad/s about tool +z with at most ``torque_limit`` N·m.

        Positive loosens a right-hand thread when the tool is coaxial with the fastener. Against a
        load above the limit the spindle stalls (velocity 0) and reports the limit as its torque.
        Returns at once; the command holds until replaced.
        """
        ...

    def spindle(self) -> SpindleState:
        """Return the spindle's measured angle (rad, cumulative), velocity (rad/s) and torque (N·m)."""
        ...

    # -- gripper and parts bin ----------------------------------------------------------------------
    def set_gripper(self, width: float, force: float) -> None:
        """Command the fingers to an opening of ``width`` m with at most ``force`` N (gripper mounted).

        The fingers close along tool ±x. Returns at once; the command holds until replaced.
        """
        ...

    def gripper(self) -> GripperState:
        """Return the gripper's measured finger opening (m) and grip force (N)."""
        ...

    def part_present(self) -> bool:
        """Return whether the mounted tool carries a loose part, whichever fastener it came from.

        A cell reads it from the socket's part-presence sensor (the magnetic socket's inductive
        switch) or from the closed fingers' opening; the loop checks it after every action, so a
        fastener that comes off its thread unannounced is deposited, never left in the tool.
        """
        ...

    def deposit(self) -> bool:
        """Carry what the tool holds to the parts bin, drop it and come back; block until back.

        Returns what the bin sensor says: whether a part arrived. False when the tool held nothing.
        """
        ...
