"""Waiting for the gripper's fingers to come to rest, as a gripper controller reports "motion done".

A parallel gripper's controller reports at its status rate when the fingers have stopped: on
the commanded opening, or blocked by what they close on, pressing it with the commanded force.
The skills used to wait a fixed time that covered the slowest case (an open of 8 mm at the
fingers' 0.1 m/s takes 40 ms; the waits were 150–300 ms). :func:`settle_fingers` reads the
opening at the status rate instead and returns once it has not changed for two readings in a
row, never later than the fixed wait it replaces.
"""

from __future__ import annotations

from domain.robot_backend import GripperState
from primitives.primitive import Context

STATUS_PERIOD = 0.01  # s between the gripper's status readings (100 Hz)
STILL = 5e-5  # m of opening change between two readings that counts as standing still
STILL_READINGS = 2  # readings in a row that mean the fingers have stopped


def settle_fingers(ctx: Context, most: float) -> GripperState:
    """Wait until the fingers stand still, at most ``most`` seconds; return the gripper state then."""
    state = ctx.backend.gripper()
    waited, still = 0.0, 0
    while waited < most - 1e-9:
        step = min(STATUS_PERIOD, most - waited)
        ctx.backend.wait(step)
        waited += step
        now = ctx.backend.gripper()
        still = still + 1 if abs(now.width - state.width) < STILL else 0
        state = now
        if still >= STILL_READINGS:
            break
    return state
