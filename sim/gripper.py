"""Parallel gripper with semi-cylindrical fingers (tactile paper) for nuts on studs.

Fingers are prismatic joints along tool ±x under position control with the commanded grip
force as motor force; the width reading is the finger gap, the force reading the mean motor force.
"""

from __future__ import annotations

import math
from typing import Any

import pybullet as p

from domain.frames import Transform
from sim.carrier import make_carrier, make_chain
from sim.shape_cache import ShapeCache

FINGER_RADIUS = 0.005
FINGER_LENGTH = 0.025
FINGER_FRICTION = 1.0
MAX_WIDTH = 0.08


class Gripper:
    """The gripper body on its own stage servo."""

    def __init__(self, client: Any, shapes: ShapeCache, pose: Transform, carrier: str = "stage") -> None:
        self._p = client
        finger = client.createCollisionShape(
            p.GEOM_CYLINDER, radius=FINGER_RADIUS, height=FINGER_LENGTH,
            collisionFramePosition=[0, 0, FINGER_LENGTH / 2])
        del shapes
        links = make_chain(carrier)
        a = links.add(0.05, finger, p.JOINT_PRISMATIC, [1, 0, 0], position=(FINGER_RADIUS, 0.0, 0.0),
                  inertial=(0.0, 0.0, FINGER_LENGTH / 2))
        b = links.add(0.05, finger, p.JOINT_PRISMATIC, [-1, 0, 0], position=(-FINGER_RADIUS, 0.0, 0.0),
                  inertial=(0.0, 0.0, FINGER_LENGTH / 2))
        self.body = links.create(client)
        self.fingers = (a, b)
        for link in self.fingers:
            client.changeDynamics(self.body, link, lateralFriction=FINGER_FRICTION, spinningFriction=0.002,
                                  jointLowerLimit=0.0, jointUpperLimit=MAX_WIDTH / 2, jointDamping=0.0,
                                  localInertiaDiagonal=[1e-5, 1e-5, 1e-5])
        self.carrier = make_carrier(carrier, client, self.body, links, pose)
        self.width_cmd, self.force_cmd = MAX_WIDTH, 20.0
        self.command(MAX_WIDTH, 20.0)
        for link in self.fingers:
            client.resetJointState(self.body, link, MAX_WIDTH / 2, 0.0)

    def command(self, width: float, force: float) -> None:
        """Drive each finger to half the opening with at most ``force`` newtons."""
        self.width_cmd, self.force_cmd = width, force
        half = min(max(width, 0.0), MAX_WIDTH) / 2
        for link in self.fingers:
            self._p.setJointMotorControl2(self.body, link, p.POSITION_CONTROL, targetPosition=half,
                                          force=max(force, 0.0), maxVelocity=0.1)

    def reading(self) -> tuple[float, float]:
        """Measured opening (m) and grip force (N)."""
        (qa, _, _, fa), (qb, _, _, fb) = self._p.getJointStates(self.body, self.fingers)
        return float(qa + qb), float(math.fabs(fa) + math.fabs(fb)) / 2.0

    def settle(self) -> None:
        """Put the fingers at their commanded opening (after a teleport)."""
        half = min(max(self.width_cmd, 0.0), MAX_WIDTH) / 2
        for link in self.fingers:
            self._p.resetJointState(self.body, link, half, 0.0)
