"""The nut-runner: spindle with a 12-point socket on a spring-compliant axial sleeve.

Sleeve: prismatic joint under torque control, F = −k·x − c·ẋ − preload, read as k·x (the joint
force sensor shows 100–200 N lateral artefacts there). Spindle: revolute joint under velocity
control with force = the commanded torque limit, never more than the tool's rated torque (its row
of the tool rack, domain/tool_rack.py: 60 N·m for the nut-runner, 300 N·m for the high-torque
runner); its applied motor torque is the torque reading. One body per tool and socket size; the
tool fits the socket for the fastener it is sent to. A deep socket takes the whole height of a
nut (the stud passes up its bore; the sim's stud has no collision shape), a standard one a screw
head's.
"""

from __future__ import annotations

import math
from typing import Any

import pybullet as p

from domain.frames import Transform
from domain.iso_hex import HexSize
from domain.tool_rack import TOOL_RACK, RackTool
from sim.carrier import make_carrier, make_chain
from sim.scenario import ToolSpec
from sim.shape_cache import ShapeCache

SOCKET_FRICTION = 0.3
STALL_RAMP = 1000.0  # N·m/s: how fast the motor builds torque against a stalled spindle


class NutRunner:
    """A nut-runner body of one tool of the rack, carrying its socket for one ISO size."""

    def __init__(self, client: Any, shapes: ShapeCache, size: HexSize, spec: ToolSpec,
                 pose: Transform, carrier: str = "stage", tool: RackTool = TOOL_RACK["nut-runner"]) -> None:
        self._p = client
        self.size = size
        self.tool = tool
        self.rated = tool.torque  # N·m the motor can give
        self.k, self.c, self.preload = spec.sleeve_stiffness, spec.sleeve_damping, spec.sleeve_preload
        # The end plate seats on the head top before the mouth meets the cover.
        self.depth = depth = (size.m if tool.deep else size.k) - 0.001
        links = make_chain(carrier)
        self.sleeve = links.add(0.1, -1, p.JOINT_PRISMATIC, [0, 0, 1])
        self.spindle = links.add(0.1, shapes.socket_collision(size, depth), p.JOINT_REVOLUTE, [0, 0, 1],
                                 parent=self.sleeve, inertial=(0.0, 0.0, depth / 2))
        self.body = links.create(client)
        for link in (self.sleeve, self.spindle):
            client.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                                  lateralFriction=SOCKET_FRICTION, localInertiaDiagonal=[1e-4, 1e-4, 1e-4])
        client.changeDynamics(self.body, self.sleeve, jointLowerLimit=0.0, jointUpperLimit=spec.sleeve_travel)
        client.setJointMotorControl2(self.body, self.sleeve, p.VELOCITY_CONTROL, force=0.0)
        self.carrier = make_carrier(carrier, client, self.body, links, pose)
        self.velocity = 0.0
        self.torque_limit = 0.0
        self.stall_torque: float | None = None  # set while the spindle is stalled on a held head
        self.axial_load = 0.0  # N pushing the socket back, from a coupled head (see socket_coupling)
        self.drive(0.0, 0.0)

    def drive(self, velocity: float, torque_limit: float) -> None:
        """Spindle velocity command (rad/s about tool +z), the torque limit (≤ rated) as motor force."""
        self.velocity, self.torque_limit = velocity, min(torque_limit, self.rated)
        self._p.setJointMotorControl2(self.body, self.spindle, p.VELOCITY_CONTROL, targetVelocity=velocity,
                                      force=max(self.torque_limit, 0.0))

    def pre_step(self) -> tuple[float, float, float]:
        """Apply the sleeve spring; return (sleeve x, spindle angle, spindle applied torque)."""
        (x, xd, _, _), (angle, _, _, torque) = self._p.getJointStates(self.body, (self.sleeve, self.spindle))
        self._p.setJointMotorControl2(self.body, self.sleeve, p.TORQUE_CONTROL,
                                      force=-self.k * x - self.c * xd - self.preload + self.axial_load)
        return x, angle, torque

    def spindle_state(self) -> tuple[float, float, float]:
        """Spindle angle, velocity and applied motor torque."""
        angle, velocity, _, torque = self._p.getJointState(self.body, self.spindle)
        if self.stall_torque is not None:
            return float(angle), 0.0, self.stall_torque
        return float(angle), float(velocity), float(torque)

    def stall(self, dt: float) -> None:
        """Ramp the motor torque towards the limit while the spindle cannot turn."""
        target = math.copysign(self.torque_limit, self.velocity) if self.velocity else 0.0
        now = self.stall_torque or 0.0
        self.stall_torque = now + max(-STALL_RAMP * dt, min(STALL_RAMP * dt, target - now))

    def sleeve_x(self) -> float:
        """Sleeve compression in metres."""
        return float(self._p.getJointState(self.body, self.sleeve)[0])

    def settle(self, spin_angle: float) -> None:
        """Reset the sleeve to rest and the spindle to ``spin_angle`` (after a free-space teleport)."""
        self._p.resetJointState(self.body, self.sleeve, 0.0, 0.0)
        self._p.resetJointState(self.body, self.spindle, spin_angle, self.velocity)
