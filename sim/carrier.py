"""The Cartesian stage: x, y, z slides and a z–y–z wrist whose axes meet at the tool point.

Each tool is one fixed-base multibody: six stage joints (links 0–5, link 5 is the tool frame)
followed by the tool's own joints. Fixed bases matter: bullet's ``JOINT_GEAR`` rows ignore a
floating base, so gear-coupled spindles must sit on a fixed-base chain. The tool frame's origin
is the tool point and its z axis points from the work back to the flange: a tool pose with a
fastener's orientation is coaxial with it and approaches along −z.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
import pybullet as p

from domain import frames
from domain.frames import Transform
from sim.tool_chain import ToolChain

STAGE_JOINTS: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
TOOL_LINK = 5
FORCES = [3000.0] * 3 + [300.0] * 3
# the stage's 3 kg of slides stopped by a rigid contact within one step: up to 4.5 N per mm/s above
# the drives' force (a held nut's flank touched by the fingers, bench safety), 5 N per mm/s assumed
STAGE_IMPACT = 5000.0
LINK_MASS = 0.5
GRAVITY = 9.81  # m/s², the world's (sim.world sets the same)


def stage_chain() -> ToolChain:
    """Return the six stage links x, y, z, α, β, γ; link 5 is the tool frame."""
    return ToolChain(
        masses=[LINK_MASS] * 6, collisions=[-1] * 6, visuals=[-1] * 6, positions=[[0.0, 0.0, 0.0]] * 6,
        orientations=[[0.0, 0.0, 0.0, 1.0]] * 6, inertial=[[0.0, 0.0, 0.0]] * 6, parents=[0, 1, 2, 3, 4, 5],
        types=[p.JOINT_PRISMATIC] * 3 + [p.JOINT_REVOLUTE] * 3,
        axes=[[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1], [0, 1, 0], [0, 0, 1]],
        tool_link=TOOL_LINK, carrier_joints=STAGE_JOINTS)


def make_chain(kind: str) -> ToolChain:
    """Links of the carrier ``kind`` (``stage`` or ``kuka``) to which a tool appends its own."""
    if kind == "kuka":
        from sim.arm_carrier import arm_chain

        return arm_chain()
    return stage_chain()


def make_carrier(kind: str, client: Any, body: int, chain: ToolChain, pose: Transform) -> Carrier:
    """Return the servo of a tool body built on ``make_chain(kind)``."""
    if kind == "kuka":
        from sim.arm_carrier import ArmCarrier

        return ArmCarrier(client, body, chain, pose)
    return StageCarrier(client, body, pose)


def zyz(q: frames.Quat, near: tuple[float, float, float]) -> tuple[float, float, float]:
    """Wrist angles (α, β, γ) with R = Rz(α)·Ry(β)·Rz(γ), the solution closest to ``near``."""
    r = frames.rows(q)
    beta = math.acos(max(-1.0, min(1.0, r[2][2])))
    if math.sin(beta) < 1e-6:
        alpha = near[0]
        total = math.atan2(r[1][0], r[0][0])
        gamma = total - alpha if beta < 1.0 else alpha - total
        return alpha, beta, _unwrap(gamma, near[2])
    alpha = math.atan2(r[1][2], r[0][2])
    gamma = math.atan2(r[2][1], -r[2][0])
    flipped = (alpha + math.pi, -beta, gamma + math.pi)
    a = (_unwrap(alpha, near[0]), beta, _unwrap(gamma, near[2]))
    b = (_unwrap(flipped[0], near[0]), flipped[1], _unwrap(flipped[2], near[2]))
    cost = [sum((x - y) ** 2 for x, y in zip(c, near, strict=True)) for c in (a, b)]
    return a if cost[0] <= cost[1] else b


class Carrier(Protocol):
    """What a tool needs from whatever carries it (stage or arm)."""

    body: int
    target: Transform
    joints: tuple[int, ...]
    impact: float  # N per m/s: a rigid contact met at speed v peaks near impact·v (docs/safety.md)

    def command(self, pose: Transform) -> None:
        """Servo the tool point towards ``pose``."""

    def teleport(self, pose: Transform) -> None:
        """Put the tool at ``pose`` at rest."""

    def park(self, pose: Transform) -> None:
        """Put the unmounted tool out of the way at ``pose``."""

    def pose(self) -> Transform:
        """Measured pose of the tool point."""

    def limit_drives(self, force: float | None, torque: float = 0.0) -> None:
        """Let the drives push with at most ``force`` N at the tool (``None``: their full force).

        ``torque`` is the spindle torque the drives must hold against (arms need it per joint).
        """

    def pre_step(self) -> None:
        """Apply what the controller adds before each physics step (gravity compensation)."""


def _unwrap(angle: float, near: float) -> float:
    return angle + 2 * math.pi * round((near - angle) / (2 * math.pi))


class StageCarrier:
    """Servo the six stage joints of a tool body to tool-point poses."""

    def __init__(self, client: Any, body: int, pose: Transform) -> None:
        self._p = client
        self.body = body
        for j in STAGE_JOINTS:
            client.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                                  localInertiaDiagonal=[1e-3, 1e-3, 1e-3])
        self.target: Transform = pose
        self.joints = STAGE_JOINTS
        self.impact = STAGE_IMPACT
        self._joints: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self._wrist_of: frames.Quat | None = None  # orientation that ``_wrist`` solves
        self._wrist = (0.0, 0.0, 0.0)
        self._forces = FORCES
        # what the z slide carries: every link from the z slide down, tool included
        carried = sum(client.getDynamicsInfo(body, j)[0] for j in range(2, client.getNumJoints(body)))
        self._lift = (0.0, 0.0, carried * GRAVITY)
        self._compensate = False
        self.teleport(pose)

    def limit_drives(self, force: float | None, torque: float = 0.0) -> None:
        """Force-limit the slides to ``force`` N with gravity compensated (``None``: full, uncompensated).

        The wrist keeps its torque: it holds the spindle's reaction whatever ``torque`` is.

        Power and force limiting: with the slides' weight carried by a feed-forward force, what
        the tool can press on the work is the slides' drive force plus the impact of the moving
        mass, so a contact cannot outgrow the protective limit within one control step.
        """
        del torque
        self._compensate = force is not None
        self._forces = FORCES if force is None else [force] * 3 + FORCES[3:]
        self._p.setJointMotorControlArray(self.body, STAGE_JOINTS, p.POSITION_CONTROL,
                                          targetPositions=self._joints, forces=self._forces)

    def pre_step(self) -> None:
        """Carry the slides' weight (the z slide's frame stays parallel to the world's)."""
        if self._compensate:
            self._p.applyExternalForce(self.body, 2, self._lift, (0.0, 0.0, 0.0), p.LINK_FRAME)

    def _solve(self, pose: Transform) -> tuple[float, ...]:
        if pose[1] != self._wrist_of:
            near = (self._joints[3], self._joints[4], self._joints[5])
            self._wrist = zyz(pose[1], near)
            self._wrist_of = pose[1]
        return (*pose[0], *self._wrist)

    def command(self, pose: Transform) -> None:
        """Servo the tool point towards ``pose``."""
        self.target = pose
        self._joints = self._solve(pose)
        self._p.setJointMotorControlArray(self.body, STAGE_JOINTS, p.POSITION_CONTROL,
                                          targetPositions=self._joints, forces=self._forces)

    def teleport(self, pose: Transform) -> None:
        """Put the tool at ``pose`` at rest (free-space moves, tool changes)."""
        self.target = pose
        self._joints = self._solve(pose)
        for j, q in zip(STAGE_JOINTS, self._joints, strict=True):
            self._p.resetJointState(self.body, j, q, 0.0)
        self.command(pose)

    def park(self, pose: Transform) -> None:
        """Put the unmounted tool out of the way at ``pose``."""
        self.teleport(pose)

    def pose(self) -> Transform:
        """Measured pose of the tool point."""
        link = self._p.getLinkState(self.body, TOOL_LINK, computeForwardKinematics=1)
        return (tuple(link[4]), tuple(link[5]))

    def joint_array(self) -> np.ndarray:
        """Commanded stage joint values (for hashing and debugging)."""
        return np.asarray(self._joints)
