"""The arm carrier: a KUKA iiwa from ``pybullet_data`` rebuilt as the fixed-base chain of a tool body.

The URDF's link frames, joint axes, limits, masses and inertias are read once in a scratch
client and rebuilt with ``createMultiBody`` so the tool's sleeve, spindle or fingers can hang
from the same fixed-base multibody (bullet's ``JOINT_GEAR`` needs that, see ``carrier``).
Arm links carry no collision or visual shapes: only the tool touches the pack, and the camera
sees no arm. Poses are servoed through ``calculateInverseKinematics`` at every step.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import pybullet as p
import pybullet_data

from domain import frames
from domain.frames import Transform
from sim.physics import PhysicsClient
from sim.tool_chain import ToolChain

ARM_BASE = (0.0, -0.5, 0.0)  # beside the pack's long side
FLANGE_TO_TOOL = 0.06  # m from the last link frame to the tool point
ARM_FORCE = 600.0  # N·m per joint
GRAVITY = 9.81  # m/s², the world's (sim.world sets the same)
HOLD_TORQUE = 2.0  # N·m every force-limited joint keeps, so that the servo still tracks
# the iiwa's links stopped by a rigid contact at the tool within one step: about 5.6 N per mm/s
# above the drives' force (bench safety, "arm: socket sideways into a head"), 10 N per mm/s assumed
ARM_IMPACT = 10000.0
IK_ITERATIONS = 20


@dataclass(frozen=True)
class ArmModel:
    """Link frames and dynamics of the iiwa at zero joint angles."""

    positions: tuple[tuple[float, float, float], ...]
    orientations: tuple[tuple[float, float, float, float], ...]
    axes: tuple[tuple[float, float, float], ...]
    masses: tuple[float, ...]
    inertial: tuple[tuple[float, float, float], ...]
    inertias: tuple[tuple[float, float, float], ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]


@functools.lru_cache(maxsize=1)
def arm_model() -> ArmModel:
    """Read the iiwa's kinematics and dynamics from ``kuka_iiwa/model.urdf`` (once per process)."""
    scratch = PhysicsClient()
    try:
        body = scratch.loadURDF(f"{pybullet_data.getDataPath()}/kuka_iiwa/model.urdf", useFixedBase=True)
        n = scratch.getNumJoints(body)
        world = [scratch.getLinkState(body, i, computeForwardKinematics=1) for i in range(n)]
        frames_at_zero: list[Transform] = [(tuple(s[4]), tuple(s[5])) for s in world]
        base: Transform = ((0.0, 0.0, 0.0), frames.IDENTITY)
        positions, orientations, axes, masses, inertial, inertias, lower, upper = ([] for _ in range(8))
        for i in range(n):
            info = scratch.getJointInfo(body, i)
            parent = base if info[16] < 0 else frames_at_zero[info[16]]
            rel = frames.compose(frames.invert(parent), frames_at_zero[i])
            dyn = scratch.getDynamicsInfo(body, i)
            positions.append(rel[0])
            orientations.append(rel[1])
            axes.append(tuple(info[13]))
            masses.append(float(dyn[0]))
            inertial.append(tuple(dyn[3]))
            inertias.append(tuple(dyn[2]))
            lower.append(float(info[8]))
            upper.append(float(info[9]))
        return ArmModel(*(tuple(v) for v in (positions, orientations, axes, masses, inertial, inertias,
                                              lower, upper)))  # type: ignore[arg-type]
    finally:
        scratch.disconnect()


def arm_chain() -> ToolChain:
    """Return the seven arm links plus a fixed tool-frame link (z pointing back into the flange)."""
    m = arm_model()
    n = len(m.masses)
    flip = list(frames.quat_axis_angle((1.0, 0.0, 0.0), math.pi))
    chain = ToolChain(
        masses=list(m.masses) + [0.01], collisions=[-1] * (n + 1), visuals=[-1] * (n + 1),
        positions=[list(v) for v in m.positions] + [[0.0, 0.0, FLANGE_TO_TOOL]],
        orientations=[list(q) for q in m.orientations] + [flip],
        inertial=[list(v) for v in m.inertial] + [[0.0, 0.0, 0.0]], parents=list(range(n + 1)),
        types=[p.JOINT_REVOLUTE] * n + [p.JOINT_FIXED], axes=[list(a) for a in m.axes] + [[0.0, 0.0, 1.0]],
        tool_link=n, carrier_joints=tuple(range(n)),
        inertias=[list(v) for v in m.inertias] + [[1e-5, 1e-5, 1e-5]], base_position=ARM_BASE)
    return chain


class ArmCarrier:
    """Servo an arm-carried tool through inverse kinematics."""

    def __init__(self, client: Any, body: int, chain: ToolChain, pose: Transform) -> None:
        self._p = client
        self.body = body
        self.joints = chain.carrier_joints
        self.tool_link = chain.tool_link
        self.base = chain.base_position
        model = arm_model()
        self._limits = (list(model.lower), list(model.upper))
        self._dofs = [j for j in range(client.getNumJoints(body))
                      if client.getJointInfo(body, j)[2] != p.JOINT_FIXED]
        for j in self.joints:
            client.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.1)
        self._axes: list[tuple[float, float, float]] = [
            (model.axes[j][0], model.axes[j][1], model.axes[j][2]) for j in self.joints
        ]
        links = range(client.getNumJoints(body))
        self._weights = [(j, client.getDynamicsInfo(body, j)[0] * GRAVITY) for j in links]
        self._drive: tuple[float, float] | None = None  # (force N, torque N·m) when force-limited
        self._forces = [ARM_FORCE] * len(self.joints)
        self.impact = ARM_IMPACT
        self.target: Transform = pose
        self.teleport(pose)

    def _solve(self, pose: Transform, iterations: int) -> list[float]:
        current = [s[0] for s in self._p.getJointStates(self.body, self._dofs)]
        lower = list(self._limits[0]) + current[len(self.joints):]
        upper = list(self._limits[1]) + [q + 1e-6 for q in current[len(self.joints):]]
        ranges = [u - lo for lo, u in zip(lower, upper, strict=True)]
        solution = self._p.calculateInverseKinematics(
            self.body, self.tool_link, pose[0], pose[1], lowerLimits=lower, upperLimits=upper,
            jointRanges=ranges, restPoses=current, maxNumIterations=iterations, residualThreshold=1e-6)
        return list(solution[: len(self.joints)])

    def command(self, pose: Transform) -> None:
        """Servo the tool point towards ``pose`` (IK from the current joint angles)."""
        self.target = pose
        if self._drive is not None:
            self._forces = self._joint_limits(*self._drive)
        self._p.setJointMotorControlArray(self.body, self.joints, p.POSITION_CONTROL,
                                          targetPositions=self._solve(pose, IK_ITERATIONS),
                                          forces=self._forces)

    def _joint_limits(self, force: float, torque: float) -> list[float]:
        """Joint torques that push the tool point with about ``force`` N and turn it with ``torque`` N·m.

        A joint whose axis passes at distance r from the tool point makes force·r of torque to push
        the tool with ``force``. The spindle's reaction ``torque`` is held by the wrist's last joint,
        whose axis is the flange's and so the tool's: giving it to a joint farther up the arm with a
        parallel axis would let that joint push the tool sideways with torque / r. The arm's weight
        is carried by :meth:`pre_step`, not by these.
        """
        states = self._p.getLinkStates(self.body, [*self.joints, self.tool_link])
        tool = states[-1][4]
        limits = []
        for axis_local, state in zip(self._axes, states[:-1], strict=True):
            axis = frames.rotate(state[5], axis_local)
            arm = [t - o for t, o in zip(tool, state[4], strict=True)]
            along = sum(a * b for a, b in zip(arm, axis, strict=True))
            r = math.sqrt(max(sum(a * a for a in arm) - along * along, 0.0))
            limits.append(HOLD_TORQUE + force * r)
        limits[-1] += torque
        return limits

    def teleport(self, pose: Transform) -> None:
        """Put the tool at ``pose`` at rest (the arm back on its base if it was parked)."""
        self._p.resetBasePositionAndOrientation(self.body, self.base, frames.IDENTITY)
        self.target = pose
        for _ in range(4):
            for j, q in zip(self.joints, self._solve(pose, 200), strict=True):
                self._p.resetJointState(self.body, j, q, 0.0)
        self.command(pose)

    def limit_drives(self, force: float | None, torque: float = 0.0) -> None:
        """Force-limit the joints to push the tool with about ``force`` N, weight compensated.

        ``None`` puts the joints back at full torque without compensation (a parked arm).
        """
        self._drive = None if force is None else (force, torque)
        self._forces = [ARM_FORCE] * len(self.joints)
        self.command(self.target)

    def pre_step(self) -> None:
        """Carry the weight of every link at its centre of mass (gravity compensation).

        A tool link's weight is carried on the flange under its centre of mass, so a sleeve still
        hangs on its spring as it does on the stage.
        """
        if self._drive is None:
            return
        states = self._p.getLinkStates(self.body, [j for j, _ in self._weights])
        for (link, weight), state in zip(self._weights, states, strict=True):
            on = link if link <= self.tool_link else self.tool_link
            self._p.applyExternalForce(self.body, on, (0.0, 0.0, weight), state[0], p.WORLD_FRAME)

    def park(self, pose: Transform) -> None:
        """Move the whole arm (its base) out of the way."""
        self._p.resetBasePositionAndOrientation(self.body, pose[0], frames.IDENTITY)

    def pose(self) -> Transform:
        """Measured pose of the tool point."""
        link = self._p.getLinkState(self.body, self.tool_link, computeForwardKinematics=1)
        return (tuple(link[4]), tuple(link[5]))
