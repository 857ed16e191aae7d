"""Free-space moves between work poses that keep the tool clear of the pack.

A move to a work pose on the same cover backs off along the normal to the
approach height, slides parallel to the cover and comes in along the normal.
A move to another cover (or another orientation) goes up to the safe height
first, turns there, comes down beside the target's approach point and then in.
"""

from __future__ import annotations

import numpy as np

from domain.frames import vector_angle
from domain.geometry import Pose
from primitives.motion.approach import axis_of
from primitives.safety_guard import SafetyGuard

SAFE_Z = 0.35  # m, world height above everything in the cell
APPROACH = 0.06  # m, stand-off along the normal of the work pose before the last straight move
FAST = 0.25  # m/s in free space
SAME_PLANE = 0.05  # rad between tool axes that counts as the same cover orientation


def transit(guard: SafetyGuard, target: Pose, *, approach: float = APPROACH, speed: float = FAST) -> None:
    """Move to ``target`` along a collision-free path, ending with a straight approach along its axis."""
    here = guard.backend.tool_pose()
    axis_here, axis_there = axis_of(here), axis_of(target)
    pos_here = np.asarray(here.position, dtype=np.float64)
    pos_there = np.asarray(target.position, dtype=np.float64)
    pre = pos_there + approach * axis_there
    if vector_angle(axis_here, axis_there) < SAME_PLANE:
        height_here = float((pos_here - pos_there) @ axis_there)
        if height_here < approach:
            guard.move(_pose(pos_here + (approach - height_here) * axis_there, here.orientation), speed=speed)
        guard.move(_pose(pre, target.orientation), speed=speed)
    else:
        top = max(SAFE_Z, float(pos_here[2]))
        guard.move(_pose(np.array([pos_here[0], pos_here[1], top]), here.orientation), speed=speed)
        guard.move(
            _pose(np.array([pre[0], pre[1], max(top, float(pre[2]))]), target.orientation), speed=speed
        )
        guard.move(_pose(pre, target.orientation), speed=speed)
    guard.move(target, speed=speed)


def back_off(guard: SafetyGuard, distance: float, *, force_limit: float = 1e4) -> None:
    """Back the tool off along its own axis (away from the work), unguarded by the contact limit."""
    here = guard.backend.tool_pose()
    away = np.asarray(here.position, dtype=np.float64) + distance * axis_of(here)
    guard.backend.move_tool(_pose(away, here.orientation), speed=0.05, force_limit=force_limit)


def _pose(position: np.ndarray, orientation: tuple[float, float, float, float]) -> Pose:
    return Pose((float(position[0]), float(position[1]), float(position[2])), orientation)
