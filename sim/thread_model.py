"""A threaded fastener: a multibody whose head turns and travels along its axis by the pitch.

Recipe (measured with pybullet 3.2.7): fixed base at the hole → prismatic z link →
revolute z link carrying the hex, coupled by a ``JOINT_GEAR`` constraint so travel = angle·P/2π;
default motors and damping zeroed, Izz inflated to 1e-5 kg·m², thread friction as a velocity motor
with force = running torque. Until the tool's measured torque reaches the breakaway torque the
head is held (its joint state reset every step), because torque passed through the socket
contact is unreliable. A seized fastener never breaks away; a stripped one loses the gear and
turns without travel; after ``engaged_length`` of travel the fastener is free. While the fingers
(not a socket) turn a head, its travel is put back on the thread law from its angle before every
step (:meth:`ThreadedFastener.follow_thread`): under the squeeze the gear row alone drifts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import pybullet as p

from domain import frames
from domain.frames import Quat, Transform, Vec3
from domain.iso_hex import HexSize, hex_size, thread_pitch
from sim.scenario import Cover, FastenerSpec, FaultKind
from sim.shape_cache import ShapeCache

PRISMATIC, REVOLUTE = 0, 1
LINKS = (-1, PRISMATIC, REVOLUTE)  # the base (at the hole), the travel link and the head
HEAD_FRICTION = 0.4  # lateral friction of a head or nut (zinc-plated steel)
STEEL = (0.62, 0.64, 0.68, 1.0)
STUD = (0.45, 0.45, 0.48, 1.0)
HEAD_INERTIA = 1e-3  # kg·m², inflated (≥ 1e-5 is needed) so the coupled solve converges at 100 iterations
LOCK_FORCE = 5000.0
CONTACT_TORQUE_TAU = 0.02  # s


class ThreadState(StrEnum):
    """Life of a fastener in the world (ground truth)."""

    FASTENED = "fastened"  # not broken away yet
    TURNING = "turning"  # broken away, still engaged
    FREE = "free"  # travelled past the engaged length
    HELD = "held"  # free and carried by the tool
    IN_BIN = "in-bin"
    MISSING = "missing"


@dataclass
class ThreadMemory:
    """The Python-side state of one fastener (snapshotted with the physics state)."""

    state: ThreadState
    hold: tuple[float, float]  # (travel m, angle rad) while fastened
    grip: Transform | None = None  # base pose relative to the tool while held
    contact_torque: float = 0.0  # low-passed loosening torque through finger contacts


def fastener_frame(spec: FastenerSpec, cover: Cover) -> Transform:
    """Pose of the hole on the cover's outer face: z along the fastener's outward axis (tilt applied)."""
    u, v, n = frames.cover_axes(cover.normal)
    pos = tuple(c + spec.at[0] * a + spec.at[1] * b for c, a, b in zip(cover.center, u, v, strict=True))
    quat = frames.cover_quat(cover.normal)
    tilt = frames.quat_mul(frames.quat_axis_angle((1.0, 0.0, 0.0), math.radians(spec.tilt_deg[0])),
                           frames.quat_axis_angle((0.0, 1.0, 0.0), math.radians(spec.tilt_deg[1])))
    del n
    return ((pos[0], pos[1], pos[2]), frames.quat_mul(quat, tilt))


class ThreadedFastener:
    """One screw or nut in the world, and the thread law that moves it."""

    def __init__(self, client: Any, shapes: ShapeCache, spec: FastenerSpec, cover: Cover, yaw: float) -> None:
        self._p = client
        self.spec = spec
        self.size: HexSize = hex_size(spec.size)
        self.height = self.size.height(spec.kind)
        self.pitch = thread_pitch(spec.size, spec.pitch_mm)  # m: the drawing's, or the coarse one
        self.hand = 1.0 if spec.hand == "right" else -1.0
        self.frame = fastener_frame(spec, cover)
        self.breakaway = spec.breakaway()
        self.running = spec.running()
        self.engaged = spec.engaged_length_mm * 1e-3
        travel = spec.initial_travel_mm * 1e-3
        angle = yaw + self.hand * travel * 2 * math.pi / self.pitch
        missing = spec.fault is FaultKind.MISSING
        self.mem = ThreadMemory(ThreadState.MISSING if missing else ThreadState.FASTENED, (travel, angle))
        self.body = -1 if missing else self._build(shapes)
        self.gear = -1
        if self.body >= 0:
            self._configure(travel, angle)

    def _build(self, shapes: ShapeCache) -> int:
        visual = shapes.hex_visual(self.size, self.height, STEEL)
        base_visual = -1
        if self.spec.kind == "nut":
            stud = self.height + 0.004
            base_visual = shapes.cylinder_visual(self.size.shank_radius, stud, STUD, z=stud / 2)
        mass = 7800.0 * self.size.s**2 * 0.87 * self.height
        return int(self._p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=base_visual,
            basePosition=self.frame[0], baseOrientation=self.frame[1],
            linkMasses=[0.002, mass],
            linkCollisionShapeIndices=[-1, shapes.hex_collision(self.size, self.height)],
            linkVisualShapeIndices=[-1, visual], linkPositions=[[0, 0, 0], [0, 0, 0]],
            linkOrientations=[[0, 0, 0, 1]] * 2, linkInertialFramePositions=[[0, 0, 0]] * 2,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_PRISMATIC, p.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1], [0, 0, 1]]))

    def _configure(self, travel: float, angle: float) -> None:
        c, b = self._p, self.body
        for j in (PRISMATIC, REVOLUTE):
            inertia = HEAD_INERTIA if j == REVOLUTE else 1e-5
            c.changeDynamics(b, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                             localInertiaDiagonal=[inertia, inertia, inertia], lateralFriction=HEAD_FRICTION)
        c.resetJointState(b, PRISMATIC, travel, 0.0)
        c.resetJointState(b, REVOLUTE, angle, 0.0)
        self.gear = int(c.createConstraint(b, REVOLUTE, b, PRISMATIC, p.JOINT_GEAR, [0, 0, 1],
                                           [0, 0, 0], [0, 0, 0]))
        self.apply_memory()

    # -- the law, applied every physics step -------------------------------------------------------
    def apply_memory(self) -> None:
        """Set motors, gear and collision filter from the Python-side state (also after a restore)."""
        if self.body < 0:
            return
        c, b, state = self._p, self.body, self.mem.state
        threaded = state in (ThreadState.FASTENED, ThreadState.TURNING) and not self._stripped_turning()
        ratio = -self.hand * 2 * math.pi / self.pitch
        c.changeConstraint(self.gear, gearRatio=ratio, maxForce=1e4 if threaded else 0.0,
                           relativePositionTarget=self.mem.hold[1] + ratio * self.mem.hold[0], erp=0.2)
        out = state in (ThreadState.FREE, ThreadState.HELD, ThreadState.IN_BIN)
        # a free part rests on the end of its thread (the head–plate contact is filtered, so an
        # unlocked slide would let it fall through the cover); carried parts keep their shape
        c.setJointMotorControl2(b, REVOLUTE, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                force=LOCK_FORCE if state in (ThreadState.HELD, ThreadState.IN_BIN)
                                else self.running if threaded or self._stripped_turning() or out else 0.0)
        c.setJointMotorControl2(b, PRISMATIC, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                force=LOCK_FORCE if self._stripped_turning() or out else 0.0)
        enabled = 0 if state in (ThreadState.HELD, ThreadState.IN_BIN) else 1
        c.setCollisionFilterGroupMask(b, REVOLUTE, enabled, enabled)

    def _lead(self) -> float:
        """Return the travel per radian of a turning head (m/rad): none once stripped."""
        return 0.0 if self._stripped_turning() else self.hand * self.pitch / (2 * math.pi)

    def _stripped_turning(self) -> bool:
        return self.spec.fault is FaultKind.STRIPPED and self.mem.state is ThreadState.TURNING

    def hold(self) -> None:
        """Keep a fastened head where it is (called each step while the tool may load it)."""
        if self.mem.state is ThreadState.FASTENED:
            travel, angle = self.mem.hold
            self._p.resetJointState(self.body, PRISMATIC, travel, 0.0)
            self._p.resetJointState(self.body, REVOLUTE, angle, 0.0)

    def realign(self, angle: float, velocity: float) -> None:
        """Put a turning head at ``angle`` and ``velocity`` on its thread law (removes coupling drift)."""
        (z, _, _, _), (theta, _, _, _) = self._p.getJointStates(self.body, (PRISMATIC, REVOLUTE))
        lead = self._lead()
        self._p.resetJointState(self.body, PRISMATIC, z + (angle - theta) * lead, velocity * lead)
        self._p.resetJointState(self.body, REVOLUTE, angle, velocity)

    def follow_thread(self) -> None:
        """Put a turning head's travel back on its thread law, from its angle (the gear's drift removed).

        Under the fingers' squeeze bullet's gear row does not hold the travel link of an M5–M6 nut
        (its error grew 1.2× a step from a few degrees until the nut slid 1.7 mm down its stud
        within 0.2 s and the fingers closed over its top): a thread never lets a nut slide
        without turning, so the travel is set from the angle before each step. A stripped thread
        does not advance at all (its travel link's 5 kN lock let the fingers drag an M6 0.5 mm
        up its stud and then push it 0.8 mm into the hole), so it stays where it broke away.
        """
        if self.mem.state is not ThreadState.TURNING:
            return
        (theta, omega, _, _), = self._p.getJointStates(self.body, (REVOLUTE,))
        lead = self._lead()
        travel, angle = self.mem.hold
        self._p.resetJointState(self.body, PRISMATIC, travel + (theta - angle) * lead, omega * lead)

    def load(self, loosening_torque: float) -> None:
        """Report the tool's measured torque on this head (positive loosens); may break it away."""
        if self.mem.state is ThreadState.FASTENED and loosening_torque * self.hand >= self.breakaway:
            self.mem.state = ThreadState.TURNING
            self.apply_memory()

    def load_contact(self, loosening_torque: float, dt: float) -> None:
        """Report the torque finger contacts put on the head, low-passed over ``CONTACT_TORQUE_TAU``.

        Rigid contacts give one-step impulse spikes (a 4 N touch can carry 100 N for 1 ms); a
        thread breaks away on a sustained torque, so the spikes are filtered out first.
        """
        mem = self.mem
        mem.contact_torque += (loosening_torque - mem.contact_torque) * min(1.0, dt / CONTACT_TORQUE_TAU)
        self.load(mem.contact_torque)

    def check_free(self) -> bool:
        """Free the fastener once it has travelled its engaged length; return whether it just came free."""
        if self.mem.state is ThreadState.TURNING and self.travel() >= self.engaged:
            self.mem.state = ThreadState.FREE
            self.apply_memory()
            return True
        return False

    def grab(self, tool_pose: Transform) -> None:
        """Let the tool carry the free fastener from now on."""
        base = self._p.getBasePositionAndOrientation(self.body)
        self.mem.grip = frames.compose(frames.invert(tool_pose), (tuple(base[0]), tuple(base[1])))
        self.mem.state = ThreadState.HELD
        self.apply_memory()

    def follow(self, tool_pose: Transform) -> None:
        """Move a held fastener with the tool."""
        if self.mem.state is ThreadState.HELD and self.mem.grip is not None:
            pos, orn = frames.compose(tool_pose, self.mem.grip)
            self._p.resetBasePositionAndOrientation(self.body, pos, orn)

    def drop_in_bin(self, position: Vec3) -> None:
        """Put the held fastener in the parts bin."""
        self._p.resetBasePositionAndOrientation(self.body, position, frames.IDENTITY)
        self.mem.state, self.mem.grip = ThreadState.IN_BIN, None
        self.apply_memory()

    # -- ground truth --------------------------------------------------------------------------------
    def travel(self) -> float:
        """Axial travel out of the hole in metres."""
        return 0.0 if self.body < 0 else float(self._p.getJointState(self.body, PRISMATIC)[0])

    def angle(self) -> float:
        """Head angle about the axis in radians."""
        return 0.0 if self.body < 0 else float(self._p.getJointState(self.body, REVOLUTE)[0])

    def head_pose(self) -> Transform:
        """Pose of the head's top face centre, z along the outward axis, x through a flat."""
        if self.body < 0:
            return self.frame
        link = self._p.getLinkState(self.body, REVOLUTE, computeForwardKinematics=1)
        frame: Transform = (tuple(link[4]), tuple(link[5]))
        return frames.compose(frame, ((0.0, 0.0, self.height), frames.IDENTITY))

    def head_orientation(self) -> Quat:
        """Orientation part of :meth:`head_pose`."""
        return self.head_pose()[1]
