"""Helpers that drive the sim through the RobotBackend protocol, reading ground truth only to aim."""

from __future__ import annotations

import math

from primitives.geometry import Pose
from sim import frames
from sim.backend import PyBulletBackend

RPM_120 = 120 * 2 * math.pi / 60


def along_axis(pose: Pose, distance: float) -> Pose:
    """Return the pose ``distance`` metres out along ``pose``'s z axis, same orientation."""
    axis = frames.z_axis(pose.orientation)
    x, y, z = (p + distance * a for p, a in zip(pose.position, axis, strict=True))
    return Pose((x, y, z), pose.orientation)


def seat(backend: PyBulletBackend, fastener_id: str) -> None:
    """Put the socket on a fastener: hover, then descend while the spindle searches slowly."""
    head = backend.truth().fasteners[fastener_id].pose
    backend.move_tool(along_axis(head, 0.12), speed=0.2)
    backend.move_tool(along_axis(head, 0.03), speed=0.2)
    backend.set_spindle(1.0, 0.5)  # low search torque: at 2 N·m the ribs wedge on the flats
    for _ in range(4):
        backend.move_tool(along_axis(head, -0.008), speed=0.01, force_limit=30.0)
        backend.step(0.2)
        if backend.spindle().velocity == 0.0:  # stalled on the held head: the socket is on
            return


def unfasten(backend: PyBulletBackend, fastener_id: str, *, seconds: float = 6.0,
             velocity_sign: float = 1.0) -> float:
    """Spin at 120 rpm retracting at v = ω/360·P (per degree); return spindle turns until it came free."""
    pitch = {"M10": 1.5e-3, "M6": 1.0e-3, "M8": 1.25e-3}[backend.truth().fasteners[fastener_id].size]
    backend.set_spindle(velocity_sign * RPM_120, 60.0)
    start = backend.spindle().angle
    speed = math.degrees(RPM_120) / 360 * pitch
    chunk = 0.05
    for _ in range(int(seconds / chunk)):
        backend.move_tool(along_axis(backend.tool_pose(), speed * chunk), speed=speed, force_limit=80.0)
        if backend.truth().fasteners[fastener_id].removed:
            break
    return (backend.spindle().angle - start) / (2 * math.pi)
