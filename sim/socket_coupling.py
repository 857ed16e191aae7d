"""When the socket sits on a head, couple spindle and head rotation with a gear constraint.

Contacts decide whether a head can enter the 12-point socket (ribs block a misaligned corner);
once it is inside, the socket–head contact is replaced: torque by a ``JOINT_GEAR`` constraint of
ratio −1 between spindle and head joints (torque through rib contacts is unreliable at 100
solver iterations, and rib contacts of a turning, rising head blow up), axial contact by
a stiff one-sided spring between the socket's end plate and the head top acting on the sleeve.
While the fastener is not broken away the spindle stalls: its motor then
reports the torque limit, and the thread model breaks away when that reaches the breakaway torque.
"""

from __future__ import annotations

import math
from typing import Any

import pybullet as p

from domain import frames
from sim.nut_runner import NutRunner
from sim.thread_model import REVOLUTE, ThreadedFastener, ThreadState

LATERAL_TOLERANCE = 0.0015  # m between socket and head axes
TILT_TOLERANCE = math.radians(6.0)
ANGLE_TOLERANCE = math.radians(6.0)  # about the nearest 12-point entry angle
MIN_INSERTION = 0.25  # fraction of the hex height inside the socket to couple
KEEP_INSERTION = 0.1  # ... and to stay coupled (hysteresis: no flapping at the threshold)
KEEP_LATERAL = 0.003  # m
COUPLING_TORQUE = 1e4  # N·m: the constraint never slips; the motor limit bounds torque
CHECK_EVERY = 4  # physics steps between engagement checks (4 ms)
PLATE_STIFFNESS = 2e4  # N/m of the end plate on the head top
PLATE_DAMPING = 40.0  # N·s/m
JAM_DEPTH = 0.002  # m past the plate (sleeve bottomed, ~40 N): the thread cannot advance, the spindle stalls


def engaged(runner: NutRunner, fastener: ThreadedFastener, client: Any, *, keep: bool = False) -> bool:
    """Whether ``fastener``'s hex sits inside ``runner``'s socket, coaxial and within the entry angles.

    With ``keep`` the looser stay-coupled limits apply.
    """
    offset = entry_offset(runner, fastener, client, keep=keep)
    return offset is not None and abs(offset) < ANGLE_TOLERANCE


def entry_offset(runner: NutRunner, fastener: ThreadedFastener, client: Any, *,
                 keep: bool = False) -> float | None:
    """Head yaw in the socket from the nearest entry angle (rad), or None if not inside and coaxial."""
    link = client.getLinkState(runner.body, runner.spindle, computeForwardKinematics=1)
    socket: frames.Transform = (tuple(link[4]), tuple(link[5]))
    (x, y, z), q = frames.compose(frames.invert(socket), fastener.head_pose())
    lateral, insertion = (KEEP_LATERAL, KEEP_INSERTION) if keep else (LATERAL_TOLERANCE, MIN_INSERTION)
    if math.hypot(x, y) > lateral or z < insertion * fastener.height:
        return None
    axis = frames.rotate(q, (0.0, 0.0, 1.0))
    if axis[2] < math.cos(TILT_TOLERANCE):
        return None
    yaw = math.atan2(2 * (q[3] * q[2] + q[0] * q[1]), 1 - 2 * (q[1] ** 2 + q[2] ** 2))
    step = math.pi / 6
    return (yaw + step / 2) % step - step / 2


class SocketCoupling:
    """The one spindle–head gear constraint, if any."""

    def __init__(self, client: Any) -> None:
        self._p = client
        self.fastener: ThreadedFastener | None = None
        self.runner: NutRunner | None = None
        self._constraint = -1
        self.spindle_hold = 0.0
        self.relative = 0.0  # head angle − spindle angle while coupled
        self._penetration = 0.0
        self._jam: float | None = None  # spindle angle where a rising head jammed on the plate

    def couple(self, runner: NutRunner, fastener: ThreadedFastener, *, centre: bool = True) -> None:
        """Centre the socket on ``fastener``'s flats (ribs clear) and lock the spindle to its head."""
        self.release()
        offset = (entry_offset(runner, fastener, self._p) or 0.0) if centre else 0.0
        angle, velocity, _ = runner.spindle_state()
        self._p.resetJointState(runner.body, runner.spindle, angle + offset, velocity)
        self._constraint = int(self._p.createConstraint(fastener.body, REVOLUTE, runner.body, runner.spindle,
                                                        p.JOINT_GEAR, [0, 0, 1], [0, 0, 0], [0, 0, 0]))
        head = fastener.mem.hold[1] if fastener.mem.state is ThreadState.FASTENED else fastener.angle()
        self.relative = head - (angle + offset)
        # Across two bodies bullet's gear erp diverges: couple velocities only, remove drift in pre_step.
        self._p.changeConstraint(self._constraint, gearRatio=-1.0, maxForce=COUPLING_TORQUE, erp=0.0)
        self.runner, self.fastener = runner, fastener
        self.spindle_hold = runner.spindle_state()[0]
        self._p.setCollisionFilterPair(runner.body, fastener.body, runner.spindle, REVOLUTE, 0)
        self._penetration = self._plate_penetration()

    def release(self) -> None:
        """Remove the coupling (socket–head contact comes back only for a fastener still in its thread)."""
        if self._constraint >= 0:
            self._p.removeConstraint(self._constraint)
        if self.runner is not None and self.fastener is not None:
            self.runner.stall_torque = None
            self.runner.axial_load = 0.0
            if self.fastener.mem.state in (ThreadState.FASTENED, ThreadState.TURNING):
                # a pair filter overrides the group mask: never re-enable it for a free or carried part
                self._p.setCollisionFilterPair(self.runner.body, self.fastener.body, self.runner.spindle,
                                               REVOLUTE, 1)
        self._constraint, self.runner, self.fastener, self._jam = -1, None, None, None

    def pre_step(self, dt: float) -> None:
        """Stall the spindle while the coupled fastener has not broken away."""
        runner, fastener = self.runner, self.fastener
        if runner is None or fastener is None:
            return
        pen = self._plate_penetration()
        runner.axial_load = max(0.0, PLATE_STIFFNESS * pen + PLATE_DAMPING * (pen - self._penetration) / dt)
        self._penetration = pen
        if fastener.mem.state is ThreadState.FASTENED:
            self._p.resetJointState(runner.body, runner.spindle, self.spindle_hold, 0.0)
            runner.stall(dt)
            return
        spin, spin_rate = self._p.getJointState(runner.body, runner.spindle)[:2]
        rising = runner.velocity * fastener.hand > 0.0
        if self._jam is None and rising and pen > JAM_DEPTH:
            self._jam = spin  # the head is screwed into the end plate with the sleeve bottomed
        elif self._jam is not None and (not rising or pen < JAM_DEPTH / 2):
            self._jam = None
        if self._jam is not None:
            self._p.resetJointState(runner.body, runner.spindle, self._jam, 0.0)
            fastener.realign(self._jam + self.relative, 0.0)
            runner.stall(dt)
        else:
            runner.stall_torque = None
            fastener.realign(spin + self.relative, spin_rate)

    def _plate_penetration(self) -> float:
        """How far the head top is past the socket's end plate (m, positive = pressing)."""
        if self.runner is None or self.fastener is None:
            return 0.0
        link = self._p.getLinkState(self.runner.body, self.runner.spindle, computeForwardKinematics=1)
        head = self._p.getLinkState(self.fastener.body, REVOLUTE, computeForwardKinematics=1)
        axis = frames.z_axis(link[5])
        top = self.fastener.height
        hz = frames.z_axis(head[5])
        rel = [h + top * a - s for h, a, s in zip(head[4], hz, link[4], strict=True)]
        return sum(r * a for r, a in zip(rel, axis, strict=True)) - self.runner.depth

    def update(self, runner: NutRunner, candidates: list[ThreadedFastener],
               step: int) -> ThreadedFastener | None:
        """Couple or release after a step (geometry checked every few steps); return the coupled fastener."""
        current, look = self.fastener, step % CHECK_EVERY == 0
        if current is not None and (runner is not self.runner or current.mem.state not in
                                    (ThreadState.FASTENED, ThreadState.TURNING)
                                    or (look and not engaged(runner, current, self._p, keep=True))):
            self.release()
        if self.fastener is None and look:
            for f in candidates:
                if f.mem.state in (ThreadState.FASTENED, ThreadState.TURNING) and engaged(runner, f, self._p):
                    self.couple(runner, f)
                    break
        return self.fastener
