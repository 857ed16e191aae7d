"""A reference unfastening aimed with ground truth: what the sim bench and the sim tests drive.

Not a primitive (primitives never see truth): it seats the socket by a slow low-torque search
and then runs the cooperated motion of the vision paper, spindle at ω while retracting at
v = ω/360·P (P per turn, ω in °/s), until the fastener comes free.
"""

from __future__ import annotations

import math

from domain import frames
from domain.geometry import Pose
from domain.iso_hex import hex_size
from sim.backend import PyBulletBackend

RPM_120 = 120 * 2 * math.pi / 60
SEARCH_SPEED = 1.0  # rad/s
SEARCH_TORQUE = 0.5  # N·m: at 2 N·m the ribs wedge on the flats


def along_axis(pose: Pose, distance: float) -> Pose:
    """Return the pose ``distance`` metres out along ``pose``'s z axis, same orientation."""
    axis = frames.z_axis(pose.orientation)
    x, y, z = (p + distance * a for p, a in zip(pose.position, axis, strict=True))
    return Pose((x, y, z), pose.orientation)


def seat(backend: PyBulletBackend, fastener_id: str, *, direction: float = 1.0) -> bool:
    """Put the socket on a fastener: hover out along its axis, descend while the spindle searches."""
    head = backend.truth().fasteners[fastener_id].pose
    approach = along_axis(head, 0.12)
    here = backend.tool_pose()
    safe = max(here.position[2], approach.position[2]) + 0.05
    backend.move_tool(Pose((here.position[0], here.position[1], safe), here.orientation), speed=0.3)
    above = Pose((approach.position[0], approach.position[1], safe), approach.orientation)
    backend.move_tool(above, speed=0.3)
    backend.move_tool(approach, speed=0.3)
    backend.move_tool(along_axis(head, 0.03), speed=0.2)
    backend.set_spindle(direction * SEARCH_SPEED, SEARCH_TORQUE)
    for _ in range(4):
        backend.move_tool(along_axis(head, -0.008), speed=0.01, force_limit=30.0)
        backend.wait(0.2)
        if backend.spindle().velocity == 0.0:  # stalled on the held head: the socket is on
            return True
    return False


def unfasten(backend: PyBulletBackend, fastener_id: str, *, seconds: float = 6.0,
             velocity_sign: float = 1.0, torque_limit: float = 60.0) -> float:
    """Spin at 120 rpm retracting at v = ω/360·P; return the spindle turns until it came free."""
    pitch = hex_size(backend.truth().fasteners[fastener_id].size).pitch
    backend.set_spindle(velocity_sign * RPM_120, torque_limit)
    start = backend.spindle().angle
    speed = math.degrees(RPM_120) / 360 * pitch
    chunk = 0.05
    for _ in range(int(seconds / chunk)):
        backend.move_tool(along_axis(backend.tool_pose(), speed * chunk), speed=speed, force_limit=80.0)
        if backend.truth().fasteners[fastener_id].removed:
            break
    backend.set_spindle(0.0, torque_limit)
    return (backend.spindle().angle - start) / (2 * math.pi)
